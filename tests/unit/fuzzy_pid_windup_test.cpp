// Anti-windup and bumpless transfer in fuzzy_pid's control law (finding 3 of
// issue 11, docs/fuzzy_pid.md §7): while the plant does not follow — a drive
// disabled, a second publisher's targets fighting the real ones, a drive
// that restarts from a fault — nothing winds up, and when it follows again
// the wheels come back to their targets without a surge beyond §3's speed
// band (0.05 m/s, 0.22 rad/s at the wheel). After a hold the command starts
// at what the wheels do.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <deque>

#include "chassis/config/config.hpp"
#include "chassis/control/config.hpp"
#include "chassis/kinematics/geometry.hpp"
#include "chassis/testing/process.hpp"
#include "controller.hpp"

namespace chassis::fuzzy_pid {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr double kTarget = 3.5556;                // 0.8 m/s at the rim
constexpr double kBandRadps = 0.05 / 0.225;       // §3's speed band at the wheel

ControllerConfig config(control::TuningMode tuning) {
  ControllerConfig c;
  const auto w = control::read_channel_config(
      config::Node::load_file(testing::source_path("deploy/control/wheel_speed_pid.yaml")));
  c.wheel = {w, w, w, w};
  c.body = {w, w, w};
  c.tuning = tuning;
  c.max_wheel_speed_radps = 14.0;
  c.targets_timeout_ns = 200 * kMs;
  c.state_timeout_ns = 100 * kMs;
  c.stale_decel_radps2 = 4.0;
  c.throttle_full_scale_radps = 14.0;
  c.measurement_filter_s = 0.08;  // as shipped
  return c;
}

// A drive in speed mode as the simulator has it: the setpoint ramps at its
// acceleration limit, the wheel follows with a first-order lag after 20 ms of
// transport; disabled, the bridge is off and the wheel coasts down.
struct Drive {
  double ramp_radps2 = 4.8;  // 0 -> 14.3 rad/s in 3 s (deploy/sim/drive_curtis1236.yaml)
  double tau_s = 0.15;
  std::deque<double> delay = std::deque<double>(2, 0.0);
  double setpoint = 0, speed = 0;
  bool enabled = true;
  void step(double command, double dt) {
    delay.push_back(command);
    const double u = delay.front();
    delay.pop_front();
    if (!enabled) {
      setpoint = speed;
      speed -= std::copysign(std::min(std::abs(speed), 1.0 * dt), speed);  // coasting, 1 rad/s^2
      return;
    }
    setpoint += std::clamp(u - setpoint, -ramp_radps2 * dt, ramp_radps2 * dt);
    speed += (setpoint - speed) * dt / tau_s;
  }
};

struct Bench {
  explicit Bench(control::TuningMode tuning)
      : c(config(tuning), kinematics::Kinematics(kinematics::ChassisGeometry::mecanum(2.060, 1.680, 0.225))) {}
  Controller c;
  std::array<Drive, 4> drives;
  Outputs out;
  std::int64_t now = 1'000 * kMs;
  std::uint64_t seq = 0;
  bool estop = false;

  void step(double target) {
    now += 10 * kMs;
    Inputs in;
    in.targets.msg.enable = true;
    in.targets.msg.speed_radps = {target, target, target, target};
    in.targets.received_ns = now;
    for (std::size_t i = 0; i < 4; ++i) {
      in.state.msg.speed_radps[i] = drives[i].speed;
      in.state.msg.status[i] = drives[i].enabled ? msg::WHEEL_STATUS_ENABLED : 0u;
    }
    in.state.msg.header.seq = ++seq;
    in.state.msg.header.stamp_ns = now;
    in.state.received_ns = now;
    in.estop = estop;
    c.cycle(in, now, out);
    for (std::size_t i = 0; i < 4; ++i) drives[i].step(out.commands.speed_radps[i], 0.01);
  }
  // Runs `seconds` at `target` and returns the highest wheel speed seen.
  double run(double target, double seconds) {
    double peak = 0;
    for (int k = 0; k < static_cast<int>(seconds * 100); ++k) {
      step(target);
      peak = std::max(peak, drives[0].speed);
    }
    return peak;
  }
};

class Windup : public ::testing::TestWithParam<control::TuningMode> {};

TEST_P(Windup, DisabledDrivesDoNotWindTheLoopUpNorSurgeWhenEnabledAgain) {
  Bench b(GetParam());
  b.run(kTarget, 6.0);
  ASSERT_NEAR(b.drives[0].speed, kTarget, 0.02);
  for (auto& d : b.drives) d.enabled = false;  // a second publisher disables the drives
  b.run(kTarget, 3.0);
  EXPECT_LT(b.drives[0].speed, 1.0) << "the drives coasted down";
  for (auto& d : b.drives) d.enabled = true;
  const double peak = b.run(kTarget, 8.0);
  RecordProperty("peak_after_disable_radps", std::to_string(peak));
  EXPECT_LE(peak, kTarget + kBandRadps) << "surge after the drives came back";
  EXPECT_NEAR(b.drives[0].speed, kTarget, 0.05) << "and it does reach the target again";
}

TEST_P(Windup, FightingTargetsDoNotLeaveASurgeBehind) {
  Bench b(GetParam());
  b.run(kTarget, 6.0);
  // Two writers on WheelTargets: the real one and one asking the opposite.
  for (int k = 0; k < 300; ++k) b.step(k % 2 == 0 ? kTarget : -kTarget);
  const double peak = b.run(kTarget, 8.0);
  RecordProperty("peak_after_fight_radps", std::to_string(peak));
  EXPECT_LE(peak, kTarget + kBandRadps);
  EXPECT_NEAR(b.drives[0].speed, kTarget, 0.05);
}

TEST_P(Windup, ADriveRestartingFromRestDoesNotOvershoot) {
  // What a restarted controller finds: targets at full speed, wheels at rest
  // behind a drive that only ramps (the restart of issue 11's finding 1).
  Bench b(GetParam());
  const double peak = b.run(kTarget, 8.0);
  RecordProperty("peak_from_rest_radps", std::to_string(peak));
  EXPECT_LE(peak, kTarget + kBandRadps);
  EXPECT_NEAR(b.drives[0].speed, kTarget, 0.05);
}

TEST_P(Windup, ReleaseAfterAHoldIsBumplessFromTheMeasuredSpeeds) {
  Bench b(GetParam());
  b.run(kTarget, 6.0);
  b.estop = true;
  for (int k = 0; k < 50; ++k) b.step(kTarget);  // 0.5 s: the wheels are slowing, still turning
  const double turning = b.drives[0].speed;
  ASSERT_GT(turning, 1.0);
  ASSERT_LT(turning, kTarget - 1.0);
  b.estop = false;
  b.step(kTarget);
  // The first command after the hold is what the wheel does, not zero and not the target.
  EXPECT_NEAR(b.out.commands.speed_radps[0], turning, 0.3);
  const double peak = b.run(kTarget, 8.0);
  EXPECT_LE(peak, kTarget + kBandRadps);
}

INSTANTIATE_TEST_SUITE_P(FuzzyAndFixed, Windup,
                         ::testing::Values(control::TuningMode::Fuzzy, control::TuningMode::Fixed),
                         [](const auto& info) { return info.param == control::TuningMode::Fuzzy ? "fuzzy" : "fixed"; });

}  // namespace
}  // namespace chassis::fuzzy_pid
