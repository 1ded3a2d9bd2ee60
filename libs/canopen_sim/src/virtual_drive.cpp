#include "chassis/canopen_sim/virtual_drive.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "chassis/core/units.hpp"
#include "dictionary.hpp"

namespace chassis::canopen_sim {

using namespace canopen;

namespace {

constexpr double kRpmToRadps = 2 * std::numbers::pi / 60.0;

}  // namespace

bool VirtualDrive::following() const {
  if (nmt_ != NmtState::Operational || fault_code_ != 0) return false;
  if (profile_.kind == DriveKind::Cia402) return device_.follows_setpoint() && mode_of_operation() == 3;
  return true;
}

void VirtualDrive::power_on(std::int64_t now_ns, std::vector<can::Frame>& out) {
  powered_ = true;
  device_.power_on();
  boot(now_ns, out, false);
}

void VirtualDrive::boot(std::int64_t now_ns, std::vector<can::Frame>& out, bool communication_only) {
  now_ns_ = now_ns;
  od_->reset(0x1000, 0x1FFF);
  if (!communication_only) {
    od_->reset(0x2000, 0xFFFF);
    device_ = cia402::Device(2);
    device_.power_on();
    target_radps_ = 0;
    throttle_ = 0;
    if (!fault_latched_) fault_code_ = 0;
    watchdog_fault_ = false;
  }
  for (auto& p : pdos_) {
    if (p.configurable) {
      p.valid = false;
      p.map.clear();
      p.type = 255;
      p.event_ms = 0;
    }
    p.pending.reset();
    p.sync_count = 0;
  }
  sdo_->reset();
  const auto hb = static_cast<std::int64_t>(od_->value({0x1017, 0})) * units::kNsPerMs;
  heartbeat_ = PeriodicSchedule(hb, now_ns + hb);
  set_nmt(NmtState::PreOperational);
  if (!silent_) out.push_back(make_heartbeat(config_.node, NmtState::BootUp));
  if (fault_latched_ && fault_code_ != 0) {
    if (profile_.kind == DriveKind::Cia402) device_.fault();
    send_emcy(fault_code_, out);
  }
}

void VirtualDrive::set_nmt(NmtState s) {
  if (s == nmt_) return;
  if (s == NmtState::Operational) {
    for (auto& p : pdos_) {
      p.next_event_ns = now_ns_;
      p.sync_count = 0;
    }
    last_rpdo_ns_ = 0;  // RPDO deadline monitoring starts with the first RPDO
  } else if (nmt_ == NmtState::Operational) {
    target_radps_ = 0;
    throttle_ = 0;
    if (device_.follows_setpoint()) device_.apply(cia402::cw::kQuickStop);
  }
  nmt_ = s;
}

void VirtualDrive::on_frame(const can::Frame& f, std::int64_t now_ns, std::vector<can::Frame>& out) {
  now_ns_ = now_ns;
  if (!powered_ || silent_ || f.error || f.extended) return;
  if (f.id == cob::kNmt) {
    const auto r = parse_nmt(f);
    if (!r || (r->node != 0 && r->node != config_.node)) return;
    switch (r->command) {
      case NmtCommand::Start:
        if (nmt_ != NmtState::BootUp) set_nmt(NmtState::Operational);
        break;
      case NmtCommand::Stop: set_nmt(NmtState::Stopped); break;
      case NmtCommand::EnterPreOperational: set_nmt(NmtState::PreOperational); break;
      case NmtCommand::ResetNode:
        if (!ignore_reset_) boot(now_ns, out, false);
        break;
      case NmtCommand::ResetCommunication:
        if (!ignore_reset_) boot(now_ns, out, true);
        break;
    }
    return;
  }
  if (f.id == cob::kSync) {
    if (nmt_ != NmtState::Operational) return;
    for (auto& p : pdos_) {
      if (p.receive && p.pending) {
        const can::Frame pending = *p.pending;
        p.pending.reset();
        apply_rpdo(p, pending, now_ns, out);
      }
    }
    for (auto& p : pdos_) {
      if (p.receive || !p.valid || p.type == 0 || p.type > 240) continue;
      if (++p.sync_count >= p.type) {
        p.sync_count = 0;
        out.push_back(build_tpdo(p));
      }
    }
    return;
  }
  if (f.id == cob::kSdoRx + config_.node) {
    if (nmt_ == NmtState::Stopped) return;
    if (auto r = sdo_->on_frame(f, now_ns)) out.push_back(*r);
    return;
  }
  for (auto& p : pdos_) {
    if (!p.receive || !p.valid || p.cob_id != f.id) continue;
    if (nmt_ != NmtState::Operational || f.remote) return;
    ++rpdos_received_;
    if (p.type <= 240) {
      p.pending = f;  // synchronous: takes effect at the next SYNC
    } else {
      apply_rpdo(p, f, now_ns, out);
    }
    return;
  }
}

void VirtualDrive::apply_rpdo(Pdo& p, const can::Frame& f, std::int64_t now_ns, std::vector<can::Frame>& out) {
  std::size_t need = 0;
  for (const auto& m : p.map) need = std::max(need, m.offset + size_of(m.field->type));
  const bool length_ok = p.configurable ? f.dlc >= need : f.dlc == p.layout->dlc;
  if (!length_ok) {
    ++bad_rpdos_;
    // CiA 301: a PDO too short for its mapping is not processed, and said so.
    send_emcy(0x8210, out);
    return;
  }
  // Check every field first: a frame is taken whole or not at all.
  for (const auto& m : p.map) {
    PdoField field = *m.field;
    field.offset = m.offset;
    const FieldValue v = read_field(field, f.payload(), profile_.byte_order);
    if ((field.constant && v.raw != *field.constant) || (!field.constant && !v.in_range)) {
      ++bad_rpdos_;
      return;
    }
  }
  last_rpdo_ns_ = now_ns;
  for (const auto& m : p.map) {
    PdoField field = *m.field;
    field.offset = m.offset;
    const FieldValue v = read_field(field, f.payload(), profile_.byte_order);
    if (p.configurable) {
      if (auto* e = od_->find(m.object); e != nullptr && !e->on_write) e->value = static_cast<std::uint64_t>(v.raw);
    }
    switch (field.signal) {
      case Signal::Controlword: {
        const auto before = device_.state();
        device_.apply(static_cast<std::uint16_t>(v.raw));
        if (before == cia402::State::Fault && device_.state() == cia402::State::SwitchOnDisabled) {
          // Fault reset: it holds only if the cause is gone.
          if (fault_latched_ || plant_.fault() != 0) {
            device_.fault();
            send_emcy(fault_code_, out);
          } else {
            fault_code_ = 0;
            watchdog_fault_ = false;
            send_emcy(0, out);
          }
        }
        break;
      }
      case Signal::TargetVelocity: target_radps_ = to_si(field.unit, v.value, config_.encoder_counts_per_rev); break;
      case Signal::Throttle: throttle_ = v.value / 100.0; break;
      default: break;
    }
  }
  // A VCL drive's PDO timeout fault clears once commands are back and neutral.
  if (profile_.kind == DriveKind::Vcl && watchdog_fault_ && !fault_latched_ && std::abs(throttle_) < 0.01) {
    watchdog_fault_ = false;
    fault_code_ = 0;
    send_emcy(0, out);
  }
}

double VirtualDrive::signal_value(const PdoField& f) const {
  const double cpr = config_.encoder_counts_per_rev;
  switch (f.signal) {
    case Signal::Statusword: return device_.statusword();
    case Signal::ActualVelocity: return from_si(f.unit, plant_.speed_radps(), cpr);
    case Signal::Position: return from_si(f.unit, plant_.position_rad(), cpr);
    case Signal::Current: return plant_.current_a();
    case Signal::Temperature: return plant_.temperature_c();
    case Signal::MotorTemperature: return plant_.motor_temperature_c();
    case Signal::FaultCode: return fault_code_;
    default: break;
  }
  if (auto v = plant_.value(f.name)) return *v;
  // An informational field the plant does not model: a value inside its range.
  const double lo = f.min.value_or(0), hi = f.max.value_or(0);
  return lo <= 0 && hi >= 0 ? 0.0 : 0.5 * (lo + hi);
}

can::Frame VirtualDrive::build_tpdo(const Pdo& p) const {
  can::Frame f;
  f.id = p.cob_id;
  std::size_t len = p.configurable ? 0 : p.layout->dlc;
  for (const auto& m : p.map) {
    PdoField field = *m.field;
    field.offset = m.offset;
    write_field(field, signal_value(field), std::span<std::uint8_t>(f.data.data(), 8), profile_.byte_order);
    len = std::max(len, m.offset + size_of(field.type));
  }
  f.dlc = static_cast<std::uint8_t>(len);
  return f;
}

std::uint16_t VirtualDrive::watchdog_fault_code() const {
  if (profile_.kind == DriveKind::Cia402) return 0x8250;  // RPDO timeout (CiA 301)
  for (const auto& [code, name] : profile_.fault_names) {
    if (name == "PDO_TIMEOUT") return code;
  }
  return 72;  // Curtis PDO_TIMEOUT
}

void VirtualDrive::send_emcy(std::uint16_t code, std::vector<can::Frame>& out) {
  if (silent_) return;
  Emergency e;
  e.node = config_.node;
  e.error_register = code != 0 ? 0x01 : 0x00;
  if (profile_.fault_code.kind == FaultCodeSource::Kind::EmcyVendor) {
    e.error_code = code != 0 ? 0xFF00 : 0x0000;  // device specific
    PdoField f;
    f.name = "fault";
    f.signal = Signal::FaultCode;
    f.type = profile_.fault_code.type;
    f.offset = profile_.fault_code.offset;
    write_raw(f, code, e.vendor, profile_.byte_order);
  } else {
    e.error_code = code;
  }
  out.push_back(make_emcy(e));
}

void VirtualDrive::raise_fault(std::uint16_t code, std::int64_t now_ns, std::vector<can::Frame>& out) {
  now_ns_ = now_ns;
  fault_code_ = code;
  if (profile_.kind == DriveKind::Cia402) device_.fault();
  send_emcy(code, out);
}

void VirtualDrive::inject_fault(std::uint16_t code, std::int64_t now_ns, std::vector<can::Frame>& out) {
  fault_latched_ = true;
  raise_fault(code, now_ns, out);
}

void VirtualDrive::clear_fault(std::int64_t now_ns, std::vector<can::Frame>& out) {
  now_ns_ = now_ns;
  fault_latched_ = false;
  // A CiA 402 drive stays in Fault until the master resets it; a VCL drive clears by itself.
  if (profile_.kind == DriveKind::Vcl && fault_code_ != 0 && !watchdog_fault_) {
    fault_code_ = 0;
    send_emcy(0, out);
  }
}

void VirtualDrive::poll(std::int64_t now_ns, std::vector<can::Frame>& out) {
  now_ns_ = now_ns;
  if (!powered_) return;
  const double standstill = profile_.standstill_rpm * kRpmToRadps;
  if (profile_.kind == DriveKind::Cia402) {
    switch (device_.state()) {
      case cia402::State::OperationEnabled:
        plant_.command(mode_of_operation() == 3 && nmt_ == NmtState::Operational ? target_radps_ : 0.0, PowerStage::On,
                       now_ns);
        break;
      case cia402::State::QuickStopActive:
        plant_.command(0.0, PowerStage::QuickStop, now_ns);
        if (std::abs(plant_.speed_radps()) < standstill) device_.quick_stop_finished();
        break;
      case cia402::State::FaultReactionActive:
        plant_.command(0.0, PowerStage::QuickStop, now_ns);
        device_.finish_fault_reaction();
        break;
      default: plant_.command(0.0, PowerStage::Off, now_ns); break;
    }
    device_.set_target_reached(std::abs(plant_.speed_radps() - target_radps_) < standstill);
  } else {
    const bool on = nmt_ == NmtState::Operational && fault_code_ == 0;
    const double full_scale = profile_.full_scale_rpm.value_or(0) * kRpmToRadps;
    // A VCL drive without commands (or faulted) ramps down itself: the
    // Curtis stops on a PDO timeout rather than letting the motor coast.
    plant_.command(on ? throttle_ * full_scale : 0.0, on ? PowerStage::On : PowerStage::QuickStop, now_ns);
  }
  if (fault_code_ == 0 && plant_.fault() != 0) raise_fault(plant_.fault(), now_ns, out);

  // The drive's own watchdog on its commands.
  std::int64_t deadline_ns = profile_.drive_watchdog_ns;
  for (const auto& p : pdos_) {
    if (p.receive && p.configurable && p.valid) deadline_ns = std::int64_t{p.event_ms} * units::kNsPerMs;
  }
  if (nmt_ == NmtState::Operational && deadline_ns > 0 && last_rpdo_ns_ != 0 && !watchdog_fault_ &&
      now_ns - last_rpdo_ns_ > deadline_ns) {
    watchdog_fault_ = true;
    if (fault_code_ == 0) raise_fault(watchdog_fault_code(), now_ns, out);
  }

  if (silent_) return;
  if (heartbeat_.due(now_ns)) out.push_back(make_heartbeat(config_.node, nmt_));
  if (nmt_ != NmtState::Operational) return;
  for (auto& p : pdos_) {
    if (p.receive || !p.valid || p.type < 254 || p.event_ms == 0) continue;
    if (now_ns >= p.next_event_ns) {
      out.push_back(build_tpdo(p));
      const std::int64_t period = std::int64_t{p.event_ms} * units::kNsPerMs;
      p.next_event_ns += period * (1 + (now_ns - p.next_event_ns) / period);
    }
  }
  if (auto r = sdo_->poll(now_ns)) out.push_back(*r);
}

}  // namespace chassis::canopen_sim
