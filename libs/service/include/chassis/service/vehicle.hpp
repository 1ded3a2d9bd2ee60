// The vehicle description (deploy/vehicles/*.yaml): geometry, inertia and
// limits, shared by the distributor, the controller and the simulator.
#pragma once

#include <string>

#include "chassis/config/config.hpp"
#include "chassis/kinematics/dynamics.hpp"
#include "chassis/kinematics/geometry.hpp"

namespace chassis::service {

struct VehicleConfig {
  std::string name;
  kinematics::ChassisGeometry geometry;
  kinematics::ChassisInertia inertia;
  double max_wheel_speed_radps = 0;  // the drives' limit, at the wheel
  double max_wheel_accel_radps2 = 0;  // the largest wheel acceleration anything may ask for
  double max_measured_wheel_speed_radps = 0;  // a measured wheel speed beyond this is a sensor fault
};

// Reads a vehicle file's root mapping. Either the symmetric layout of the
// paper (`geometry: {wheelbase_m, track_m, wheel_radius_m, roller_angle_deg}`)
// or per-wheel `wheels: [{x_m, y_m, radius_m, roller_angle_deg}, x4]`.
VehicleConfig load_vehicle(const config::Node& root);

}  // namespace chassis::service
