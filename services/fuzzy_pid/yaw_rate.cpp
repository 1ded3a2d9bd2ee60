#include "yaw_rate.hpp"

#include <algorithm>
#include <cmath>

namespace chassis::fuzzy_pid {

YawRate::Result YawRate::update(const msg::ImuState& imu, std::int64_t imu_received_ns, double encoder_wz,
                                bool at_rest, std::int64_t now_ns) noexcept {
  Result r;
  if (config_.source == YawRateSource::Encoders) {
    r.wz_radps = encoder_wz;
    return r;
  }
  const double gz = imu.angular_velocity_radps[2];
  const bool usable = imu_received_ns != 0 && now_ns - imu_received_ns <= config_.imu_timeout_ns &&
                      (imu.valid & msg::IMU_VALID_GYRO_Z) != 0 && (imu.status & msg::IMU_STATUS_FAULT) == 0 &&
                      std::isfinite(gz);
  const bool new_sample = usable && (imu.header.seq != last_seq_ || imu.header.stamp_ns != last_stamp_);
  if (new_sample) {
    // The time this sample stands for: since the previous one used, by the
    // driver's stamps (samples may arrive in bursts), by their arrival if
    // the stamps do not advance; at most the timeout (a longer gap was
    // silence, not measurement).
    const std::int64_t by_stamp = imu.header.stamp_ns - last_stamp_;
    const std::int64_t by_arrival = imu_received_ns - last_sample_ns_;
    const double dt = last_sample_ns_ == 0 ? 0.0
                                           : std::clamp(static_cast<double>(by_stamp > 0 ? by_stamp : by_arrival) * 1e-9,
                                                        0.0, static_cast<double>(config_.imu_timeout_ns) * 1e-9);
    if (at_rest && dt > 0.0) {
      // The mean of the readings at rest, over at most rest_memory_s: a
      // running mean while the weight grows, then exponential forgetting.
      rest_weight_s_ = std::min(rest_weight_s_ + dt, config_.rest_memory_s);
      bias_ += dt / rest_weight_s_ * (gz - bias_);
    } else if (!at_rest && config_.moving_time_constant_s > 0.0 && dt > 0.0) {
      bias_ += dt / (config_.moving_time_constant_s + dt) * ((gz - encoder_wz) - bias_);
    }
    last_seq_ = imu.header.seq;
    last_stamp_ = imu.header.stamp_ns;
    last_sample_ns_ = imu_received_ns;
  }
  if (std::abs(bias_) > config_.max_bias_radps) {
    runaway_ = true;
  } else if (std::abs(bias_) < 0.5 * config_.max_bias_radps) {
    runaway_ = false;
  }
  r.bias_radps = bias_;
  r.imu_silent = !usable;
  r.bias_runaway = runaway_;
  if (usable && !runaway_) {
    r.wz_radps = gz - bias_;
    r.from_imu = true;
  } else {
    r.wz_radps = encoder_wz;
  }
  return r;
}

}  // namespace chassis::fuzzy_pid
