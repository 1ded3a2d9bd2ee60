// A motor whose speed follows its command with one time constant while the
// drive's power stage is on, and coasts down with another when it is off:
// the smallest model that closes a speed loop, for tests and tools that need
// a drive without the full Curtis model (drive.hpp).
#pragma once

namespace chassis::plant {

class FirstOrderMotor {
 public:
  explicit FirstOrderMotor(double time_constant_s = 0.05, double coast_time_constant_s = 2.0,
                           double amps_per_radps2 = 0.02, double idle_current_a = 2.0)
      : tau_(time_constant_s), coast_tau_(coast_time_constant_s), amps_per_accel_(amps_per_radps2), idle_a_(idle_current_a) {}

  // dt seconds towards `target_radps` (powered) or coasting (not powered).
  void step(double target_radps, bool powered, double dt);
  void set_speed(double radps) { speed_ = radps; }

  [[nodiscard]] double speed_radps() const { return speed_; }
  [[nodiscard]] double position_rad() const { return position_; }
  [[nodiscard]] double current_a() const { return current_; }

 private:
  double tau_, coast_tau_, amps_per_accel_, idle_a_;
  double speed_ = 0, position_ = 0, current_ = 0;
};

}  // namespace chassis::plant
