// The DDS face of the simulated vehicle: MotorCommands in, WheelState and the
// ground truth out, mapped onto chassis::plant exactly as can_gateway maps
// them onto the real drives, so fuzzy_pid cannot tell the two apart.
#pragma once

#include <array>
#include <optional>
#include <string_view>

#include "chassis/msg/types.hpp"
#include "chassis/plant/plant.hpp"

namespace chassis::sim {

// What MotorCommands may reach the drives is the topic's door rule
// (libs/service validate.hpp: finite, within the vehicle's wheel speed limit,
// throttle within ±100, a known mode), applied in main.cpp.

// The four drive commands one MotorCommands carries.
[[nodiscard]] std::array<plant::DriveCommand, 4> drive_commands(const msg::MotorCommands& c);

// WHEEL_STATUS_* bits for a drive's status; always SIMULATED.
[[nodiscard]] std::uint32_t status_bits(const plant::DriveStatus& s);

// What the four drives report: encoder speed and position (this reads the
// encoders, so call it once per publish period), current, heatsink
// temperature, status bits and fault codes. The header is left to the writer.
[[nodiscard]] msg::WheelState wheel_state(plant::Plant& plant);

// An IMU reading as its driver would publish it: gyro z and accelerometers
// x, y valid (the planar model has no roll or pitch), SIMULATED. The header
// is left to the writer.
[[nodiscard]] msg::ImuState imu_state(const plant::ImuReading& reading);

// The true pose and body velocity, and the norm of the true wheel speeds'
// part that no body twist explains (the wheels fighting through roller slip).
[[nodiscard]] msg::Odometry true_pose(const plant::Plant& plant);

}  // namespace chassis::sim
