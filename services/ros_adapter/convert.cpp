#include "convert.hpp"

#include <cmath>
#include <cstdio>

#include "chassis/core/units.hpp"

namespace chassis::ros_adapter {
namespace {

std::string format_number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

msg::std_msgs::msg::Header header(std::int64_t stamp_ns, const std::string& frame) {
  msg::std_msgs::msg::Header h;
  h.stamp = to_ros_time(stamp_ns);
  h.frame_id = frame;
  return h;
}

// A rotation by `yaw` about z.
msg::geometry_msgs::msg::Quaternion yaw_quaternion(double yaw) {
  msg::geometry_msgs::msg::Quaternion q;
  q.x = 0;
  q.y = 0;
  q.z = std::sin(yaw / 2);
  q.w = std::cos(yaw / 2);
  return q;
}

// Row-major 6x6 (x, y, z, rot x, rot y, rot z) with the planar variances on
// x, y, rot z and a near-zero one for what a ground vehicle does not do.
std::array<double, 36> planar_covariance(const std::array<double, 3>& v) {
  constexpr double kKnown = 1e-9;
  std::array<double, 36> c{};
  const double diag[6] = {v[0], v[1], kKnown, kKnown, kKnown, v[2]};
  for (int i = 0; i < 6; ++i) c[static_cast<std::size_t>(i * 7)] = diag[i];
  return c;
}

msg::diagnostic_msgs::msg::KeyValue kv(std::string key, std::string value) {
  msg::diagnostic_msgs::msg::KeyValue k;
  k.key = std::move(key);
  k.value = std::move(value);
  return k;
}

}  // namespace

ros::Time to_ros_time(std::int64_t ns) {
  std::int64_t sec = ns / units::kNsPerS;
  std::int64_t rem = ns % units::kNsPerS;
  if (rem < 0) {
    rem += units::kNsPerS;
    --sec;
  }
  ros::Time t;
  t.sec = static_cast<std::int32_t>(sec);
  t.nanosec = static_cast<std::uint32_t>(rem);
  return t;
}

std::int64_t from_ros_time(const ros::Time& t) {
  return std::int64_t{t.sec} * units::kNsPerS + std::int64_t{t.nanosec};
}

ros::Odometry to_ros(const msg::Odometry& o, const OdometryOut& f) {
  ros::Odometry out;
  out.header = header(o.header.stamp_ns, f.frame_id);
  out.child_frame_id = f.child_frame_id;
  out.pose.pose.position.x = o.x_m;
  out.pose.pose.position.y = o.y_m;
  out.pose.pose.position.z = 0;
  out.pose.pose.orientation = yaw_quaternion(o.yaw_rad);
  out.pose.covariance = planar_covariance(f.pose_variance);
  out.twist.twist.linear.x = o.vx_mps;
  out.twist.twist.linear.y = o.vy_mps;
  out.twist.twist.angular.z = o.wz_radps;
  out.twist.covariance = planar_covariance(f.twist_variance);
  return out;
}

ros::TFMessage to_tf(const msg::Odometry& o, const OdometryOut& f) {
  msg::geometry_msgs::msg::TransformStamped t;
  t.header = header(o.header.stamp_ns, f.frame_id);
  t.child_frame_id = f.child_frame_id;
  t.transform.translation.x = o.x_m;
  t.transform.translation.y = o.y_m;
  t.transform.translation.z = 0;
  t.transform.rotation = yaw_quaternion(o.yaw_rad);
  ros::TFMessage out;
  out.transforms.push_back(std::move(t));
  return out;
}

ros::JointState to_ros(const msg::WheelState& w, const std::array<std::string, 4>& joint_names) {
  ros::JointState j;
  j.header = header(w.header.stamp_ns, "");
  for (std::size_t i = 0; i < 4; ++i) {
    j.name.push_back(joint_names[i]);
    j.position.push_back(w.position_rad[i]);
    j.velocity.push_back(w.speed_radps[i]);
  }
  return j;
}

std::uint8_t to_ros_level(msg::DiagnosticLevel level) {
  switch (level) {
    case msg::DiagnosticLevel::Ok:
    case msg::DiagnosticLevel::Info: return ros::DiagnosticStatus::OK;
    case msg::DiagnosticLevel::Warn: return ros::DiagnosticStatus::WARN;
    case msg::DiagnosticLevel::Error:
    case msg::DiagnosticLevel::Fatal: return ros::DiagnosticStatus::ERROR;
  }
  return ros::DiagnosticStatus::ERROR;
}

ros::DiagnosticStatus to_ros(const msg::Diagnostic& d, std::string_view hardware_id) {
  ros::DiagnosticStatus s;
  s.level = to_ros_level(d.level);
  s.name = d.header.source.str() + ": " + d.key.str();
  s.message = d.message.str();
  s.hardware_id = std::string(hardware_id);
  s.values.push_back(kv("key", d.key.str()));
  s.values.push_back(kv("code", std::to_string(d.code)));
  s.values.push_back(kv("level", std::string(msg::to_string(d.level))));
  s.values.push_back(kv("source", d.header.source.str()));
  return s;
}

ros::DiagnosticStatus to_ros(const msg::ServiceStatus& st, std::string_view hardware_id, bool stale) {
  ros::DiagnosticStatus s;
  s.name = "chassis: " + st.service.str() + "@" + st.host.str();
  s.hardware_id = std::string(hardware_id);
  if (stale) {
    s.level = ros::DiagnosticStatus::STALE;
    s.message = "no health report";
  } else if (st.state == msg::ServiceState::Ready) {
    s.level = ros::DiagnosticStatus::OK;
    s.message = "ready";
  } else {
    s.level = ros::DiagnosticStatus::WARN;
    s.message = st.state == msg::ServiceState::Starting ? "starting" : "stopping";
  }
  s.values.push_back(kv("pid", std::to_string(st.pid)));
  s.values.push_back(kv("vendor", st.vendor.str()));
  s.values.push_back(kv("domain", std::to_string(st.domain)));
  s.values.push_back(kv("state", std::string(msg::to_string(st.state))));
  return s;
}

ros::DiagnosticStatus estop_status(bool engaged, std::string_view reason, std::string_view hardware_id) {
  ros::DiagnosticStatus s;
  s.name = "chassis: e-stop";
  s.hardware_id = std::string(hardware_id);
  s.level = engaged ? ros::DiagnosticStatus::ERROR : ros::DiagnosticStatus::OK;
  s.message = engaged ? "engaged: " + std::string(reason) : "released";
  s.values.push_back(kv("engaged", engaged ? "true" : "false"));
  return s;
}

Converted from_cmd_vel(const ros::Twist& t, std::optional<std::int64_t> stamp_ns, std::int64_t wall_now_ns,
                       const CmdVelRules& rules) {
  Converted out;
  const double all[6] = {t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y, t.angular.z};
  for (double v : all) {
    if (!std::isfinite(v)) {
      out.refusal = Refusal{"cmd_vel.not_finite",
                            "cmd_vel has a NaN or infinite component (linear " + format_number(t.linear.x) + ", " +
                                format_number(t.linear.y) + ", " + format_number(t.linear.z) + "; angular " +
                                format_number(t.angular.x) + ", " + format_number(t.angular.y) + ", " +
                                format_number(t.angular.z) + "); refused"};
      return out;
    }
  }
  if (stamp_ns && rules.max_age_ns > 0) {
    const std::int64_t age = wall_now_ns - *stamp_ns;
    if (*stamp_ns == 0 || age > rules.max_age_ns || -age > rules.max_age_ns) {
      out.refusal = Refusal{"cmd_vel.stale",
                            *stamp_ns == 0 ? std::string("TwistStamped header.stamp is zero; refused (set it, or "
                                                         "cmd_vel.max_age_ms: 0)")
                                           : "TwistStamped is " + format_number(units::ns_to_ms(age)) +
                                                 " ms old, beyond cmd_vel.max_age_ms " +
                                                 format_number(units::ns_to_ms(rules.max_age_ns)) +
                                                 "; refused"};
      return out;
    }
  }
  if (t.linear.z != 0 || t.angular.x != 0 || t.angular.y != 0) {
    out.notice = Refusal{"cmd_vel.ignored_axes", "cmd_vel linear.z " + format_number(t.linear.z) + ", angular.x " +
                                                     format_number(t.angular.x) + ", angular.y " +
                                                     format_number(t.angular.y) +
                                                     " ignored: a ground vehicle has only x, y and yaw"};
  }
  msg::OperatorInput in{};
  in.input = msg::InputSource::Ros;
  in.mode = msg::DriveMode::Omni;
  in.direct_velocity = true;
  in.vx_mps = t.linear.x;
  in.vy_mps = t.linear.y;
  in.wz_radps = t.angular.z;
  in.deadman = t.linear.x != 0 || t.linear.y != 0 || t.angular.z != 0;
  out.input = in;
  return out;
}

std::array<msg::OperatorInput, 2> reset_press() {
  msg::OperatorInput in{};
  in.input = msg::InputSource::Ros;
  in.mode = msg::DriveMode::Omni;
  in.direct_velocity = true;  // at zero: the neutral a cmd_vel stop sends
  in.reset = true;
  msg::OperatorInput release = in;
  release.reset = false;
  return {in, release};
}

std::string JoyControl::spelling() const {
  char b[48];
  switch (kind) {
    case Kind::None: return "none";
    case Kind::Button: std::snprintf(b, sizeof b, "button %d", index); break;
    case Kind::AxisAbove: std::snprintf(b, sizeof b, "axis %d > %.2f", index, threshold); break;
    case Kind::AxisBelow: std::snprintf(b, sizeof b, "axis %d < %.2f", index, threshold); break;
  }
  return b;
}

namespace {

// A control: a button index, or {axis: N, above: T} / {axis: N, below: T}.
JoyControl read_control(const config::Node& n) {
  JoyControl c;
  if (n.is_scalar()) {
    c.kind = JoyControl::Kind::Button;
    c.index = n.as<int>(config::in_range(0, 127));
    return c;
  }
  c.index = n.get<int>("axis", config::in_range(0, 63));
  const auto above = n.find<double>("above", config::in_range(-1.0, 1.0));
  const auto below = n.find<double>("below", config::in_range(-1.0, 1.0));
  if (above.has_value() == below.has_value()) {
    n.fail("an axis control needs exactly one of `above` and `below`");
  }
  c.kind = above ? JoyControl::Kind::AxisAbove : JoyControl::Kind::AxisBelow;
  c.threshold = above ? *above : *below;
  return c;
}

}  // namespace

JoyMapping read_joy_mapping(const config::Node& n) {
  JoyMapping m;
  if (auto axes = n.child("axes")) {
    const char* names[3] = {"x", "y", "yaw"};
    for (std::size_t i = 0; i < 3; ++i) {
      if (auto a = axes->child(names[i])) {
        m.sticks[i].index = a->get<int>("index", config::in_range(0, 63));
        m.sticks[i].invert = a->get_or<bool>("invert", false);
      }
    }
  }
  if (auto b = n.child("controls")) {
    if (auto c = b->child("deadman")) m.deadman = read_control(*c);
    if (auto c = b->child("estop")) m.estop = read_control(*c);
    if (auto c = b->child("turbo")) m.turbo = c->is_null() ? JoyControl{} : read_control(*c);
    if (auto c = b->child("reset")) m.reset = c->is_null() ? JoyControl{} : read_control(*c);
  }
  if (auto modes = n.child("modes")) {
    const char* names[6] = {"idle", "omni", "straight", "oblique", "rotate", "path"};
    for (std::size_t i = 0; i < 6; ++i) {
      if (auto c = modes->child(names[i])) m.modes[i] = read_control(*c);
    }
  }
  m.initial_mode = n.get_enum_or<msg::DriveMode>("initial_mode", msg::DriveMode::Omni,
                                                 {{"idle", msg::DriveMode::Idle},
                                                  {"omni", msg::DriveMode::Omni},
                                                  {"straight", msg::DriveMode::Straight},
                                                  {"oblique", msg::DriveMode::Oblique},
                                                  {"rotate", msg::DriveMode::Rotate}});
  m.oblique_angle_rad = n.get_or<double>("oblique_angle_deg", 45.0, config::in_range(-180.0, 180.0)) * M_PI / 180.0;
  m.path = n.get_or<std::string>("path", "");
  if (m.path.size() > 31) n.fail("path: at most 31 characters");
  if (m.modes[static_cast<std::size_t>(msg::DriveMode::Path)].kind != JoyControl::Kind::None && m.path.empty()) {
    n.fail("modes.path is mapped but no `path` names what to follow");
  }
  m.rearm_after_ns = units::ms_to_ns(n.get_or<double>("rearm_after_ms", 250.0, config::in_range(50.0, 10000.0)));
  if (m.deadman.kind == JoyControl::Kind::None || m.estop.kind == JoyControl::Kind::None) {
    n.fail("controls.deadman and controls.estop must be mapped");
  }
  return m;
}

JoyInput::JoyInput(JoyMapping mapping) : m_(std::move(mapping)), mode_(m_.initial_mode) {}

Converted JoyInput::on_joy(const ros::Joy& j, std::int64_t now_ns) {
  Converted out;
  auto missing = [&](const std::string& what) {
    out.refusal = Refusal{"joy.mapping", "Joy has " + std::to_string(j.axes.size()) + " axes and " +
                                             std::to_string(j.buttons.size()) + " buttons; the mapping's " + what +
                                             " is not among them; refused"};
  };
  auto axis = [&](int index, double* v) {
    if (index < 0 || static_cast<std::size_t>(index) >= j.axes.size()) return false;
    *v = static_cast<double>(j.axes[static_cast<std::size_t>(index)]);
    return true;
  };
  auto active = [&](const JoyControl& c, bool* on) {
    double v = 0;
    switch (c.kind) {
      case JoyControl::Kind::None: *on = false; return true;
      case JoyControl::Kind::Button:
        if (c.index < 0 || static_cast<std::size_t>(c.index) >= j.buttons.size()) return false;
        *on = j.buttons[static_cast<std::size_t>(c.index)] != 0;
        return true;
      case JoyControl::Kind::AxisAbove:
        if (!axis(c.index, &v)) return false;
        *on = v > c.threshold;
        return true;
      case JoyControl::Kind::AxisBelow:
        if (!axis(c.index, &v)) return false;
        *on = v < c.threshold;
        return true;
    }
    return false;
  };

  double sticks[3] = {0, 0, 0};
  const char* stick_names[3] = {"axes.x", "axes.y", "axes.yaw"};
  for (std::size_t i = 0; i < 3; ++i) {
    if (!axis(m_.sticks[i].index, &sticks[i])) {
      missing(std::string(stick_names[i]) + " (axis " + std::to_string(m_.sticks[i].index) + ")");
      return out;
    }
    if (m_.sticks[i].invert) sticks[i] = -sticks[i];
  }
  bool deadman = false, turbo = false, estop = false, reset = false;
  const std::pair<const JoyControl*, bool*> controls[] = {
      {&m_.deadman, &deadman}, {&m_.turbo, &turbo}, {&m_.estop, &estop}, {&m_.reset, &reset}};
  const char* control_names[4] = {"deadman", "turbo", "estop", "reset"};
  for (std::size_t i = 0; i < 4; ++i) {
    if (!active(*controls[i].first, controls[i].second)) {
      missing("controls." + std::string(control_names[i]) + " (" + controls[i].first->spelling() + ")");
      return out;
    }
  }
  for (std::size_t i = 0; i < m_.modes.size(); ++i) {
    bool on = false;
    if (!active(m_.modes[i], &on)) {
      missing("mode control (" + m_.modes[i].spelling() + ")");
      return out;
    }
    if (on && !mode_was_[i]) mode_ = static_cast<msg::DriveMode>(i);
    mode_was_[i] = on;
  }

  // The deadman counts once it has been seen released: after start, and
  // after the stream went silent long enough for the planner to have stopped.
  if (seen_ && now_ns - last_ns_ > m_.rearm_after_ns) armed_ = false;
  seen_ = true;
  last_ns_ = now_ns;
  if (!deadman) armed_ = true;

  msg::OperatorInput in{};
  in.input = msg::InputSource::Ros;
  in.stick_x = sticks[0];
  in.stick_y = sticks[1];
  in.stick_yaw = sticks[2];
  in.deadman = deadman && armed_;
  in.turbo = turbo;
  in.estop = estop;
  in.reset = reset;
  in.mode = mode_;
  in.oblique_angle_rad = m_.oblique_angle_rad;
  if (mode_ == msg::DriveMode::Path) in.path_name = m_.path;
  for (std::size_t b = 0; b < j.buttons.size() && b < 32; ++b) {
    if (j.buttons[b] != 0) in.buttons |= 1u << b;
  }
  out.input = in;
  return out;
}

}  // namespace chassis::ros_adapter
