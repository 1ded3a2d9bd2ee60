#include "chassis/service/endpoints.hpp"

#include <fnmatch.h>

#include <algorithm>
#include <filesystem>

#include "chassis/service/topics.hpp"

namespace chassis::endpoints {
namespace {

namespace t = topics;

// What every process made with libs/service writes: its Diagnostics and its
// health report (service.hpp).
std::vector<std::string_view> service_writes(std::initializer_list<std::string_view> own) {
  std::vector<std::string_view> out{t::diagnostics.name, t::service_status.name};
  out.insert(out.end(), own);
  return out;
}

const std::vector<Row>& rows() {
  static const std::vector<Row> r = {
      // The operator: a joystick, the keyboard or a scenario.
      {.role = "teleop", .writes = service_writes({t::operator_input.name})},
      // Operator input -> body setpoint; raises and releases its own e-stop
      // (EStopSwitch) and follows everyone's (EStopMonitor).
      {.role = "planner",
       .writes = service_writes({t::body_setpoint.name, t::estop.name}),
       .reads = {t::operator_input.name, t::odometry.name, t::estop.name}},
      {.role = "distributor",
       .writes = service_writes({t::wheel_targets.name, t::odometry.name}),
       .reads = {t::body_setpoint.name, t::wheel_state.name}},
      {.role = "fuzzy_pid",
       .writes = service_writes({t::motor_commands.name, t::controller_state.name, t::loop_stats.name, t::estop.name}),
       .reads = {t::operator_input.name, t::wheel_targets.name, t::wheel_state.name, t::imu.name, t::estop.name}},
      // The simulated vehicle, in either frontend (DDS motor commands, or
      // CAN frames from a gateway); operator input for its e-stop's release.
      {.role = "sim",
       .writes = service_writes({t::wheel_state.name, t::true_pose.name, t::imu.name}),
       .reads = {t::motor_commands.name, t::operator_input.name, t::estop.name}},
      {.role = "can_gateway",
       .writes = service_writes({t::wheel_state.name, t::estop.name}),
       .reads = {t::motor_commands.name, t::operator_input.name, t::estop.name}},
      // The ROS 2 door (services/ros_adapter): into the stack only operator
      // input; out of it odometry, wheel state, diagnostics, health and the
      // e-stop. Its second participant, the ROS side, holds only ROS topics
      // ("rt/..." DDS names, whatever namespace its configuration gives them).
      {.role = "ros_adapter",
       .writes = service_writes({t::operator_input.name, "rt/*"}),
       .reads = {t::odometry.name, t::wheel_state.name, t::diagnostics.name, t::service_status.name, t::estop.name,
                 t::operator_input.name, "rt/*"}},
      // The Foxglove bridge (services/bridge): a live view of every topic;
      // operator input from a client only where its configuration says
      // client_publish: true.
      {.role = "bridge",
       .writes = service_writes({t::bridge_status.name}),
       .reads_everything = true,
       .writes_if_configured = {{.key = "client_publish", .writes = {t::operator_input.name}}}},
      // The logger: the recorder reads every topic; the replayer publishes
      // what it replays.
      {.role = "recorder",
       .writes = service_writes({t::recorder_status.name}),
       .reads = {t::recorder_command.name},
       .reads_everything = true},
      {.role = "replayer",
       .writes = service_writes({t::replay_status.name}),
       .reads = {t::replay_command.name},
       .writes_recorded_topics = true},
      // chassis-launch: its host's LauncherStatus, and the others' for
      // their clock offsets; a controlled shutdown e-stops the vehicle and
      // waits for the wheels to rest.
      {.role = "launcher",
       .writes = {t::launcher_status.name, t::diagnostics.name, t::estop.name},
       .reads = {t::launcher_status.name, t::wheel_state.name}},
      // chassis-experiment follows a simulated run's progress (it is no
      // deployment service: give it an identity with `chassis-security add
      // --role experiment`).
      {.role = "experiment", .reads = {t::true_pose.name, t::body_setpoint.name, t::operator_input.name}},
      // chassis-status: reads only.
      {.role = "status",
       .reads = {t::service_status.name, t::launcher_status.name, t::loop_stats.name, t::diagnostics.name,
                 t::estop.name, t::bridge_status.name}},
  };
  return r;
}

}  // namespace

std::span<const Row> table() { return rows(); }

const Row* find(std::string_view role) {
  for (const auto& r : rows()) {
    if (r.role == role) return &r;
  }
  return nullptr;
}

std::string role_of(std::string_view executable, std::span<const std::string> command) {
  const std::string name = std::filesystem::path(executable).filename().string();
  std::string role = name;
  if (name == "logger") {
    role = command.empty() ? "" : command.front() == "record" ? "recorder" : command.front() == "replay" ? "replayer" : "";
  } else if (name == "chassis-launch") {
    role = "launcher";
  } else if (name == "chassis-status") {
    role = "status";
  }
  return find(role) != nullptr ? role : std::string();
}

bool matches(std::span<const std::string_view> patterns, std::string_view topic) {
  const std::string name(topic);
  return std::any_of(patterns.begin(), patterns.end(),
                     [&](std::string_view p) { return fnmatch(std::string(p).c_str(), name.c_str(), 0) == 0; });
}

}  // namespace chassis::endpoints
