#include "gateway.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>

#include "chassis/core/format.hpp"
#include "chassis/core/units.hpp"

namespace chassis::can_gateway {
namespace {

using canopen::DriveCommand;
using canopen::LinkPhase;
using msg::DiagnosticLevel;

using units::ms_to_ns;

// Supervision (timeouts, SDO, heartbeats) runs at least this often.
constexpr std::int64_t kPollNs = 2'000'000;
// A WheelState waits for the TPDOs of the last SYNC at most this part of a period.
constexpr double kWheelStateWait = 0.8;
constexpr std::int64_t kStatsEveryNs = 10'000'000'000;

}  // namespace

std::string_view to_string(State s) {
  switch (s) {
    case State::Starting: return "starting";
    case State::Running: return "running";
    case State::Faulted: return "faulted";
  }
  return "?";
}

GatewayConfig load_config(const config::Node& root,
                          const std::function<std::filesystem::path(const std::string&)>& resolve) {
  GatewayConfig c;
  c.bus = root.get<std::string>("bus");
  c.bitrate_bps = root.get_or<double>("bitrate_bps", 500'000, config::in_range(10'000.0, 1'000'000.0));
  c.max_bus_load = root.get_or<double>("max_bus_load_pct", 70, config::in_range(1.0, 100.0)) / 100.0;
  const config::Node rate = root.at("rate_hz");
  c.rate_hz = root.get<double>("rate_hz", config::in_range(1.0, 1000.0));
  c.sync_period_ns = ms_to_ns(root.get_or<double>("sync_period_ms", 1000.0 / c.rate_hz, config::non_negative));
  c.command_timeout_ns = ms_to_ns(root.get_or<double>("command_timeout_ms", 100, config::positive));
  c.rearm_speed_radps = root.get_or<double>("rearm_speed_radps", 0.05, config::non_negative);
  c.priority = root.get_or<int>("priority", 0, config::in_range(0, 99));
  if (auto m = root.child("master_heartbeat")) {
    c.master_node = m->get<canopen::NodeId>("node_id", config::in_range<canopen::NodeId>(1, canopen::kMaxNodeId));
    c.master_heartbeat_ns = ms_to_ns(m->get<double>("period_ms", config::positive));
  }
  c.timeout_scale = root.get_or<double>("timeout_scale", 1.0, config::in_range(1.0, 20.0));
  const config::Node drives = root.at("drives");
  c.drives = canopen::load_drives_file(resolve(drives.as<std::string>()));
  if (c.timeout_scale != 1.0) {
    // One scaled copy per profile, shared by the drives that use it.
    std::map<const canopen::DriveProfile*, std::shared_ptr<const canopen::DriveProfile>> scaled;
    auto scale = [&](std::int64_t& ns) { ns = static_cast<std::int64_t>(static_cast<double>(ns) * c.timeout_scale); };
    for (auto& d : c.drives) {
      auto& s = scaled[d.profile.get()];
      if (!s) {
        auto p = std::make_shared<canopen::DriveProfile>(*d.profile);
        scale(p->heartbeat_timeout_ns);
        scale(p->sdo_timeout_ns);
        scale(p->boot_timeout_ns);
        scale(p->enable_timeout_ns);
        scale(p->drive_watchdog_ns);
        for (auto& t : p->tpdos) {
          if (t.timeout_ns == 0) {
            // DriveLink's default, three periods, made explicit so it scales too.
            const std::int64_t control = ms_to_ns(1000.0 / c.rate_hz);
            const std::int64_t period = t.transmission == canopen::Transmission::Sync ? c.sync_period_ns * t.sync_every : t.period_ns;
            t.timeout_ns = 3 * std::max(period, control);
          }
          scale(t.timeout_ns);
        }
        s = p;
      }
      d.profile = s;
    }
  }

