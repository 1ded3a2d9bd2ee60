// The ROS adapter's configuration and its DDS side (services/ros_adapter/README.md).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "chassis/config/config.hpp"
#include "chassis/dds/dds.hpp"
#include "convert.hpp"

namespace chassis::ros_adapter {

// One ROS topic of the adapter: its DDS name ("rt/" + the fully qualified
// ROS name) and QoS.
struct RosTopic {
  std::string ros_name;  // "/odom"
  std::string dds_name;  // "rt/odom"
  dds::Qos qos;
};

struct Config {
  std::string ros_namespace;       // "" or "/robot1"
  std::optional<std::uint32_t> ros_domain;  // unset: ROS_DOMAIN_ID, else the stack's domain
  std::string ros_vendor_config;   // vendor XML for the ROS participant; "" = the stack's
  std::string hardware_id = "chassis";
  // The vehicle file whose ranges bound an OperatorInput's velocities at the
  // adapter's door (service::InputLimits::from_vehicle); "" = none.
  std::string vehicle;

  bool cmd_vel_enabled = true;
  bool cmd_vel_stamped = false;    // geometry_msgs/TwistStamped instead of Twist
  CmdVelRules cmd_vel_rules;
  RosTopic cmd_vel;

  bool reset_enabled = true;      // std_msgs/Bool: true = one reset press
  RosTopic reset;

  bool joy_enabled = false;
  JoyMapping joy_mapping;
  RosTopic joy;

  OdometryOut odom_out;
  double odom_rate_hz = 50;
  RosTopic odom;
  bool tf_enabled = true;
  RosTopic tf;

  bool joint_states_enabled = true;
  std::array<std::string, 4> joint_names{"wheel_1_joint", "wheel_2_joint", "wheel_3_joint", "wheel_4_joint"};
  double joint_states_rate_hz = 50;
  RosTopic joint_states;

  RosTopic diagnostics;
  std::int64_t diagnostics_period_ns = 1'000'000'000;  // health and e-stop summary
  RosTopic estop;
};

// ROS's QoS profiles: `default` (reliable, volatile, keep-last 10) and
// `sensor_data` (best-effort, volatile, keep-last 5).
dds::Qos ros_default_qos();
dds::Qos ros_sensor_data_qos();

// Reads the adapter's configuration (deploy/config/ros_adapter.yaml); throws
// config::Error with file, line and key.
Config read_config(const config::Node& root);

}  // namespace chassis::ros_adapter
