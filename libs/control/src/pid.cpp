#include "chassis/control/pid.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "chassis/core/format.hpp"

namespace chassis::control {

namespace {
std::string num(double v) { return format("%g", v); }
}  // namespace

void validate(const PidConfig& c) {
  if (!std::isfinite(c.output_min) || !std::isfinite(c.output_max) || !(c.output_min < c.output_max)) {
    throw std::invalid_argument("PID output limits [" + num(c.output_min) + ", " +
                                num(c.output_max) + "] must be finite with min < max");
  }
  if (!(c.output_rate_limit > 0.0)) {  // also rejects NaN; infinity means none
    throw std::invalid_argument("PID output rate limit " + num(c.output_rate_limit) +
                                " must be > 0 (infinity: no limit)");
  }
  if (!std::isfinite(c.derivative_filter_s) || c.derivative_filter_s < 0.0) {
    throw std::invalid_argument("PID derivative filter time constant " + num(c.derivative_filter_s) +
                                " s must be finite and >= 0");
  }
}

Pid::Pid(const PidConfig& config) : config_(config) {
  validate(config_);
  reset(0.0);
}

void Pid::reset(double output) noexcept {
  if (!std::isfinite(output)) output = 0.0;
  output = std::clamp(output, config_.output_min, config_.output_max);
  integral_ = output;
  last_output_ = output;
  have_history_ = false;
  observed_ok_ = false;
  state_ = PidState{};
  state_.output = output;
  state_.i = output;
}

bool Pid::observe(double setpoint, double measurement, double dt_s) noexcept {
  observed_ok_ = std::isfinite(setpoint) && std::isfinite(measurement) && std::isfinite(dt_s) && dt_s > 0.0;
  if (!observed_ok_) {
    have_history_ = false;  // a rate across the gap would use the wrong dt
    return false;
  }
  const double e = setpoint - measurement;
  const double tf = config_.derivative_filter_s;
  if (have_history_) {
    // Backward Euler of Tf·v' + v = dx/dt (see the header).
    state_.measurement_rate = (tf * state_.measurement_rate + (measurement - prev_measurement_)) / (tf + dt_s);
    state_.error_rate = (tf * state_.error_rate + (e - prev_error_)) / (tf + dt_s);
  } else {
    state_.measurement_rate = 0.0;  // no history: no rate, no derivative kick
    state_.error_rate = 0.0;
  }
  prev_measurement_ = measurement;
  prev_error_ = e;
  have_history_ = true;
  dt_ = dt_s;
  state_.setpoint = setpoint;
  state_.measurement = measurement;
  state_.error = e;
  return true;
}

double Pid::actuate(const Gains& g, const Actuator& a) noexcept {
  const bool gains_ok = std::isfinite(g.kp) && std::isfinite(g.ki) && std::isfinite(g.kd);
  if (!observed_ok_ || !gains_ok) {
    state_.held = true;
    state_.output = last_output_;
    return last_output_;
  }
  observed_ok_ = false;  // one actuate per observe
  // The output's limits this step: its own, narrowed to the actuator's
  // window (an empty intersection pins it to the nearer edge).
  const double lo = std::clamp(std::max(config_.output_min, std::isnan(a.lo) ? config_.output_min : a.lo),
                               config_.output_min, config_.output_max);
  const double hi = std::clamp(std::min(config_.output_max, std::isnan(a.hi) ? config_.output_max : a.hi), lo,
                               config_.output_max);
  const double e = state_.error;
  const double p = g.kp * e;
  const double d = -g.kd * state_.measurement_rate;
  const double step_max = config_.output_rate_limit * dt_;  // inf when there is no rate limit

  const auto limit = [&](double raw) {
    return std::clamp(std::clamp(raw, lo, hi), last_output_ - step_max, last_output_ + step_max);
  };
  double increment = g.ki * e * dt_;
  // A plant that does not follow in this direction: integrating only winds up.
  const bool held = (increment > 0.0 && a.hold_up) || (increment < 0.0 && a.hold_down);
  if (held) increment = 0.0;
  double integral = std::clamp(integral_ + increment, config_.output_min, config_.output_max);
  double raw = p + integral + d;
  double u = limit(raw);
  // Conditional integration: keep the increment only if it does not drive a
  // limited output further into its limit.
  if ((u < raw && increment > 0.0) || (u > raw && increment < 0.0)) {
    integral = std::clamp(integral_, config_.output_min, config_.output_max);
    raw = p + integral + d;
    u = limit(raw);
  }
  integral_ = integral;
  last_output_ = u;

  state_.p = p;
  state_.i = integral;
  state_.d = d;
  state_.gains = g;
  state_.output = u;
  state_.saturated = u != raw;
  state_.integral_held = held;
  state_.held = false;
  return u;
}

double Pid::step(double setpoint, double measurement, double dt_s, const Gains& gains, const Actuator& a) noexcept {
  observe(setpoint, measurement, dt_s);
  return actuate(gains, a);
}

}  // namespace chassis::control
