#include "chassis/plant/plant.hpp"

#include <cmath>
#include <cstddef>
#include <sstream>
#include <stdexcept>

namespace chassis::plant {
namespace {

std::size_t delay_steps(const PlantParams& p) {
  return static_cast<std::size_t>(std::llround(p.command_delay_s / p.step_s));
}

// Validates before any member is built from the parameters.
const PlantParams& validated(const PlantParams& p) {
  p.validate();
  return p;
}

// The wheels as they are: the vehicle file's geometry with each radius off
// by its tolerance. The controller's side keeps the nominal geometry.
kinematics::Kinematics true_kinematics(const PlantParams& p) {
  auto g = p.geometry;
  for (std::size_t i = 0; i < g.wheels.size(); ++i) g.wheels[i].radius_m *= p.disturbances.wheel_radius_scale[i];
  return kinematics::Kinematics(g);
}

// Drive `i` as it is: the drive file's, with this drive's spread.
DriveParams drive_for(const PlantParams& p, std::size_t i) {
  DriveParams d = p.drive;
  const auto& v = p.disturbances.drives[i];
  d.kp_nm_per_radps *= v.gain_scale;
  d.ki_nm_per_rad *= v.gain_scale;
  d.torque_lag_s = v.torque_lag_s;
  d.torque_limit_scale = v.torque_limit_scale;
  d.torque_ripple = p.disturbances.torque_ripple.amplitude;
  d.torque_ripple_per_rev = p.disturbances.torque_ripple.per_rev;
  d.torque_ripple_phase_rad = p.disturbances.torque_ripple.phase_rad[i];
  return d;
}

bool in_window(const EncoderFault& f, double t) { return f.kind != EncoderFaultKind::None && t >= f.from_s && t < f.until_s; }

}  // namespace

void PlantParams::validate() const {
  if (!(std::isfinite(step_s) && step_s > 0.0 && step_s <= 0.01)) {
    std::ostringstream msg;
    msg << "PlantParams: step_s must lie in (0, 0.01] s (the drives' speed loops run at this period), got " << step_s;
    throw std::invalid_argument(msg.str());
  }
  if (!(std::isfinite(command_delay_s) && command_delay_s >= 0.0 && command_delay_s <= 1.0)) {
    std::ostringstream msg;
    msg << "PlantParams: command_delay_s must lie in [0, 1] s, got " << command_delay_s;
    throw std::invalid_argument(msg.str());
  }
  chassis.validate();
  drive.validate();
  encoder.validate();
  disturbances.validate();
  imu.validate();
  for (std::size_t i = 0; i < 4; ++i) drive_for(*this, i).validate();
}

Plant::Plant(const PlantParams& params)
    : params_(validated(params)),
      chassis_(true_kinematics(params_), params_.inertia, params_.chassis),
      drives_{Drive(drive_for(params_, 0)), Drive(drive_for(params_, 1)), Drive(drive_for(params_, 2)),
              Drive(drive_for(params_, 3))},
      encoders_{Encoder(params_.encoder, params_.drive.gear_ratio, params_.seed),
                Encoder(params_.encoder, params_.drive.gear_ratio, params_.seed + 1),
                Encoder(params_.encoder, params_.drive.gear_ratio, params_.seed + 2),
                Encoder(params_.encoder, params_.drive.gear_ratio, params_.seed + 3)},
      delays_{DelayLine<DriveCommand>(delay_steps(params_)), DelayLine<DriveCommand>(delay_steps(params_)),
              DelayLine<DriveCommand>(delay_steps(params_)), DelayLine<DriveCommand>(delay_steps(params_))},
      imu_(params_.imu, params_.seed + 100),
      fault_noise_{NormalNoise(params_.seed + 10), NormalNoise(params_.seed + 11), NormalNoise(params_.seed + 12),
                   NormalNoise(params_.seed + 13)} {
  if (params_.disturbances.payload.mass_kg > 0.0) {
    chassis_.set_mass_properties(combined(chassis_.mass_properties(), params_.disturbances.payload));
  }
  reset(ChassisState{});
}

bool Plant::command(int wheel, const DriveCommand& c) {
  if (!std::isfinite(c.wheel_speed_radps) || !std::isfinite(c.throttle_pct)) return false;
  delays_.at(static_cast<std::size_t>(wheel)).push(c);
  return true;
}

void Plant::set_emergency_stop(bool engaged) {
  for (auto& d : drives_) d.set_emergency_stop(engaged);
}

void Plant::step() {
  const double dt = params_.step_s;
  Eigen::Vector4d torque;
  const auto& w = chassis_.state().wheel_speeds.radps;
  for (std::size_t i = 0; i < drives_.size(); ++i) {
    if (auto c = delays_[i].pop()) drives_[i].command(*c);
    torque(static_cast<Eigen::Index>(i)) = drives_[i].step(w(static_cast<Eigen::Index>(i)), dt);
  }
  chassis_.step(torque, dt);
  ++steps_;
  const auto& step = params_.disturbances.payload_step;
  if (step.enabled && !payload_stepped_ && time_s() >= step.at_s) {
    payload_stepped_ = true;
    chassis_.set_mass_properties(combined(chassis_.mass_properties(), step.change));
  }
  if (params_.imu.enabled) {
    // The specific force at the mount point: the CoG's acceleration moved
    // there (a + alpha x r - wz^2 r), less gravity's in-plane part.
    const auto& a = chassis_.acceleration();
    const double wz = chassis_.state().twist.wz_radps;
    const Eigen::Vector2d r = params_.imu.position_m - chassis_.mass_properties().cog_m;
    const Eigen::Vector2d at_mount =
        a.head<2>() + a.z() * Eigen::Vector2d(-r.y(), r.x()) - wz * wz * r - chassis_.gravity_in_plane();
    imu_.accumulate(wz, at_mount, dt);
  }
}

EncoderReading Plant::read_encoder(int wheel) {
  const auto i = static_cast<std::size_t>(wheel);
  const double t = time_s();
  const auto& fault = params_.disturbances.encoders.at(i);
  const bool faulty = in_window(fault, t);
  if (faulty && fault.kind == EncoderFaultKind::Dropout) {
    EncoderReading r = last_reading_[i];
    r.fresh = false;
    return r;
  }
  double angle = chassis_.state().wheel_angle_rad(wheel);
  if (faulty && fault.kind == EncoderFaultKind::Stuck) {
    if (!stuck_[i]) stuck_angle_[i] = angle;
    stuck_[i] = true;
    angle = stuck_angle_[i];
  } else {
    stuck_[i] = false;
  }
  EncoderReading r = encoders_[i].read(angle, t);
  if (faulty && fault.kind == EncoderFaultKind::Noise) r.speed_radps += fault.speed_noise_radps * fault_noise_[i]();
  last_reading_[i] = r;
  return r;
}

bool Plant::read_imu(ImuReading& out) { return params_.imu.enabled && imu_.read(time_s(), out); }

void Plant::reset(const ChassisState& state) {
  chassis_.reset(state);
  for (std::size_t i = 0; i < encoders_.size(); ++i) {
    encoders_[i].reset(chassis_.state().wheel_angle_rad(static_cast<Eigen::Index>(i)), time_s());
  }
}

}  // namespace chassis::plant
