#include "chassis/canopen_sim/drive_plant.hpp"

#include "chassis/core/units.hpp"

namespace chassis::canopen_sim {

FirstOrderPlant::FirstOrderPlant(double time_constant_s, double coast_time_constant_s, double amps_per_radps2,
                                 double idle_current_a)
    : motor_(time_constant_s, coast_time_constant_s, amps_per_radps2, idle_current_a) {}

void FirstOrderPlant::command(double target, PowerStage stage, std::int64_t now_ns) {
  std::lock_guard lock(mutex_);
  if (last_ns_ == 0) {
    last_ns_ = now_ns;
    return;
  }
  const double dt = units::ns_to_s(now_ns - last_ns_);
  last_ns_ = now_ns;
  motor_.step(stage == PowerStage::QuickStop ? 0.0 : target, stage != PowerStage::Off, dt);
}

double FirstOrderPlant::speed_radps() const {
  std::lock_guard lock(mutex_);
  return motor_.speed_radps();
}
double FirstOrderPlant::position_rad() const {
  std::lock_guard lock(mutex_);
  return motor_.position_rad();
}
double FirstOrderPlant::current_a() const {
  std::lock_guard lock(mutex_);
  return motor_.current_a();
}
double FirstOrderPlant::temperature_c() const { return 35.0; }
std::uint16_t FirstOrderPlant::fault() const {
  std::lock_guard lock(mutex_);
  return fault_;
}
void FirstOrderPlant::set_fault(std::uint16_t code) {
  std::lock_guard lock(mutex_);
  fault_ = code;
}
void FirstOrderPlant::set_speed(double motor_radps) {
  std::lock_guard lock(mutex_);
  motor_.set_speed(motor_radps);
}

}  // namespace chassis::canopen_sim