  const std::int64_t period_ns = ms_to_ns(1000.0 / c.rate_hz);
  if (c.command_timeout_ns < 2 * period_ns) {
    root.at("command_timeout_ms").fail("must be at least two control periods (" + format("%.1f", 2000.0 / c.rate_hz) +
                                       " ms at rate_hz " + format("%g", c.rate_hz) + "), or every jitter is a stale command");
  }
  for (const auto& d : c.drives) {
    const auto& p = *d.profile;
    for (const auto& t : p.tpdos) {
      if (t.transmission == canopen::Transmission::Sync && c.sync_period_ns == 0) {
        (root.has("sync_period_ms") ? root.at("sync_period_ms") : root)
            .fail("profile '" + p.name + "' (" + p.source + ") sends TPDO '" + t.name +
                  "' on SYNC: it needs a sync_period_ms > 0");
      }
    }
    if (p.drive_watchdog_ns > 0 && p.drive_watchdog_ns < 3 * period_ns) {
      rate.fail("the drives' own watchdog (drive_watchdog_ms " + format("%.0f", 1e-6 * static_cast<double>(p.drive_watchdog_ns)) +
                " in profile '" + p.name + "') trips after less than three control periods at this rate; raise rate_hz or the watchdog");
    }
  }
  if (c.master_node != 0) {
    for (const auto& d : c.drives) {
      if (d.node == c.master_node) root.at("master_heartbeat").at("node_id").fail("node id " + std::to_string(c.master_node) + " is drive '" + d.name + "'");
    }
  }
  const auto load = bus_load(c);
  if (load.load > c.max_bus_load) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "this configuration would load the bus to %.1f %%, %.1f points over the %.0f %% limit; ",
                  100 * load.load, 100 * (load.load - c.max_bus_load), 100 * c.max_bus_load);
    rate.fail(std::string(buf) + load.describe(3) +
              ". Lower rate_hz, raise bitrate_bps (if the bus runs faster), send TPDOs less often in the profile, "
              "or raise max_bus_load_pct");
  }
  return c;
}

std::vector<canopen::FrameStream> frame_streams(const GatewayConfig& c) {
  std::vector<canopen::FrameStream> s;
  const double sync_hz = c.sync_period_ns > 0 ? 1e9 / static_cast<double>(c.sync_period_ns) : 0.0;
  const double rpdo_hz = 1e9 / static_cast<double>(c.min_tx_interval_ns());
  char id[16];
  for (const auto& d : c.drives) {
    for (const auto& p : d.profile->rpdos) {
      std::snprintf(id, sizeof id, "0x%03X", p.cob_id.resolve(d.node));
      s.push_back({d.name + " " + p.name + " " + id, p.dlc, false, rpdo_hz});
    }
    for (const auto& p : d.profile->tpdos) {
      std::snprintf(id, sizeof id, "0x%03X", p.cob_id.resolve(d.node));
      s.push_back({d.name + " " + p.name + " " + id, p.dlc, false, p.rate_hz(sync_hz, c.rate_hz, false)});
    }
    s.push_back({d.name + " heartbeat", 1, false, 1e9 / static_cast<double>(d.profile->heartbeat_period_ns)});
  }
  if (sync_hz > 0) s.push_back({"SYNC 0x080", 0, false, sync_hz});
  if (c.master_heartbeat_ns > 0) s.push_back({"master heartbeat", 1, false, 1e9 / static_cast<double>(c.master_heartbeat_ns)});
  return s;
}

canopen::BusLoad bus_load(const GatewayConfig& c) { return canopen::estimate_bus_load(frame_streams(c), c.bitrate_bps); }

Gateway::Gateway(GatewayConfig config, can::Bus& bus, Outputs& out)
    : config_(std::move(config)), bus_(bus), out_(out), control_period_ns_(ms_to_ns(1000.0 / config_.rate_hz)) {
  link_of_cob_.fill(-1);
  for (const auto& d : config_.drives) {
    links_.push_back(std::make_unique<canopen::DriveLink>(d, config_.sync_period_ns, control_period_ns_));
    const int index = static_cast<int>(links_.size() - 1);
    // Every function code of the node id, so that frames the profile does
    // not describe are counted per drive, plus its absolute COB-IDs.
    for (std::uint32_t fc = 1; fc < 16; ++fc) link_of_cob_[fc << 7 | d.node] = index;
    for (const auto id : links_.back()->rx_cob_ids()) link_of_cob_[id & 0x7FF] = index;
  }
}

