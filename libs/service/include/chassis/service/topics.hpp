// The topics of docs/architecture.md §3: one name and one QoS profile each, in one place.
//
// Staleness is judged by each consumer on CLOCK_MONOTONIC against its own
// configured timeout, not by DDS deadlines: a DDS deadline must be offered by
// every writer (a replayed recording, a test tool) no looser than any reader
// requests, or the endpoints silently do not match.
#pragma once

#include <functional>
#include <string_view>

#include "chassis/dds/dds.hpp"
#include "chassis/msg/types.hpp"
#include "chassis/service/validate.hpp"

namespace chassis::topics {

template <class T>
struct Topic {
  std::string_view name;
  dds::Qos qos;
};

// Operator and motion chain: commands, reliable keep-last.
inline const Topic<msg::OperatorInput> operator_input{"chassis/operator_input", dds::Qos::setpoint()};
inline const Topic<msg::BodySetpoint> body_setpoint{"chassis/body_setpoint", dds::Qos::setpoint()};
inline const Topic<msg::WheelTargets> wheel_targets{"chassis/wheel_targets", dds::Qos::setpoint()};
inline const Topic<msg::MotorCommands> motor_commands{"chassis/motor_commands", dds::Qos::setpoint()};
// High-rate state: only the newest sample matters.
inline const Topic<msg::WheelState> wheel_state{"chassis/wheel_state", dds::Qos::state()};
// IMU driver (or sim) -> fuzzy_pid's yaw-rate channel: high-rate state, newest wins.
inline const Topic<msg::ImuState> imu{"chassis/imu", dds::Qos::state()};
inline const Topic<msg::Odometry> odometry{"chassis/odometry", dds::Qos::state()};
inline const Topic<msg::ControllerState> controller_state{"chassis/controller_state", dds::Qos::state()};
inline const Topic<msg::LoopStats> loop_stats{"chassis/loop_stats", dds::Qos::state()};
// The simulator's ground truth, for evaluation only: nothing in the control
// chain may read it.
inline const Topic<msg::Odometry> true_pose{"sim/true_pose", dds::Qos::state()};
// Health and safety. Several writers latch e-stop state; a reader keeps each
// writer's latest sample (see EStopMonitor).
inline const Topic<msg::Diagnostic> diagnostics{"chassis/diagnostics", dds::Qos::events()};
inline const Topic<msg::EStop> estop{"chassis/estop", dds::Qos::latched().with_depth(16)};
// Each process and each launcher latch their latest health report, renewed
// about once a second: a late joiner sees every live one at once. A reader
// taking many writers' reports should deepen its history (with_depth), or a
// burst overwrites reports before they are taken. tools/status reads them;
// the logger does not replay them.
inline const Topic<msg::ServiceStatus> service_status{"chassis/health/service", dds::Qos::latched()};
inline const Topic<msg::LauncherStatus> launcher_status{"chassis/health/launcher", dds::Qos::latched()};
// The Foxglove bridge's clients, channels and drop counts (services/bridge).
inline const Topic<msg::BridgeStatus> bridge_status{"chassis/health/bridge", dds::Qos::latched()};
// The logger's remote control (services/logger). Commands must all arrive;
// each recorder and replayer latches its own status for late joiners.
inline const Topic<msg::RecorderCommand> recorder_command{"chassis/recorder/command", dds::Qos::events()};
inline const Topic<msg::RecorderStatus> recorder_status{"chassis/recorder/status", dds::Qos::latched().with_depth(16)};
inline const Topic<msg::ReplayCommand> replay_command{"chassis/replay/command", dds::Qos::events()};
inline const Topic<msg::ReplayStatus> replay_status{"chassis/replay/status", dds::Qos::latched().with_depth(16)};

template <class T>
dds::Writer<T> writer(const dds::Participant& p, const Topic<T>& t, dds::WriterEvents events = {}) {
  return dds::Writer<T>(p, t.name, t.qos, std::move(events));
}

template <class T>
dds::Reader<T> reader(const dds::Participant& p, const Topic<T>& t, typename dds::Reader<T>::Callback cb = {},
                      dds::ReaderEvents events = {}) {
  return dds::Reader<T>(p, t.name, t.qos, std::move(cb), std::move(events));
}

// A reader that runs the type's rule (validate.hpp) on every sample at the
// door: valid samples go to `on_sample`, each refused one to `on_refused`
// (diagnose it) and nowhere else — it counts as no sample. Both run on the
// DDS listener thread.
template <class T>
dds::Reader<T> checked_reader(const dds::Participant& p, const Topic<T>& t, const service::InputLimits& limits,
                              typename dds::Reader<T>::Callback on_sample,
                              std::function<void(const service::Refusal&)> on_refused, dds::ReaderEvents events = {}) {
  return dds::Reader<T>(
      p, t.name, t.qos,
      [limits, on_sample = std::move(on_sample), on_refused = std::move(on_refused)](const T& m,
                                                                                    const dds::SampleInfo& info) {
        if (auto why = service::check(m, limits)) {
          if (on_refused) on_refused(*why);
          return;
        }
        on_sample(m, info);
      },
      std::move(events));
}

}  // namespace chassis::topics
