// The ROS adapter's DDS-free core: the stack's messages as ROS messages,
// cmd_vel and Joy as OperatorInput, and the configuration's names and QoS.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "adapter.hpp"
#include "chassis/service/door.hpp"
#include "chassis/service/vehicle.hpp"
#include "chassis/testing/process.hpp"
#include "convert.hpp"

namespace chassis::ros_adapter {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(RosAdapter, TimeSplitsIntoSecondsAndNanoseconds) {
  EXPECT_EQ(to_ros_time(1'500'000'001).sec, 1);
  EXPECT_EQ(to_ros_time(1'500'000'001).nanosec, 500'000'001u);
  // Before the epoch: floor seconds, nanoseconds still in [0, 1e9).
  EXPECT_EQ(to_ros_time(-1).sec, -1);
  EXPECT_EQ(to_ros_time(-1).nanosec, 999'999'999u);
  EXPECT_EQ(from_ros_time(to_ros_time(1'797'000'000'123'456'789)), 1'797'000'000'123'456'789);
}

TEST(RosAdapter, OdometryIsPoseInOdomAndTwistInTheBody) {
  msg::Odometry o{};
  o.header.stamp_ns = 2'000'000'005;
  o.x_m = 1.5;
  o.y_m = -2;
  o.yaw_rad = M_PI / 2;
  o.vx_mps = 0.8;
  o.vy_mps = 0.1;
  o.wz_radps = -0.2;
  OdometryOut f;
  f.pose_variance = {0.04, 0.09, 0.01};
  const auto r = to_ros(o, f);
  EXPECT_EQ(r.header.frame_id, "odom");
  EXPECT_EQ(r.child_frame_id, "base_link");
  EXPECT_EQ(r.header.stamp.sec, 2);
  EXPECT_EQ(r.header.stamp.nanosec, 5u);
  EXPECT_EQ(r.pose.pose.position.x, 1.5);
  EXPECT_EQ(r.pose.pose.position.y, -2);
  EXPECT_NEAR(r.pose.pose.orientation.z, std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(r.pose.pose.orientation.w, std::sqrt(0.5), 1e-12);
  EXPECT_EQ(r.twist.twist.linear.x, 0.8);
  EXPECT_EQ(r.twist.twist.linear.y, 0.1);
  EXPECT_EQ(r.twist.twist.angular.z, -0.2);
  EXPECT_EQ(r.pose.covariance[0], 0.04);
  EXPECT_EQ(r.pose.covariance[7], 0.09);
  EXPECT_EQ(r.pose.covariance[35], 0.01);
  EXPECT_EQ(r.pose.covariance[14], 1e-9);  // z: a ground vehicle's, known
  EXPECT_EQ(r.pose.covariance[1], 0.0);
  const auto tf = to_tf(o, f);
  ASSERT_EQ(tf.transforms.size(), 1u);
  EXPECT_EQ(tf.transforms[0].header.frame_id, "odom");
  EXPECT_EQ(tf.transforms[0].child_frame_id, "base_link");
  EXPECT_EQ(tf.transforms[0].transform.translation.x, 1.5);
  EXPECT_EQ(tf.transforms[0].transform.rotation, r.pose.pose.orientation);
}

TEST(RosAdapter, JointStateNamesEachWheel) {
  msg::WheelState w{};
  w.header.stamp_ns = 7;
  for (int i = 0; i < 4; ++i) {
    w.position_rad[i] = i * 1.5;
    w.speed_radps[i] = -i;
  }
  const auto j = to_ros(w, {"a", "b", "c", "d"});
  EXPECT_EQ(j.name, (std::vector<std::string>{"a", "b", "c", "d"}));
  EXPECT_EQ(j.position, (std::vector<double>{0, 1.5, 3, 4.5}));
  EXPECT_EQ(j.velocity, (std::vector<double>{0, -1, -2, -3}));
  EXPECT_TRUE(j.effort.empty());
  EXPECT_EQ(j.header.stamp.nanosec, 7u);
}

TEST(RosAdapter, DiagnosticsKeepLevelSourceAndKey) {
  msg::Diagnostic d{};
  d.header.source = "planner@host";
  d.level = msg::DiagnosticLevel::Fatal;
  d.key = "operator_input.not_finite";
  d.code = 3;
  d.message = "refused";
  const auto s = to_ros(d, "chassis");
  EXPECT_EQ(s.level, ros::DiagnosticStatus::ERROR);
  EXPECT_EQ(s.name, "planner@host: operator_input.not_finite");
  EXPECT_EQ(s.message, "refused");
  EXPECT_EQ(s.hardware_id, "chassis");
  ASSERT_EQ(s.values.size(), 4u);
  EXPECT_EQ(s.values[1].key, "code");
  EXPECT_EQ(s.values[1].value, "3");
  EXPECT_EQ(to_ros_level(msg::DiagnosticLevel::Info), ros::DiagnosticStatus::OK);
  EXPECT_EQ(to_ros_level(msg::DiagnosticLevel::Warn), ros::DiagnosticStatus::WARN);

  msg::ServiceStatus st{};
  st.service = "planner";
  st.host = "local";
  st.state = msg::ServiceState::Ready;
  EXPECT_EQ(to_ros(st, "chassis", false).level, ros::DiagnosticStatus::OK);
  EXPECT_EQ(to_ros(st, "chassis", false).name, "chassis: planner@local");
  EXPECT_EQ(to_ros(st, "chassis", true).level, ros::DiagnosticStatus::STALE);
  EXPECT_EQ(estop_status(true, "teleop: button", "chassis").level, ros::DiagnosticStatus::ERROR);
  EXPECT_EQ(estop_status(true, "teleop: button", "chassis").message, "engaged: teleop: button");
}

ros::Twist twist(double vx, double vy, double wz) {
  ros::Twist t;
  t.linear.x = vx;
  t.linear.y = vy;
  t.angular.z = wz;
  return t;
}

TEST(RosAdapter, CmdVelIsADirectVelocityWithTheStreamAsDeadman) {
  const auto r = from_cmd_vel(twist(0.5, -0.2, 0.1), std::nullopt, 0, {});
  ASSERT_TRUE(r.input.has_value());
  EXPECT_FALSE(r.refusal.has_value());
  EXPECT_FALSE(r.notice.has_value());
  EXPECT_TRUE(r.input->direct_velocity);
  EXPECT_EQ(r.input->mode, msg::DriveMode::Omni);
  EXPECT_EQ(r.input->input, msg::InputSource::Ros);
  EXPECT_EQ(r.input->vx_mps, 0.5);
  EXPECT_EQ(r.input->vy_mps, -0.2);
  EXPECT_EQ(r.input->wz_radps, 0.1);
  EXPECT_TRUE(r.input->deadman);
  // A zero Twist is a stop: the controls let go.
  const auto zero = from_cmd_vel(twist(0, 0, 0), std::nullopt, 0, {});
  ASSERT_TRUE(zero.input.has_value());
  EXPECT_FALSE(zero.input->deadman);
}

TEST(RosAdapter, CmdVelWithANonFiniteComponentIsRefused) {
  for (int i = 0; i < 6; ++i) {
    ros::Twist t = twist(0.5, 0, 0);
    double* parts[6] = {&t.linear.x, &t.linear.y, &t.linear.z, &t.angular.x, &t.angular.y, &t.angular.z};
    *parts[i] = i % 2 == 0 ? kNaN : -std::numeric_limits<double>::infinity();
    const auto r = from_cmd_vel(t, std::nullopt, 0, {});
    EXPECT_FALSE(r.input.has_value()) << i;
    ASSERT_TRUE(r.refusal.has_value()) << i;
    EXPECT_EQ(r.refusal->key, "cmd_vel.not_finite");
  }
  // Finite but absurd values pass on: the planner's limits refuse them
  // (operator_input.velocity_range) and say which limit.
  const auto absurd = from_cmd_vel(twist(1e300, 0, 0), std::nullopt, 0, {});
  ASSERT_TRUE(absurd.input.has_value());
  EXPECT_EQ(absurd.input->vx_mps, 1e300);
}

TEST(RosAdapter, CmdVelAxesAGroundVehicleLacksAreIgnoredWithANotice) {
  ros::Twist t = twist(0.3, 0, 0);
  t.angular.x = 0.2;
  const auto r = from_cmd_vel(t, std::nullopt, 0, {});
  ASSERT_TRUE(r.input.has_value());
  ASSERT_TRUE(r.notice.has_value());
  EXPECT_EQ(r.notice->key, "cmd_vel.ignored_axes");
  EXPECT_EQ(r.input->vx_mps, 0.3);
}

TEST(RosAdapter, TwistStampedAgeIsJudgedOnlyWhenAsked) {
  const std::int64_t now = 1'000'000'000'000;
  // Not judged by default: a zero stamp (a publisher that leaves the header
  // empty) is accepted.
  EXPECT_TRUE(from_cmd_vel(twist(0.1, 0, 0), 0, now, {}).input.has_value());
  CmdVelRules rules{200'000'000};
  EXPECT_TRUE(from_cmd_vel(twist(0.1, 0, 0), now - 150'000'000, now, rules).input.has_value());
  const auto old = from_cmd_vel(twist(0.1, 0, 0), now - 250'000'000, now, rules);
  ASSERT_TRUE(old.refusal.has_value());
  EXPECT_EQ(old.refusal->key, "cmd_vel.stale");
  EXPECT_TRUE(from_cmd_vel(twist(0.1, 0, 0), now + 250'000'000, now, rules).refusal.has_value());
  const auto zero = from_cmd_vel(twist(0.1, 0, 0), 0, now, rules);
  ASSERT_TRUE(zero.refusal.has_value());
  EXPECT_NE(zero.refusal->message.find("zero"), std::string::npos);
}

ros::Joy joy(std::vector<float> axes, std::vector<std::int32_t> buttons) {
  ros::Joy j;
  j.axes = std::move(axes);
  j.buttons = std::move(buttons);
  return j;
}

JoyMapping small_mapping() {
  const auto n = config::Node::parse(R"(
axes: {x: {index: 1}, y: {index: 0}, yaw: {index: 2, invert: true}}
controls: {deadman: 0, estop: 1, turbo: {axis: 3, below: -0.5}, reset: 2}
modes: {rotate: 3}
rearm_after_ms: 300
)",
                                     "joy.yaml");
  auto m = read_joy_mapping(n);
  n.check_all_used();
  return m;
}

TEST(RosAdapter, JoyAxesAndButtonsMapToTheOperatorInput) {
  JoyInput in(small_mapping());
  auto r = in.on_joy(joy({0.25f, 0.5f, 0.75f, 1.0f}, {0, 0, 0, 0}), 1'000'000'000);
  ASSERT_TRUE(r.input.has_value());
  EXPECT_EQ(r.input->stick_x, 0.5);
  EXPECT_EQ(r.input->stick_y, 0.25);
  EXPECT_EQ(r.input->stick_yaw, -0.75);
  EXPECT_FALSE(r.input->direct_velocity);
  EXPECT_FALSE(r.input->turbo);
  EXPECT_EQ(r.input->mode, msg::DriveMode::Omni);
  r = in.on_joy(joy({0, 0, 0, -0.9f}, {1, 1, 0, 1}), 1'050'000'000);
  ASSERT_TRUE(r.input.has_value());
  EXPECT_TRUE(r.input->deadman);
  EXPECT_TRUE(r.input->estop);
  EXPECT_TRUE(r.input->turbo);
  EXPECT_EQ(r.input->mode, msg::DriveMode::Rotate);
  EXPECT_EQ(r.input->buttons, 0b1011u);
}

TEST(RosAdapter, JoyDeadmanCountsOnlyAfterItWasSeenReleased) {
  JoyInput in(small_mapping());
  // Held from the first message: not armed.
  auto r = in.on_joy(joy({0, 0, 0, 1}, {1, 0, 0, 0}), 1'000'000'000);
  EXPECT_FALSE(r.input->deadman);
  r = in.on_joy(joy({0, 0, 0, 1}, {0, 0, 0, 0}), 1'050'000'000);
  r = in.on_joy(joy({0, 0, 0, 1}, {1, 0, 0, 0}), 1'100'000'000);
  EXPECT_TRUE(r.input->deadman);
  // The stream falls silent longer than rearm_after_ms: held again, not armed.
  r = in.on_joy(joy({0, 0, 0, 1}, {1, 0, 0, 0}), 1'500'000'000);
  EXPECT_FALSE(r.input->deadman);
  EXPECT_FALSE(in.deadman_armed());
}

TEST(RosAdapter, JoyWithoutAMappedButtonIsRefused) {
  JoyInput in(small_mapping());
  const auto r = in.on_joy(joy({0, 0, 0, 1}, {0}), 1);
  EXPECT_FALSE(r.input.has_value());
  ASSERT_TRUE(r.refusal.has_value());
  EXPECT_EQ(r.refusal->key, "joy.mapping");
  EXPECT_NE(r.refusal->message.find("controls.estop (button 1)"), std::string::npos) << r.refusal->message;
}

// What the adapter publishes passes OperatorInput's door rule first
// (main.cpp: service::at_the_door with the `vehicle:` file's limits).
service::InputLimits table1_limits() {
  return service::InputLimits::from_vehicle(
      service::load_vehicle(config::Node::load_file(testing::source_path("deploy/vehicles/table1.yaml"))));
}

TEST(RosAdapter, CmdVelBeyondTheVehicleIsRefusedAtTheDoor) {
  const auto limits = table1_limits();
  ros::Twist t{};
  t.linear.x = 0.5;
  auto r = from_cmd_vel(t, std::nullopt, 0, {});
  ASSERT_TRUE(r.input.has_value());
  EXPECT_TRUE(service::at_the_door(*r.input, limits).pass.has_value());
  // 50 m/s converts (it is finite) but never passes the door.
  t.linear.x = 50;
  r = from_cmd_vel(t, std::nullopt, 0, {});
  ASSERT_TRUE(r.input.has_value());
  const auto door = service::at_the_door(*r.input, limits);
  EXPECT_FALSE(door.pass.has_value());
  ASSERT_TRUE(door.refusal.has_value());
  EXPECT_EQ(door.refusal->key, "operator_input.velocity_range");
}

TEST(RosAdapter, JoyAxesOutOfRangeOrNotFiniteAreRefusedAtTheDoorButTheEStopCounts) {
  const auto limits = table1_limits();
  JoyInput in(small_mapping());
  // Axis 1 (x) NaN: the conversion passes axes as they come; the door refuses.
  auto r = in.on_joy(joy({0, kNaN, 0, 1}, {0, 0, 0, 0}), 1'000'000'000);
  ASSERT_TRUE(r.input.has_value());
  auto door = service::at_the_door(*r.input, limits);
  EXPECT_FALSE(door.pass.has_value());
  EXPECT_EQ(door.refusal->key, "operator_input.not_finite");
  // Axis 0 (y) at 5: outside [-1, 1]; with the e-stop button held, the stop alone goes on.
  r = in.on_joy(joy({5, 0, 0, 1}, {1, 1, 0, 0}), 1'050'000'000);
  ASSERT_TRUE(r.input.has_value());
  door = service::at_the_door(*r.input, limits);
  EXPECT_EQ(door.refusal->key, "operator_input.stick_range");
  ASSERT_TRUE(door.pass.has_value());
  EXPECT_TRUE(door.pass->estop);
  EXPECT_FALSE(door.pass->deadman);
  EXPECT_EQ(door.pass->stick_y, 0.0);
}

TEST(RosAdapter, ConfigurationNamesTopicsAsRosDoes) {
  const auto c = read_config(config::Node::parse("{}", "empty.yaml"));
  EXPECT_EQ(c.cmd_vel.dds_name, "rt/cmd_vel");
  EXPECT_EQ(c.odom.dds_name, "rt/odom");
  EXPECT_EQ(c.tf.dds_name, "rt/tf");
  EXPECT_EQ(c.joint_states.dds_name, "rt/joint_states");
  EXPECT_EQ(c.diagnostics.dds_name, "rt/diagnostics");
  EXPECT_EQ(c.estop.dds_name, "rt/estop");
  EXPECT_TRUE(c.reset_enabled);
  EXPECT_EQ(c.reset.dds_name, "rt/reset");
  EXPECT_EQ(c.reset.qos, ros_default_qos());
  EXPECT_EQ(c.cmd_vel.qos, ros_default_qos());
  EXPECT_EQ(c.joy.qos, ros_sensor_data_qos());
  EXPECT_EQ(c.odom.qos.depth, 10);
  EXPECT_EQ(c.tf.qos.depth, 100);
  EXPECT_EQ(c.estop.qos.durability, dds::Durability::TransientLocal);
  EXPECT_TRUE(c.cmd_vel_enabled);
  EXPECT_FALSE(c.cmd_vel_stamped);

  // A namespace moves relative names below it; absolute ones stay.
  const auto ns = read_config(config::Node::parse(
      "namespace: /robot1\nodom: {topic: wheel_odom, qos: sensor_data}\ncmd_vel: {stamped: true, qos: {depth: 1}}\n",
      "ns.yaml"));
  EXPECT_EQ(ns.odom.dds_name, "rt/robot1/wheel_odom");
  EXPECT_EQ(ns.odom.ros_name, "/robot1/wheel_odom");
  EXPECT_EQ(ns.odom.qos, ros_sensor_data_qos());
  EXPECT_EQ(ns.cmd_vel.dds_name, "rt/robot1/cmd_vel");
  EXPECT_EQ(ns.cmd_vel.qos.depth, 1);
  EXPECT_EQ(ns.cmd_vel.qos.reliability, dds::Reliability::Reliable);
  EXPECT_TRUE(ns.cmd_vel_stamped);
  EXPECT_EQ(ns.tf.dds_name, "rt/tf");
  EXPECT_EQ(ns.diagnostics.dds_name, "rt/diagnostics");
  EXPECT_EQ(ns.reset.dds_name, "rt/robot1/reset");
}

// A reset from ROS is one press: set, then clear, both at neutral, so a
// second press is an edge again and neither moves the vehicle.
TEST(RosAdapter, AResetPressIsAnEdgeAtNeutral) {
  const auto press = reset_press();
  EXPECT_TRUE(press[0].reset);
  EXPECT_FALSE(press[1].reset);
  for (const auto& in : press) {
    EXPECT_EQ(in.input, msg::InputSource::Ros);
    EXPECT_FALSE(in.deadman);
    EXPECT_FALSE(in.estop);
    EXPECT_TRUE(in.direct_velocity);
    EXPECT_EQ(in.vx_mps, 0.0);
    EXPECT_EQ(in.vy_mps, 0.0);
    EXPECT_EQ(in.wz_radps, 0.0);
  }
  const auto off = read_config(config::Node::parse("reset: {enabled: false}\n", "off.yaml"));
  EXPECT_FALSE(off.reset_enabled);
}

TEST(RosAdapter, ConfigurationErrorsSayWhere) {
  auto error_of = [](const std::string& yaml) -> std::string {
    try {
      read_config(config::Node::parse(yaml, "bad.yaml"));
    } catch (const config::Error& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(error_of("odom: {topic: 'odom//x'}").find("bad.yaml:1"), std::string::npos);
  EXPECT_NE(error_of("odom: {topic: '2odom'}").find("must not start with a digit"), std::string::npos);
  EXPECT_NE(error_of("joy: {enabled: true}").find("both enabled"), std::string::npos);
  EXPECT_NE(error_of("cmd_vel: {qos: {depth: 0}}").find("depth"), std::string::npos);
  EXPECT_NE(error_of("namespace: 'a b'").find("not allowed"), std::string::npos);
}

}  // namespace
}  // namespace chassis::ros_adapter
