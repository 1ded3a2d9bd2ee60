// The door rules (libs/service validate.hpp) and who may release a stop
// (authority.hpp), without DDS.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <cmath>
#include <limits>

#include "chassis/config/config.hpp"
#include "chassis/service/authority.hpp"
#include "chassis/service/door.hpp"
#include "chassis/service/validate.hpp"
#include "chassis/service/vehicle.hpp"
#include "chassis/testing/process.hpp"

namespace chassis::service {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
const double kNan = std::nan("");

InputLimits table1() {
  return InputLimits::from_vehicle(
      load_vehicle(config::Node::load_file(testing::source_path("deploy/vehicles/table1.yaml"))));
}

TEST(InputLimits, BodyLimitsFollowFromTheWheelLimitThroughTheKinematics) {
  const auto l = table1();
  // R = 0.225 m, 14 rad/s: 3.15 m/s straight ahead or sideways; yaw on the
  // spot needs (L + W) / 2 / R = 8.31 rad/s of wheel per rad/s.
  EXPECT_NEAR(l.vx_mps, 3.15, 1e-9);
  EXPECT_NEAR(l.vy_mps, 3.15, 1e-9);
  EXPECT_NEAR(l.speed_mps, 3.15, 1e-9);
  EXPECT_NEAR(l.yaw_rate_radps, 14.0 * 0.225 / 1.87, 1e-9);
  EXPECT_NEAR(l.accel_mps2, 50.0 * 0.225, 1e-9);
  EXPECT_DOUBLE_EQ(l.wheel_speed_radps, 14.0);
  EXPECT_DOUBLE_EQ(l.measured_wheel_speed_radps, 28.0);
}

TEST(InputLimits, TighteningNeverWidens) {
  InputLimits mine;
  mine.speed_mps = 2.0;
  mine.vx_mps = 100.0;
  const auto l = table1().tighten(mine);
  EXPECT_DOUBLE_EQ(l.speed_mps, 2.0);
  EXPECT_NEAR(l.vx_mps, 3.15, 1e-9);
}

msg::WheelTargets targets(double w) {
  msg::WheelTargets t{};
  t.header.source = "distributor@local";
  t.enable = true;
  t.speed_radps = {w, w, w, w};
  t.body_vx_mps = w * 0.225;
  t.scale = 1.0;
  return t;
}

TEST(InputRules, WheelTargetsBeyondTheWheelLimitOrNotFiniteAreRefusedNotClamped) {
  const auto l = table1();
  EXPECT_FALSE(check(targets(3.56), l));
  EXPECT_FALSE(check(targets(14.0), l)) << "a desaturated target sits exactly at the limit";
  for (double bad : {kInf, -kInf, kNan, 1e300, 14.01}) {
    auto t = targets(3.56);
    t.speed_radps[2] = bad;
    const auto why = check(t, l);
    ASSERT_TRUE(why) << bad;
    EXPECT_EQ(why->key, std::isfinite(bad) ? "wheel_targets.speed" : "wheel_targets.not_finite");
    EXPECT_NE(why->message.find("distributor@local"), std::string::npos) << why->message;
    EXPECT_NE(why->message.find("speed_radps[2]"), std::string::npos) << why->message;
  }
  auto t = targets(1.0);
  t.accel_radps2[0] = 1e300;
  EXPECT_EQ(check(t, l)->key, "wheel_targets.accel");
  t = targets(1.0);
  t.scale = 2;
  EXPECT_EQ(check(t, l)->key, "wheel_targets.scale");
  t = targets(1.0);
  t.body_wz_radps = kNan;
  EXPECT_EQ(check(t, l)->key, "wheel_targets.not_finite");
}

TEST(InputRules, MotorCommands) {
  const auto l = table1();
  msg::MotorCommands c{};
  c.enable = true;
  c.speed_radps = {3.0, 3.0, 3.0, 3.0};
  EXPECT_FALSE(check(c, l));
  c.speed_radps[1] = 1e300;
  EXPECT_EQ(check(c, l)->key, "motor_commands.speed");
  c.speed_radps[1] = kNan;
  EXPECT_EQ(check(c, l)->key, "motor_commands.not_finite");
  c.speed_radps[1] = 0;
  c.throttle_pct[3] = 101;
  EXPECT_EQ(check(c, l)->key, "motor_commands.throttle");
  c.throttle_pct[3] = 0;
  c.mode = static_cast<msg::CommandMode>(7);
  EXPECT_EQ(check(c, l)->key, "motor_commands.mode");
}

TEST(InputRules, BodySetpointAndOperatorInput) {
  const auto l = table1();
  msg::BodySetpoint sp{};
  sp.enable = true;
  sp.vx_mps = 0.8;
  EXPECT_FALSE(check(sp, l));
  sp.vx_mps = 3.2;
  EXPECT_EQ(check(sp, l)->key, "body_setpoint.speed");
  sp.vx_mps = 0.8;
  sp.wz_radps = kInf;
  EXPECT_EQ(check(sp, l)->key, "body_setpoint.not_finite");
  sp.wz_radps = 1.7;
  EXPECT_EQ(check(sp, l)->key, "body_setpoint.yaw_rate");
  sp.wz_radps = 0;
  sp.ax_mps2 = 1e300;
  EXPECT_EQ(check(sp, l)->key, "body_setpoint.accel");

  msg::OperatorInput in{};
  in.stick_x = 1.0;
  EXPECT_FALSE(check(in, l));
  in.stick_x = 1.5;
  EXPECT_EQ(check(in, l)->key, "operator_input.stick_range");
  in.stick_x = kNan;
  EXPECT_EQ(check(in, l)->key, "operator_input.not_finite");
  in.stick_x = 0;
  in.direct_velocity = true;
  in.vy_mps = 0.8;
  EXPECT_FALSE(check(in, l));
  in.vy_mps = 1e300;
  EXPECT_EQ(check(in, l)->key, "operator_input.velocity_range");
  in.vy_mps = 0;
  in.mode = static_cast<msg::DriveMode>(-1);
  EXPECT_EQ(check(in, l)->key, "operator_input.mode");
}

TEST(Door, PassesAValidInputAndNothingOfARefusedOneButItsEStop) {
  const auto l = table1();
  msg::OperatorInput in{};
  in.input = msg::InputSource::Ros;
  in.mode = msg::DriveMode::Omni;
  in.direct_velocity = true;
  in.deadman = true;
  in.vx_mps = 0.5;
  auto v = at_the_door(in, l);
  ASSERT_TRUE(v.pass.has_value());
  EXPECT_FALSE(v.refusal);
  EXPECT_EQ(v.pass->vx_mps, 0.5);

  // 50 m/s: refused, and nothing at all is passed on (not a clamped 3.15).
  in.vx_mps = 50;
  v = at_the_door(in, l);
  ASSERT_TRUE(v.refusal.has_value());
  EXPECT_EQ(v.refusal->key, "operator_input.velocity_range");
  EXPECT_FALSE(v.pass.has_value());
  in.vx_mps = kNan;
  v = at_the_door(in, l);
  EXPECT_EQ(v.refusal->key, "operator_input.not_finite");
  EXPECT_FALSE(v.pass.has_value());

  // The same with the e-stop pressed: the press alone goes on, at neutral,
  // and meets the rule itself.
  in.estop = true;
  in.reset = true;
  in.stick_x = 0.7;
  v = at_the_door(in, l);
  EXPECT_EQ(v.refusal->key, "operator_input.not_finite");
  ASSERT_TRUE(v.pass.has_value());
  EXPECT_TRUE(v.pass->estop);
  EXPECT_FALSE(v.pass->deadman);
  EXPECT_FALSE(v.pass->reset);
  EXPECT_FALSE(v.pass->direct_velocity);
  EXPECT_EQ(v.pass->vx_mps, 0.0);
  EXPECT_EQ(v.pass->stick_x, 0.0);
  EXPECT_EQ(v.pass->input, msg::InputSource::Ros);
  EXPECT_EQ(v.pass->mode, msg::DriveMode::Idle);
  EXPECT_FALSE(check(*v.pass, l));
  // An input that is no InputSource at all: its stop says none.
  in.input = static_cast<msg::InputSource>(99);
  v = at_the_door(in, l);
  EXPECT_EQ(v.refusal->key, "operator_input.source");
  ASSERT_TRUE(v.pass.has_value());
  EXPECT_EQ(v.pass->input, msg::InputSource::None);
  EXPECT_FALSE(check(*v.pass, l));
}

TEST(InputRules, WheelStateAndOdometry) {
  const auto l = table1();
  msg::WheelState ws{};
  ws.speed_radps = {3, 3, 3, 3};
  EXPECT_FALSE(check(ws, l));
  ws.speed_radps[0] = 29;
  EXPECT_EQ(check(ws, l)->key, "wheel_state.implausible");
  ws.speed_radps[0] = kNan;
  EXPECT_EQ(check(ws, l)->key, "wheel_state.not_finite");
  msg::Odometry o{};
  EXPECT_FALSE(check(o, l));
  o.yaw_rad = kInf;
  EXPECT_EQ(check(o, l)->key, "odometry.not_finite");
}

msg::OperatorInput input_from(const char* source, bool reset) {
  msg::OperatorInput in{};
  in.header.source = source;
  in.reset = reset;
  return in;
}

TEST(Operators, NamesByServiceOrByServiceAtHost) {
  const Operators ops({"teleop", "bridge@tablet"});
  EXPECT_TRUE(ops.names("teleop@local"));
  EXPECT_TRUE(ops.names("teleop@anywhere"));
  EXPECT_TRUE(ops.names("bridge@tablet"));
  EXPECT_FALSE(ops.names("bridge@laptop"));
  EXPECT_FALSE(ops.names("teleoperator@local"));
  EXPECT_FALSE(ops.names("rogue@local"));
  EXPECT_THROW(Operators({"a b"}), std::invalid_argument);
  EXPECT_THROW(Operators({"@host"}), std::invalid_argument);
}

TEST(Operators, FromTheEnvironmentDefaultingToTeleop) {
  unsetenv("CHASSIS_OPERATORS");
  EXPECT_EQ(Operators::from_environment(false).describe(), "teleop");
  setenv("CHASSIS_OPERATORS", "teleop@console, bridge@tablet", 1);
  EXPECT_EQ(Operators::from_environment(false).describe(), "teleop@console, bridge@tablet");
  setenv("CHASSIS_OPERATORS", "teleop,,x y", 1);
  EXPECT_THROW(Operators::from_environment(false), std::invalid_argument);
  unsetenv("CHASSIS_OPERATORS");
}

TEST(Operators, UnderSecurityOnlyTheAuthenticatedIdentityCounts) {
  msg::MessageHeader teleop{};
  teleop.source = "teleop@local";
  const dds::SampleInfo anonymous;  // no identity: security off, or a GUID prefix of no peer
  std::string why;
  EXPECT_TRUE(Operators({"teleop"}).admits(teleop, anonymous)) << "unsecured: header.source decides";
  const Operators ops({"teleop"}, true);
  EXPECT_FALSE(ops.admits(teleop, anonymous, &why)) << "secured: no identity, no operator";
  EXPECT_NE(why.find("no authenticated identity"), std::string::npos) << why;
  dds::SampleInfo info;
  info.writer_identity = "teleop@local";
  EXPECT_TRUE(ops.admits(teleop, info));
  info.writer_identity = "planner@local";  // a permitted writer of operator input using teleop's name
  EXPECT_FALSE(ops.admits(teleop, info, &why));
  EXPECT_NE(why.find("authenticated as 'planner@local'"), std::string::npos) << why;
  msg::MessageHeader planner{};
  planner.source = "planner@local";
  EXPECT_FALSE(ops.admits(planner, info, &why)) << "honest, but no operator";
  unsetenv("CHASSIS_OPERATORS");
  EXPECT_TRUE(Operators::from_environment(true).secured());
  EXPECT_FALSE(Operators::from_environment(true).admits(teleop, anonymous));
  ResetButton b(Operators({"teleop"}, true));
  EXPECT_EQ(b.on_input(input_from("teleop@local", true), anonymous, &why), ResetButton::Edge::Refused);
  info.writer_identity = "teleop@local";
  EXPECT_EQ(b.on_input(input_from("teleop@local", false), info), ResetButton::Edge::None);
  EXPECT_EQ(b.on_input(input_from("teleop@local", true), info), ResetButton::Edge::Reset);
}

TEST(ResetButton, OneEdgePerPressPerWriterAndOnlyFromOperators) {
  ResetButton b(Operators({"teleop"}));
  const dds::SampleInfo info;
  EXPECT_EQ(b.on_input(input_from("teleop@local", true), info), ResetButton::Edge::Reset);
  EXPECT_EQ(b.on_input(input_from("teleop@local", true), info), ResetButton::Edge::None) << "held: one reset";
  std::string why;
  EXPECT_EQ(b.on_input(input_from("rogue@local", true), info, &why), ResetButton::Edge::Refused);
  EXPECT_NE(why.find("rogue@local"), std::string::npos) << why;
  EXPECT_EQ(b.on_input(input_from("teleop@local", false), info), ResetButton::Edge::None);
  EXPECT_EQ(b.on_input(input_from("teleop@local", true), info), ResetButton::Edge::Reset);
}

}  // namespace
}  // namespace chassis::service
