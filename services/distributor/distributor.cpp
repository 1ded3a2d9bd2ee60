#include "distributor.hpp"

#include <cmath>
#include <cstdio>

#include "chassis/core/format.hpp"

namespace chassis::distributor {
namespace {


}  // namespace

Limits read_limits(const config::Node& cfg, double max_wheel_speed_radps) {
  const auto lim = cfg.at("limits");
  Limits limits;
  limits.max_speed_mps = lim.get<double>("max_speed_mps", config::in_range(0.01, 5.0));
  limits.max_yaw_rate_radps = lim.get<double>("max_yaw_rate_radps", config::in_range(0.01, 5.0));
  limits.max_accel_mps2 = lim.get<double>("max_accel_mps2", config::in_range(0.01, 10.0));
  limits.max_yaw_accel_radps2 = lim.get<double>("max_yaw_accel_radps2", config::in_range(0.01, 20.0));
  limits.max_wheel_speed_radps = max_wheel_speed_radps;
  limits.max_wheel_speed_measured_radps = lim.get<double>("max_wheel_speed_measured_radps", config::in_range(0.1, 400.0));
  limits.max_odometry_gap_s = cfg.get_or<double>("max_odometry_gap_ms", 200.0, config::in_range(1.0, 2000.0)) * 1e-3;
  return limits;
}

Distributor::Distributor(const kinematics::Kinematics& kinematics, const Limits& limits,
                         const service::InputLimits& vehicle)
    : kinematics_(kinematics), limits_(limits) {
  service::InputLimits own;
  own.speed_mps = limits.max_speed_mps;
  own.yaw_rate_radps = limits.max_yaw_rate_radps;
  own.accel_mps2 = limits.max_accel_mps2;
  own.yaw_accel_radps2 = limits.max_yaw_accel_radps2;
  own.measured_wheel_speed_radps = limits.max_wheel_speed_measured_radps;
  input_limits_ = vehicle.tighten(own);
}

std::optional<msg::WheelTargets> Distributor::distribute(const msg::BodySetpoint& sp, Rejection* why) const {
  auto reject = [&](std::string key, std::string message) -> std::optional<msg::WheelTargets> {
    if (why != nullptr) *why = {std::move(key), std::move(message)};
    return std::nullopt;
  };
  if (auto r = service::check(sp, input_limits_)) return reject(std::move(r->key), std::move(r->message));

  msg::WheelTargets t{};
  t.enable = sp.enable;
  const kinematics::BodyTwist q{sp.vx_mps, sp.vy_mps, sp.wz_radps};
  // Desaturation (docs/architecture.md §6): one factor for all wheels keeps the direction.
  const auto d = kinematics::desaturate(kinematics_.wheel_speeds(q), limits_.max_wheel_speed_radps);
  const auto accel_w = kinematics_.wheel_speeds({sp.ax_mps2, sp.ay_mps2, sp.awz_radps2});
  for (int i = 0; i < kinematics::kWheelCount; ++i) {
    t.speed_radps[static_cast<std::size_t>(i)] = d.speeds.radps(i);
    t.accel_radps2[static_cast<std::size_t>(i)] = d.scale * accel_w.radps(i);
  }
  t.body_vx_mps = d.scale * q.vx_mps;
  t.body_vy_mps = d.scale * q.vy_mps;
  t.body_wz_radps = d.scale * q.wz_radps;
  t.scale = d.scale;
  if (!sp.enable) {
    t.speed_radps = {};
    t.accel_radps2 = {};
    t.body_vx_mps = t.body_vy_mps = t.body_wz_radps = 0;
  }
  return t;
}

std::optional<msg::Odometry> Distributor::odometry(const msg::WheelState& ws, Rejection* why) {
  if (auto r = service::check(ws, input_limits_)) {
    if (why != nullptr) *why = {std::move(r->key), std::move(r->message)};
    return std::nullopt;
  }
  const auto w = kinematics::WheelSpeeds::from_array(ws.speed_radps);
  const auto twist = kinematics_.body_twist(w);
  const std::int64_t stamp = ws.header.stamp_ns;
  if (last_stamp_ns_ != 0) {
    const double dt = static_cast<double>(stamp - last_stamp_ns_) * 1e-9;
    if (dt > 0 && dt <= limits_.max_odometry_gap_s) {
      // The wheel speeds are samples of a continuous motion: integrate the
      // mean of the two twists over the interval (trapezoid), each piece an
      // exact arc.
      const kinematics::BodyTwist mean{0.5 * (twist.vx_mps + last_twist_.vx_mps),
                                       0.5 * (twist.vy_mps + last_twist_.vy_mps),
                                       0.5 * (twist.wz_radps + last_twist_.wz_radps)};
      pose_ = kinematics::integrate_pose(pose_, mean, dt);
    } else if (why != nullptr && dt > limits_.max_odometry_gap_s) {
      *why = {"wheel_state.gap", format("%.3f s without WheelState: odometry restarted its interval", dt)};
    }
  }
  last_stamp_ns_ = stamp;
  last_twist_ = twist;

  msg::Odometry o{};
  o.x_m = pose_.x_m;
  o.y_m = pose_.y_m;
  o.yaw_rad = pose_.yaw_rad;
  o.vx_mps = twist.vx_mps;
  o.vy_mps = twist.vy_mps;
  o.wz_radps = twist.wz_radps;
  o.wheel_residual_radps = kinematics_.residual(w).radps.norm();
  return o;
}

}  // namespace chassis::distributor
