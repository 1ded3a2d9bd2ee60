// The outer loop's yaw-rate measurement (controller.hpp): the gyro of an
// ImuState when it can be trusted, the encoders' odometry (A+ of the wheel
// speeds) when it cannot.
//
// Why a gyro: the wheel encoders tell how the wheels turn, not how the body
// does. Whenever the rollers slip — a yaw acceleration (the body follows its
// wheels late by the contact's time constant), a wheel on ice, a load that
// moves the CoG — the odometry's yaw rate is the wheels', and a loop closed
// on it cannot see the error. A gyro measures the body's.
//
// What a gyro gets wrong is its bias (data sheets: a turn-on bias of up to
// ~1 °/s, wandering and drifting with temperature), so this class estimates
// it, and uses the gyro only while the estimate is plausible:
//   - at rest (every wheel and every target below standstill_speed), the
//     true yaw rate is 0 and the reading is the bias: the estimate is the
//     mean of the readings at rest, weighted over rest_memory_s (so one long
//     stop outweighs a short one, and an old stop fades);
//   - moving, the estimate follows (gyro − odometry) with the long time
//     constant moving_time_constant_s: over minutes, roller slip averages out
//     of that difference and a drifting bias does not (0 disables it);
//   - the gyro is used only when its newest sample is at most imu_timeout
//     old, its driver reports no fault, and |estimate| <= max_bias. Else the
//     odometry's rate is used in the same control cycle, with a condition the
//     service turns into a Diagnostic: kImuSilent or kImuBias. The bias
//     check has hysteresis: trusted again below half of max_bias.
//
// No allocation, no clock: the caller passes the times. DDS-free, as the rest
// of the control law.
#pragma once

#include <cstdint>

#include "chassis/msg/types.hpp"

namespace chassis::fuzzy_pid {

enum class YawRateSource { Encoders, Imu };

struct YawRateConfig {
  YawRateSource source = YawRateSource::Encoders;
  std::int64_t imu_timeout_ns = 10'000'000;  // newest ImuState older than this: silent
  double standstill_speed_radps = 0.02;      // at rest: every wheel speed and target below this
  double rest_memory_s = 30.0;               // the rest estimate weighs at most this much of the past
  double moving_time_constant_s = 120.0;     // 0: no bias tracking while moving
  double max_bias_radps = 0.035;             // 2 °/s: beyond a sound MEMS gyro's bias envelope
};

class YawRate {
 public:
  explicit YawRate(const YawRateConfig& config) : config_(config) {}

  struct Result {
    double wz_radps = 0.0;   // what the outer loop measures
    bool from_imu = false;   // the gyro's (bias-corrected), else the odometry's
    bool imu_silent = false;  // the source is imu but no usable sample is there
    bool bias_runaway = false;  // the bias estimate is beyond max_bias
    double bias_radps = 0.0;  // the estimate in force
  };

  // One control update. `imu` is the newest ImuState and when it arrived
  // (0: never); `encoder_wz` the odometry's yaw rate; `at_rest` whether the
  // vehicle stands still (the caller judges it from wheel speeds and targets).
  Result update(const msg::ImuState& imu, std::int64_t imu_received_ns, double encoder_wz, bool at_rest,
                std::int64_t now_ns) noexcept;

  [[nodiscard]] double bias_radps() const noexcept { return bias_; }
  [[nodiscard]] const YawRateConfig& config() const noexcept { return config_; }

 private:
  YawRateConfig config_;
  double bias_ = 0.0;
  double rest_weight_s_ = 0.0;  // how much rest time the estimate carries
  std::uint64_t last_seq_ = 0;
  std::int64_t last_stamp_ = 0;
  std::int64_t last_sample_ns_ = 0;  // arrival of the previous sample used
  bool runaway_ = false;
};

}  // namespace chassis::fuzzy_pid
