#include "chassis/control/fuzzy_pid.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "chassis/core/format.hpp"

namespace chassis::control {

namespace {

std::string num(double v) { return format("%g", v); }

void check_range(const char* name, const GainRange& r, double base) {
  const std::string n = name;
  if (!std::isfinite(r.min) || !std::isfinite(r.max) || r.min < 0.0 || !(r.min <= r.max)) {
    throw std::invalid_argument(n + " limits [" + num(r.min) + ", " + num(r.max) +
                                "] must be finite with 0 <= min <= max (a gain never goes negative)");
  }
  if (!(base >= r.min && base <= r.max)) {
    throw std::invalid_argument("base " + n + " " + num(base) + " lies outside its limits [" + num(r.min) + ", " +
                                num(r.max) + "]");
  }
}

}  // namespace

void validate(const ChannelConfig& c) {
  validate(c.pid);
  check_range("kp", c.kp_range, c.base.kp);
  check_range("ki", c.ki_range, c.base.ki);
  check_range("kd", c.kd_range, c.base.kd);
  const FuzzyTuning& f = c.fuzzy;
  if (c.mode == TuningMode::Fuzzy && !f.engine) throw std::invalid_argument("mode fuzzy needs a fuzzy engine");
  if (!f.engine) return;
  if (f.engine->input_count() != 2 || f.engine->output_count() != 3) {
    throw std::invalid_argument("the fuzzy PID needs an engine with 2 inputs (|E|, |dE/dt|) and 3 outputs "
                                "(dKp, dKi, dKd); '" + f.engine->spec().name + "' has " +
                                std::to_string(f.engine->input_count()) + " and " +
                                std::to_string(f.engine->output_count()));
  }
  const auto idx_ok = [](std::size_t i, std::size_t n) { return i < n; };
  if (!idx_ok(f.input_abs_error, 2) || !idx_ok(f.input_abs_error_rate, 2) ||
      f.input_abs_error == f.input_abs_error_rate) {
    throw std::invalid_argument("fuzzy inputs: |E| and |dE/dt| must be two different engine inputs");
  }
  if (!idx_ok(f.output_kp, 3) || !idx_ok(f.output_ki, 3) || !idx_ok(f.output_kd, 3) || f.output_kp == f.output_ki ||
      f.output_kp == f.output_kd || f.output_ki == f.output_kd) {
    throw std::invalid_argument("fuzzy outputs: dKp, dKi and dKd must be three different engine outputs");
  }
  for (const auto& [name, v] : {std::pair{"ke", f.ke}, {"kec", f.kec}}) {
    if (!std::isfinite(v) || !(v > 0.0)) throw std::invalid_argument(std::string(name) + " must be a finite number > 0");
  }
  for (const auto& [name, v] : {std::pair{"kup", f.kup}, {"kui", f.kui}, {"kud", f.kud}}) {
    if (!std::isfinite(v)) throw std::invalid_argument(std::string(name) + " must be a finite number");
  }
  if (f.table && (f.input_abs_error != 0 || f.input_abs_error_rate != 1)) {
    // The table's axes are the engine's inputs in order.
    throw std::invalid_argument("a query table needs |E| as the engine's first input and |dE/dt| as its second");
  }
}

FuzzyPid::FuzzyPid(ChannelConfig config) : config_(std::move(config)), pid_((validate(config_), config_.pid)) {
  reset(0.0);
}

void FuzzyPid::reset(double output) noexcept {
  pid_.reset(output);
  state_ = ChannelState{};
  state_.output = pid_.state().output;
  state_.kp = config_.base.kp;
  state_.ki = config_.base.ki;
  state_.kd = config_.base.kd;
}

bool FuzzyPid::set_mode(TuningMode mode) noexcept {
  if (mode == TuningMode::Fuzzy && !config_.fuzzy.engine) return false;
  config_.mode = mode;
  return true;
}

Gains FuzzyPid::tuned_gains(double abs_error, double abs_error_rate) noexcept {
  FuzzyTuning& f = config_.fuzzy;
  double in[2];
  in[f.input_abs_error] = f.ke * abs_error;
  in[f.input_abs_error_rate] = f.kec * abs_error_rate;
  double delta[3];
  if (f.table) {
    f.table->evaluate(in[0], in[1], delta);
  } else {
    f.engine->evaluate(in, delta);  // NaN inputs give the outputs' defaults
  }
  const Gains& b = config_.base;
  return {std::clamp(b.kp + f.kup * delta[f.output_kp], config_.kp_range.min, config_.kp_range.max),
          std::clamp(b.ki + f.kui * delta[f.output_ki], config_.ki_range.min, config_.ki_range.max),
          std::clamp(b.kd + f.kud * delta[f.output_kd], config_.kd_range.min, config_.kd_range.max)};
}

double FuzzyPid::step(double setpoint, double measurement, double dt_s, const Actuator& actuator) noexcept {
  const bool ok = pid_.observe(setpoint, measurement, dt_s);
  const PidState& s = pid_.state();
  const bool tune = ok && config_.mode == TuningMode::Fuzzy;
  const Gains g = tune ? tuned_gains(std::abs(s.error), std::abs(s.error_rate)) : config_.base;
  const double u = pid_.actuate(g, actuator);
  state_.held = !ok;
  if (ok) {
    state_.setpoint = s.setpoint;
    state_.measurement = s.measurement;
    state_.error = s.error;
    state_.error_rate = s.error_rate;
    state_.kp = g.kp;
    state_.ki = g.ki;
    state_.kd = g.kd;
    state_.saturated = s.saturated;
    state_.integral_held = s.integral_held;
    state_.fuzzy = tune;
  }
  state_.output = u;
  return u;
}

}  // namespace chassis::control