void Gateway::start(std::int64_t now_ns) {
  std::vector<can::Filter> filters;
  for (const auto& l : links_) {
    for (const auto& f : l->filters()) filters.push_back(f);
  }
  filters.push_back(can::Filter::exact(canopen::cob::kNmt));   // another NMT master would be a problem worth knowing
  filters.push_back(can::Filter::exact(canopen::cob::kSync));  // so would another SYNC producer
  bus_.set_filters(filters);
  bus_.set_error_reporting(true);
  state_ = State::Starting;
  recovering_ = false;
  for (auto& l : links_) l->start(now_ns);
  if (config_.sync_period_ns > 0) sync_ = canopen::PeriodicSchedule(config_.sync_period_ns, now_ns);
  if (config_.master_heartbeat_ns > 0) heartbeat_ = canopen::PeriodicSchedule(config_.master_heartbeat_ns, now_ns);
  wheel_state_ = canopen::PeriodicSchedule(control_period_ns_, now_ns + control_period_ns_);
  next_report_ns_ = now_ns + kStatsEveryNs;
  out_.diagnostic(DiagnosticLevel::Info, "startup", 0,
                  "starting " + std::to_string(links_.size()) + " drives on " + bus_.name() + "; " + bus_load(config_).describe(2));
}

void Gateway::command(const msg::MotorCommands& c, std::int64_t received_ns) {
  auto refuse = [&](const std::string& key, const std::string& why) {
    ++commands_refused_;
    out_.diagnostic(DiagnosticLevel::Error, key, 0, "MotorCommands refused, the last valid one stays until it is stale: " + why);
  };
  if (c.mode != msg::CommandMode::Speed && c.mode != msg::CommandMode::Throttle) {
    refuse("motor_commands.mode", "unknown command mode " + std::to_string(static_cast<int>(c.mode)));
    return;
  }
  const bool speed = c.mode == msg::CommandMode::Speed;
  for (std::size_t w = 0; w < 4; ++w) {
    const double v = speed ? c.speed_radps[w] : c.throttle_pct[w];
    if (!std::isfinite(v)) {
      refuse("motor_commands.not_finite", std::string(speed ? "speed_radps[" : "throttle_pct[") + std::to_string(w) + "] is " + format("%g", v));
      return;
    }
    if (!speed && std::abs(v) > 100.0) {
      refuse("motor_commands.range", "throttle_pct[" + std::to_string(w) + "] = " + format("%g", v) + " is outside [-100, 100]");
      return;
    }
  }
  if (!speed) {
    for (const auto& l : links_) {
      if (!l->accepts_throttle()) {
        refuse("motor_commands.throttle_unsupported", l->label() + ": profile '" + l->config().profile->name +
                                                          "' has no throttle and no full_scale_rpm to convert one");
        return;
      }
    }
  }
  if (have_cmd_ && stale_reported_) {
    out_.diagnostic(DiagnosticLevel::Info, "motor_commands.resumed", 0, "MotorCommands arrive again");
  }
  stale_reported_ = false;
  cmd_ = c;
  cmd_ns_ = received_ns;
  have_cmd_ = true;
  cmd_fresh_ = true;
  // The restart interlock opens only on a command that would not move the vehicle.
  bool zero = !c.enable;
  if (!zero) {
    zero = true;
    for (std::size_t w = 0; w < 4; ++w) {
      zero = zero && (speed ? std::abs(c.speed_radps[w]) <= config_.rearm_speed_radps : std::abs(c.throttle_pct[w]) <= 1.0);
    }
  }
  if (zero && !c.quick_stop) armed_ = true;
}

