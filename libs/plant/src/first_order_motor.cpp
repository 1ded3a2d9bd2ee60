#include "chassis/plant/first_order_motor.hpp"

#include <cmath>

namespace chassis::plant {

void FirstOrderMotor::step(double target, bool powered, double dt) {
  if (dt <= 0) return;
  const double before = speed_;
  // Exact discretisation of dw/dt = (target - w) / tau over dt.
  if (powered) {
    speed_ = target + (speed_ - target) * std::exp(-dt / tau_);
  } else {
    speed_ *= std::exp(-dt / coast_tau_);
  }
  position_ += 0.5 * (before + speed_) * dt;
  current_ = powered ? idle_a_ + amps_per_accel_ * std::abs(speed_ - before) / dt : 0.0;
}

}  // namespace chassis::plant
