#include "events.hpp"

#include <cstdio>

#include "chassis/can/error_frame.hpp"
#include "chassis/core/format.hpp"

namespace chassis::can_gateway {

using msg::DiagnosticLevel;

std::string_view to_string(State s) {
  switch (s) {
    case State::Starting: return "starting";
    case State::Running: return "running";
    case State::Faulted: return "faulted";
  }
  return "?";
}

Narrator::Narrator(const GatewayConfig& config, const std::vector<std::unique_ptr<canopen::DriveLink>>& links,
                   std::string bus_name)
    : config_(config), links_(links), bus_name_(std::move(bus_name)) {}

std::string Narrator::link_label(int link) const {
  return link >= 0 && static_cast<std::size_t>(link) < links_.size() ? links_[static_cast<std::size_t>(link)]->label()
                                                                     : "drive ?";
}

void Narrator::narrate(const Event& e, Outputs& out) const {
  auto say = [&](DiagnosticLevel level, const std::string& key, const std::string& text, std::uint32_t code = 0) {
    out.diagnostic(level, key, code, text);
  };
  auto refused = [&](const std::string& key, const std::string& why) {
    say(DiagnosticLevel::Error, key, "MotorCommands refused, the last valid one stays until it is stale: " + why);
  };
  // A fault latches, the first one engages the e-stop (e.state: before it).
  auto fault = [&](DiagnosticLevel level, const std::string& key) {
    const std::string reason(e.text.view());
    const bool first = e.state != State::Faulted;
    say(level, key, reason + (first ? "; every drive stopped until an explicit reset" : ""));
    if (first) out.estop(true, "can_gateway: " + reason);
  };
  const std::string frame = can::to_string(e.frame);
  switch (e.kind) {
    case EventKind::Startup:
      say(DiagnosticLevel::Info, "startup",
          "starting " + std::to_string(links_.size()) + " drives on " + bus_name_ + "; " + bus_load(config_).describe(2));
      break;
    case EventKind::StartupDone:
      say(DiagnosticLevel::Info, "startup.done", "every drive operational and enabled");
      out.started();
      break;
    case EventKind::StartupFailed: fault(DiagnosticLevel::Fatal, "startup.failed"); break;
    case EventKind::ResetFailed: fault(DiagnosticLevel::Fatal, "reset.failed"); break;
    case EventKind::DriveFailed:
      fault(DiagnosticLevel::Error,
            (e.link >= 0 ? links_[static_cast<std::size_t>(e.link)]->name() : std::string("drive")) + "." +
                std::string(canopen::to_string(e.failure)));
      break;
    case EventKind::BusOff: fault(DiagnosticLevel::Error, "can.bus_off"); break;
    case EventKind::StartLatched:
      out.estop(true, "can_gateway started: waiting for an operator reset");
      out.start_latch(true);
      say(DiagnosticLevel::Warn, "latch.start", "started: the drives follow no command until an operator's reset");
      break;
    case EventKind::StartReleased:
      out.estop(false, "");
      out.start_latch(false);
      say(DiagnosticLevel::Info, "latch.released",
          "operator reset: the drives follow commands once a zero command arrives");
      break;
    case EventKind::ResetNothing:
      say(DiagnosticLevel::Info, "reset", "reset requested; nothing to reset (" + std::string(to_string(e.state)) + ")");
      break;
    case EventKind::ResetRefusedBusOff:
      say(DiagnosticLevel::Error, "reset.refused",
          "reset refused: the CAN controller on " + bus_name_ +
              " is still bus-off (restart it: ip link set DEV type can restart, or set restart-ms)");
      break;
    case EventKind::ResetRequested: {
      std::string which;
      for (std::size_t i = 0; i < links_.size() && i < 64; ++i) {
        if ((e.count >> i & 1) != 0) which += (which.empty() ? "" : ", ") + links_[i]->name();
      }
      say(DiagnosticLevel::Info, "reset",
          "reset requested: " + (which.empty() ? std::string("no drive failed; re-arming") : "recovering " + which));
      break;
    }
    case EventKind::ResetDone:
      out.estop(false, "");
      say(DiagnosticLevel::Info, "reset.done",
          "every drive operational and enabled again (was: " + std::string(e.text.view()) +
              "); the drives follow commands once a zero command arrives");
      break;
    case EventKind::CommandModeUnknown:
      refused("motor_commands.mode", "unknown command mode " + std::to_string(static_cast<int>(e.value)));
      break;
    case EventKind::CommandNotFinite:
      refused("motor_commands.not_finite", std::string(e.flag ? "speed_radps[" : "throttle_pct[") +
                                               std::to_string(e.wheel) + "] is " + format("%g", e.value));
      break;
    case EventKind::CommandOutOfRange:
      refused("motor_commands.range",
              "throttle_pct[" + std::to_string(e.wheel) + "] = " + format("%g", e.value) + " is outside [-100, 100]");
      break;
    case EventKind::ThrottleUnsupported: {
      const auto& l = *links_.at(static_cast<std::size_t>(e.link));
      refused("motor_commands.throttle_unsupported",
              l.label() + ": profile '" + l.config().profile->name + "' has no throttle and no full_scale_rpm to convert one");
      break;
    }
    case EventKind::CommandsResumed: say(DiagnosticLevel::Info, "motor_commands.resumed", "MotorCommands arrive again"); break;
    case EventKind::CommandsStale:
      say(DiagnosticLevel::Warn, "motor_commands.stale",
          format("no MotorCommands for %.0f ms (timeout %.0f ms): zero and quick stop", e.value, e.value2));
      break;
    case EventKind::ExternalStop:
      say(e.flag ? DiagnosticLevel::Warn : DiagnosticLevel::Info, "estop",
          e.flag ? "e-stop engaged (" + std::string(e.text.view()) + "): every drive quick-stops"
                 : "e-stop released: the drives follow commands again once a zero command arrives");
      break;
    case EventKind::CanRestarted:
      say(DiagnosticLevel::Warn, "can.restarted",
          e.flag ? "CAN frames arrive again on " + bus_name_ + " after bus-off"
                 : "CAN controller on " + bus_name_ + " restarted after bus-off");
      break;
    case EventKind::CanErrorState: {
      const auto d = can::decode_error_frame(e.frame);
      const auto state = d.state.value_or(can::BusState::ErrorActive);
      say(state == can::BusState::ErrorActive ? DiagnosticLevel::Info : DiagnosticLevel::Warn, "can.error_state",
          "CAN controller on " + bus_name_ + " " + std::string(can::to_string(state)) + ": " + d.description);
      break;
    }
    case EventKind::CanError:
      say(DiagnosticLevel::Warn, "can.error", "CAN error on " + bus_name_ + ": " + can::decode_error_frame(e.frame).description);
      break;
    case EventKind::ForeignNmt:
      say(DiagnosticLevel::Warn, "can.foreign_nmt", "an NMT command from another node: " + frame + " (two NMT masters on one bus?)");
      break;
    case EventKind::ForeignSync: say(DiagnosticLevel::Warn, "can.foreign_sync", "a SYNC from another producer: " + frame); break;
    case EventKind::UnknownFrame:
      say(DiagnosticLevel::Warn, "can.frame.unknown",
          "frame from no configured drive: " + frame + " (" + std::to_string(e.count) + " so far)");
      break;
    case EventKind::TxFailed:
      say(DiagnosticLevel::Error, "can.tx_failed",
          "cannot send on " + bus_name_ + ": " + std::string(e.text.view()) + " (" + std::to_string(e.count) + " so far)");
      break;
    case EventKind::LinkProblem: {
      const auto& l = *links_.at(static_cast<std::size_t>(e.link));
      say(DiagnosticLevel::Warn, l.report_key(e.report),
          l.describe(e.report) + " (" + std::to_string(e.report.count) + " so far)", static_cast<std::uint32_t>(e.report.count));
      break;
    }
    case EventKind::Stats: {
      const auto& s = e.stats;
      char buf[320];
      std::snprintf(buf, sizeof buf,
                    "%s: tx %llu, rx %llu, error frames %llu, deferred %llu (superseded %llu, dropped %llu), kernel drops %llu; "
                    "bad frames %llu, out of range %llu, unknown %llu, commands refused %llu; %s",
                    bus_name_.c_str(), static_cast<unsigned long long>(s.tx_frames), static_cast<unsigned long long>(s.rx_frames),
                    static_cast<unsigned long long>(s.rx_error_frames), static_cast<unsigned long long>(s.tx_deferred),
                    static_cast<unsigned long long>(s.tx_superseded), static_cast<unsigned long long>(s.tx_dropped),
                    static_cast<unsigned long long>(s.rx_dropped), static_cast<unsigned long long>(e.bad_frames),
                    static_cast<unsigned long long>(e.out_of_range), static_cast<unsigned long long>(e.count),
                    static_cast<unsigned long long>(e.commands_refused), std::string(to_string(e.state)).c_str());
      say(DiagnosticLevel::Info, "can.stats", buf);
      break;
    }
  }
}

}  // namespace chassis::can_gateway