void Gateway::external_stop(bool engaged, const std::string& reason) {
  if (engaged == external_stop_) return;
  external_stop_ = engaged;
  external_reason_ = reason;
  out_.diagnostic(engaged ? DiagnosticLevel::Warn : DiagnosticLevel::Info, "estop", 0,
                  engaged ? "e-stop engaged (" + reason + "): every drive quick-stops"
                          : "e-stop released: the drives follow commands again once a zero command arrives");
}

void Gateway::reset(std::int64_t now_ns) {
  if (state_ != State::Faulted) {
    out_.diagnostic(DiagnosticLevel::Info, "reset", 0, "reset requested; nothing to reset (" + std::string(to_string(state_)) + ")");
    return;
  }
  if (bus_off_) {
    out_.diagnostic(DiagnosticLevel::Error, "reset.refused", 0,
                    "reset refused: the CAN controller on " + bus_.name() + " is still bus-off (restart it: ip link set DEV type can restart, or set restart-ms)");
    return;
  }
  std::string which;
  for (auto& l : links_) {
    if (l->failed()) {
      which += (which.empty() ? "" : ", ") + l->name();
      l->recover(now_ns);
    }
  }
  state_ = State::Starting;
  recovering_ = true;
  armed_ = false;
  out_.diagnostic(DiagnosticLevel::Info, "reset", 0,
                  "reset requested: " + (which.empty() ? std::string("no drive failed; re-arming") : "recovering " + which));
}

void Gateway::fault(const std::string& key, const std::string& reason, DiagnosticLevel level) {
  out_.diagnostic(level, key, 0, reason + (state_ == State::Faulted ? "" : "; every drive stopped until an explicit reset"));
  if (state_ == State::Faulted) return;
  state_ = State::Faulted;
  fault_reason_ = reason;
  recovering_ = false;
  armed_ = false;
  out_.estop(true, "can_gateway: " + reason);
}

void Gateway::on_error_frame(const can::Frame& f, std::int64_t now_ns) {
  (void)now_ns;
  const auto e = can::decode_error_frame(f);
  if (e.bus_off) {
    bus_off_ = true;
    bus_state_ = can::BusState::BusOff;
    fault("can.bus_off", "CAN bus-off on " + bus_.name() + ": " + e.description, DiagnosticLevel::Error);
    return;
  }
  if (e.restarted) {
    bus_off_ = false;
    bus_state_ = can::BusState::ErrorActive;
    out_.diagnostic(DiagnosticLevel::Warn, "can.restarted", 0, "CAN controller on " + bus_.name() + " restarted after bus-off");
    return;
  }
  if (e.state && *e.state != bus_state_) {
    bus_state_ = *e.state;
    out_.diagnostic(*e.state == can::BusState::ErrorActive ? DiagnosticLevel::Info : DiagnosticLevel::Warn, "can.error_state", 0,
                    "CAN controller on " + bus_.name() + " " + std::string(can::to_string(*e.state)) + ": " + e.description);
    return;
  }
  out_.diagnostic(DiagnosticLevel::Warn, "can.error", 0, "CAN error on " + bus_.name() + ": " + e.description);
}

void Gateway::on_frames(std::span<const can::Frame> frames, std::int64_t now_ns) {
  for (const auto& f : frames) {
    if (f.error) {
      on_error_frame(f, now_ns);
      continue;
    }
    if (bus_off_) {
      // Receiving again: the controller is back on the bus.
      bus_off_ = false;
      bus_state_ = can::BusState::ErrorActive;
      out_.diagnostic(DiagnosticLevel::Warn, "can.restarted", 0, "CAN frames arrive again on " + bus_.name() + " after bus-off");
    }
    const int index = f.extended || f.id > can::kMaxStandardId ? -1 : link_of_cob_[f.id];
    if (index >= 0) {
      links_[static_cast<std::size_t>(index)]->on_frame(f, now_ns);
      continue;
    }
    if (!f.extended && f.id == canopen::cob::kNmt) {
      out_.diagnostic(DiagnosticLevel::Warn, "can.foreign_nmt", 0, "an NMT command from another node: " + can::to_string(f) + " (two NMT masters on one bus?)");
    } else if (!f.extended && f.id == canopen::cob::kSync) {
      out_.diagnostic(DiagnosticLevel::Warn, "can.foreign_sync", 0, "a SYNC from another producer: " + can::to_string(f));
    } else {
      ++frames_unknown_;
      out_.diagnostic(DiagnosticLevel::Warn, "can.frame.unknown", 0,
                      "frame from no configured drive: " + can::to_string(f) + " (" + std::to_string(frames_unknown_) + " so far)");
    }
  }
}

