#include "chassis/service/validate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <numbers>

#include "chassis/kinematics/kinematics.hpp"

namespace chassis::service {
namespace {

// Slack for values computed right at a limit (a desaturated wheel target is
// exactly the wheel limit, give or take rounding).
bool within(double v, double limit) { return std::abs(v) <= limit * (1 + 1e-9) + 1e-12; }

std::string format(const char* f, ...) __attribute__((format(printf, 1, 2)));
std::string format(const char* f, ...) {
  char buf[256];
  va_list a;
  va_start(a, f);
  std::vsnprintf(buf, sizeof buf, f, a);
  va_end(a);
  return buf;
}

// "WheelTargets from planner@local" for messages.
template <class T>
std::string from(const T& m, const char* type) {
  return std::string(type) + " from " + (m.header.source.empty() ? std::string("?") : m.header.source.str());
}

template <class E>
bool valid_enum(E e) {
  const auto v = static_cast<std::int32_t>(e);
  return v >= 0 && v < msg::EnumTraits<E>::count;
}

// The first non-finite element of `values`, as "name[i]", or "".
template <std::size_t N>
std::optional<std::size_t> first_non_finite(const std::array<double, N>& values) {
  for (std::size_t i = 0; i < N; ++i) {
    if (!std::isfinite(values[i])) return i;
  }
  return std::nullopt;
}

Refusal refuse(std::string key, std::string message) { return {std::move(key), std::move(message) + "; refused"}; }

}  // namespace

InputLimits InputLimits::from_vehicle(const VehicleConfig& v) {
  const kinematics::Kinematics k(v.geometry);
  // The largest |w_i| a unit twist needs; a limit on w divided by it is the
  // twist's limit in that direction.
  auto peak = [&](double vx, double vy, double wz) {
    return k.wheel_speeds({vx, vy, wz}).radps.cwiseAbs().maxCoeff();
  };
  double best_dir = 0;
  for (int deg = 0; deg < 360; ++deg) {
    const double th = deg * std::numbers::pi / 180.0;
    best_dir = std::max(best_dir, 1.0 / peak(std::cos(th), std::sin(th), 0.0));
  }
  InputLimits l;
  l.wheel_speed_radps = v.max_wheel_speed_radps;
  l.wheel_accel_radps2 = v.max_wheel_accel_radps2;
  l.measured_wheel_speed_radps = v.max_measured_wheel_speed_radps;
  l.vx_mps = v.max_wheel_speed_radps / peak(1, 0, 0);
  l.vy_mps = v.max_wheel_speed_radps / peak(0, 1, 0);
  l.speed_mps = v.max_wheel_speed_radps * best_dir;
  l.yaw_rate_radps = v.max_wheel_speed_radps / peak(0, 0, 1);
  l.accel_mps2 = v.max_wheel_accel_radps2 * best_dir;
  l.yaw_accel_radps2 = v.max_wheel_accel_radps2 / peak(0, 0, 1);
  return l;
}

InputLimits InputLimits::tighten(const InputLimits& o) const {
  auto t = [](double a, double b) { return std::min(a, b); };
  InputLimits l = *this;
  l.wheel_speed_radps = t(l.wheel_speed_radps, o.wheel_speed_radps);
  l.wheel_accel_radps2 = t(l.wheel_accel_radps2, o.wheel_accel_radps2);
  l.measured_wheel_speed_radps = t(l.measured_wheel_speed_radps, o.measured_wheel_speed_radps);
  l.vx_mps = t(l.vx_mps, o.vx_mps);
  l.vy_mps = t(l.vy_mps, o.vy_mps);
  l.speed_mps = t(l.speed_mps, o.speed_mps);
  l.yaw_rate_radps = t(l.yaw_rate_radps, o.yaw_rate_radps);
  l.accel_mps2 = t(l.accel_mps2, o.accel_mps2);
  l.yaw_accel_radps2 = t(l.yaw_accel_radps2, o.yaw_accel_radps2);
  return l;
}

std::optional<Refusal> check(const msg::OperatorInput& m, const InputLimits& l) {
  const std::string who = from(m, "OperatorInput");
  if (!valid_enum(m.mode)) {
    return refuse("operator_input.mode", format("%s: mode %d is not a DriveMode", who.c_str(), static_cast<int>(m.mode)));
  }
  if (!valid_enum(m.input)) {
    return refuse("operator_input.source",
                  format("%s: input %d is not an InputSource", who.c_str(), static_cast<int>(m.input)));
  }
  const std::array<double, 7> values{m.stick_x, m.stick_y, m.stick_yaw, m.oblique_angle_rad, m.vx_mps, m.vy_mps,
                                     m.wz_radps};
  if (auto i = first_non_finite(values)) {
    static const char* names[] = {"stick_x", "stick_y", "stick_yaw", "oblique_angle_rad", "vx_mps", "vy_mps", "wz_radps"};
    return refuse("operator_input.not_finite",
                  format("%s: %s = %g is not finite", who.c_str(), names[*i], values[*i]));
  }
  if (!within(m.stick_x, 1) || !within(m.stick_y, 1) || !within(m.stick_yaw, 1)) {
    return refuse("operator_input.stick_range", format("%s: stick (%.3g, %.3g, %.3g) outside [-1, 1]", who.c_str(),
                                                       m.stick_x, m.stick_y, m.stick_yaw));
  }
  if (!within(m.oblique_angle_rad, 2 * std::numbers::pi)) {
    return refuse("operator_input.angle_range",
                  format("%s: oblique_angle_rad %.3g outside [-2 pi, 2 pi]", who.c_str(), m.oblique_angle_rad));
  }
  if (m.direct_velocity && (!within(m.vx_mps, l.vx_mps) || !within(m.vy_mps, l.vy_mps) ||
                            !within(std::hypot(m.vx_mps, m.vy_mps), l.speed_mps) ||
                            !within(m.wz_radps, l.yaw_rate_radps))) {
    return refuse("operator_input.velocity_range",
                  format("%s: velocity (%.3g m/s, %.3g m/s, %.3g rad/s) beyond the limits (%.3g, %.3g m/s, "
                         "|v| %.3g m/s, %.3g rad/s)",
                         who.c_str(), m.vx_mps, m.vy_mps, m.wz_radps, l.vx_mps, l.vy_mps, l.speed_mps,
                         l.yaw_rate_radps));
  }
  return std::nullopt;
}

std::optional<Refusal> check(const msg::BodySetpoint& m, const InputLimits& l) {
  const std::string who = from(m, "BodySetpoint");
  if (!valid_enum(m.mode)) {
    return refuse("body_setpoint.mode", format("%s: mode %d is not a DriveMode", who.c_str(), static_cast<int>(m.mode)));
  }
  const std::array<double, 6> values{m.vx_mps, m.vy_mps, m.wz_radps, m.ax_mps2, m.ay_mps2, m.awz_radps2};
  if (auto i = first_non_finite(values)) {
    static const char* names[] = {"vx_mps", "vy_mps", "wz_radps", "ax_mps2", "ay_mps2", "awz_radps2"};
    return refuse("body_setpoint.not_finite", format("%s: %s = %g is not finite", who.c_str(), names[*i], values[*i]));
  }
  const double speed = std::hypot(m.vx_mps, m.vy_mps);
  if (!within(speed, l.speed_mps) || !within(m.vx_mps, l.vx_mps) || !within(m.vy_mps, l.vy_mps)) {
    return refuse("body_setpoint.speed", format("%s: speed (%.4g, %.4g) m/s, |v| %.4g m/s, exceeds the limit %.4g m/s",
                                                who.c_str(), m.vx_mps, m.vy_mps, speed, l.speed_mps));
  }
  if (!within(m.wz_radps, l.yaw_rate_radps)) {
    return refuse("body_setpoint.yaw_rate", format("%s: yaw rate %.3g rad/s exceeds the limit %.3g rad/s", who.c_str(),
                                                   m.wz_radps, l.yaw_rate_radps));
  }
  const double accel = std::hypot(m.ax_mps2, m.ay_mps2);
  if (!within(accel, l.accel_mps2) || !within(m.awz_radps2, l.yaw_accel_radps2)) {
    return refuse("body_setpoint.accel",
                  format("%s: acceleration (%.3g m/s^2, %.3g rad/s^2) beyond the limits (%.3g m/s^2, %.3g rad/s^2)",
                         who.c_str(), accel, m.awz_radps2, l.accel_mps2, l.yaw_accel_radps2));
  }
  return std::nullopt;
}

std::optional<Refusal> check(const msg::WheelTargets& m, const InputLimits& l) {
  const std::string who = from(m, "WheelTargets");
  if (auto i = first_non_finite(m.speed_radps)) {
    return refuse("wheel_targets.not_finite",
                  format("%s: speed_radps[%zu] = %g is not finite", who.c_str(), *i, m.speed_radps[*i]));
  }
  if (auto i = first_non_finite(m.accel_radps2)) {
    return refuse("wheel_targets.not_finite",
                  format("%s: accel_radps2[%zu] = %g is not finite", who.c_str(), *i, m.accel_radps2[*i]));
  }
  const std::array<double, 4> body{m.body_vx_mps, m.body_vy_mps, m.body_wz_radps, m.scale};
  if (auto i = first_non_finite(body)) {
    static const char* names[] = {"body_vx_mps", "body_vy_mps", "body_wz_radps", "scale"};
    return refuse("wheel_targets.not_finite", format("%s: %s = %g is not finite", who.c_str(), names[*i], body[*i]));
  }
  for (std::size_t i = 0; i < 4; ++i) {
    if (!within(m.speed_radps[i], l.wheel_speed_radps)) {
      return refuse("wheel_targets.speed", format("%s: speed_radps[%zu] = %.4g beyond the wheel limit %.4g rad/s",
                                                  who.c_str(), i, m.speed_radps[i], l.wheel_speed_radps));
    }
    if (!within(m.accel_radps2[i], l.wheel_accel_radps2)) {
      return refuse("wheel_targets.accel", format("%s: accel_radps2[%zu] = %.4g beyond the limit %.4g rad/s^2",
                                                  who.c_str(), i, m.accel_radps2[i], l.wheel_accel_radps2));
    }
  }
  if (!within(std::hypot(m.body_vx_mps, m.body_vy_mps), l.speed_mps) || !within(m.body_vx_mps, l.vx_mps) ||
      !within(m.body_vy_mps, l.vy_mps) || !within(m.body_wz_radps, l.yaw_rate_radps)) {
    return refuse("wheel_targets.body", format("%s: body velocity (%.3g m/s, %.3g m/s, %.3g rad/s) beyond the limits",
                                               who.c_str(), m.body_vx_mps, m.body_vy_mps, m.body_wz_radps));
  }
  if (!(m.scale >= 0 && m.scale <= 1)) {
    return refuse("wheel_targets.scale", format("%s: scale %.4g outside [0, 1]", who.c_str(), m.scale));
  }
  return std::nullopt;
}

std::optional<Refusal> check(const msg::MotorCommands& m, const InputLimits& l) {
  const std::string who = from(m, "MotorCommands");
  if (!valid_enum(m.mode)) {
    return refuse("motor_commands.mode",
                  format("%s: mode %d is not a CommandMode", who.c_str(), static_cast<int>(m.mode)));
  }
  if (auto i = first_non_finite(m.speed_radps)) {
    return refuse("motor_commands.not_finite",
                  format("%s: speed_radps[%zu] = %g is not finite", who.c_str(), *i, m.speed_radps[*i]));
  }
  if (auto i = first_non_finite(m.throttle_pct)) {
    return refuse("motor_commands.not_finite",
                  format("%s: throttle_pct[%zu] = %g is not finite", who.c_str(), *i, m.throttle_pct[*i]));
  }
  for (std::size_t i = 0; i < 4; ++i) {
    if (!within(m.speed_radps[i], l.wheel_speed_radps)) {
      return refuse("motor_commands.speed", format("%s: speed_radps[%zu] = %.4g beyond the wheel limit %.4g rad/s",
                                                   who.c_str(), i, m.speed_radps[i], l.wheel_speed_radps));
    }
    if (!within(m.throttle_pct[i], 100.0)) {
      return refuse("motor_commands.throttle",
                    format("%s: throttle_pct[%zu] = %.4g outside -100..100", who.c_str(), i, m.throttle_pct[i]));
    }
  }
  return std::nullopt;
}

std::optional<Refusal> check(const msg::WheelState& m, const InputLimits& l) {
  const std::string who = from(m, "WheelState");
  if (auto i = first_non_finite(m.speed_radps)) {
    return refuse("wheel_state.not_finite",
                  format("%s: speed_radps[%zu] = %g is not finite", who.c_str(), *i, m.speed_radps[*i]));
  }
  if (auto i = first_non_finite(m.position_rad)) {
    return refuse("wheel_state.not_finite",
                  format("%s: position_rad[%zu] = %g is not finite", who.c_str(), *i, m.position_rad[*i]));
  }
  for (std::size_t i = 0; i < 4; ++i) {
    if (!within(m.speed_radps[i], l.measured_wheel_speed_radps)) {
      return refuse("wheel_state.implausible",
                    format("%s: speed_radps[%zu] = %.4g beyond the plausible %.4g rad/s", who.c_str(), i,
                           m.speed_radps[i], l.measured_wheel_speed_radps));
    }
  }
  return std::nullopt;
}

std::optional<Refusal> check(const msg::Odometry& m, const InputLimits& /*l*/) {
  const std::string who = from(m, "Odometry");
  const std::array<double, 7> values{m.x_m, m.y_m, m.yaw_rad, m.vx_mps, m.vy_mps, m.wz_radps, m.wheel_residual_radps};
  if (auto i = first_non_finite(values)) {
    static const char* names[] = {"x_m", "y_m", "yaw_rad", "vx_mps", "vy_mps", "wz_radps", "wheel_residual_radps"};
    return refuse("odometry.not_finite", format("%s: %s = %g is not finite", who.c_str(), names[*i], values[*i]));
  }
  return std::nullopt;
}

}  // namespace chassis::service
