#include "gateway.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "chassis/core/units.hpp"

namespace chassis::can_gateway {
namespace {

using canopen::DriveCommand;
using canopen::LinkPhase;

// Supervision (timeouts, SDO, heartbeats) runs at least this often.
constexpr std::int64_t kPollNs = 2'000'000;
// A WheelState waits for the TPDOs of the last SYNC at most this part of a period.
constexpr double kWheelStateWait = 0.8;
constexpr std::int64_t kStatsEveryNs = 10 * units::kNsPerS;
// Frame-driven events and link reports: at most one a second each.
constexpr std::int64_t kEventRepeatNs = units::kNsPerS;

Event event(EventKind k) {
  Event e;
  e.kind = k;
  return e;
}

}  // namespace

// The Outputs& constructor: every event narrated at once, on this thread.
class Gateway::DirectSink final : public EventSink {
 public:
  DirectSink(const Gateway& g, Outputs& out) : narrator_(g.config_, g.links_, g.bus_.name()), out_(out) {}
  void event(const Event& e) override { narrator_.narrate(e, out_); }
  void wheel_state(const msg::WheelState& s) override {
    msg::WheelState copy = s;
    out_.wheel_state(copy);
  }

 private:
  Narrator narrator_;
  Outputs& out_;
};

Gateway::Gateway(GatewayConfig config, can::Bus& bus, EventSink& sink)
    : config_(std::move(config)), bus_(bus), sink_(&sink), control_period_ns_(units::ms_to_ns(1000.0 / config_.rate_hz)) {
  make_links();
}

Gateway::Gateway(GatewayConfig config, can::Bus& bus, Outputs& out)
    : config_(std::move(config)), bus_(bus), sink_(nullptr), control_period_ns_(units::ms_to_ns(1000.0 / config_.rate_hz)) {
  make_links();
  direct_ = std::make_unique<DirectSink>(*this, out);
  sink_ = direct_.get();
}

void Gateway::make_links() {
  link_of_cob_.fill(-1);
  for (const auto& d : config_.drives) {
    links_.push_back(std::make_unique<canopen::DriveLink>(d, config_.sync_period_ns, control_period_ns_));
    const int index = static_cast<int>(links_.size() - 1);
    // Every function code of the node id, so that frames the profile does
    // not describe are counted per drive, plus its absolute COB-IDs.
    for (std::uint32_t fc = 1; fc < 16; ++fc) link_of_cob_[fc << 7 | d.node] = index;
    for (const auto id : links_.back()->rx_cob_ids()) link_of_cob_[id & 0x7FF] = index;
  }
  next_link_report_ns_.resize(links_.size());
  // Everything tick() fills, sized once: a start-up's worth of frames per drive.
  out_frames_.reserve(64 * links_.size() + 16);
}

Gateway::~Gateway() = default;

bool Gateway::due(EventKind k, std::int64_t now_ns) {
  auto& next = next_event_ns_[static_cast<std::size_t>(k)];
  if (now_ns < next) return false;
  next = now_ns + kEventRepeatNs;
  return true;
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
  emit(event(EventKind::Startup));
}

void Gateway::command(const msg::MotorCommands& c, std::int64_t received_ns) {
  auto refuse = [&](Event e) {
    ++commands_refused_;
    emit(e);
  };
  if (c.mode != msg::CommandMode::Speed && c.mode != msg::CommandMode::Throttle) {
    auto e = event(EventKind::CommandModeUnknown);
    e.value = static_cast<int>(c.mode);
    refuse(e);
    return;
  }
  const bool speed = c.mode == msg::CommandMode::Speed;
  for (std::size_t w = 0; w < 4; ++w) {
    const double v = speed ? c.speed_radps[w] : c.throttle_pct[w];
    if (!std::isfinite(v) || (!speed && std::abs(v) > 100.0)) {
      auto e = event(std::isfinite(v) ? EventKind::CommandOutOfRange : EventKind::CommandNotFinite);
      e.wheel = static_cast<std::uint8_t>(w);
      e.value = v;
      e.flag = speed;
      refuse(e);
      return;
    }
  }
  if (!speed) {
    for (std::size_t i = 0; i < links_.size(); ++i) {
      if (!links_[i]->accepts_throttle()) {
        auto e = event(EventKind::ThrottleUnsupported);
        e.link = static_cast<std::int8_t>(i);
        refuse(e);
        return;
      }
    }
  }
  if (have_cmd_ && stale_reported_) emit(event(EventKind::CommandsResumed));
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

void Gateway::external_stop(bool engaged, std::string_view reason) {
  if (engaged == external_stop_) return;
  external_stop_ = engaged;
  external_reason_.assign(reason);
  auto e = event(EventKind::ExternalStop);
  e.flag = engaged;
  e.text.assign(external_reason_.view());
  emit(e);
}

void Gateway::reset(std::int64_t now_ns) {
  if (state_ == State::Running && start_latched_) {
    // The start latch: released, and the restart interlock still wants a zero command.
    start_latched_ = false;
    armed_ = false;
    emit(event(EventKind::StartReleased));
    return;
  }
  if (state_ != State::Faulted) {
    auto e = event(EventKind::ResetNothing);
    e.state = state_;
    emit(e);
    return;
  }
  if (bus_off_) {
    emit(event(EventKind::ResetRefusedBusOff));
    return;
  }
  auto e = event(EventKind::ResetRequested);
  for (std::size_t i = 0; i < links_.size(); ++i) {
    if (links_[i]->failed()) {
      e.count |= std::uint64_t{1} << i;
      links_[i]->recover(now_ns);
    }
  }
  state_ = State::Starting;
  recovering_ = true;
  armed_ = false;
  emit(e);
}

// Latches Faulted: every drive stopped and the e-stop engaged (by the
// narrator) until an explicit reset. `reason` is kept for fault_reason().
void Gateway::fault(Event e, std::string reason) {
  e.state = state_;  // Faulted already: a further fault, reported but not latched again
  e.text.assign(reason);
  emit(e);
  if (state_ == State::Faulted) return;
  state_ = State::Faulted;
  fault_reason_ = std::move(reason);
  recovering_ = false;
  armed_ = false;
}

void Gateway::on_error_frame(const can::Frame& f, std::int64_t now_ns) {
  const auto e = can::decode_error_frame(f, false);  // the narrator describes it
  if (e.bus_off) {
    bus_off_ = true;
    bus_state_ = can::BusState::BusOff;
    auto ev = event(EventKind::BusOff);
    ev.frame = f;
    fault(ev, "CAN bus-off on " + bus_.name() + ": " + can::decode_error_frame(f).description);
    return;
  }
  if (e.restarted) {
    bus_off_ = false;
    bus_state_ = can::BusState::ErrorActive;
    emit(event(EventKind::CanRestarted));
    return;
  }
  if (e.state && *e.state != bus_state_) {
    bus_state_ = *e.state;
    auto ev = event(EventKind::CanErrorState);
    ev.frame = f;
    emit(ev);
    return;
  }
  if (due(EventKind::CanError, now_ns)) {
    auto ev = event(EventKind::CanError);
    ev.frame = f;
    emit(ev);
  }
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
      auto e = event(EventKind::CanRestarted);
      e.flag = true;
      emit(e);
    }
    const int index = f.extended || f.id > can::kMaxStandardId ? -1 : link_of_cob_[f.id];
    if (index >= 0) {
      links_[static_cast<std::size_t>(index)]->on_frame(f, now_ns);
      continue;
    }
    EventKind kind = EventKind::UnknownFrame;
    if (!f.extended && f.id == canopen::cob::kNmt) {
      kind = EventKind::ForeignNmt;
    } else if (!f.extended && f.id == canopen::cob::kSync) {
      kind = EventKind::ForeignSync;
    } else {
      ++frames_unknown_;
    }
    if (due(kind, now_ns)) {
      auto e = event(kind);
      e.frame = f;
      e.count = frames_unknown_;
      emit(e);
    }
  }
}

