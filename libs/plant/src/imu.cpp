#include "chassis/plant/imu.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string_view>

namespace chassis::plant {
namespace {

void require(bool ok, std::string_view field, double value, std::string_view rule) {
  if (ok) return;
  std::ostringstream msg;
  msg << "ImuParams: " << field << " must be " << rule << ", got " << value;
  throw std::invalid_argument(msg.str());
}

bool finite_non_negative(double v) { return std::isfinite(v) && v >= 0.0; }

}  // namespace

void ImuParams::validate() const {
  if (!enabled) return;
  require(std::isfinite(rate_hz) && rate_hz >= 1.0 && rate_hz <= 10000.0, "rate_hz", rate_hz, "in [1, 10000] Hz");
  require(finite_non_negative(gyro_noise_density_radps_per_rthz), "gyro_noise_density_radps_per_rthz",
          gyro_noise_density_radps_per_rthz, ">= 0");
  require(std::isfinite(gyro_bias_radps), "gyro_bias_radps", gyro_bias_radps, "finite");
  require(finite_non_negative(gyro_bias_random_walk_radps_per_rts), "gyro_bias_random_walk_radps_per_rts",
          gyro_bias_random_walk_radps_per_rts, ">= 0");
  require(std::isfinite(gyro_bias_drift_radps_per_s), "gyro_bias_drift_radps_per_s", gyro_bias_drift_radps_per_s,
          "finite");
  require(std::isfinite(gyro_scale_error) && std::abs(gyro_scale_error) < 0.5, "gyro_scale_error", gyro_scale_error,
          "in (-0.5, 0.5)");
  require(finite_non_negative(accel_noise_density_mps2_per_rthz), "accel_noise_density_mps2_per_rthz",
          accel_noise_density_mps2_per_rthz, ">= 0");
  require(std::isfinite(position_m.x()) && std::isfinite(position_m.y()), "position_m", position_m.norm(), "finite");
  require(!std::isnan(fault.silent_from_s) && fault.silent_from_s >= 0.0, "fault.silent_from_s", fault.silent_from_s,
          ">= 0 s");
  require(!std::isnan(fault.silent_until_s) &&
              (fault.silent_until_s > fault.silent_from_s || std::isinf(fault.silent_from_s)),
          "fault.silent_until_s", fault.silent_until_s, "after silent_from_s");
  require(!std::isnan(fault.bias_ramp_from_s) && fault.bias_ramp_from_s >= 0.0, "fault.bias_ramp_from_s",
          fault.bias_ramp_from_s, ">= 0 s");
  require(std::isfinite(fault.bias_ramp_radps_per_s), "fault.bias_ramp_radps_per_s", fault.bias_ramp_radps_per_s,
          "finite");
}

Imu::Imu(const ImuParams& params, std::uint64_t seed) : params_(params), noise_(seed) { params_.validate(); }

void Imu::accumulate(double yaw_rate_radps, const Eigen::Vector2d& specific_force_mps2, double dt_s) {
  sum_rate_ += yaw_rate_radps * dt_s;
  sum_force_ += specific_force_mps2 * dt_s;
  sum_t_ += dt_s;
}

double Imu::bias_radps(double t_s) const {
  double b = params_.gyro_bias_radps + params_.gyro_bias_drift_radps_per_s * t_s + walk_radps_;
  if (t_s > params_.fault.bias_ramp_from_s) b += params_.fault.bias_ramp_radps_per_s * (t_s - params_.fault.bias_ramp_from_s);
  return b;
}

bool Imu::read(double t_s, ImuReading& out) {
  if (t_s >= params_.fault.silent_from_s && t_s < params_.fault.silent_until_s) {
    // What the sensor measured meanwhile is lost with it.
    sum_rate_ = 0.0;
    sum_force_.setZero();
    sum_t_ = 0.0;
    last_read_s_ = t_s;
    return false;
  }
  const double interval = sum_t_;
  const double since = t_s - last_read_s_;
  last_read_s_ = t_s;
  if (since > 0.0) walk_radps_ += params_.gyro_bias_random_walk_radps_per_rts * std::sqrt(since) * noise_();
  const double rate = interval > 0.0 ? sum_rate_ / interval : 0.0;
  const Eigen::Vector2d force = interval > 0.0 ? Eigen::Vector2d(sum_force_ / interval) : Eigen::Vector2d::Zero();
  // White noise averaged over the interval: sigma = density / sqrt(interval).
  const double root = interval > 0.0 ? 1.0 / std::sqrt(interval) : 0.0;
  out.t_s = t_s;
  out.true_bias_radps = bias_radps(t_s);
  out.gyro_z_radps =
      (1.0 + params_.gyro_scale_error) * rate + out.true_bias_radps + params_.gyro_noise_density_radps_per_rthz * root * noise_();
  out.accel_x_mps2 = force.x() + params_.accel_noise_density_mps2_per_rthz * root * noise_();
  out.accel_y_mps2 = force.y() + params_.accel_noise_density_mps2_per_rthz * root * noise_();
  sum_rate_ = 0.0;
  sum_force_.setZero();
  sum_t_ = 0.0;
  return true;
}

}  // namespace chassis::plant
