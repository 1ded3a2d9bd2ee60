// chassis::control — the fuzzy self-tuning PID of the paper's Fig. 5, one
// control channel (one wheel speed, or one body velocity component).
//
// Each step: e = r − y and its filtered rate ė; the fuzzy engine reads
// ke·|e| and kec·|ė| (the paper's |E| and |Ė|, scaled into its input
// universes; the engine clamps them there) and gives ΔKp, ΔKi, ΔKd on its
// output universes; the gains in force are
//
//   Kp = clamp(Kp0 + kup·ΔKp, Kp_min, Kp_max)   (and likewise Ki, Kd)
//
// and the PID (pid.hpp) computes the output with them. Mode Fixed uses
// Kp0, Ki0, Kd0 as they are: the same controller without the tuner, the
// baseline every comparison runs against. With a query table the engine's
// surface is read by bilinear interpolation instead of inferred.
//
// step() is noexcept and does not allocate.
#pragma once

#include <cstddef>
#include <memory>
#include <optional>

#include "chassis/control/pid.hpp"
#include "chassis/fuzzy/engine.hpp"
#include "chassis/fuzzy/query_table.hpp"

namespace chassis::control {

enum class TuningMode { Fixed, Fuzzy };

struct GainRange {
  double min = 0.0;
  double max = 0.0;
};

struct FuzzyTuning {
  // A two-input, three-output engine; each channel works on its own copy
  // (copies share the compiled rule base).
  std::optional<fuzzy::Engine> engine;
  // Non-null: look the gains up in this surface instead of inferring them.
  std::shared_ptr<const fuzzy::QueryTable> table;
  // Engine variables, bound by name when the configuration is read.
  std::size_t input_abs_error = 0;
  std::size_t input_abs_error_rate = 1;
  std::size_t output_kp = 0;
  std::size_t output_ki = 1;
  std::size_t output_kd = 2;
  // Scale factors: |E|·ke and |Ė|·kec into the engine; ΔK·ku out of it.
  double ke = 1.0;
  double kec = 1.0;
  double kup = 0.0;
  double kui = 0.0;
  double kud = 0.0;
};

struct ChannelConfig {
  TuningMode mode = TuningMode::Fixed;
  Gains base;  // Kp0, Ki0, Kd0
  GainRange kp_range, ki_range, kd_range;
  PidConfig pid;
  FuzzyTuning fuzzy;  // required in mode Fuzzy; kept in Fixed so a channel can switch
};
// Throws std::invalid_argument naming the first bad field.
void validate(const ChannelConfig& config);

// One step of one channel: the fields of idl/control.idl ChannelState, plus
// what is useful in tests and diagnostics.
struct ChannelState {
  double setpoint = 0.0;
  double measurement = 0.0;
  double error = 0.0;
  double error_rate = 0.0;
  double kp = 0.0, ki = 0.0, kd = 0.0;  // in force this step
  double output = 0.0;
  bool saturated = false;
  bool integral_held = false;  // the plant did not follow: no integration this step
  bool fuzzy = false;  // the gains came from the tuner this step
  bool held = false;   // invalid input: previous output held
};

class FuzzyPid {
 public:
  explicit FuzzyPid(ChannelConfig config);  // validates

  // `actuator`: what the loop around it allows this step (pid.hpp).
  double step(double setpoint, double measurement, double dt_s, const Actuator& actuator = {}) noexcept;
  void reset(double output = 0.0) noexcept;

  // Switch between the tuned and the fixed controller at run time; the
  // integral carries over, so the switch is bumpless. False (and no change)
  // if Fuzzy is asked for without a configured engine.
  bool set_mode(TuningMode mode) noexcept;
  TuningMode mode() const noexcept { return config_.mode; }

  const ChannelState& state() const noexcept { return state_; }
  const Pid& pid() const noexcept { return pid_; }
  const ChannelConfig& config() const noexcept { return config_; }

  // The gains the tuner gives for this |e| and |ė|, as step() computes them
  // (it changes nothing but the engine's scratch buffers).
  Gains tuned_gains(double abs_error, double abs_error_rate) noexcept;

 private:
  ChannelConfig config_;
  Pid pid_;
  ChannelState state_;
};

}  // namespace chassis::control
