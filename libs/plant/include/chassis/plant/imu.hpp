// A yaw-rate gyro and the accelerometers beside it, bolted to the chassis:
// what an IMU driver would publish as ImuState (idl/sensor.idl).
//
// The gyro's error model is the one a MEMS rate sensor's data sheet gives:
// a turn-on bias, a bias that wanders (rate random walk) and drifts (with
// temperature), white rate noise of a given density, and a scale-factor
// error. Each reading is the mean of the true rate over the interval since
// the previous reading (the sensor's own decimation filter), so the white
// noise on it has σ = density / √interval.
//
//   reading = (1 + scale_error) · mean(ω_true) + bias(t) + noise
//   bias(t) = bias_0 + drift · t + random walk (σ = rw · √dt per interval)
//             + ramp · (t − ramp_from) for t > ramp_from  (the fault)
//
// The accelerometers read the specific force at the mount point p, body
// frame: the CoG's acceleration moved to p (a + α × r − ω² r, r = p − c) less
// gravity's in-plane part (on a slope an accelerometer at rest reads the
// grade), plus white noise of their density.
//
// Deterministic: seeded noise, nothing allocated after construction.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>

#include "chassis/plant/encoder.hpp"

namespace chassis::plant {

struct ImuFault {
  // No readings during [silent_from_s, silent_until_s): the driver stops publishing.
  double silent_from_s = std::numeric_limits<double>::infinity();
  double silent_until_s = std::numeric_limits<double>::infinity();
  // From bias_ramp_from_s the gyro bias grows by bias_ramp_radps_per_s: a
  // sensor failing, or heated beyond its temperature compensation.
  double bias_ramp_from_s = std::numeric_limits<double>::infinity();
  double bias_ramp_radps_per_s = 0.0;
};

struct ImuParams {
  bool enabled = false;
  double rate_hz = 200.0;
  double gyro_noise_density_radps_per_rthz = 0.0;
  double gyro_bias_radps = 0.0;                      // at turn-on
  double gyro_bias_random_walk_radps_per_rts = 0.0;  // the bias wanders by this × √t
  double gyro_bias_drift_radps_per_s = 0.0;          // and drifts linearly
  double gyro_scale_error = 0.0;                     // reading = (1 + this) × true rate
  double accel_noise_density_mps2_per_rthz = 0.0;
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();  // mount point, body frame, from the wheels' centre
  ImuFault fault;

  void validate() const;  // throws std::invalid_argument naming the field
};

struct ImuReading {
  double t_s = 0.0;            // when it was taken
  double gyro_z_radps = 0.0;   // yaw rate, body frame
  double accel_x_mps2 = 0.0;   // specific force at the mount point, body frame
  double accel_y_mps2 = 0.0;
  double true_bias_radps = 0.0;  // the gyro bias in force (truth, for tests and evaluation)
};

class Imu {
 public:
  Imu(const ImuParams& params, std::uint64_t seed);

  // Once per plant step, after the chassis stepped: the true yaw rate over
  // the step and the specific force at the mount point.
  void accumulate(double yaw_rate_radps, const Eigen::Vector2d& specific_force_mps2, double dt_s);
  // A reading at t_s, from what accumulated since the previous one; false
  // (and nothing taken) while the fault keeps the sensor silent.
  bool read(double t_s, ImuReading& out);
  // The bias at t_s without its random walk's future (truth, for tests).
  [[nodiscard]] double bias_radps(double t_s) const;

  [[nodiscard]] const ImuParams& params() const { return params_; }

 private:
  ImuParams params_;
  NormalNoise noise_;
  double sum_rate_ = 0.0;
  Eigen::Vector2d sum_force_ = Eigen::Vector2d::Zero();
  double sum_t_ = 0.0;
  double walk_radps_ = 0.0;
  double last_read_s_ = 0.0;
};

}  // namespace chassis::plant
