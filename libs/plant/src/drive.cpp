#include "chassis/plant/drive.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string_view>

namespace chassis::plant {
namespace {

void require(bool ok, std::string_view field, double value, std::string_view rule) {
  if (ok) return;
  std::ostringstream msg;
  msg << "DriveParams: " << field << " must be " << rule << ", got " << value;
  throw std::invalid_argument(msg.str());
}

bool positive(double v) { return std::isfinite(v) && v > 0.0; }
bool non_negative(double v) { return std::isfinite(v) && v >= 0.0; }

// Moves `from` towards `to` by at most `max_step`.
double approach(double from, double to, double max_step) {
  if (to > from) return std::min(to, from + max_step);
  return std::max(to, from - max_step);
}

}  // namespace

void DriveParams::validate() const {
  require(positive(gear_ratio), "gear_ratio", gear_ratio, "> 0");
  require(std::isfinite(gear_efficiency) && gear_efficiency > 0.0 && gear_efficiency <= 1.0, "gear_efficiency",
          gear_efficiency, "in (0, 1]");
  require(positive(max_speed_motor_radps), "max_speed_motor_radps", max_speed_motor_radps, "> 0 rad/s");
  require(positive(max_torque_nm), "max_torque_nm", max_torque_nm, "> 0 N m");
  require(positive(max_power_w), "max_power_w", max_power_w, "> 0 W");
  require(positive(torque_constant_nm_per_a), "torque_constant_nm_per_a", torque_constant_nm_per_a, "> 0 N m/A");
  require(non_negative(magnetizing_current_a), "magnetizing_current_a", magnetizing_current_a, ">= 0 A");
  require(std::isfinite(current_limit_a) && current_limit_a > magnetizing_current_a, "current_limit_a",
          current_limit_a, "larger than magnetizing_current_a (else no current is left to make torque)");
  require(non_negative(kp_nm_per_radps), "kp_nm_per_radps", kp_nm_per_radps, ">= 0");
  require(non_negative(ki_nm_per_rad), "ki_nm_per_rad", ki_nm_per_rad, ">= 0");
  require(kp_nm_per_radps > 0.0 || ki_nm_per_rad > 0.0, "kp_nm_per_radps", kp_nm_per_radps,
          "> 0 unless ki_nm_per_rad is (a speed loop needs a gain)");
  require(positive(accel_time_s), "accel_time_s", accel_time_s, "> 0 s");
  require(positive(decel_time_s), "decel_time_s", decel_time_s, "> 0 s");
  require(positive(quick_stop_time_s), "quick_stop_time_s", quick_stop_time_s, "> 0 s");
  require(non_negative(stop_speed_motor_radps), "stop_speed_motor_radps", stop_speed_motor_radps, ">= 0 rad/s");
  require(non_negative(brake_holding_torque_nm), "brake_holding_torque_nm", brake_holding_torque_nm, ">= 0 N m");
  require(std::isfinite(throttle_deadband_pct) && throttle_deadband_pct >= 0.0 && throttle_deadband_pct < 100.0,
          "throttle_deadband_pct", throttle_deadband_pct, "in [0, 100)");
  require(non_negative(command_timeout_s), "command_timeout_s", command_timeout_s, ">= 0 s (0 = no watchdog)");
  require(std::isfinite(ambient_c), "ambient_c", ambient_c, "finite");
  require(positive(thermal_capacity_j_per_k), "thermal_capacity_j_per_k", thermal_capacity_j_per_k, "> 0 J/K");
  require(positive(thermal_resistance_k_per_w), "thermal_resistance_k_per_w", thermal_resistance_k_per_w, "> 0 K/W");
  require(non_negative(loss_w_per_a2), "loss_w_per_a2", loss_w_per_a2, ">= 0 W/A^2");
  require(std::isfinite(cutback_start_c), "cutback_start_c", cutback_start_c, "finite");
  require(std::isfinite(cutback_end_c) && cutback_end_c > cutback_start_c, "cutback_end_c", cutback_end_c,
          "above cutback_start_c");
  require(std::isfinite(torque_limit_scale) && torque_limit_scale > 0.0 && torque_limit_scale <= 2.0,
          "torque_limit_scale", torque_limit_scale, "in (0, 2]");
  require(non_negative(torque_lag_s) && torque_lag_s <= 1.0, "torque_lag_s", torque_lag_s, "in [0, 1] s");
  require(std::isfinite(torque_ripple) && torque_ripple >= 0.0 && torque_ripple < 1.0, "torque_ripple", torque_ripple,
          "in [0, 1) of the torque");
  require(torque_ripple_per_rev >= 0 && torque_ripple_per_rev <= 1000, "torque_ripple_per_rev",
          torque_ripple_per_rev, "in [0, 1000]");
  require(std::isfinite(torque_ripple_phase_rad), "torque_ripple_phase_rad", torque_ripple_phase_rad, "finite");
}

double throttle_to_motor_speed(double throttle_pct, double deadband_pct, double max_speed_motor_radps) {
  const double t = std::clamp(throttle_pct, -100.0, 100.0);
  const double magnitude = std::abs(t);
  if (magnitude <= deadband_pct) return 0.0;
  return std::copysign((magnitude - deadband_pct) / (100.0 - deadband_pct) * max_speed_motor_radps, t);
}

Drive::Drive(const DriveParams& params) : params_(params) {
  params_.validate();
  temperature_c_ = params_.ambient_c;
  status_.temperature_c = temperature_c_;
}

bool Drive::command(const DriveCommand& c) {
  if (!std::isfinite(c.wheel_speed_radps) || !std::isfinite(c.throttle_pct)) return false;
  command_ = c;
  commanded_ = true;
  since_command_s_ = 0.0;
  // Curtis clears 72 PDO_TIMEOUT as soon as the PDOs come back.
  if (fault_ == kFaultPdoTimeout) fault_ = kFaultNone;
  return true;
}

double Drive::command_motor_speed() const {
  const double limit = params_.max_speed_motor_radps;
  if (command_.mode == CommandMode::Throttle) {
    return throttle_to_motor_speed(command_.throttle_pct, params_.throttle_deadband_pct, limit);
  }
  return std::clamp(command_.wheel_speed_radps * params_.gear_ratio, -limit, limit);
}

double Drive::flux_fraction(double motor_speed_radps) const {
  // Field weakening: above base speed the flux, and with it the magnetising
  // current and the torque per amp, fall as base/|w| (constant voltage).
  const double w = std::abs(motor_speed_radps);
  const double base = params_.base_speed_motor_radps();
  return w > base ? base / w : 1.0;
}

double Drive::cutback_factor() const {
  return std::clamp((params_.cutback_end_c - temperature_c_) / (params_.cutback_end_c - params_.cutback_start_c), 0.0,
                    1.0);
}

double Drive::torque_limit_nm(double motor_speed_radps) const {
  const double flux = flux_fraction(motor_speed_radps);
  const double current_limit = params_.current_limit_a * cutback_factor();
  const double id = params_.magnetizing_current_a * flux;
  const double iq_max = std::sqrt(std::max(0.0, current_limit * current_limit - id * id));
  const double by_current = params_.torque_constant_nm_per_a * flux * iq_max;
  const double w = std::abs(motor_speed_radps);
  const double by_power = w > 0.0 ? params_.max_power_w / w : params_.max_torque_nm;
  return std::min({params_.max_torque_nm, by_power, by_current}) * params_.torque_limit_scale;
}

double Drive::step(double wheel_speed_radps, double dt_s) {
  const double w = wheel_speed_radps * params_.gear_ratio;
  if (commanded_) {
    since_command_s_ += dt_s;
    if (params_.command_timeout_s > 0.0 && since_command_s_ > params_.command_timeout_s && fault_ == kFaultNone) {
      fault_ = kFaultPdoTimeout;
    }
  }
  const bool quick_stop = estop_ || command_.quick_stop;
  const bool run = commanded_ && command_.enable && fault_ == kFaultNone && !quick_stop;

  // A drive enabled while its motor still turns catches it at its speed
  // instead of braking it to zero first.
  if (run && !bridge_) {
    bridge_ = true;
    ramp_motor_radps_ = w;
    integral_nm_ = 0.0;
  }

  double torque = 0.0;
  double limit = torque_limit_nm(w);
  bool limited = false;
  if (bridge_) {
    const double full = params_.max_speed_motor_radps;
    double target = 0.0;
    double time_s = params_.decel_time_s;
    if (quick_stop || fault_ != kFaultNone) {
      time_s = params_.quick_stop_time_s;
    } else if (run) {
      target = command_motor_speed();
      const bool growing = std::abs(target) > std::abs(ramp_motor_radps_) &&
                           (ramp_motor_radps_ == 0.0 || (target > 0.0) == (ramp_motor_radps_ > 0.0));
      time_s = growing ? params_.accel_time_s : params_.decel_time_s;
    }
    ramp_motor_radps_ = approach(ramp_motor_radps_, target, full / time_s * dt_s);

    if (!run && ramp_motor_radps_ == 0.0 && std::abs(w) <= params_.stop_speed_motor_radps) {
      bridge_ = false;
      integral_nm_ = 0.0;
    } else {
      // PI with conditional integration: the integrator stops while the
      // output is saturated in the direction the error pushes it.
      const double error = ramp_motor_radps_ - w;
      const double request = params_.kp_nm_per_radps * error + integral_nm_;
      torque = std::clamp(request, -limit, limit);
      limited = torque != request;
      if (!limited || (request > 0.0) != (error > 0.0)) integral_nm_ += params_.ki_nm_per_rad * error * dt_s;
      integral_nm_ = std::clamp(integral_nm_, -limit, limit);
    }
  }
  if (!bridge_) ramp_motor_radps_ = 0.0;

  // The current loop's lag (backward Euler, exact pass-through at 0) and the
  // motor's torque ripple, on what reaches the shaft.
  motor_angle_rad_ = std::fmod(motor_angle_rad_ + w * dt_s, 2.0 * std::numbers::pi);
  if (params_.torque_lag_s > 0.0) {
    lagged_torque_nm_ = bridge_ ? lagged_torque_nm_ + dt_s / (params_.torque_lag_s + dt_s) * (torque - lagged_torque_nm_)
                                : 0.0;
    torque = lagged_torque_nm_;
  }
  if (params_.torque_ripple > 0.0 && params_.torque_ripple_per_rev > 0) {
    torque *= 1.0 + params_.torque_ripple *
                        std::sin(params_.torque_ripple_per_rev * motor_angle_rad_ + params_.torque_ripple_phase_rad);
  }

  // Stator current: d-axis (flux) and q-axis (torque) components in quadrature.
  double current = 0.0;
  if (bridge_) {
    const double flux = flux_fraction(w);
    const double id = params_.magnetizing_current_a * flux;
    const double iq = std::abs(torque) / (params_.torque_constant_nm_per_a * flux);
    current = std::hypot(id, iq);
  }
  temperature_c_ += dt_s *
                    (params_.loss_w_per_a2 * current * current -
                     (temperature_c_ - params_.ambient_c) / params_.thermal_resistance_k_per_w) /
                    params_.thermal_capacity_j_per_k;

  // The EM brake, with the bridge off: static friction up to its holding
  // torque, modelled as a stiff hold of the shaft at zero angle change: a PI
  // on the shaft speed with the speed loop's Kp (stable at this step for the
  // lightest load the shaft sees: deploy/sim/drive_curtis1236.yaml) and an
  // integral 20 Kp, its zero below the loaded crossover, so that a standing
  // load such as a slope is held after a sag of load / (20 Kp) rad of shaft
  // (under a millimetre of travel for the campaign's floors); past the
  // holding torque it slips and passes only that torque. Mechanical: no
  // current-loop lag, no ripple.
  double brake = 0.0;
  const bool brake_set = !bridge_ && params_.brake_holding_torque_nm > 0.0;
  if (brake_set) {
    const double hold = params_.brake_holding_torque_nm;
    const double ki = 20.0 * params_.kp_nm_per_radps;
    const double request = -params_.kp_nm_per_radps * w + brake_integral_nm_;
    brake = std::clamp(request, -hold, hold);
    if (brake == request || (request > 0.0) != (w < 0.0)) brake_integral_nm_ -= ki * w * dt_s;
    brake_integral_nm_ = std::clamp(brake_integral_nm_, -hold, hold);
  } else {
    brake_integral_nm_ = 0.0;
  }

  // Gearbox loss from the power flow: motoring the wheel gets eta N T,
  // braking (the wheel drives the motor) costs N T / eta. A smooth blend over
  // +-1 W keeps the torque continuous when the speed crosses zero.
  const double shaft = torque + brake;
  const double flow = std::tanh(shaft * w / 1.0);
  const double wheel_torque = params_.gear_ratio * shaft * std::pow(params_.gear_efficiency, flow);

  status_.setpoint_motor_radps = ramp_motor_radps_;
  status_.motor_speed_radps = w;
  status_.motor_torque_nm = torque;
  status_.wheel_torque_nm = wheel_torque;
  status_.torque_limit_nm = limit;
  status_.current_a = current;
  status_.temperature_c = temperature_c_;
  status_.bridge_enabled = bridge_;
  status_.brake_set = brake_set;
  status_.brake_torque_nm = brake;
  status_.quick_stop = quick_stop;
  status_.warning = temperature_c_ > params_.cutback_start_c;
  status_.torque_limited = limited;
  status_.fault_code = fault_;
  return wheel_torque;
}

}  // namespace chassis::plant