bool Gateway::command_stale(std::int64_t now_ns) const {
  return have_cmd_ && now_ns - cmd_ns_ > config_.command_timeout_ns;
}

std::string Gateway::holding_reason() const {
  if (state_ == State::Faulted) return "faulted: " + fault_reason_;
  if (state_ == State::Starting) return recovering_ ? "recovering after a reset" : "starting";
  if (bus_off_) return "bus-off";
  if (external_stop_) return "e-stop: " + external_reason_;
  if (!have_cmd_) return "no MotorCommands yet";
  if (stale_reported_) return "MotorCommands stale";
  if (cmd_.quick_stop) return "quick stop commanded";
  if (!armed_) return "waiting for a zero command (restart interlock)";
  if (!cmd_.enable) return "disabled by MotorCommands";
  return "";
}

DriveCommand Gateway::drive_command(const canopen::DriveLink& link) const {
  DriveCommand d;
  if (shutting_down_) {
    d.mode = DriveCommand::Mode::QuickStop;
    return d;
  }
  if (state_ == State::Starting) return d;  // Hold
  if (state_ == State::Faulted || bus_off_ || external_stop_ || stale_reported_ || (have_cmd_ && cmd_.quick_stop)) {
    d.mode = DriveCommand::Mode::QuickStop;
    return d;
  }
  if (!have_cmd_ || !armed_) return d;
  const auto& cfg = link.config();
  const auto w = static_cast<std::size_t>(cfg.wheel);
  if (!cmd_.enable) {
    const double standstill = cfg.profile->standstill_rpm * 2 * std::numbers::pi / 60.0;
    d.mode = std::abs(link.telemetry().speed_radps) <= standstill ? DriveCommand::Mode::Disable : DriveCommand::Mode::Hold;
    return d;
  }
  d.mode = DriveCommand::Mode::Run;
  if (cmd_.mode == msg::CommandMode::Speed) {
    d.motor_speed_radps = cfg.motor_from_wheel(cmd_.speed_radps[w]);
  } else {
    d.throttle = cmd_.throttle_pct[w] / 100.0 * cfg.direction;
  }
  return d;
}

void Gateway::shutdown(std::int64_t now_ns) {
  shutting_down_ = true;
  out_frames_.clear();
  send_commands(now_ns, false);
  send(out_frames_);
  out_frames_.clear();
}

void Gateway::send(const std::vector<can::Frame>& frames) {
  for (const auto& f : frames) {
    if (bus_.send(f) == can::SendResult::Failed) {
      ++tx_failed_;
      out_.diagnostic(DiagnosticLevel::Error, "can.tx_failed", 0,
                      "cannot send on " + bus_.name() + ": " + bus_.last_error() + " (" + std::to_string(tx_failed_) + " so far)");
    }
  }
}

void Gateway::send_commands(std::int64_t now_ns, bool refresh) {
  for (auto& l : links_) l->command(drive_command(*l), now_ns, out_frames_);
  last_tx_ns_ = now_ns;
  cmd_fresh_ = false;
  // While commands arrive they set the pace, each sent as it comes; a
  // repetition fills in only when the next one is half a period late, then
  // keeps a grid of its own, so a late loop catches up instead of drifting
  // to a lower rate. (Repeating on the period itself would race the next
  // command and hold it back by min_tx_interval.)
  refresh_due_ns_ = refresh ? refresh_due_ns_ + control_period_ns_ : now_ns + control_period_ns_ + control_period_ns_ / 2;
  if (refresh_due_ns_ <= now_ns - control_period_ns_) refresh_due_ns_ = now_ns + control_period_ns_;
}

