// A discrete PID for a real-time loop: derivative on the measurement through a
// first-order filter, output limits, an output rate limit, anti-windup by
// conditional integration, and gains that may change every step without
// kicking the output.
//
//   u = Kp·e + I − Kd·ẏ_f,   I = Σ Ki·e·dt   (integrated only while it does not
//                                             push a limited output further)
//
// Choices, and why:
// - The integral is stored as the accumulated Ki·e·dt, not as Σe·dt times
//   the current Ki. The fuzzy tuner changes Ki every step; with this form a
//   new Ki only weights the errors still to come, so the output does not jump
//   when Ki does (bumpless by construction, no rescaling step to forget).
// - Anti-windup by conditional integration (clamping): the step's increment
//   is dropped when the output is limited — by its bounds or by the rate
//   limit — and the increment points further into that limit. It needs no
//   tuning parameter; back-calculation would need a tracking time constant
//   that, with Kp and Ki changing every step, has no fixed right value. The
//   integral itself is also kept inside the output limits.
// - What lies beyond the PID's own output limits is told to it each step
//   (Actuator): the window the output may take before the command it is part
//   of saturates (the command is feed-forward + output, clamped to the
//   drive's limit), and whether the plant follows at all. The output is
//   limited to that window and integration is conditional on it exactly as
//   on the output limits; a plant that does not follow (a disabled or
//   faulted drive, a wheel that does not track its command) holds the
//   integral in the direction it cannot follow. docs/fuzzy_pid.md §7 argues
//   the choice.
// - Derivative on the measurement, not the error, so a set-point step does
//   not kick the output; filtered (time constant Tf) because a wheel encoder
//   difference is noisy. Backward-Euler form of Tf·v' + v = ẏ, stable for
//   every dt:  v_k = (Tf·v_{k−1} + y_k − y_{k−1}) / (Tf + dt).
//
// Nothing here allocates or throws after construction.
#pragma once

#include <limits>

namespace chassis::control {

struct Gains {
  double kp = 0.0;
  double ki = 0.0;  // per second
  double kd = 0.0;  // seconds
  friend bool operator==(const Gains&, const Gains&) = default;
};

struct PidConfig {
  double output_min = -1.0;
  double output_max = 1.0;
  // Largest |du/dt| in output units per second; infinity: no rate limit.
  double output_rate_limit = std::numeric_limits<double>::infinity();
  // Time constant of the filter on both derivatives (measurement rate, and
  // the error rate the fuzzy tuner reads), >= 0; 0: plain difference.
  double derivative_filter_s = 0.0;
};
// Throws std::invalid_argument naming the first bad field.
void validate(const PidConfig& config);

// What the rest of the loop allows one step (see above). The default allows
// anything within the PID's own limits.
struct Actuator {
  double lo = -std::numeric_limits<double>::infinity();  // the output's window this step
  double hi = std::numeric_limits<double>::infinity();
  bool hold_up = false;    // the plant does not follow upwards: the integral may not grow
  bool hold_down = false;  // ... downwards: it may not shrink
};

// What one step computed: what a ControllerState publishes.
struct PidState {
  double setpoint = 0.0;
  double measurement = 0.0;
  double error = 0.0;       // setpoint − measurement
  double error_rate = 0.0;  // filtered de/dt
  double measurement_rate = 0.0;  // filtered dy/dt, the D term's input
  double p = 0.0, i = 0.0, d = 0.0;
  double output = 0.0;
  Gains gains;              // in force this step
  bool saturated = false;   // the output was cut by its limits, its rate limit or the actuator's window
  bool integral_held = false;  // the plant did not follow: this step's increment was dropped
  bool held = false;        // the inputs were invalid: the output is the previous one
};

class Pid {
 public:
  explicit Pid(const PidConfig& config);  // validates

  // One step with the given gains: observe() then actuate().
  double step(double setpoint, double measurement, double dt_s, const Gains& gains,
              const Actuator& actuator = {}) noexcept;

  // The two halves of step(), for a gain scheduler that needs this step's
  // error and error rate before it picks the gains. observe() returns false
  // (and the following actuate() holds the previous output) if setpoint or
  // measurement is not finite or dt_s is not a finite number > 0.
  bool observe(double setpoint, double measurement, double dt_s) noexcept;
  double actuate(const Gains& gains, const Actuator& actuator = {}) noexcept;

  // Forget the history; the next output starts from `output` (clamped into
  // the limits): the integral takes it, so a hand-over from another
  // controller is bumpless.
  void reset(double output = 0.0) noexcept;

  const PidState& state() const noexcept { return state_; }
  double integral() const noexcept { return integral_; }
  const PidConfig& config() const noexcept { return config_; }

 private:
  PidConfig config_;
  PidState state_;
  double integral_ = 0.0;
  double last_output_ = 0.0;
  double prev_measurement_ = 0.0;
  double prev_error_ = 0.0;
  double dt_ = 0.0;
  bool have_history_ = false;
  bool observed_ok_ = false;
};

}  // namespace chassis::control
