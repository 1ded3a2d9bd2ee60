// What a simulated drive has behind its power stage: a DrivePlant turns the
// drive's speed command into motion, motor side, SI units. The sim service
// puts the chassis dynamics behind it (services/sim), tests a first-order
// motor (FirstOrderPlant, on the model of libs/plant).
#pragma once

#include <cstdint>
#include <mutex>
#include <optional>
#include <string_view>

#include "chassis/plant/first_order_motor.hpp"

namespace chassis::canopen_sim {

// What the drive's power stage does this cycle.
enum class PowerStage : std::uint8_t {
  Off,        // no torque: the motor coasts
  On,         // the drive's own speed loop follows the command
  QuickStop,  // braking to standstill on the quick stop ramp
};

class DrivePlant {
 public:
  virtual ~DrivePlant() = default;
  // Called every drive cycle with the time: the motor speed the drive's
  // speed loop is asked for, and what its power stage does.
  virtual void command(double motor_speed_radps, PowerStage stage, std::int64_t now_ns) = 0;
  [[nodiscard]] virtual double speed_radps() const = 0;
  [[nodiscard]] virtual double position_rad() const = 0;
  [[nodiscard]] virtual double current_a() const = 0;
  [[nodiscard]] virtual double temperature_c() const = 0;
  [[nodiscard]] virtual double motor_temperature_c() const { return temperature_c(); }
  // A fault the plant detects (over-current, over-temperature): an EMCY
  // error code for a CiA 402 drive, a fault code for a VCL one. 0 = none.
  [[nodiscard]] virtual std::uint16_t fault() const { return 0; }
  // Values for informational fields (battery voltage, ...) by field name.
  [[nodiscard]] virtual std::optional<double> value(std::string_view field_name) const {
    (void)field_name;
    return std::nullopt;
  }
};

// plant::FirstOrderMotor behind a drive: enough to close a loop. Thread-safe
// (a test reads it while the drives' thread runs it).
class FirstOrderPlant : public DrivePlant {
 public:
  explicit FirstOrderPlant(double time_constant_s = 0.05, double coast_time_constant_s = 2.0,
                           double amps_per_radps2 = 0.02, double idle_current_a = 2.0);
  void command(double motor_speed_radps, PowerStage stage, std::int64_t now_ns) override;
  [[nodiscard]] double speed_radps() const override;
  [[nodiscard]] double position_rad() const override;
  [[nodiscard]] double current_a() const override;
  [[nodiscard]] double temperature_c() const override;
  [[nodiscard]] std::uint16_t fault() const override;
  void set_fault(std::uint16_t code);
  void set_speed(double motor_radps);

 private:
  mutable std::mutex mutex_;
  plant::FirstOrderMotor motor_;
  std::int64_t last_ns_ = 0;
  std::uint16_t fault_ = 0;
};

}  // namespace chassis::canopen_sim