bool Gateway::command_stale(std::int64_t now_ns) const {
  return have_cmd_ && now_ns - cmd_ns_ > config_.command_timeout_ns;
}

std::string Gateway::holding_reason() const {
  if (state_ == State::Faulted) return "faulted: " + fault_reason_;
  if (state_ == State::Starting) return recovering_ ? "recovering after a reset" : "starting";
  if (start_latched_) return "started: waiting for an operator reset";
  if (bus_off_) return "bus-off";
  if (external_stop_) return "e-stop: " + std::string(external_reason_.view());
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
  if (state_ == State::Starting || start_latched_) return d;  // Hold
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
  send(out_frames_, now_ns);
  out_frames_.clear();
}

void Gateway::send(const std::vector<can::Frame>& frames, std::int64_t now_ns) {
  for (const auto& f : frames) {
    if (bus_.send(f) == can::SendResult::Failed) {
      ++tx_failed_;
      if (due(EventKind::TxFailed, now_ns)) {
        auto e = event(EventKind::TxFailed);
        e.count = tx_failed_;
        e.text.assign(bus_.last_error());
        emit(e);
      }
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

void Gateway::publish_wheel_state() {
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
  sink_->wheel_state(s);
}

// Start-up done or failed; a drive failing while running.
void Gateway::advance_state() {
  if (state_ == State::Starting) {
    const bool done = std::all_of(links_.begin(), links_.end(), [](const auto& l) { return l->running() || l->failed(); });
    if (!done) return;
    std::string failures;
    for (const auto& l : links_) {
      if (l->failed()) failures += (failures.empty() ? "" : "; ") + l->failure();
    }
    if (!failures.empty()) {
      fault(event(recovering_ ? EventKind::ResetFailed : EventKind::StartupFailed),
            (recovering_ ? "recovery failed: " : "start-up failed: ") + failures);
      return;
    }
    state_ = State::Running;
    armed_ = false;
    if (recovering_) {
      auto e = event(EventKind::ResetDone);
      e.text.assign(fault_reason_);
      emit(e);
      fault_reason_.clear();
      recovering_ = false;
    } else {
      emit(event(EventKind::StartupDone));
      if (config_.latch_at_start) {
        start_latched_ = true;
        emit(event(EventKind::StartLatched));
      }
    }
  } else if (state_ == State::Running) {
    for (std::size_t i = 0; i < links_.size(); ++i) {
      if (links_[i]->failed()) {
        auto e = event(EventKind::DriveFailed);
        e.link = static_cast<std::int8_t>(i);
        e.failure = links_[i]->failure_kind();
        fault(e, links_[i]->failure());
        break;
      }
    }
  }
}

// Stale commands stop the drives; stopping conditions close the restart interlock.
void Gateway::supervise_commands(std::int64_t now_ns) {
  if (command_stale(now_ns) && !stale_reported_) {
    stale_reported_ = true;
    auto e = event(EventKind::CommandsStale);
    e.value = units::ns_to_ms(now_ns - cmd_ns_);
    e.value2 = units::ns_to_ms(config_.command_timeout_ns);
    emit(e);
  }
  if (state_ != State::Running || bus_off_ || external_stop_ || stale_reported_ || (have_cmd_ && cmd_.quick_stop)) armed_ = false;
}

// RPDOs: a new command at once (but not faster than min_tx_interval), else refreshed every period.
void Gateway::send_rpdos(std::int64_t now_ns) {
  const double interval = static_cast<double>(config_.min_tx_interval_ns());
  tx_tokens_ = std::min(2.0, tx_tokens_ + static_cast<double>(now_ns - tokens_ns_) / interval);
  tokens_ns_ = now_ns;
  if (tx_tokens_ >= 1.0 && (cmd_fresh_ || now_ns >= refresh_due_ns_)) {
    tx_tokens_ -= 1.0;
    send_commands(now_ns, !cmd_fresh_);
  }
}

// SYNC after the commands, so synchronous drives act on this cycle's; our own heartbeat.
void Gateway::send_bus_services(std::int64_t now_ns) {
  if (sync_.enabled() && sync_.due(now_ns)) {
    out_frames_.push_back(canopen::make_sync());
    last_sync_ns_ = now_ns;
    wheel_state_due_ = true;
  }
  if (heartbeat_.enabled() && heartbeat_.due(now_ns)) {
    out_frames_.push_back(canopen::make_heartbeat(config_.master_node, canopen::NmtState::Operational));
  }
}

// WheelState: with SYNC, once every drive's TPDOs for it are in (or at most
// most of a period after it); without, on its own period.
void Gateway::wheel_state_due(std::int64_t now_ns) {
  if (sync_.enabled()) {
    if (!wheel_state_due_) return;
    const bool complete = std::all_of(links_.begin(), links_.end(),
                                      [&](const auto& l) { return !l->running() || l->synced_since(last_sync_ns_); });
    if (complete || now_ns - last_sync_ns_ >= static_cast<std::int64_t>(kWheelStateWait * static_cast<double>(config_.sync_period_ns))) {
      publish_wheel_state();
      wheel_state_due_ = false;
    }
  } else if (wheel_state_.due(now_ns)) {
    publish_wheel_state();
  }
}

// The drives' problems (each at most once a second) and the statistics.
void Gateway::report(std::int64_t now_ns) {
  for (std::size_t i = 0; i < links_.size(); ++i) {
    links_[i]->drain_reports([&](const canopen::LinkReport& r) {
      auto& next = next_link_report_ns_[i][static_cast<std::size_t>(r.kind)];
      if (now_ns < next) return;  // the count in the next one says how many
      next = now_ns + kEventRepeatNs;
      auto e = event(EventKind::LinkProblem);
      e.link = static_cast<std::int8_t>(i);
      e.report = r;
      emit(e);
    });
  }
  if (now_ns < next_report_ns_) return;
  next_report_ns_ = now_ns + kStatsEveryNs;
  auto e = event(EventKind::Stats);
  e.stats = bus_.stats();
  for (const auto& l : links_) {
    e.bad_frames += l->counters().bad_frames;
    e.out_of_range += l->counters().out_of_range;
  }
  e.count = frames_unknown_;
  e.commands_refused = commands_refused_;
  e.state = state_;
  emit(e);
}

// The earliest of the RPDO deadline, SYNC, heartbeat, WheelState, supervision.
std::int64_t Gateway::next_deadline(std::int64_t now_ns) const {
  const double interval = static_cast<double>(config_.min_tx_interval_ns());
  std::int64_t next = now_ns + kPollNs;
  const std::int64_t token_at = now_ns + static_cast<std::int64_t>(std::max(0.0, 1.0 - tx_tokens_) * interval);
  next = std::min(next, cmd_fresh_ ? token_at : std::max(refresh_due_ns_, token_at));
  if (sync_.enabled()) next = std::min(next, sync_.next_ns());
  if (heartbeat_.enabled()) next = std::min(next, heartbeat_.next_ns());
  if (!sync_.enabled()) next = std::min(next, wheel_state_.next_ns());
  return std::max(next, now_ns);
}

std::int64_t Gateway::tick(std::int64_t now_ns) {
  out_frames_.clear();
  for (auto& l : links_) l->poll(now_ns, out_frames_);
  advance_state();
  supervise_commands(now_ns);
  send_rpdos(now_ns);
  send_bus_services(now_ns);
  send(out_frames_, now_ns);
  wheel_state_due(now_ns);
  report(now_ns);
  return next_deadline(now_ns);
}

}  // namespace chassis::can_gateway
