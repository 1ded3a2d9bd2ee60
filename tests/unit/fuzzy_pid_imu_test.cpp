// fuzzy_pid's yaw-rate channel on the gyro (services/fuzzy_pid/yaw_rate.hpp):
// the bias estimated at rest, the gyro used while it can be trusted, and the
// fall-back to the odometry in the same control cycle in which the IMU is
// found silent or its bias estimate out of bounds; no allocation.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "chassis/config/config.hpp"
#include "chassis/control/config.hpp"
#include "chassis/kinematics/geometry.hpp"
#include "chassis/testing/allocations.hpp"
#include "chassis/testing/process.hpp"
#include "controller.hpp"
#include "controller_config.hpp"
#include "yaw_rate.hpp"

namespace chassis::fuzzy_pid {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr double kDeg = std::numbers::pi / 180.0;

msg::ImuState gyro(double wz, std::uint64_t seq, std::int64_t stamp_ns) {
  msg::ImuState m{};
  m.header.seq = seq;
  m.header.stamp_ns = stamp_ns;
  m.angular_velocity_radps[2] = wz;
  m.valid = msg::IMU_VALID_GYRO_Z;
  return m;
}

YawRateConfig imu_config() {
  YawRateConfig c;
  c.source = YawRateSource::Imu;
  c.imu_timeout_ns = 25 * kMs;
  c.max_bias_radps = 2.0 * kDeg;
  return c;
}

TEST(YawRate, EncodersSourcePassesTheOdometryThrough) {
  YawRate y({});
  const auto r = y.update(gyro(0.3, 1, 10 * kMs), 10 * kMs, 0.1, false, 10 * kMs);
  EXPECT_EQ(r.wz_radps, 0.1);
  EXPECT_FALSE(r.from_imu);
  EXPECT_FALSE(r.imu_silent);
}

TEST(YawRate, TheBiasLearntAtRestIsTakenOffWhileMoving) {
  // A gyro with a 0.6 deg/s bias: 2 s at rest (the true rate is 0), then
  // turning at 0.2 rad/s while the odometry, fooled by slip, says 0.19.
  YawRate y(imu_config());
  const double bias = 0.6 * kDeg;
  std::int64_t t = 0;
  std::uint64_t seq = 0;
  for (int k = 0; k < 200; ++k) {
    t += 10 * kMs;
    const auto r = y.update(gyro(bias, ++seq, t), t, 0.0, true, t);
    EXPECT_TRUE(r.from_imu);
  }
  EXPECT_NEAR(y.bias_radps(), bias, 1e-12);
  for (int k = 0; k < 100; ++k) {
    t += 10 * kMs;
    const auto r = y.update(gyro(0.2 + bias, ++seq, t), t, 0.19, false, t);
    ASSERT_TRUE(r.from_imu);
    // Moving, the estimate follows gyro - odometry only over minutes (120 s).
    EXPECT_NEAR(r.wz_radps, 0.2, 0.01 * 1.0 / 120.0 + 1e-9);
  }
}

TEST(YawRate, ASilentImuFallsBackInTheFirstUpdateAfterItsTimeout) {
  YawRate y(imu_config());
  std::int64_t t = 0;
  std::uint64_t seq = 0;
  msg::ImuState last;
  std::int64_t last_received = 0;
  for (int k = 0; k < 50; ++k) {
    t += 10 * kMs;
    last = gyro(0.05, ++seq, t);
    last_received = t;
    EXPECT_TRUE(y.update(last, last_received, 0.04, false, t).from_imu);
  }
  // The IMU falls silent after the sample at t. Updates every 10 ms: the
  // newest sample is 10 and 20 ms old (usable: timeout 25 ms), then 30 ms.
  const std::int64_t silent_from = t;
  for (int k = 1; k <= 5; ++k) {
    t += 10 * kMs;
    const auto r = y.update(last, last_received, 0.04, false, t);
    if (t - silent_from <= 25 * kMs) {
      EXPECT_TRUE(r.from_imu) << k;
      EXPECT_EQ(r.wz_radps, 0.05 - y.bias_radps());
    } else {
      EXPECT_FALSE(r.from_imu) << k;
      EXPECT_TRUE(r.imu_silent);
      EXPECT_EQ(r.wz_radps, 0.04);
    }
  }
  // It speaks again: used at once.
  t += 10 * kMs;
  EXPECT_TRUE(y.update(gyro(0.05, ++seq, t), t, 0.04, false, t).from_imu);
}

TEST(YawRate, ARunawayBiasEstimateFallsBackWhenItCrossesTheBoundAndRecoversBelowHalf) {
  // At rest the gyro's bias ramps at 1 deg/s per s (a failing sensor): the
  // rest estimate follows it; in the very update in which it passes 2 deg/s
  // the odometry takes over; it is trusted again only below 1 deg/s.
  YawRate y(imu_config());
  std::int64_t t = 0;
  std::uint64_t seq = 0;
  bool crossed = false;
  for (int k = 0; k < 1000 && !crossed; ++k) {
    t += 10 * kMs;
    const double b = 1.0 * kDeg * static_cast<double>(t) * 1e-9;
    const auto r = y.update(gyro(b, ++seq, t), t, 0.0, true, t);
    if (std::abs(r.bias_radps) > 2.0 * kDeg) {
      crossed = true;
      EXPECT_FALSE(r.from_imu);
      EXPECT_TRUE(r.bias_runaway);
      EXPECT_FALSE(r.imu_silent);
    } else {
      EXPECT_TRUE(r.from_imu) << "at " << static_cast<double>(t) * 1e-9 << " s, estimate " << r.bias_radps / kDeg;
    }
  }
  ASSERT_TRUE(crossed);
  // Back to a sane reading of 0.5 deg/s at rest: below 1 deg/s the gyro is used again.
  bool recovered = false;
  for (int k = 0; k < 20000 && !recovered; ++k) {
    t += 10 * kMs;
    const auto r = y.update(gyro(0.5 * kDeg, ++seq, t), t, 0.0, true, t);
    if (r.from_imu) {
      recovered = true;
      EXPECT_LT(std::abs(r.bias_radps), 1.0 * kDeg);
    } else {
      EXPECT_GE(std::abs(r.bias_radps), 1.0 * kDeg - 1e-12);
    }
  }
  EXPECT_TRUE(recovered);
}

TEST(YawRate, ADriverFaultOrAMissingGyroChannelIsNotUsed) {
  YawRate y(imu_config());
  auto m = gyro(0.1, 1, 10 * kMs);
  m.status = msg::IMU_STATUS_FAULT;
  auto r = y.update(m, 10 * kMs, 0.02, false, 10 * kMs);
  EXPECT_FALSE(r.from_imu);
  EXPECT_TRUE(r.imu_silent);
  m = gyro(0.1, 2, 20 * kMs);
  m.valid = msg::IMU_VALID_ACCEL_X;
  r = y.update(m, 20 * kMs, 0.02, false, 20 * kMs);
  EXPECT_FALSE(r.from_imu);
}

// ---- in the controller -------------------------------------------------------

ControllerConfig imu_controller() {
  const auto cfg = config::Node::load_file(testing::source_path("deploy/config/fuzzy_pid.yaml"));
  const auto dir = testing::source_path("deploy/config");
  auto cc = read_controller_config(
      cfg, [&](const std::string& f) { return std::filesystem::path(dir) / f; }, 14.0);
  cc.outer_loop = true;
  cc.body_channels = {false, false, true};
  cc.body[2] =
      control::read_channel_config(config::Node::load_file(testing::source_path("deploy/control/body_yaw_rate_pid.yaml")));
  cc.yaw_rate = imu_config();
  cc.period_s = 0.01;
  return cc;
}

kinematics::Kinematics table1() {
  return kinematics::Kinematics(kinematics::ChassisGeometry::mecanum(2.060, 1.680, 0.225));
}

// Driving straight ahead at 0.5 m/s: targets and encoders agree exactly.
Inputs straight(const kinematics::Kinematics& k, std::int64_t now, std::uint64_t seq) {
  Inputs in;
  const auto w = k.wheel_speeds({0.5, 0.0, 0.0});
  in.targets.msg.enable = true;
  in.targets.msg.speed_radps = w.to_array();
  in.targets.msg.body_vx_mps = 0.5;
  in.targets.received_ns = now;
  in.state.msg.speed_radps = w.to_array();
  in.state.msg.header.seq = seq;
  in.state.msg.header.stamp_ns = static_cast<std::int64_t>(seq) * 10 * kMs;
  in.state.received_ns = now;
  return in;
}

TEST(ImuYawLoop, TheGyroSeesTheYawTheEncodersCannotAndTheLoopTurnsAgainstIt) {
  // The wheels turn exactly as commanded (straight ahead), but the body yaws
  // at +0.05 rad/s (a wheel on ice): the odometry sees nothing, the gyro
  // does, and the wz channel adds a clockwise yaw to the wheel commands.
  const auto k = table1();
  Controller c(imu_controller(), k);
  Outputs out;
  std::int64_t now = 1000 * kMs;
  for (std::uint64_t seq = 1; seq <= 100; ++seq) {
    auto in = straight(k, now, seq);
    in.imu = {gyro(0.05, seq, now), now};
    c.cycle(in, now, out);
    now += 10 * kMs;
  }
  EXPECT_TRUE(out.state.yaw_rate_from_imu);
  EXPECT_EQ(out.conditions & (kImuSilent | kImuBias), 0u);
  const auto commanded = k.body_twist(kinematics::WheelSpeeds::from_array(out.commands.speed_radps));
  EXPECT_LT(commanded.wz_radps, -0.01);
  EXPECT_NEAR(out.state.body[2].measurement, 0.05, 0.005);
  // The same with the encoders' yaw rate: nothing to correct.
  auto enc = imu_controller();
  enc.yaw_rate.source = YawRateSource::Encoders;
  Controller e(enc, k);
  now = 1000 * kMs;
  for (std::uint64_t seq = 1; seq <= 100; ++seq) {
    auto in = straight(k, now, seq);
    in.imu = {gyro(0.05, seq, now), now};
    e.cycle(in, now, out);
    now += 10 * kMs;
  }
  EXPECT_FALSE(out.state.yaw_rate_from_imu);
  EXPECT_NEAR(k.body_twist(kinematics::WheelSpeeds::from_array(out.commands.speed_radps)).wz_radps, 0.0, 1e-9);
}

TEST(ImuYawLoop, ImuSilenceFallsBackToTheOdometryWithinOneControlPeriod) {
  // 100 Hz control, IMU at 100 Hz, timeout 25 ms. The IMU's last sample
  // arrives at t_last: the cycles up to t_last + 25 ms still use it; the
  // first cycle after that — within one control period of the timeout —
  // measures the odometry and raises kImuSilent.
  const auto k = table1();
  Controller c(imu_controller(), k);
  Outputs out;
  std::int64_t now = 1000 * kMs;
  Stamped<msg::ImuState> imu;
  std::uint64_t seq = 1;
  for (; seq <= 100; ++seq) {
    auto in = straight(k, now, seq);
    imu = {gyro(0.02, seq, now), now};
    in.imu = imu;
    c.cycle(in, now, out);
    ASSERT_TRUE(out.state.yaw_rate_from_imu);
    now += 10 * kMs;
  }
  const std::int64_t t_last = imu.received_ns;
  std::int64_t fell_back_at = 0;
  for (int k2 = 0; k2 < 10; ++k2, ++seq) {
    auto in = straight(k, now, seq);
    in.imu = imu;  // nothing newer
    c.cycle(in, now, out);
    if (!out.state.yaw_rate_from_imu && fell_back_at == 0) {
      fell_back_at = now;
      EXPECT_NE(out.conditions & kImuSilent, 0u);
      EXPECT_NEAR(out.state.body[2].measurement, 0.0, 0.02);  // on its way to the odometry's 0
    }
    if (now - t_last <= 25 * kMs) {
      EXPECT_TRUE(out.state.yaw_rate_from_imu);
    }
    now += 10 * kMs;
  }
  ASSERT_NE(fell_back_at, 0);
  EXPECT_GT(fell_back_at - t_last, 25 * kMs);
  EXPECT_LE(fell_back_at - t_last, 25 * kMs + 10 * kMs);
  // kImuSilent stays while it is silent; the gyro is taken back at once.
  auto in = straight(k, now, seq);
  in.imu = {gyro(0.02, 1000, now), now};
  c.cycle(in, now, out);
  EXPECT_TRUE(out.state.yaw_rate_from_imu);
  EXPECT_EQ(out.conditions & kImuSilent, 0u);
}

TEST(ImuYawLoop, NoHeapAllocationOnTheGyroPathOrItsFallBack) {
  const auto k = table1();
  Controller c(imu_controller(), k);
  Outputs out;
  std::int64_t now = 1000 * kMs;
  std::uint64_t seq = 1;
  auto run = [&](int cycles, bool imu_on, double bias) {
    for (int n = 0; n < cycles; ++n, ++seq) {
      auto in = straight(k, now, seq);
      if (imu_on) in.imu = {gyro(0.01 + bias, seq, now), now};
      c.cycle(in, now, out);
      now += 10 * kMs;
    }
  };
  run(50, true, 0.0);
  testing::AllocationCounter count;
  run(500, true, 0.0);
  run(100, false, 0.0);   // silent
  run(500, true, 1.0);    // a biased gyro: the moving estimate runs away, the odometry takes over
  EXPECT_EQ(count.count(), 0);
  EXPECT_NE(out.conditions & kImuBias, 0u);
}

TEST(ImuYawLoop, TheConfigurationNamesTheChannelsAndTheSource) {
  const auto doc = config::Node::parse(R"(
vehicle: v.yaml
wheel: ../control/wheel_speed_pid.yaml
outer_loop:
  enabled: true
  channels: [wz]
  wz: ../control/body_yaw_rate_pid.yaml
  yaw_rate: imu
  imu: {timeout_ms: 30, max_bias_dps: 1.5, bias_rest_memory_s: 20}
timeouts: {wheel_targets_ms: 200, wheel_state_ms: 100}
stale_decel_radps2: 4
command: {mode: speed}
)",
                                       "fuzzy_pid.yaml");
  const auto dir = testing::source_path("deploy/config");
  const auto cc = read_controller_config(
      doc, [&](const std::string& f) { return std::filesystem::path(dir) / f; }, 14.0);
  EXPECT_TRUE(cc.outer_loop);
  EXPECT_EQ(cc.body_channels, (std::array<bool, 3>{false, false, true}));
  EXPECT_EQ(cc.yaw_rate.source, YawRateSource::Imu);
  EXPECT_EQ(cc.yaw_rate.imu_timeout_ns, 30 * kMs);
  EXPECT_NEAR(cc.yaw_rate.max_bias_radps, 1.5 * kDeg, 1e-15);
  EXPECT_DOUBLE_EQ(cc.yaw_rate.rest_memory_s, 20.0);
  const auto bad = config::Node::parse(R"(
wheel: ../control/wheel_speed_pid.yaml
outer_loop: {enabled: true, channels: [vx], vx: ../control/body_velocity_pid.yaml, yaw_rate: imu}
timeouts: {wheel_targets_ms: 200, wheel_state_ms: 100}
stale_decel_radps2: 4
command: {mode: speed}
)",
                                       "bad.yaml");
  EXPECT_THROW(read_controller_config(bad, [&](const std::string& f) { return std::filesystem::path(dir) / f; }, 14.0),
               config::Error);
}

}  // namespace
}  // namespace chassis::fuzzy_pid
