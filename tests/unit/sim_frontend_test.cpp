// The sim's DDS face without DDS traffic: what MotorCommands it refuses, how
// one maps onto the four drives, what WheelState says about them, and how
// commands reach the loop.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "chassis/config/config.hpp"
#include "chassis/plant/config.hpp"
#include "chassis/service/validate.hpp"
#include "chassis/service/vehicle.hpp"
#include "chassis/testing/process.hpp"
#include "frontend.hpp"
#include "sim_loop.hpp"

namespace chassis::sim {
namespace {

msg::MotorCommands speed_command(std::array<double, 4> w) {
  msg::MotorCommands c{};
  c.enable = true;
  c.mode = msg::CommandMode::Speed;
  c.speed_radps = w;
  return c;
}

plant::PlantParams params() {
  const std::string dir = testing::source_path("deploy/sim/");
  const auto sim = config::Node::load_file(dir + "sim.yaml");
  plant::PlantParams p;
  p.geometry = kinematics::ChassisGeometry::mecanum(2.060, 1.680, 0.225);
  p.inertia = {2000.0, 2020.0, 1.619};
  p.chassis = plant::read_chassis(sim.at("plant"));
  p.drive = plant::read_drive(config::Node::load_file(dir + "drive_curtis1236.yaml"));
  p.encoder = plant::read_encoder(sim.at("encoder"));
  p.command_delay_s = 0.0;
  return p;
}

TEST(SimFrontend, RefusesWhatMustNotMoveAMotor) {
  // The door rule the sim applies to MotorCommands (libs/service validate.hpp),
  // with the vehicle's ranges.
  const auto limits = service::InputLimits::from_vehicle(
      service::load_vehicle(config::Node::load_file(testing::source_path("deploy/vehicles/table1.yaml"))));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  auto key = [&](const msg::MotorCommands& c) {
    const auto why = service::check(c, limits);
    return why ? why->key : std::string();
  };
  EXPECT_EQ(key(speed_command({1, 2, 3, 4})), "");
  EXPECT_EQ(key(speed_command({1, 2, 14, -14})), "") << "the wheel limit itself";
  EXPECT_EQ(key(speed_command({1, 2, 300, 4})), "motor_commands.speed") << "never clamped into motion";
  EXPECT_EQ(key(speed_command({1, 2, 1e300, 4})), "motor_commands.speed");
  EXPECT_EQ(key(speed_command({1, nan, 3, 4})), "motor_commands.not_finite");
  EXPECT_EQ(key(speed_command({1, 2, -inf, 4})), "motor_commands.not_finite");
  auto t = speed_command({0, 0, 0, 0});
  t.mode = msg::CommandMode::Throttle;
  t.throttle_pct = {10, -100, 100, 0};
  EXPECT_EQ(key(t), "");
  t.throttle_pct[2] = 100.5;
  EXPECT_EQ(key(t), "motor_commands.throttle");
  t.throttle_pct[2] = nan;
  EXPECT_EQ(key(t), "motor_commands.not_finite");
  auto m = speed_command({0, 0, 0, 0});
  m.mode = static_cast<msg::CommandMode>(7);
  EXPECT_EQ(key(m), "motor_commands.mode");
}

TEST(SimFrontend, OneMessageIsFourDriveCommands) {
  auto c = speed_command({1, 2, 3, 4});
  c.quick_stop = true;
  c.throttle_pct = {5, 6, 7, 8};
  const auto d = drive_commands(c);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_TRUE(d[i].enable);
    EXPECT_TRUE(d[i].quick_stop);
    EXPECT_EQ(d[i].mode, plant::CommandMode::Speed);
    EXPECT_DOUBLE_EQ(d[i].wheel_speed_radps, static_cast<double>(i + 1));
    EXPECT_DOUBLE_EQ(d[i].throttle_pct, static_cast<double>(i + 5));
  }
  c.mode = msg::CommandMode::Throttle;
  EXPECT_EQ(drive_commands(c)[2].mode, plant::CommandMode::Throttle);
}

TEST(SimFrontend, StatusBitsSayWhatTheDriveIsDoing) {
  plant::DriveStatus s{};
  EXPECT_EQ(status_bits(s), msg::WHEEL_STATUS_SIMULATED);
  s.bridge_enabled = true;
  s.warning = true;
  EXPECT_EQ(status_bits(s), msg::WHEEL_STATUS_SIMULATED | msg::WHEEL_STATUS_ENABLED | msg::WHEEL_STATUS_WARNING);
  s = {};
  s.fault_code = plant::kFaultPdoTimeout;
  s.quick_stop = true;
  EXPECT_EQ(status_bits(s), msg::WHEEL_STATUS_SIMULATED | msg::WHEEL_STATUS_FAULT | msg::WHEEL_STATUS_QUICK_STOP);
}

TEST(SimFrontend, WheelStateAndTruthComeFromThePlant) {
  plant::Plant plant(params());
  const auto w = plant.kinematics().wheel_speeds({0.8, 0.0, 0.0});
  for (int k = 0; k < 4000; ++k) {
    if (k % 10 == 0) {
      const auto cmds = drive_commands(speed_command(w.to_array()));
      for (int i = 0; i < 4; ++i) plant.command(i, cmds[static_cast<std::size_t>(i)]);
    }
    plant.step();
  }
  (void)wheel_state(plant);  // starts the encoders' count window
  for (int k = 0; k < 10; ++k) plant.step();
  const auto ws = wheel_state(plant);
  const auto truth = true_pose(plant);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(ws.speed_radps[i], 0.8 / 0.225, 0.09) << i;  // one count in 10 ms
    EXPECT_NEAR(ws.position_rad[i], plant.truth().wheel_angle_rad(static_cast<int>(i)), 1e-3) << i;
    EXPECT_EQ(ws.status[i], msg::WHEEL_STATUS_SIMULATED | msg::WHEEL_STATUS_ENABLED) << i;
    EXPECT_EQ(ws.fault_code[i], 0) << i;
    EXPECT_GE(ws.current_a[i], 80.0f) << i;  // at least the magnetising current
    EXPECT_GT(ws.temperature_c[i], 24.9f) << i;
  }
  EXPECT_NEAR(truth.vx_mps, 0.8, 1e-3);
  EXPECT_NEAR(truth.x_m, plant.truth().pose.x_m, 0.0);
  // Straight ahead the wheels barely fight; what is left is the speed loops
  // still settling after the ramp, whose load transfer loaded front and rear
  // wheels differently.
  EXPECT_LT(truth.wheel_residual_radps, 1e-3);
}

