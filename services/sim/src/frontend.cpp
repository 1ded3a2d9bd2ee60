#include "frontend.hpp"

#include <cmath>

namespace chassis::sim {

std::array<plant::DriveCommand, 4> drive_commands(const msg::MotorCommands& c) {
  std::array<plant::DriveCommand, 4> out{};
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i].enable = c.enable;
    out[i].quick_stop = c.quick_stop;
    out[i].mode = c.mode == msg::CommandMode::Throttle ? plant::CommandMode::Throttle : plant::CommandMode::Speed;
    out[i].wheel_speed_radps = c.speed_radps[i];
    out[i].throttle_pct = c.throttle_pct[i];
  }
  return out;
}

std::uint32_t status_bits(const plant::DriveStatus& s) {
  std::uint32_t bits = msg::WHEEL_STATUS_SIMULATED;
  if (s.bridge_enabled) bits |= msg::WHEEL_STATUS_ENABLED;
  if (s.fault_code != plant::kFaultNone) bits |= msg::WHEEL_STATUS_FAULT;
  if (s.warning) bits |= msg::WHEEL_STATUS_WARNING;
  if (s.quick_stop) bits |= msg::WHEEL_STATUS_QUICK_STOP;
  return bits;
}

msg::WheelState wheel_state(plant::Plant& plant) {
  msg::WheelState m{};
  for (int i = 0; i < 4; ++i) {
    const auto u = static_cast<std::size_t>(i);
    const auto reading = plant.read_encoder(i);
    const auto& s = plant.drive(i).status();
    m.speed_radps[u] = reading.speed_radps;
    m.position_rad[u] = reading.position_rad;
    m.current_a[u] = static_cast<float>(s.current_a);
    m.temperature_c[u] = static_cast<float>(s.temperature_c);
    m.status[u] = status_bits(s);
    // A dropped-out encoder: its last values, flagged stale, as a drive
    // whose feedback stopped would be reported.
    if (!reading.fresh) m.status[u] |= msg::WHEEL_STATUS_STALE;
    m.fault_code[u] = s.fault_code;
  }
  return m;
}

msg::ImuState imu_state(const plant::ImuReading& reading) {
  msg::ImuState m{};
  m.angular_velocity_radps[2] = reading.gyro_z_radps;
  m.linear_acceleration_mps2[0] = reading.accel_x_mps2;
  m.linear_acceleration_mps2[1] = reading.accel_y_mps2;
  m.valid = msg::IMU_VALID_GYRO_Z | msg::IMU_VALID_ACCEL_X | msg::IMU_VALID_ACCEL_Y;
  m.status = msg::IMU_STATUS_SIMULATED;
  return m;
}

msg::Odometry true_pose(const plant::Plant& plant) {
  const auto& t = plant.truth();
  msg::Odometry m{};
  m.x_m = t.pose.x_m;
  m.y_m = t.pose.y_m;
  m.yaw_rad = t.pose.yaw_rad;
  m.vx_mps = t.twist.vx_mps;
  m.vy_mps = t.twist.vy_mps;
  m.wz_radps = t.twist.wz_radps;
  m.wheel_residual_radps = plant.kinematics().residual(t.wheel_speeds).radps.norm();
  return m;
}

}  // namespace chassis::sim
