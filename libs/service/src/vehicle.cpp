#include "chassis/service/vehicle.hpp"

#include <numbers>
#include <stdexcept>

namespace chassis::service {
namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
// Plausible ranges, argued in deploy/vehicles/README.md.
constexpr config::InRange<double> kSpan{0.1, 10.0};       // wheelbase, track
constexpr config::InRange<double> kPosition{-10.0, 10.0};  // a wheel's x, y
constexpr config::InRange<double> kRadius{0.02, 1.0};     // wheel radius
}  // namespace

VehicleConfig load_vehicle(const config::Node& root) {
  VehicleConfig v;
  v.name = root.get<std::string>("name");
  const auto inertia = root.at("inertia");
  v.inertia.mass_kg = inertia.get<double>("mass_kg", config::in_range(10.0, 50000.0));
  v.inertia.yaw_inertia_kgm2 = inertia.get<double>("yaw_inertia_kgm2", config::in_range(0.1, 500000.0));
  v.inertia.wheel_inertia_kgm2 = inertia.get<double>("wheel_inertia_kgm2", config::in_range(0.0001, 100.0));

  const bool symmetric = root.has("geometry");
  const bool per_wheel = root.has("wheels");
  if (symmetric == per_wheel) root.fail("expected exactly one of 'geometry' (symmetric layout) or 'wheels'");
  try {
    if (symmetric) {
      const auto g = root.at("geometry");
      v.geometry = kinematics::ChassisGeometry::mecanum(
          g.get<double>("wheelbase_m", kSpan), g.get<double>("track_m", kSpan), g.get<double>("wheel_radius_m", kRadius),
          g.get_or<double>("roller_angle_deg", 45.0, config::in_range(0.0, 90.0)) * kDeg);
    } else {
      const auto wheels = root.at("wheels");
      const auto items = wheels.items();
      if (items.size() != kinematics::ChassisGeometry{}.wheels.size()) {
        wheels.fail("expected 4 wheels (the paper's wheels 1..4), got " + std::to_string(items.size()));
      }
      for (std::size_t i = 0; i < items.size(); ++i) {
        auto& w = v.geometry.wheels[i];
        w.position_m = {items[i].get<double>("x_m", kPosition), items[i].get<double>("y_m", kPosition)};
        w.radius_m = items[i].get<double>("radius_m", kRadius);
        w.roller_angle_rad = items[i].get<double>("roller_angle_deg", config::in_range(-90.0, 90.0)) * kDeg;
      }
    }
  } catch (const std::invalid_argument& e) {
    root.fail(std::string("invalid geometry: ") + e.what());
  }
  const auto limits = root.at("limits");
  v.max_wheel_speed_radps = limits.get<double>("max_wheel_speed_radps", config::in_range(0.1, 200.0));
  // From a crawler's 1 rad/s^2 to beyond any grip (1000 rad/s^2 is 225 m/s^2 at a 0.225 m rim).
  v.max_wheel_accel_radps2 = limits.get<double>("max_wheel_accel_radps2", config::in_range(1.0, 1000.0));
  v.max_measured_wheel_speed_radps = limits.get_or<double>("max_measured_wheel_speed_radps", 2 * v.max_wheel_speed_radps,
                                                           config::in_range(0.1, 10000.0));
  if (v.max_measured_wheel_speed_radps < v.max_wheel_speed_radps) {
    limits.at("max_measured_wheel_speed_radps").fail("must be at least max_wheel_speed_radps");
  }
  root.check_all_used();  // a vehicle file is a document of its own
  return v;
}

}  // namespace chassis::service