void Gateway::publish_wheel_state(std::int64_t now_ns) {
  (void)now_ns;
  msg::WheelState s{};
  for (const auto& l : links_) {
    const auto& cfg = l->config();
    const auto& t = l->telemetry();
    const auto w = static_cast<std::size_t>(cfg.wheel);
    s.speed_radps[w] = cfg.wheel_from_motor(t.speed_radps);
    s.position_rad[w] = cfg.wheel_from_motor(t.position_rad);
    s.current_a[w] = static_cast<float>(t.current_a);
    s.temperature_c[w] = static_cast<float>(t.temperature_c);
    std::uint32_t st = 0;
    if (t.enabled && l->running()) st |= msg::WHEEL_STATUS_ENABLED;
    if (t.fault || l->failed()) st |= msg::WHEEL_STATUS_FAULT;
    if (t.warning || bus_state_ == can::BusState::ErrorPassive || bus_state_ == can::BusState::ErrorWarning) st |= msg::WHEEL_STATUS_WARNING;
    if (t.quick_stop || drive_command(*l).mode == DriveCommand::Mode::QuickStop) st |= msg::WHEEL_STATUS_QUICK_STOP;
    if (t.stale || !l->running()) st |= msg::WHEEL_STATUS_STALE;
    s.status[w] = st;
    s.fault_code[w] = t.fault_code;
  }
  out_.wheel_state(s);
}

void Gateway::report_links() {
  for (auto& l : links_) {
    l->drain_reports([&](const std::string& key, std::uint64_t count, const std::string& message) {
      out_.diagnostic(DiagnosticLevel::Warn, key, static_cast<std::uint32_t>(count), message + " (" + std::to_string(count) + " so far)");
    });
  }
}

