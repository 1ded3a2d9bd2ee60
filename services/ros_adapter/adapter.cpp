#include "adapter.hpp"

#include <stdexcept>

#include "chassis/core/units.hpp"
#include "chassis/dds/ros_names.hpp"

namespace chassis::ros_adapter {

dds::Qos ros_default_qos() { return {dds::Reliability::Reliable, dds::Durability::Volatile, 10, {}, {}}; }
dds::Qos ros_sensor_data_qos() { return {dds::Reliability::BestEffort, dds::Durability::Volatile, 5, {}, {}}; }

namespace {

// `qos: default | sensor_data | {reliability, durability, depth}`.
dds::Qos read_qos(const config::Node& section, const dds::Qos& fallback) {
  auto q = section.child("qos");
  if (!q) return fallback;
  if (q->is_scalar()) {
    const auto name = q->as<std::string>(config::one_of({"default", "sensor_data"}));
    return name == "default" ? ros_default_qos() : ros_sensor_data_qos();
  }
  dds::Qos out = fallback;
  out.reliability = q->get_enum_or<dds::Reliability>(
      "reliability", fallback.reliability,
      {{"reliable", dds::Reliability::Reliable}, {"best_effort", dds::Reliability::BestEffort}});
  out.durability = q->get_enum_or<dds::Durability>(
      "durability", fallback.durability,
      {{"volatile", dds::Durability::Volatile}, {"transient_local", dds::Durability::TransientLocal}});
  out.depth = q->get_or<std::int32_t>("depth", fallback.depth, config::in_range(1, 1000));
  return out;
}

RosTopic read_topic(const config::Node& section, const std::string& ros_namespace, const char* default_name,
                    const dds::Qos& default_qos) {
  RosTopic t;
  const auto name = section.get_or<std::string>("topic", default_name);
  try {
    t.ros_name = dds::resolve_ros_name(ros_namespace, name);
    t.dds_name = dds::ros_topic_to_dds(t.ros_name);
  } catch (const std::invalid_argument& e) {
    section.fail(std::string("topic: ") + e.what());
  }
  t.qos = read_qos(section, default_qos);
  return t;
}

// An optional section: its node, or an empty mapping so defaults apply.
config::Node section_or_empty(const config::Node& root, const char* key, config::Node& empty) {
  if (auto c = root.child(key)) return *c;
  return empty;
}

std::array<double, 3> read_variances(const config::Node& n, const char* key, std::array<double, 3> fallback) {
  return n.get_or<std::array<double, 3>>(key, fallback, config::in_range(0.0, 1e6));
}

}  // namespace

Config read_config(const config::Node& root) {
  Config c;
  c.ros_namespace = root.get_or<std::string>("namespace", "");
  if (!c.ros_namespace.empty()) {
    try {
      dds::resolve_ros_name(c.ros_namespace, "x");
    } catch (const std::invalid_argument& e) {
      root.at("namespace").fail(e.what());
    }
  }
  if (auto d = root.find<std::uint32_t>("ros_domain", config::in_range(0u, 232u))) c.ros_domain = *d;
  c.ros_vendor_config = root.get_or<std::string>("ros_vendor_config", "");
  c.hardware_id = root.get_or<std::string>("hardware_id", c.hardware_id);
  c.vehicle = root.get_or<std::string>("vehicle", "");

  config::Node empty = config::Node::parse("{}", "(defaults)");
  const std::string& ns = c.ros_namespace;

  const auto cmd = section_or_empty(root, "cmd_vel", empty);
  c.cmd_vel_enabled = cmd.get_or<bool>("enabled", true);
  c.cmd_vel_stamped = cmd.get_or<bool>("stamped", false);
  c.cmd_vel_rules.max_age_ns = units::ms_to_ns(cmd.get_or<double>("max_age_ms", 0.0, config::in_range(0.0, 10000.0)));
  c.cmd_vel = read_topic(cmd, ns, "cmd_vel", ros_default_qos());

  // The operator's reset for a ROS user without a gamepad: a latched e-stop
  // waits for one (README.md, "Resetting from ROS").
  const auto reset = section_or_empty(root, "reset", empty);
  c.reset_enabled = reset.get_or<bool>("enabled", true);
  c.reset = read_topic(reset, ns, "reset", ros_default_qos());

  const auto joy = section_or_empty(root, "joy", empty);
  c.joy_enabled = joy.get_or<bool>("enabled", false);
  c.joy = read_topic(joy, ns, "joy", ros_sensor_data_qos());
  if (c.joy_enabled) {
    c.joy_mapping = read_joy_mapping(joy);
  } else {
    joy.mark_used();  // a mapping kept for later while joy is off
  }
  if (c.cmd_vel_enabled && c.joy_enabled) {
    root.fail("cmd_vel and joy both enabled: the planner takes one operator at a time; enable one of them");
  }

  const auto odom = section_or_empty(root, "odom", empty);
  c.odom_out.frame_id = odom.get_or<std::string>("frame_id", c.odom_out.frame_id);
  c.odom_out.child_frame_id = odom.get_or<std::string>("child_frame_id", c.odom_out.child_frame_id);
  c.odom_out.pose_variance = read_variances(odom, "pose_variance", c.odom_out.pose_variance);
  c.odom_out.twist_variance = read_variances(odom, "twist_variance", c.odom_out.twist_variance);
  c.odom_rate_hz = odom.get_or<double>("rate_hz", c.odom_rate_hz, config::in_range(1.0, 1000.0));
  c.odom = read_topic(odom, ns, "odom", ros_default_qos());

  // tf2's broadcasters and listeners: reliable, volatile, keep-last 100.
  const auto tf = section_or_empty(root, "tf", empty);
  c.tf_enabled = tf.get_or<bool>("enabled", true);
  c.tf = read_topic(tf, ns, "/tf", ros_default_qos().with_depth(100));

  const auto js = section_or_empty(root, "joint_states", empty);
  c.joint_states_enabled = js.get_or<bool>("enabled", true);
  c.joint_names = js.get_or<std::array<std::string, 4>>("names", c.joint_names);
  c.joint_states_rate_hz = js.get_or<double>("rate_hz", c.joint_states_rate_hz, config::in_range(1.0, 1000.0));
  c.joint_states = read_topic(js, ns, "joint_states", ros_default_qos());

  const auto diag = section_or_empty(root, "diagnostics", empty);
  c.diagnostics_period_ns = units::ms_to_ns(diag.get_or<double>("period_ms", 1000.0, config::in_range(100.0, 60000.0)));
  c.diagnostics = read_topic(diag, ns, "/diagnostics", ros_default_qos());

  // A late joiner learns whether the vehicle is stopped, as from /tf_static.
  const auto estop = section_or_empty(root, "estop", empty);
  c.estop = read_topic(estop, ns, "estop", {dds::Reliability::Reliable, dds::Durability::TransientLocal, 1, {}, {}});
  return c;
}

}  // namespace chassis::ros_adapter
