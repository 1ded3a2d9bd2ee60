#include "planner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "chassis/core/units.hpp"

namespace chassis::planner {
namespace {

using config::Node;

std::string format(const char* f, auto... args) {
  char buf[192];
  std::snprintf(buf, sizeof buf, f, args...);
  return buf;
}

// Plausible ranges, argued in README.md ("Configuration").
struct AxisRanges {
  config::InRange<double> speed, accel, jerk;
};
constexpr AxisRanges kLinear{{0.01, 5.0}, {0.01, 10.0}, {0.01, 100.0}};
constexpr AxisRanges kYaw{{0.01, 5.0}, {0.01, 20.0}, {0.01, 200.0}};

AxisLimits read_axis(const Node& n, const char* unit_v, const char* unit_a, const char* unit_j, const AxisRanges& r) {
  AxisLimits l;
  l.speed = n.get<double>(std::string("speed_") + unit_v, r.speed);
  l.accel = n.get<double>(std::string("accel_") + unit_a, r.accel);
  l.decel = n.get<double>(std::string("decel_") + unit_a, r.accel);
  l.jerk = n.get<double>(std::string("jerk_") + unit_j, r.jerk);
  return l;
}

StickScale read_scale(const Node& n, const PlannerConfig& c) {
  StickScale s;
  // Bounded by the axis limits below; the range only keeps absurd numbers out of the message.
  s.vx_mps = n.get<double>("vx_mps", config::in_range(0.0, 5.0));
  s.vy_mps = n.get<double>("vy_mps", config::in_range(0.0, 5.0));
  s.wz_radps = n.get<double>("wz_radps", config::in_range(0.0, 5.0));
  // Full stick must be reachable, or part of the stick's travel does nothing.
  auto check = [&](const char* key, double v, double limit, const char* limit_key) {
    if (v > limit) n.at(key).fail(format("%.3f exceeds %s (%.3f)", v, limit_key, limit));
  };
  check("vx_mps", s.vx_mps, c.vx.speed, "limits.vx.speed_mps");
  check("vy_mps", s.vy_mps, c.vy.speed, "limits.vy.speed_mps");
  check("wz_radps", s.wz_radps, c.wz.speed, "limits.wz.speed_radps");
  return s;
}

using units::ms_to_ns;

}  // namespace

PlannerConfig read_config(const Node& cfg) {
  PlannerConfig c;
  c.rate_hz = cfg.get_or<double>("rate_hz", 50.0, config::in_range(1.0, 1000.0));
  if (auto in = cfg.child("input")) {
    c.input_timeout_ns = ms_to_ns(in->get_or<double>("timeout_ms", 250.0, config::in_range(10.0, 2000.0)));
    c.require_deadman = in->get_or<bool>("require_deadman", true);
    c.reset_after_timeout = in->get_or<bool>("reset_after_timeout", false);
  }
  c.odometry_timeout_ns = ms_to_ns(cfg.get_or<double>("odometry_timeout_ms", 200.0, config::in_range(10.0, 2000.0)));
  const Node lim = cfg.at("limits");
  c.vx = read_axis(lim.at("vx"), "mps", "mps2", "mps3", kLinear);
  c.vy = read_axis(lim.at("vy"), "mps", "mps2", "mps3", kLinear);
  c.wz = read_axis(lim.at("wz"), "radps", "radps2", "radps3", kYaw);
  if (auto st = cfg.child("stop")) c.stop_jerk_limited = st->get_or<bool>("jerk_limited", false);
  const Node sticks = cfg.at("sticks");
  c.normal = read_scale(sticks.at("normal"), c);
  c.turbo = read_scale(sticks.at("turbo"), c);
  if (auto h = cfg.child("heading_hold")) {
    c.heading_gain_per_s = h->get_or<double>("gain_per_s", c.heading_gain_per_s, config::in_range(0.0, 20.0));
    c.heading_max_rate_radps = h->get_or<double>("max_rate_radps", c.heading_max_rate_radps, config::in_range(0.001, 2.0));
  }
  if (auto l = cfg.child("line_hold")) {
    c.line_gain_per_s = l->get_or<double>("gain_per_s", c.line_gain_per_s, config::in_range(0.0, 20.0));
    c.line_max_correction_mps = l->get_or<double>("max_correction_mps", c.line_max_correction_mps, config::in_range(0.001, 2.0));
  }
  if (auto p = cfg.child("path")) {
    auto& f = c.path;
    f.lateral_gain_per_s = p->get_or<double>("lateral_gain_per_s", f.lateral_gain_per_s, config::in_range(0.0, 20.0));
    f.heading_gain_per_s = p->get_or<double>("heading_gain_per_s", f.heading_gain_per_s, config::in_range(0.0, 20.0));
    f.max_correction_mps = p->get_or<double>("max_correction_mps", f.max_correction_mps, config::in_range(0.001, 2.0));
    f.max_lateral_accel_mps2 = p->get_or<double>("max_lateral_accel_mps2", 1.0, config::in_range(0.01, 10.0));
    f.arrival_tolerance_m = p->get_or<double>("arrival_tolerance_m", f.arrival_tolerance_m, config::in_range(0.001, 5.0));
  } else {
    c.path.max_lateral_accel_mps2 = 1.0;
  }
  return c;
}

const char* to_string(StopReason r) {
  switch (r) {
    case StopReason::None: return "none";
    case StopReason::NoInput: return "no operator input";
    case StopReason::Deadman: return "deadman released";
    case StopReason::EStop: return "e-stop";
    case StopReason::Rearm: return "waiting for neutral after e-stop";
    case StopReason::Returned: return "waiting for neutral after an operator timeout";
    case StopReason::Idle: return "idle";
    case StopReason::NoOdometry: return "no odometry";
    case StopReason::PathError: return "path error";
    case StopReason::PathComplete: return "path complete";
  }
  return "?";
}

Planner::Planner(PlannerConfig config, std::map<std::string, PathSpec> paths)
    : config_(std::move(config)), paths_(std::move(paths)), guard_(config_.vx, config_.vy, config_.wz) {
  service::InputLimits own;
  own.vx_mps = config_.vx.speed;
  own.vy_mps = config_.vy.speed;
  own.yaw_rate_radps = config_.wz.speed;
  input_limits_ = config_.vehicle_limits.tighten(own);
}

void Planner::notice(msg::DiagnosticLevel level, std::string key, std::string message) {
  notices_.push_back({level, std::move(key), std::move(message)});
}

std::vector<Notice> Planner::take_notices() { return std::exchange(notices_, {}); }

EStopRequest Planner::take_estop_request() { return std::exchange(estop_request_, EStopRequest::None); }

bool Planner::on_input(const msg::OperatorInput& in, std::int64_t now_ns, bool from_operator,
                       const std::string& why_not) {
  const std::string source = in.header.source.str();
  if (buttons_.size() > 64) std::erase_if(buttons_, [&](const auto& kv) { return kv.first != source; });
  Buttons& was = buttons_[source];
  // The e-stop button first: anyone may stop the vehicle, and a press counts
  // even in an input refused below.
  if (in.estop && !was.estop) {
    own_estop_ = true;
    estop_request_ = EStopRequest::Engage;
    estop_reason_ = "e-stop button (" + source + ")";
  }
  const bool reset_edge = in.reset && !was.reset && !in.estop;
  was = {in.estop, in.reset};
  if (!from_operator) {
    if (reset_edge) {
      notice(msg::DiagnosticLevel::Warn, "reset.refused", "reset refused: " + why_not);
    } else {
      notice(msg::DiagnosticLevel::Warn, "operator_input.not_operator",
             "OperatorInput ignored: " + why_not + "; only the deployment's operators drive the vehicle");
    }
    return false;
  }
  // Released even when this instance did not engage it: a planner restarted
  // while its e-stop was latched must still be able to release it in every
  // other process's monitor. Another process's e-stop stays theirs.
  if (reset_edge) {
    own_estop_ = false;
    need_reset_ = false;
    estop_request_ = EStopRequest::Release;
    notice(msg::DiagnosticLevel::Info, "estop.reset", "operator reset: the planner's e-stop is released");
  }

  // The door rule of OperatorInput (libs/service validate.hpp).
  if (auto why = service::check(in, input_limits_)) {
    notice(msg::DiagnosticLevel::Error, why->key, why->message);
    return false;
  }
  // A scenario's direct velocities are smooth functions of time (§3.2's
  // sine, §3.4's ramp): their slope, from the writer's stamps, is fed
  // forward so the planner reproduces them instead of lagging behind. A slope
  // beyond what the axis can do is a step, not a rate. Sticks are noisy and
  // get no slope.
  input_rate_ = {};
  input_rate_span_ns_ = 0;
  if (have_input_ && in.direct_velocity && input_.direct_velocity && in.mode == input_.mode) {
    const std::int64_t span = in.header.stamp_ns - input_.header.stamp_ns;
    if (span > 0 && span < 200'000'000) {
      const double s = static_cast<double>(span) * 1e-9;
      auto slope = [&](double now, double before, const AxisLimits& l) {
        const double r = (now - before) / s;
        return std::abs(r) <= std::max(l.accel, l.decel) ? r : 0.0;
      };
      input_rate_ = {slope(in.vx_mps, input_.vx_mps, config_.vx), slope(in.vy_mps, input_.vy_mps, config_.vy),
                     slope(in.wz_radps, input_.wz_radps, config_.wz)};
      input_rate_span_ns_ = span;
    }
  }
  input_ = in;
  have_input_ = true;
  input_rx_ns_ = now_ns;
  return true;
}

bool Planner::on_odometry(const msg::Odometry& o, std::int64_t now_ns) {
  if (auto why = service::check(o, input_limits_)) {
    notice(msg::DiagnosticLevel::Error, why->key, why->message);
    return false;
  }
  odom_ = o;
  have_odom_ = true;
  odom_rx_ns_ = now_ns;
  return true;
}

std::optional<kinematics::Pose2d> Planner::pose(std::int64_t now_ns) const {
  if (!have_odom_ || now_ns - odom_rx_ns_ > config_.odometry_timeout_ns) return std::nullopt;
  return kinematics::Pose2d{odom_.x_m, odom_.y_m, odom_.yaw_rad};
}

kinematics::BodyTwist Planner::commanded_velocity(std::int64_t now_ns, kinematics::BodyTwist* rate) const {
  *rate = {};
  if (input_.direct_velocity) {
    // Up to one input interval ahead, where the next input will take over.
    const double ahead = static_cast<double>(std::clamp<std::int64_t>(now_ns - input_rx_ns_, 0, input_rate_span_ns_)) * 1e-9;
    *rate = input_rate_;
    return {input_.vx_mps + input_rate_.vx_mps * ahead, input_.vy_mps + input_rate_.vy_mps * ahead,
            input_.wz_radps + input_rate_.wz_radps * ahead};
  }
  const StickScale& k = input_.turbo ? config_.turbo : config_.normal;
  return {input_.stick_x * k.vx_mps, input_.stick_y * k.vy_mps, input_.stick_yaw * k.wz_radps};
}

bool Planner::neutral() const {
  constexpr double stick = 0.05, vel = 1e-6;
  const bool sticks = std::abs(input_.stick_x) <= stick && std::abs(input_.stick_y) <= stick &&
                      std::abs(input_.stick_yaw) <= stick;
  const bool velocity = !input_.direct_velocity ||
                        (std::abs(input_.vx_mps) <= vel && std::abs(input_.vy_mps) <= vel && std::abs(input_.wz_radps) <= vel);
  return sticks && velocity && !(config_.require_deadman && input_.deadman);
}

void Planner::enter_mode(msg::DriveMode m) {
  mode_ = m;
  hold_.reset();
  follower_.reset();
  last_follow_.reset();
  path_complete_noticed_ = false;
  was_commanding_ = false;  // the new mode starts from the current motion
}

void Planner::set_stop(StopReason r) {
  if (r == stop_) return;
  const auto timeout_ms = units::ns_to_ms(config_.input_timeout_ns);
  switch (r) {
    case StopReason::NoInput:
      if (have_input_) {
        notice(msg::DiagnosticLevel::Warn, "operator_input.timeout",
               format("no valid OperatorInput for %.0f ms: controlled stop at the deceleration limit", timeout_ms));
      }
      break;
    case StopReason::Deadman:
      notice(msg::DiagnosticLevel::Info, "operator_input.deadman", "deadman released: controlled stop");
      break;
    case StopReason::EStop:
      notice(msg::DiagnosticLevel::Warn, "estop.engaged",
             "e-stop engaged: setpoint zeroed; after a reset, let go of the controls once to resume");
      break;
    case StopReason::Rearm:
      notice(msg::DiagnosticLevel::Info, "estop.rearm",
             "e-stop released: waiting for neutral sticks (and the deadman released) before moving");
      break;
    case StopReason::Returned:
      notice(msg::DiagnosticLevel::Warn, "operator_input.returned",
             need_reset_ ? "OperatorInput back after a timeout: waiting for a reset and neutral sticks (deadman "
                           "released) before moving"
                         : "OperatorInput back after a timeout: waiting for neutral sticks (deadman released) before "
                           "moving");
      break;
    case StopReason::NoOdometry:
      notice(msg::DiagnosticLevel::Error, "odometry.stale",
             format("no Odometry within %.0f ms: MODE_PATH cannot follow its path; controlled stop",
                    units::ns_to_ms(config_.odometry_timeout_ns)));
      break;
    default:
      break;
  }
  stop_ = r;
}

Planner::Target Planner::directional(const kinematics::BodyTwist& cmd, const kinematics::BodyTwist& rate, double angle,
                                     std::int64_t now_ns, double dt) {
  const double c = std::cos(angle), s = std::sin(angle);
  const auto p = pose(now_ns);
  if (!was_commanding_ || angle != along_angle_rad_) {
    // Take over from the current motion, with limits that keep s*(c, s)
    // within both axes' limits so the direction of travel stays exact.
    along_.set_limits(limits_along(config_.vx, config_.vy, c, s));
    const auto v = guard_.velocity();
    const auto a = guard_.acceleration();
    along_.reset(v.vx_mps * c + v.vy_mps * s, a.vx_mps * c + a.vy_mps * s);
    if (angle != along_angle_rad_ && hold_ && p) {
      hold_->x_m = p->x_m;  // a new direction: a new line, through here
      hold_->y_m = p->y_m;
    }
    along_angle_rad_ = angle;
  }
  along_.step(cmd.vx_mps * c + cmd.vy_mps * s, rate.vx_mps * c + rate.vy_mps * s, dt);
  kinematics::BodyTwist out{along_.velocity() * c, along_.velocity() * s, 0.0};
  const kinematics::BodyTwist accel{along_.acceleration() * c, along_.acceleration() * s, 0.0};
  if (!p) {
    notice(msg::DiagnosticLevel::Warn, "odometry.stale.heading",
           format("no Odometry: %s runs open loop, heading not held", mode_ == msg::DriveMode::Straight ? "MODE_STRAIGHT" : "MODE_OBLIQUE"));
    return {out, accel};
  }
  if (!hold_) hold_ = Hold{p->yaw_rad, p->x_m, p->y_m};
  out.wz_radps = std::clamp(-config_.heading_gain_per_s * wrap_angle(p->yaw_rad - hold_->yaw_rad),
                            -config_.heading_max_rate_radps, config_.heading_max_rate_radps);
  if (std::abs(along_.velocity()) > 1e-3 && config_.line_gain_per_s > 0) {
    // Back onto the line of travel through the hold point: the lateral
    // error against the world direction yaw_hold + angle, corrected sideways.
    const double th = hold_->yaw_rad + angle;
    const double e = -(p->x_m - hold_->x_m) * std::sin(th) + (p->y_m - hold_->y_m) * std::cos(th);
    const double corr = std::clamp(-config_.line_gain_per_s * e, -config_.line_max_correction_mps,
                                   config_.line_max_correction_mps);
    const double wx = -std::sin(th) * corr, wy = std::cos(th) * corr;
    const double cy = std::cos(p->yaw_rad), sy = std::sin(p->yaw_rad);
    out.vx_mps += cy * wx + sy * wy;
    out.vy_mps += -sy * wx + cy * wy;
  }
  return {out, accel};
}

std::optional<Planner::Target> Planner::follow_path(std::int64_t now_ns, double dt, StopReason& why) {
  const std::string name = input_.path_name.str();
  if (name.empty()) {
    notice(msg::DiagnosticLevel::Error, "path.missing", "MODE_PATH requested without a path name (OperatorInput.path_name)");
    why = StopReason::PathError;
    return std::nullopt;
  }
  const auto it = paths_.find(name);
  if (it == paths_.end()) {
    std::string known;
    for (const auto& [n, p] : paths_) known += (known.empty() ? "" : ", ") + n;
    notice(msg::DiagnosticLevel::Error, "path.unknown",
           known.empty() ? "path '" + name + "' requested, but no path file is configured (path.file)"
                         : "path '" + name + "' is not in the path file; it has: " + known);
    why = StopReason::PathError;
    return std::nullopt;
  }
  const auto p = pose(now_ns);
  if (!p) {
    why = StopReason::NoOdometry;
    return std::nullopt;
  }
  if (!follower_ || follower_->spec().name != name) {
    // The path's speed along itself has changing body-frame direction:
    // plan it within the tighter of the two translation axes.
    const AxisLimits along{std::min(config_.vx.speed, config_.vy.speed), std::min(config_.vx.accel, config_.vy.accel),
                           std::min(config_.vx.decel, config_.vy.decel), std::min(config_.vx.jerk, config_.vy.jerk)};
    follower_ = std::make_unique<PathFollower>(it->second, *p, config_.path, along, config_.wz.speed);
    path_complete_noticed_ = false;
    was_commanding_ = false;
    notice(msg::DiagnosticLevel::Info, "path.started",
           format("following path '%s' (%.2f m at %.2f m/s) from (%.2f, %.2f, %.1f deg)", name.c_str(),
                  it->second.length_m(), it->second.speed_mps, p->x_m, p->y_m, p->yaw_rad * 180.0 / std::numbers::pi));
  }
  if (follower_->complete()) {
    why = StopReason::PathComplete;  // until the operator asks for another path or mode
    return std::nullopt;
  }
  if (!was_commanding_) follower_->resume(*p, guard_.velocity());
  const FollowerOutput out = follower_->step(*p, dt);
  last_follow_ = out;
  if (out.complete) {
    if (!path_complete_noticed_) {
      path_complete_noticed_ = true;
      notice(msg::DiagnosticLevel::Info, "path.complete",
             format("path '%s' complete at s = %.2f m, lateral error %.3f m", name.c_str(), out.s_m, out.lateral_error_m));
    }
    why = StopReason::PathComplete;
    return std::nullopt;
  }
  return Target{out.twist, out.accel};
}

msg::BodySetpoint Planner::step(std::int64_t now_ns, double dt, bool estop_engaged) {
  msg::BodySetpoint sp{};
  if (estop_engaged || own_estop_) {
    // The drives quick-stop; a ramp here would only fight them, and the
    // shaper must not resume from where it was when the e-stop is released.
    set_stop(StopReason::EStop);
    rearm_ = true;
    guard_.reset();
    was_commanding_ = false;
    sp.enable = false;
    sp.mode = mode_;
    return sp;
  }

  StopReason why = StopReason::None;
  std::optional<Target> target;
  const bool fresh = have_input_ && now_ns - input_rx_ns_ <= config_.input_timeout_ns;
  if (!fresh) {
    why = StopReason::NoInput;
    if (have_input_ && !returned_) {
      // An operator that went silent (frozen, unplugged, out of range) and
      // comes back does not resume motion by itself: it must be seen at
      // neutral first (and reset, where configured).
      rearm_ = true;
      returned_ = true;
      need_reset_ = config_.reset_after_timeout;
    }
  } else {
    if (input_.mode != mode_) enter_mode(input_.mode);
    if (rearm_ && neutral() && !need_reset_) {
      rearm_ = false;
      returned_ = false;
    }
    if (config_.require_deadman && !input_.deadman) {
      why = StopReason::Deadman;
    } else if (rearm_) {
      why = returned_ ? StopReason::Returned : StopReason::Rearm;
    } else {
      kinematics::BodyTwist rate;
      const auto cmd = commanded_velocity(now_ns, &rate);
      switch (mode_) {
        case msg::DriveMode::Idle:
          why = StopReason::Idle;
          break;
        case msg::DriveMode::Omni:
          target = Target{cmd, rate};
          break;
        case msg::DriveMode::Rotate:
          target = Target{{0.0, 0.0, cmd.wz_radps}, {0.0, 0.0, rate.wz_radps}};
          break;
        case msg::DriveMode::Straight:
          target = directional(cmd, rate, 0.0, now_ns, dt);
          break;
        case msg::DriveMode::Oblique:
          target = directional(cmd, rate, input_.oblique_angle_rad, now_ns, dt);
          break;
        case msg::DriveMode::Path:
          target = follow_path(now_ns, dt, why);
          break;
      }
    }
  }

  if (target) {
    set_stop(StopReason::None);
    guard_.step(target->twist, target->accel, dt);
    was_commanding_ = true;
  } else {
    set_stop(why);
    // Idle and a path's end are planned: a comfortable stop. The others are
    // safety stops at the deceleration limit.
    const bool planned = why == StopReason::Idle || why == StopReason::PathComplete;
    guard_.step({}, {}, dt, planned || config_.stop_jerk_limited);
    was_commanding_ = false;
  }
  const auto v = guard_.velocity();
  const auto a = guard_.acceleration();
  // Stopping keeps the drives enabled until the ramp has reached zero.
  sp.enable = target.has_value() || !guard_.at_rest();
  sp.mode = mode_;
  sp.vx_mps = v.vx_mps;
  sp.vy_mps = v.vy_mps;
  sp.wz_radps = v.wz_radps;
  sp.ax_mps2 = a.vx_mps;
  sp.ay_mps2 = a.vy_mps;
  sp.awz_radps2 = a.wz_radps;
  return sp;
}

}  // namespace chassis::planner
