#include "chassis/canopen/drive_link.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace chassis::canopen {
namespace {

std::string ms(std::int64_t ns) { return std::to_string((ns + 500'000) / 1'000'000) + " ms"; }

std::string hex(std::uint32_t v, int width) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%0*X", width, v);
  return buf;
}

// A TPDO is stale after three of its periods without one (or the profile's own timeout).
constexpr std::int64_t kStalePeriods = 3;
// Position is integrated from speed only across gaps shorter than this.
constexpr std::int64_t kMaxIntegrationGapNs = 200'000'000;

}  // namespace

std::string_view to_string(ReportKind k) {
  switch (k) {
    case ReportKind::TpdoStale: return "tpdo.stale";
    case ReportKind::FrameExtended: return "frame.extended";
    case ReportKind::HeartbeatMalformed: return "heartbeat.malformed";
    case ReportKind::EmcyMalformed: return "emcy.malformed";
    case ReportKind::Emcy: return "emcy";
    case ReportKind::SdoUnexpected: return "sdo.unexpected";
    case ReportKind::FrameUnexpected: return "frame.unexpected";
    case ReportKind::TpdoRemote: return "tpdo.remote";
    case ReportKind::TpdoDlc: return "tpdo.dlc";
    case ReportKind::TpdoEarly: return "tpdo.early";
    case ReportKind::TpdoRange: return "tpdo.range";
    case ReportKind::CommandClamped: return "command.clamped";
  }
  return "?";
}

std::string_view to_string(LinkPhase p) {
  switch (p) {
    case LinkPhase::Idle: return "idle";
    case LinkPhase::Booting: return "booting";
    case LinkPhase::Configuring: return "configuring";
    case LinkPhase::Starting: return "starting";
    case LinkPhase::Enabling: return "enabling";
    case LinkPhase::Running: return "running";
    case LinkPhase::Failed: return "failed";
  }
  return "?";
}

std::string_view to_string(FailureKind k) {
  switch (k) {
    case FailureKind::None: return "none";
    case FailureKind::Startup: return "start-up failed";
    case FailureKind::DriveFault: return "drive fault";
    case FailureKind::HeartbeatLost: return "heartbeat lost";
    case FailureKind::UnexpectedBoot: return "unexpected boot-up";
    case FailureKind::LeftOperational: return "left operational";
  }
  return "?";
}

DriveLink::DriveLink(DriveConfig config, std::int64_t sync_period_ns, std::int64_t control_period_ns)
    : config_(std::move(config)),
      profile_(*config_.profile),
      sync_period_ns_(sync_period_ns),
      control_period_ns_(control_period_ns),
      heartbeat_(profile_.heartbeat_timeout_ns),
      sdo_(config_.node, profile_.sdo_timeout_ns) {
  label_ = "drive '" + config_.name + "' (node " + hex(config_.node, 2) + ")";
  key_prefix_ = config_.name + ".";
  for (const auto& p : profile_.tpdos) {
    TpdoState t{&p, p.cob_id.resolve(config_.node), p.timeout_ns, 0};
    if (t.timeout_ns == 0) {
      const std::int64_t period = p.transmission == Transmission::Sync ? sync_period_ns_ * p.sync_every : p.period_ns;
      t.timeout_ns = kStalePeriods * std::max(period, control_period_ns_);
    }
    tpdos_.push_back(t);
  }
}

std::vector<can::Filter> DriveLink::filters() const {
  // Mask 0x07F: any function code for our node id. Frames of our node that
  // the profile does not know still arrive and are counted as unexpected.
  std::vector<can::Filter> f{{config_.node, 0x07F, false}};
  for (const auto id : rx_cob_ids()) {
    if ((id & 0x7F) != config_.node) f.push_back(can::Filter::exact(id));
  }
  return f;
}

std::vector<std::uint32_t> DriveLink::rx_cob_ids() const {
  std::vector<std::uint32_t> ids{cob::kHeartbeat + config_.node, cob::kEmcy + config_.node, sdo_.response_cob_id()};
  for (const auto& t : tpdos_) ids.push_back(t.cob_id);
  return ids;
}

bool DriveLink::synced_since(std::int64_t t) const {
  return std::all_of(tpdos_.begin(), tpdos_.end(), [&](const TpdoState& s) {
    return s.layout->transmission != Transmission::Sync || s.last_ns >= t;
  });
}

bool DriveLink::accepts_throttle() const {
  return profile_.rpdo_field(Signal::Throttle) != nullptr || profile_.full_scale_rpm.has_value();
}

void DriveLink::fail(FailureKind kind, std::string why) {
  if (phase_ == LinkPhase::Failed) return;
  phase_ = LinkPhase::Failed;
  failure_kind_ = kind;
  failure_ = label_ + ": " + std::move(why);
  update_flags();
}

LinkReport& DriveLink::report(ReportKind kind) {
  const auto k = static_cast<std::size_t>(kind);
  auto& r = reports_[k];
  const std::uint64_t count = r.count + 1;
  r = LinkReport{};
  r.kind = kind;
  r.count = count;
  fresh_ |= 1u << k;
  return r;
}

void DriveLink::start(std::int64_t now_ns) {
  now_ns_ = now_ns;
  phase_ = LinkPhase::Booting;
  failure_kind_ = FailureKind::None;
  failure_.clear();
  boot_seen_ = false;
  nmt_sent_ = false;
  pdos_live_ = false;
  allow_fault_reset_ = true;  // a fault left from before start-up is reset once, as part of start-up
  fault_reset_done_ = false;
  heartbeat_.forget();
  master402_.reset();
  last_emcy_.reset();
  telemetry_ = DriveTelemetry{};
  for (auto& t : tpdos_) t.last_ns = 0;
  phase_deadline_ns_ = now_ns + profile_.boot_timeout_ns;
  sdo_steps_.clear();
  sdo_next_ = 0;
  // The first poll sends the NMT reset (so that every frame goes out through one path).
}

void DriveLink::recover(std::int64_t now_ns) {
  now_ns_ = now_ns;
  const bool on_bus = !heartbeat_.timed_out(now_ns) && heartbeat_.state() == NmtState::Operational;
  if (phase_ == LinkPhase::Failed && failure_kind_ == FailureKind::DriveFault && on_bus) {
    phase_ = LinkPhase::Enabling;
    failure_kind_ = FailureKind::None;
    failure_.clear();
    allow_fault_reset_ = true;
    fault_reset_done_ = false;
    master402_.reset();
    phase_deadline_ns_ = now_ns + profile_.enable_timeout_ns;
    update_flags();
    return;
  }
  start(now_ns);
}

void DriveLink::begin_configuring(std::int64_t now_ns, std::vector<can::Frame>& out) {
  phase_ = LinkPhase::Configuring;
  sdo_steps_.clear();
  sdo_next_ = 0;
  if (profile_.device_profile) sdo_steps_.push_back({true, {{0x1000, 0}, {}, "device type"}});
  if (profile_.configure_heartbeat) {
    const auto period_ms = static_cast<std::uint64_t>(profile_.heartbeat_period_ns / 1'000'000);
    sdo_steps_.push_back({false, {{0x1017, 0}, le_bytes(period_ms, 2), "producer heartbeat time " + std::to_string(period_ms) + " ms"}});
  }
  for (const auto& w : profile_.startup) {
    sdo_steps_.push_back({false, {w.object, le_bytes(static_cast<std::uint64_t>(w.value), size_of(w.type)),
                                  w.name + " = " + std::to_string(w.value)}});
  }
  const auto deadline_ms = static_cast<std::uint16_t>(std::min<std::int64_t>(profile_.drive_watchdog_ns / 1'000'000, 65535));
  for (const auto& p : profile_.rpdos) {
    if (!p.configure) continue;
    for (auto& w : mapping_writes(p, config_.node, true, deadline_ms)) sdo_steps_.push_back({false, std::move(w)});
  }
  for (const auto& p : profile_.tpdos) {
    if (!p.configure) continue;
    for (auto& w : mapping_writes(p, config_.node, false)) sdo_steps_.push_back({false, std::move(w)});
  }
  next_sdo(now_ns, out);
}

void DriveLink::next_sdo(std::int64_t now_ns, std::vector<can::Frame>& out) {
  if (sdo_next_ == sdo_steps_.size()) {
    // Configured: NMT start, then wait for its heartbeat to say operational.
    phase_ = LinkPhase::Starting;
    phase_started_ns_ = now_ns;
    phase_deadline_ns_ = now_ns + std::max(profile_.boot_timeout_ns, 3 * profile_.heartbeat_period_ns);
    out.push_back(make_nmt(NmtCommand::Start, config_.node));
    pdos_live_ = true;
    // The heartbeat may only now have its period (0x1017 was just written).
    heartbeat_.expect_from(now_ns);
    return;
  }
  const auto& s = sdo_steps_[sdo_next_];
  if (s.read_device_type) {
    out.push_back(sdo_.start_upload(s.write.object, now_ns));
  } else {
    out.push_back(sdo_.start_download(s.write.object, s.write.data, now_ns));
  }
}

void DriveLink::poll(std::int64_t now_ns, std::vector<can::Frame>& out) {
  now_ns_ = now_ns;
  // Requests that answers in on_frame() produced go first.
  if (!pending_.empty()) {
    out.insert(out.end(), pending_.begin(), pending_.end());
    pending_.clear();
  }
  switch (phase_) {
    case LinkPhase::Idle:
    case LinkPhase::Failed:
      break;
    case LinkPhase::Booting:
      if (!nmt_sent_) {
        // First poll after start(): the NMT command that begins the boot.
        if (profile_.reset_on_startup) out.push_back(make_nmt(NmtCommand::ResetNode, config_.node));
        nmt_sent_ = true;
      }
      if (boot_seen_) {
        begin_configuring(now_ns, out);
      } else if (now_ns > phase_deadline_ns_) {
        if (profile_.reset_on_startup) {
          const auto st = heartbeat_.state();
          fail(FailureKind::Startup,
               "no boot-up message within " + ms(profile_.boot_timeout_ns) + " after NMT reset node" +
                   (st ? " (it did send heartbeats, state " + std::string(to_string(*st)) + ", so it ignored the reset)"
                       : " (is it powered, on this bus, and at this node id?)"));
        } else {
          fail(FailureKind::Startup, "no heartbeat within " + ms(profile_.boot_timeout_ns) +
                                         " (is it powered, on this bus, and at this node id?)");
        }
      }
      break;
    case LinkPhase::Configuring:
      if (auto f = sdo_.poll(now_ns)) {
        out.push_back(*f);
        const auto& s = sdo_steps_[sdo_next_];
        fail(FailureKind::Startup, "SDO " + std::string(s.read_device_type ? "read" : "write") + " of " +
                                       to_string(s.write.object) + " (" + s.write.what + "): " + sdo_.error());
      }
      break;
    case LinkPhase::Starting:
      if (heartbeat_.state() == NmtState::Operational) {
        phase_ = LinkPhase::Enabling;
        phase_deadline_ns_ = now_ns + profile_.enable_timeout_ns;
      } else if (now_ns > phase_deadline_ns_) {
        const auto st = heartbeat_.state();
        fail(FailureKind::Startup, "not operational " + ms(now_ns - phase_started_ns_) +
                                       " after NMT start (its heartbeat says " +
                                       (st ? std::string(to_string(*st)) : std::string("nothing")) + ")");
      }
      break;
    case LinkPhase::Enabling:
    case LinkPhase::Running:
      break;
  }

  // Heartbeat supervision from NMT start on.
  if (phase_ == LinkPhase::Starting || phase_ == LinkPhase::Enabling || phase_ == LinkPhase::Running) {
    if (heartbeat_.timed_out(now_ns)) {
      fail(phase_ == LinkPhase::Running ? FailureKind::HeartbeatLost : FailureKind::Startup,
           "no heartbeat for " + ms(now_ns - heartbeat_.last_seen_ns()) + " (timeout " + ms(profile_.heartbeat_timeout_ns) + ")");
    }
  }

  if (phase_ == LinkPhase::Enabling) {
    bool ready = false;
    if (profile_.kind == DriveKind::Cia402) {
      ready = telemetry_.updated_ns != 0 && telemetry_.state402 == cia402::State::OperationEnabled;
    } else {
      ready = telemetry_.updated_ns != 0 && telemetry_.fault_code == 0 &&
              std::all_of(tpdos_.begin(), tpdos_.end(), [](const TpdoState& t) { return t.last_ns != 0; });
    }
    if (ready) {
      phase_ = LinkPhase::Running;
      allow_fault_reset_ = false;
    } else if (now_ns > phase_deadline_ns_) {
      std::string why;
      if (telemetry_.updated_ns == 0) {
        why = "no TPDO within " + ms(profile_.enable_timeout_ns) + " of NMT start (are its PDOs mapped as the profile says?)";
      } else if (profile_.kind == DriveKind::Cia402) {
        why = "not enabled within " + ms(profile_.enable_timeout_ns) + ": statusword " + hex(telemetry_.statusword, 4) +
              " (" + std::string(cia402::to_string(telemetry_.state402)) + ")" + fault_text();
      } else {
        why = "still reports a fault after " + ms(profile_.enable_timeout_ns) + fault_text();
      }
      fail(FailureKind::Startup, why);
    }
  }

  // Staleness of telemetry.
  bool stale = false;
  for (const auto& t : tpdos_) {
    if (t.last_ns == 0 || now_ns - t.last_ns > t.timeout_ns) stale = true;
  }
  if (stale && !telemetry_.stale && phase_ == LinkPhase::Running) {
    for (std::size_t i = 0; i < tpdos_.size(); ++i) {
      const auto& t = tpdos_[i];
      if (t.last_ns == 0 || now_ns - t.last_ns > t.timeout_ns) {
        auto& r = report(ReportKind::TpdoStale);
        r.pdo = static_cast<std::int16_t>(i);
        r.age_ns = now_ns - t.last_ns;
        break;
      }
    }
  }
  telemetry_.stale = stale;
}

void DriveLink::on_frame(const can::Frame& f, std::int64_t now_ns) {
  now_ns_ = now_ns;
  ++counters_.frames;
  if (f.error) return;
  if (f.extended) {
    ++counters_.unexpected;
    report(ReportKind::FrameExtended).frame = f;
    return;
  }
  if (f.id == cob::kHeartbeat + config_.node) {
    const auto h = heartbeat_of(f);
    if (!h) {
      ++counters_.bad_frames;
      report(ReportKind::HeartbeatMalformed).frame = f;
      return;
    }
    on_heartbeat(*h, now_ns);
    return;
  }
  if (f.id == cob::kEmcy + config_.node) {
    const auto e = emcy_of(f);
    if (!e) {
      ++counters_.bad_frames;
      report(ReportKind::EmcyMalformed).frame = f;
      return;
    }
    on_emcy(*e, f);
    return;
  }
  if (f.id == sdo_.response_cob_id()) {
    if (phase_ != LinkPhase::Configuring || !sdo_.busy()) {
      ++counters_.unexpected;
      report(ReportKind::SdoUnexpected).frame = f;
      return;
    }
    if (auto next = sdo_.on_frame(f, now_ns)) pending_.push_back(*next);
    const auto& s = sdo_steps_[sdo_next_];
    if (sdo_.state() == SdoClient::State::Failed) {
      fail(FailureKind::Startup, "SDO " + std::string(s.read_device_type ? "read" : "write") + " of " +
                                     to_string(s.write.object) + " (" + s.write.what + ") refused: " + sdo_.error());
      return;
    }
    if (sdo_.state() == SdoClient::State::Done) {
      if (s.read_device_type) {
        const auto value = static_cast<std::uint32_t>(from_le(sdo_.data()));
        if ((value & 0xFFFF) != *profile_.device_profile) {
          fail(FailureKind::Startup, "device type 0x1000 reads " + hex(value, 8) + ", not device profile " +
                                         std::to_string(*profile_.device_profile) + " as profile '" + profile_.name +
                                         "' expects (is this the right profile for this drive?)");
          return;
        }
      }
      ++sdo_next_;
      next_sdo(now_ns, pending_);
    }
    return;
  }
  for (std::size_t i = 0; i < tpdos_.size(); ++i) {
    if (tpdos_[i].cob_id == f.id) {
      on_tpdo(i, f);
      return;
    }
  }
  ++counters_.unexpected;
  report(ReportKind::FrameUnexpected).frame = f;
}

void DriveLink::on_heartbeat(const Heartbeat& h, std::int64_t now_ns) {
  // Heartbeats from before our NMT command say nothing about this start-up.
  if (phase_ == LinkPhase::Booting && !nmt_sent_) return;
  const auto event = heartbeat_.on_heartbeat(h, now_ns);
  telemetry_.nmt = h.state;
  if (phase_ == LinkPhase::Booting) {
    // Without a reset any heartbeat proves it is there; with one, only its boot-up message.
    if (!profile_.reset_on_startup || h.state == NmtState::BootUp) boot_seen_ = true;
    return;
  }
  if (phase_ == LinkPhase::Configuring) {
    if (h.state == NmtState::BootUp && event == HeartbeatMonitor::Event::BootUp) {
      fail(FailureKind::Startup, "sent a boot-up message again during configuration (it reset itself)");
    }
    return;
  }
  if (phase_ == LinkPhase::Starting || phase_ == LinkPhase::Enabling || phase_ == LinkPhase::Running) {
    if (h.state == NmtState::BootUp) {
      fail(phase_ == LinkPhase::Running ? FailureKind::UnexpectedBoot : FailureKind::Startup,
           "sent a boot-up message: it reset by itself (power loss, a watchdog?)");
    } else if (phase_ != LinkPhase::Starting && h.state != NmtState::Operational) {
      fail(phase_ == LinkPhase::Running ? FailureKind::LeftOperational : FailureKind::Startup,
           "left NMT operational: its heartbeat says " + std::string(to_string(h.state)) +
               " (another NMT master on the bus?)");
    }
  }
}

void DriveLink::on_emcy(const Emergency& e, const can::Frame& f) {
  ++counters_.emcy;
  last_emcy_ = e;
  const std::uint16_t code = vendor_fault_code(e);
  report(ReportKind::Emcy).frame = f;
  if (profile_.fault_code.kind != FaultCodeSource::Kind::Pdo) telemetry_.fault_code = code;
  // A VCL drive says "fault" only this way; a CiA 402 drive's statusword is the authority.
  if (profile_.kind == DriveKind::Vcl && code != 0 && (phase_ == LinkPhase::Running || phase_ == LinkPhase::Enabling)) {
    if (!allow_fault_reset_) fail(FailureKind::DriveFault, "reports a fault: " + emcy_text(e));
  }
  update_flags();
}

void DriveLink::on_tpdo(std::size_t index, const can::Frame& f) {
  TpdoState& t = tpdos_[index];
  const PdoLayout& p = *t.layout;
  auto bad = [&](ReportKind kind) {
    auto& r = report(kind);
    r.frame = f;
    r.pdo = static_cast<std::int16_t>(index);
    return &r;
  };
  if (f.remote) {
    ++counters_.bad_frames;
    bad(ReportKind::TpdoRemote);
    return;
  }
  if (f.dlc != p.dlc) {
    ++counters_.bad_frames;
    bad(ReportKind::TpdoDlc);
    return;
  }
  if (!pdos_live_) {
    ++counters_.unexpected;
    bad(ReportKind::TpdoEarly);
    return;
  }
  ++counters_.tpdos;
  const std::int64_t stamp = f.stamp_ns != 0 ? f.stamp_ns : now_ns_;
  const double cpr = config_.encoder_counts_per_rev;
  bool has_position = false;
  for (std::size_t fi = 0; fi < p.fields.size(); ++fi) {
    const auto& field = p.fields[fi];
    const FieldValue v = read_field(field, f.payload(), profile_.byte_order);
    if (!v.in_range) {
      ++counters_.out_of_range;
      auto* r = bad(ReportKind::TpdoRange);
      r->field = static_cast<std::int16_t>(fi);
      r->value = v.value;
      r->raw = v.raw;
      continue;
    }
    switch (field.signal) {
      case Signal::Statusword:
        telemetry_.statusword = static_cast<std::uint16_t>(v.raw);
        telemetry_.state402 = cia402::decode_statusword(telemetry_.statusword);
        break;
      case Signal::ActualVelocity: {
        const double speed = to_si(field.unit, v.value, cpr);
        if (!profile_.tpdo_field(Signal::Position)) {
          // No position from the drive (a VCL map): integrate the speed, trapezoidal.
          if (last_position_stamp_ns_ != 0 && stamp > last_position_stamp_ns_ && stamp - last_position_stamp_ns_ < kMaxIntegrationGapNs) {
            telemetry_.position_rad += 0.5 * (speed + telemetry_.speed_radps) * 1e-9 * static_cast<double>(stamp - last_position_stamp_ns_);
          }
          last_position_stamp_ns_ = stamp;
        }
        telemetry_.speed_radps = speed;
        break;
      }
      case Signal::Position:
        telemetry_.position_rad = to_si(field.unit, v.value, cpr);
        has_position = true;
        break;
      case Signal::Current: telemetry_.current_a = v.value; break;
      case Signal::Temperature: telemetry_.temperature_c = v.value; break;
      case Signal::MotorTemperature: telemetry_.motor_temperature_c = v.value; break;
      case Signal::FaultCode:
        if (profile_.fault_code.kind == FaultCodeSource::Kind::Pdo) {
          telemetry_.fault_code = static_cast<std::uint16_t>(v.raw);
          if (profile_.kind == DriveKind::Vcl && v.raw != 0 && phase_ == LinkPhase::Running) {
            const auto name = profile_.fault_name(telemetry_.fault_code);
            fail(FailureKind::DriveFault, "reports fault code " + std::to_string(v.raw) + (name.empty() ? "" : " " + name));
          }
        }
        break;
      default: break;
    }
  }
  (void)has_position;
  t.last_ns = stamp;
  telemetry_.updated_ns = std::max(telemetry_.updated_ns, stamp);
  if (profile_.kind == DriveKind::Cia402 && phase_ == LinkPhase::Running &&
      (telemetry_.state402 == cia402::State::Fault || telemetry_.state402 == cia402::State::FaultReactionActive)) {
    fail(FailureKind::DriveFault, "reports a fault: statusword " + hex(telemetry_.statusword, 4) + " (" +
                                      std::string(cia402::to_string(telemetry_.state402)) + ")" + fault_text());
  }
  if (profile_.kind == DriveKind::Cia402 && phase_ == LinkPhase::Running &&
      telemetry_.state402 != cia402::State::OperationEnabled && telemetry_.state402 != cia402::State::QuickStopActive &&
      telemetry_.state402 != cia402::State::SwitchedOn && telemetry_.state402 != cia402::State::ReadyToSwitchOn &&
      telemetry_.state402 != cia402::State::SwitchOnDisabled) {
    fail(FailureKind::DriveFault, "left the enabled states: statusword " + hex(telemetry_.statusword, 4) + " (" +
                                      std::string(cia402::to_string(telemetry_.state402)) + ")");
  }
  update_flags();
}

// The drive's own fault code: in the EMCY's manufacturer field where the
// profile says so, else the EMCY error code itself.
std::uint16_t DriveLink::vendor_fault_code(const Emergency& e) const {
  if (profile_.fault_code.kind != FaultCodeSource::Kind::EmcyVendor) return e.error_code;
  if (e.error_code == 0) return 0;
  PdoField field;
  field.name = "fault";
  field.signal = Signal::FaultCode;
  field.type = profile_.fault_code.type;
  field.offset = profile_.fault_code.offset;
  return static_cast<std::uint16_t>(read_field(field, e.vendor, profile_.byte_order).raw);
}

std::string DriveLink::emcy_text(const Emergency& e) const {
  std::string what = "EMCY " + describe_emcy_code(e.error_code) + ", error register " + hex(e.error_register, 2) +
                     " (" + describe_error_register(e.error_register) + ")";
  const std::uint16_t code = vendor_fault_code(e);
  if (profile_.fault_code.kind == FaultCodeSource::Kind::EmcyVendor && e.error_code != 0) {
    const auto name = profile_.fault_name(code);
    what += ", fault code " + std::to_string(code) + (name.empty() ? "" : " " + name);
  }
  return what;
}

std::string DriveLink::report_key(const LinkReport& r) const { return key_prefix_ + std::string(to_string(r.kind)); }

std::string DriveLink::describe(const LinkReport& r) const {
  const auto tpdo = [&]() -> const TpdoState& { return tpdos_.at(static_cast<std::size_t>(r.pdo)); };
  const auto frame = [&] { return can::to_string(r.frame); };
  std::string m;
  switch (r.kind) {
    case ReportKind::TpdoStale:
      m = "no TPDO '" + tpdo().layout->name + "' (" + hex(tpdo().cob_id, 3) + ") for " + ms(r.age_ns) + " (timeout " +
          ms(tpdo().timeout_ns) + ")";
      break;
    case ReportKind::FrameExtended: m = "extended frame " + frame() + " (this profile uses 11-bit COB-IDs only)"; break;
    case ReportKind::HeartbeatMalformed: m = parse_heartbeat(r.frame).error + ": " + frame(); break;
    case ReportKind::EmcyMalformed: m = parse_emcy(r.frame).error + ": " + frame(); break;
    case ReportKind::Emcy: {
      const auto e = emcy_of(r.frame);
      m = e ? emcy_text(*e) : "EMCY " + frame();
      break;
    }
    case ReportKind::SdoUnexpected: m = "SDO response outside a transfer: " + frame(); break;
    case ReportKind::FrameUnexpected:
      m = "frame on COB-ID " + hex(r.frame.id, 3) + " that profile '" + profile_.name + "' does not describe: " + frame();
      break;
    case ReportKind::TpdoRemote:
      m = "remote request on TPDO '" + tpdo().layout->name + "' " + hex(tpdo().cob_id, 3) + " (PDOs are not requested here)";
      break;
    case ReportKind::TpdoDlc:
      m = "TPDO '" + tpdo().layout->name + "' " + hex(tpdo().cob_id, 3) + " with " + std::to_string(r.frame.dlc) +
          " data bytes, the profile says " + std::to_string(tpdo().layout->dlc) + ": " + frame();
      break;
    case ReportKind::TpdoEarly: m = "TPDO '" + tpdo().layout->name + "' before NMT start: ignored"; break;
    case ReportKind::TpdoRange: {
      const auto& field = tpdo().layout->fields.at(static_cast<std::size_t>(r.field));
      char buf[192];
      std::snprintf(buf, sizeof buf, "TPDO '%s' field '%s' = %g %s (raw %lld) outside [%g, %g]: value ignored",
                    tpdo().layout->name.c_str(), field.name.c_str(), r.value, std::string(to_string(field.unit)).c_str(),
                    static_cast<long long>(r.raw), field.min.value_or(-INFINITY), field.max.value_or(INFINITY));
      m = buf;
      break;
    }
    case ReportKind::CommandClamped: {
      char buf[160];
      std::snprintf(buf, sizeof buf, "command %.1f rpm (motor) beyond the RPDO '%s' range: clamped", r.value,
                    profile_.rpdos.at(static_cast<std::size_t>(r.pdo)).name.c_str());
      m = buf;
      break;
    }
  }
  return label_ + ": " + m;
}

std::string DriveLink::fault_text() const {
  if (!last_emcy_ || last_emcy_->error_code == 0) return {};
  std::string s = "; last EMCY " + describe_emcy_code(last_emcy_->error_code);
  if (profile_.fault_code.kind == FaultCodeSource::Kind::EmcyVendor) {
    const auto name = profile_.fault_name(telemetry_.fault_code);
    s += ", fault code " + std::to_string(telemetry_.fault_code) + (name.empty() ? "" : " " + name);
  }
  return s;
}

void DriveLink::update_flags() {
  auto& t = telemetry_;
  if (profile_.kind == DriveKind::Cia402) {
    t.enabled = t.state402 == cia402::State::OperationEnabled && phase_ == LinkPhase::Running;
    t.fault = t.state402 == cia402::State::Fault || t.state402 == cia402::State::FaultReactionActive || phase_ == LinkPhase::Failed;
    t.warning = (t.statusword & cia402::sw::kWarning) != 0;
    t.quick_stop = t.state402 == cia402::State::QuickStopActive;
  } else {
    t.enabled = phase_ == LinkPhase::Running && t.fault_code == 0;
    t.fault = t.fault_code != 0 || phase_ == LinkPhase::Failed;
    t.warning = false;
  }
}

void DriveLink::command(const DriveCommand& c, std::int64_t now_ns, std::vector<can::Frame>& out) {
  now_ns_ = now_ns;
  if (!pdos_live_) return;
  const bool running = phase_ == LinkPhase::Running;
  DriveCommand::Mode mode = c.mode;
  if (!running) mode = phase_ == LinkPhase::Enabling ? DriveCommand::Mode::Hold : DriveCommand::Mode::QuickStop;

  std::uint16_t controlword = 0;
  if (profile_.kind == DriveKind::Cia402) {
    cia402::Goal goal = cia402::Goal::Enabled;
    if (mode == DriveCommand::Mode::QuickStop) goal = cia402::Goal::QuickStop;
    if (mode == DriveCommand::Mode::Disable) goal = cia402::Goal::SwitchedOn;
    const bool reset = allow_fault_reset_ && !fault_reset_done_;
    controlword = master402_.next(telemetry_.state402, goal, reset);
    if ((controlword & cia402::cw::kFaultReset) != 0) fault_reset_done_ = true;
  }
  const bool moving = mode == DriveCommand::Mode::Run &&
                      (profile_.kind != DriveKind::Cia402 || telemetry_.state402 == cia402::State::OperationEnabled);
  double motor = moving ? c.motor_speed_radps : 0.0;
  std::optional<double> throttle = moving ? c.throttle : std::nullopt;
  if (throttle && profile_.full_scale_rpm && !profile_.rpdo_field(Signal::Throttle)) {
    motor = *throttle * *profile_.full_scale_rpm * 2 * std::numbers::pi / 60.0;  // speed mode: 100 % = full scale
  }

  for (std::size_t pi = 0; pi < profile_.rpdos.size(); ++pi) {
    const auto& p = profile_.rpdos[pi];
    can::Frame f;
    f.id = p.cob_id.resolve(config_.node);
    f.dlc = p.dlc;
    bool clamped = false;
    for (const auto& field : p.fields) {
      auto data = std::span<std::uint8_t>(f.data.data(), p.dlc);
      switch (field.signal) {
        case Signal::Controlword: write_raw(field, controlword, data, profile_.byte_order); break;
        case Signal::TargetVelocity:
          clamped |= !write_field(field, from_si(field.unit, motor, config_.encoder_counts_per_rev), data, profile_.byte_order);
          break;
        case Signal::Throttle: {
          double pct = 0;
          if (throttle) {
            pct = *throttle * 100.0;
          } else {
            pct = motor * 60.0 / (2 * std::numbers::pi) / *profile_.full_scale_rpm * 100.0;
          }
          clamped |= !write_field(field, pct, data, profile_.byte_order);
          break;
        }
        default: write_field(field, 0, data, profile_.byte_order); break;  // constants
      }
    }
    if (clamped) {
      ++counters_.commands_clamped;
      auto& r = report(ReportKind::CommandClamped);
      r.pdo = static_cast<std::int16_t>(pi);
      r.value = motor * 60 / (2 * std::numbers::pi);
    }
    out.push_back(f);
  }
}

}  // namespace chassis::canopen
