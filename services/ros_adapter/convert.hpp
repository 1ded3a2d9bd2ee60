// The ROS adapter's DDS-free core (services/ros_adapter/README.md): the
// stack's messages as ROS 2 messages, and ROS 2 operator input (cmd_vel,
// sensor_msgs/Joy) as the stack's OperatorInput. Everything here takes its
// time as an argument, so the tests drive it without DDS.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "chassis/config/config.hpp"
#include "chassis/msg/types.hpp"

namespace chassis::ros_adapter {

namespace ros {
using Time = msg::builtin_interfaces::msg::Time;
using Bool = msg::std_msgs::msg::Bool;
using Twist = msg::geometry_msgs::msg::Twist;
using TwistStamped = msg::geometry_msgs::msg::TwistStamped;
using Odometry = msg::nav_msgs::msg::Odometry;
using TFMessage = msg::tf2_msgs::msg::TFMessage;
using Joy = msg::sensor_msgs::msg::Joy;
using JointState = msg::sensor_msgs::msg::JointState;
using DiagnosticStatus = msg::diagnostic_msgs::msg::DiagnosticStatus;
using DiagnosticArray = msg::diagnostic_msgs::msg::DiagnosticArray;
}  // namespace ros

// CLOCK_REALTIME nanoseconds <-> builtin_interfaces/Time (floor seconds,
// nanoseconds in [0, 1e9)).
ros::Time to_ros_time(std::int64_t ns);
std::int64_t from_ros_time(const ros::Time& t);

// ---------------------------------------------------------------------------
// out: the stack -> ROS

struct OdometryOut {
  std::string frame_id = "odom";             // header.frame_id: the pose's frame
  std::string child_frame_id = "base_link";  // the body; the twist is in it
  // Variances on the diagonal of the 6x6 covariances (x, y, yaw and vx, vy,
  // wz); z, roll and pitch are those of a planar vehicle, known: 1e-9.
  std::array<double, 3> pose_variance{0.01, 0.01, 0.01};
  std::array<double, 3> twist_variance{0.01, 0.01, 0.01};
};

// The distributor's wheel odometry (pose in the odometry frame, body-frame
// velocity) as nav_msgs/Odometry, stamped with the sample's own stamp.
ros::Odometry to_ros(const msg::Odometry& o, const OdometryOut& frames);
// The same pose as the transform frame_id -> child_frame_id.
ros::TFMessage to_tf(const msg::Odometry& o, const OdometryOut& frames);
// Measured wheel angles and speeds under the given joint names, in wheel
// order 0..3 (the paper's wheels 1..4). effort is left empty: the drives
// report current, not torque.
ros::JointState to_ros(const msg::WheelState& w, const std::array<std::string, 4>& joint_names);

// diagnostic_msgs levels: OK and INFO -> OK, WARN -> WARN, ERROR and FATAL
// -> ERROR (ROS has no INFO or FATAL).
std::uint8_t to_ros_level(msg::DiagnosticLevel level);
// One Diagnostic of the stack: name "<source>: <key>", the message, values
// key, code, level, source.
ros::DiagnosticStatus to_ros(const msg::Diagnostic& d, std::string_view hardware_id);
// One service's health report: name "chassis: <service>@<host>", OK when
// ready, WARN while starting or stopping, STALE when `stale` (no report
// within its period).
ros::DiagnosticStatus to_ros(const msg::ServiceStatus& s, std::string_view hardware_id, bool stale);
// The e-stop: name "chassis: e-stop", ERROR while engaged (message: who and
// why), OK when released.
ros::DiagnosticStatus estop_status(bool engaged, std::string_view reason, std::string_view hardware_id);

// ---------------------------------------------------------------------------
// in: ROS -> OperatorInput. Both produce an OperatorInput for the planner to
// judge like any operator's (its limits, timeout, deadman and e-stop rules),
// or say why the ROS message is refused before it gets that far.

struct Refusal {
  std::string key;      // diagnostic key, e.g. "cmd_vel.not_finite"
  std::string message;  // what was wrong, with the values
};

struct Converted {
  std::optional<msg::OperatorInput> input;  // publish this
  std::optional<Refusal> refusal;           // or refuse, publishing nothing
  std::optional<Refusal> notice;            // with `input`: something ignored worth a warning
};

struct CmdVelRules {
  // TwistStamped only: a command whose header.stamp is older than this
  // against the wall clock (or in the future by as much) is refused; 0 = the
  // stamp is not judged (arrival time is what the planner's timeout uses).
  std::int64_t max_age_ns = 0;
};

// geometry_msgs/Twist in the body frame (REP 103: x forward, y left, z up)
// -> OperatorInput with direct velocities (vx, vy, wz) in MODE_OMNI. Every
// component must be finite; linear.z, angular.x and angular.y mean nothing
// to a ground vehicle and are ignored (with a notice when not zero). The
// deadman is held while any of vx, vy, wz is not zero: a zero Twist is a
// stop, and lets go of the controls (what the planner's e-stop re-arm waits
// for). `stamp_ns` is the TwistStamped header's (nullopt for a Twist).
Converted from_cmd_vel(const ros::Twist& t, std::optional<std::int64_t> stamp_ns, std::int64_t wall_now_ns,
                       const CmdVelRules& rules);

// A reset press from ROS (std_msgs/Bool `true` on the reset topic; `false`
// asks nothing): the operator at neutral — no deadman, zero velocity, MODE_OMNI
// — with `reset` set, then the same with it clear, so each press is one rising
// edge for the planner, fuzzy_pid and the gateway whatever came before. The
// release matters: without it a second press would not be an edge.
std::array<msg::OperatorInput, 2> reset_press();

// A Joy button, or an axis past a threshold (a trigger or a d-pad direction).
struct JoyControl {
  enum class Kind { None, Button, AxisAbove, AxisBelow };
  Kind kind = Kind::None;
  int index = 0;
  double threshold = 0;
  [[nodiscard]] std::string spelling() const;  // "button 4", "axis 5 < -0.50"
};

struct JoyStick {
  int index = 0;
  bool invert = false;
};

struct JoyMapping {
  std::array<JoyStick, 3> sticks{JoyStick{1, false}, JoyStick{0, false}, JoyStick{2, false}};  // x, y, yaw
  JoyControl deadman{JoyControl::Kind::Button, 9, 0};
  JoyControl turbo{JoyControl::Kind::Button, 10, 0};
  JoyControl estop{JoyControl::Kind::Button, 1, 0};
  JoyControl reset{JoyControl::Kind::Button, 6, 0};
  std::array<JoyControl, 6> modes{};  // indexed by DriveMode; a press selects the mode
  msg::DriveMode initial_mode = msg::DriveMode::Omni;
  double oblique_angle_rad = 0.7853981633974483;
  std::string path;                  // what the path-mode button asks the planner for
  std::int64_t rearm_after_ns = 250'000'000;  // a Joy stream silent this long must show the deadman released again
};

// The `joy:` section's mapping keys (services/ros_adapter/README.md).
JoyMapping read_joy_mapping(const config::Node& n);

// sensor_msgs/Joy (axes in [-1, 1], buttons 0/1, as joy_node publishes
// them) -> OperatorInput sticks and buttons, per message.
class JoyInput {
 public:
  explicit JoyInput(JoyMapping mapping);
  // `now_ns`: CLOCK_MONOTONIC arrival time. The deadman counts only after it
  // has been seen released once since start, and again after the stream was
  // silent for rearm_after_ns: a joy_node restarted with the button held (or
  // something lying on it) does not start the vehicle.
  Converted on_joy(const ros::Joy& j, std::int64_t now_ns);
  [[nodiscard]] bool deadman_armed() const { return armed_; }

 private:
  JoyMapping m_;
  bool armed_ = false;
  std::int64_t last_ns_ = 0;
  bool seen_ = false;
  std::array<bool, 6> mode_was_{};
  msg::DriveMode mode_;
};

}  // namespace chassis::ros_adapter
