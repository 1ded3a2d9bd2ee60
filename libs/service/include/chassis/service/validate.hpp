// What a service accepts at its door: one rule per topic type, shared by every
// process that reads the type (and by the doors that turn outside input into
// it: a WebSocket client's OperatorInput, a ROS cmd_vel), with its ranges from
// the vehicle file. A sample that breaks its rule is refused whole — never
// clamped into motion — and counts as no sample: the reader's staleness rule
// (its "when an input goes silent") takes over if nothing valid follows.
//
//   const auto limits = service::InputLimits::from_vehicle(vehicle);
//   auto r = topics::checked_reader(p, topics::wheel_targets, limits,
//       [&](const msg::WheelTargets& t, const dds::SampleInfo&) { ... },   // valid samples only
//       [&](const service::Refusal& why) { s.diagnose(Error, why.key, 0, "%s", why.message.c_str()); });
//
// docs/safety.md lists every rule and where it is enforced.
#pragma once

#include <limits>
#include <optional>
#include <string>

#include "chassis/msg/types.hpp"
#include "chassis/service/vehicle.hpp"

namespace chassis::service {

// The largest value anything may ask of the vehicle or report about it.
// from_vehicle() derives them from the vehicle file; a service may tighten
// them to its own limits (tighten()), never widen them. Infinity: no limit.
struct InputLimits {
  static constexpr double kNoLimit = std::numeric_limits<double>::infinity();
  double wheel_speed_radps = kNoLimit;           // |wheel target|, |motor command| (the drives' limit)
  double wheel_accel_radps2 = kNoLimit;          // |wheel target acceleration| (feed-forward)
  double measured_wheel_speed_radps = kNoLimit;  // |measured wheel speed| beyond this is a sensor fault
  double vx_mps = kNoLimit;                      // |body vx|
  double vy_mps = kNoLimit;                      // |body vy|
  double speed_mps = kNoLimit;                   // |(vx, vy)|
  double yaw_rate_radps = kNoLimit;              // |wz|
  double accel_mps2 = kNoLimit;                  // |(ax, ay)|
  double yaw_accel_radps2 = kNoLimit;            // |awz|

  // Body limits from the wheel limits through the kinematics: the fastest
  // translation in any direction (and yaw rate) whose wheel speeds (and
  // accelerations) stay within the vehicle's.
  static InputLimits from_vehicle(const VehicleConfig& v);
  // The smaller of each pair.
  [[nodiscard]] InputLimits tighten(const InputLimits& other) const;
};

// Why a sample was refused: a diagnostic key ("wheel_targets.not_finite")
// and a message naming the writer, the field and the value.
struct Refusal {
  std::string key;
  std::string message;
};

// The rules. nullopt: the sample may be used.
std::optional<Refusal> check(const msg::OperatorInput& m, const InputLimits& l);
std::optional<Refusal> check(const msg::BodySetpoint& m, const InputLimits& l);
std::optional<Refusal> check(const msg::WheelTargets& m, const InputLimits& l);
std::optional<Refusal> check(const msg::MotorCommands& m, const InputLimits& l);
std::optional<Refusal> check(const msg::WheelState& m, const InputLimits& l);
std::optional<Refusal> check(const msg::Odometry& m, const InputLimits& l);

}  // namespace chassis::service
