// The plant's parameters from YAML (deploy/sim/*.yaml), through the one
// configuration loader, so that every bad value is reported with its file,
// line and key. Units are in the key names; speeds at the motor are in rpm,
// as drive engineers and Curtis's programmer give them. Any front end (the
// DDS simulator, a CANopen drive emulation) reads the same sections.
#pragma once

#include "chassis/config/config.hpp"
#include "chassis/plant/chassis.hpp"
#include "chassis/plant/disturbance.hpp"
#include "chassis/plant/drive.hpp"
#include "chassis/plant/encoder.hpp"
#include "chassis/plant/imu.hpp"

namespace chassis::plant {

// A drive file's root (deploy/sim/drive_curtis1236.yaml): sections gearbox,
// motor, controller, thermal. Every key is required.
DriveParams read_drive(const config::Node& root);

// The contact model, friction and mass layout: contact (slip | rigid),
// friction_coefficient, slip_stiffness, slip_reference_min_speed_mps,
// slip_stiffness_load_exponent, cog_height_m (slip only), cog_offset_m
// ([x, y]), rolling_resistance, wheel_viscous_friction_nms_per_rad (one
// value or four). All required.
ChassisParams read_chassis(const config::Node& section);

// counts_per_rev, location (motor | wheel), speed_noise_radps (default 0).
EncoderParams read_encoder(const config::Node& section);

// A `disturbances` section (libs/plant/README.md, "Disturbances"): payload,
// payload_step, wheel_radius_scale, roller_ripple, drives, torque_ripple,
// ground (friction_coefficient, rolling_resistance, slip_stiffness of the
// whole surface; slope; patches), encoders. Every key optional: the section's keys
// are applied to `disturbances` and `chassis`, what it leaves out stays as
// it was (so a vehicle's section and then a scenario's can be applied in
// turn; patches and encoder faults add up). The ground and the roller ripple
// go into `chassis` (read it first: a patch's rolling resistance defaults to
// the chassis').
void read_disturbances(const config::Node& section, Disturbances& disturbances, ChassisParams& chassis);

// An `imu` section: enabled, rate_hz, position_m, gyro {noise_density_dps_per_rthz,
// bias_dps, bias_random_walk_dps_per_rts, bias_drift_dps_per_s, scale_error},
// accel {noise_density_mps2_per_rthz}, fault {silent_s: [from, until],
// bias_ramp: {from_s, dps_per_s}}.
ImuParams read_imu(const config::Node& section);

}  // namespace chassis::plant