std::int64_t Gateway::tick(std::int64_t now_ns) {
  out_frames_.clear();
  for (auto& l : links_) l->poll(now_ns, out_frames_);

  if (state_ == State::Starting) {
    const bool done = std::all_of(links_.begin(), links_.end(), [](const auto& l) { return l->running() || l->failed(); });
    if (done) {
      std::string failures;
      for (const auto& l : links_) {
        if (l->failed()) failures += (failures.empty() ? "" : "; ") + l->failure();
      }
      if (!failures.empty()) {
        fault(recovering_ ? "reset.failed" : "startup.failed", (recovering_ ? "recovery failed: " : "start-up failed: ") + failures,
              DiagnosticLevel::Fatal);
      } else {
        state_ = State::Running;
        armed_ = false;
        if (recovering_) {
          out_.estop(false, "");
          out_.diagnostic(DiagnosticLevel::Info, "reset.done", 0,
                          "every drive operational and enabled again (was: " + fault_reason_ + "); the drives follow commands once a zero command arrives");
          fault_reason_.clear();
          recovering_ = false;
        } else {
          out_.diagnostic(DiagnosticLevel::Info, "startup.done", 0, "every drive operational and enabled");
          out_.started();
        }
      }
    }
  } else if (state_ == State::Running) {
    for (const auto& l : links_) {
      if (l->failed()) {
        fault(l->name() + "." + std::string(canopen::to_string(l->failure_kind())), l->failure(), DiagnosticLevel::Error);
        break;
      }
    }
  }

  // Stopping conditions close the restart interlock.
  if (command_stale(now_ns) && !stale_reported_) {
    stale_reported_ = true;
    out_.diagnostic(DiagnosticLevel::Warn, "motor_commands.stale", 0,
                    "no MotorCommands for " + format("%.0f", 1e-6 * static_cast<double>(now_ns - cmd_ns_)) +
                        " ms (timeout " + format("%.0f", 1e-6 * static_cast<double>(config_.command_timeout_ns)) + " ms): zero and quick stop");
  }
  if (state_ != State::Running || bus_off_ || external_stop_ || stale_reported_ || (have_cmd_ && cmd_.quick_stop)) armed_ = false;

  // RPDOs: a new command at once (but not faster than min_tx_interval), else refreshed every period.
  const double interval = static_cast<double>(config_.min_tx_interval_ns());
  tx_tokens_ = std::min(2.0, tx_tokens_ + static_cast<double>(now_ns - tokens_ns_) / interval);
  tokens_ns_ = now_ns;
  if (tx_tokens_ >= 1.0 && (cmd_fresh_ || now_ns >= refresh_due_ns_)) {
    tx_tokens_ -= 1.0;
    send_commands(now_ns, !cmd_fresh_);
  }

  // SYNC after the commands, so synchronous drives act on this cycle's.
  if (sync_.enabled() && sync_.due(now_ns)) {
    out_frames_.push_back(canopen::make_sync());
    last_sync_ns_ = now_ns;
    wheel_state_due_ = true;
  }
  if (heartbeat_.enabled() && heartbeat_.due(now_ns)) {
    out_frames_.push_back(canopen::make_heartbeat(config_.master_node, canopen::NmtState::Operational));
  }
  send(out_frames_);

  // WheelState: with SYNC, once every drive's TPDOs for it are in (or at
  // most most of a period after it); without, on its own period.
  if (sync_.enabled()) {
    if (wheel_state_due_) {
      const bool complete = std::all_of(links_.begin(), links_.end(),
                                        [&](const auto& l) { return !l->running() || l->synced_since(last_sync_ns_); });
      if (complete || now_ns - last_sync_ns_ >= static_cast<std::int64_t>(kWheelStateWait * static_cast<double>(config_.sync_period_ns))) {
        publish_wheel_state(now_ns);
        wheel_state_due_ = false;
      }
    }
  } else if (wheel_state_.due(now_ns)) {
    publish_wheel_state(now_ns);
  }

  report_links();
  if (now_ns >= next_report_ns_) {
    next_report_ns_ = now_ns + kStatsEveryNs;
    const auto s = bus_.stats();
    std::uint64_t bad = 0, range = 0;
    for (const auto& l : links_) {
      bad += l->counters().bad_frames;
      range += l->counters().out_of_range;
    }
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "%s: tx %llu, rx %llu, error frames %llu, deferred %llu (superseded %llu, dropped %llu), kernel drops %llu; "
                  "bad frames %llu, out of range %llu, unknown %llu, commands refused %llu; %s",
                  bus_.name().c_str(), static_cast<unsigned long long>(s.tx_frames), static_cast<unsigned long long>(s.rx_frames),
                  static_cast<unsigned long long>(s.rx_error_frames), static_cast<unsigned long long>(s.tx_deferred),
                  static_cast<unsigned long long>(s.tx_superseded), static_cast<unsigned long long>(s.tx_dropped),
                  static_cast<unsigned long long>(s.rx_dropped), static_cast<unsigned long long>(bad),
                  static_cast<unsigned long long>(range), static_cast<unsigned long long>(frames_unknown_),
                  static_cast<unsigned long long>(commands_refused_), std::string(to_string(state_)).c_str());
    out_.diagnostic(DiagnosticLevel::Info, "can.stats", 0, buf);
  }

  // Next: the earliest of the RPDO deadline, SYNC, heartbeat, WheelState, supervision.
  std::int64_t next = now_ns + kPollNs;
  const std::int64_t token_at = now_ns + static_cast<std::int64_t>(std::max(0.0, 1.0 - tx_tokens_) * interval);
  next = std::min(next, cmd_fresh_ ? token_at : std::max(refresh_due_ns_, token_at));
  if (sync_.enabled()) next = std::min(next, sync_.next_ns());
  if (heartbeat_.enabled()) next = std::min(next, heartbeat_.next_ns());
  if (!sync_.enabled()) next = std::min(next, wheel_state_.next_ns());
  return std::max(next, now_ns);
}

}  // namespace chassis::can_gateway