TEST(CommandInbox, HandsOverInArrivalOrderOnceEachIsDue) {
  CommandInbox inbox;
  for (int k = 1; k <= 3; ++k) inbox.push(k * 10, speed_command({double(k), 0, 0, 0}));
  msg::MotorCommands out{};
  EXPECT_FALSE(inbox.pop_arrived_by(9, out));  // none has arrived yet at t = 9
  ASSERT_TRUE(inbox.pop_arrived_by(15, out));
  EXPECT_EQ(out.speed_radps[0], 1.0);
  EXPECT_FALSE(inbox.pop_arrived_by(15, out));  // the next is held back until due, not lost
  ASSERT_TRUE(inbox.pop_arrived_by(30, out));
  EXPECT_EQ(out.speed_radps[0], 2.0);
  ASSERT_TRUE(inbox.pop_arrived_by(30, out));
  EXPECT_EQ(out.speed_radps[0], 3.0);
  EXPECT_FALSE(inbox.pop_arrived_by(1000, out));
  EXPECT_EQ(inbox.dropped(), 0u);
}

TEST(CommandInbox, CountsWhatAFullRingDrops) {
  // A stalled loop: the first 64 are kept in order, the rest are counted.
  CommandInbox inbox;
  for (int k = 0; k < 70; ++k) inbox.push(k, speed_command({double(k), 0, 0, 0}));
  EXPECT_EQ(inbox.dropped(), 6u);
  msg::MotorCommands out{};
  for (int k = 0; k < 64; ++k) {
    ASSERT_TRUE(inbox.pop_arrived_by(100, out));
    EXPECT_EQ(out.speed_radps[0], double(k));
  }
  EXPECT_FALSE(inbox.pop_arrived_by(100, out));
  inbox.push(200, speed_command({7, 0, 0, 0}));  // room again
  ASSERT_TRUE(inbox.pop_arrived_by(200, out));
  EXPECT_EQ(out.speed_radps[0], 7.0);
}

}  // namespace
}  // namespace chassis::sim
