#include "chassis/canopen/virtual_drive.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "chassis/core/clock.hpp"

namespace chassis::canopen {
namespace {

constexpr double kRpmToRadps = 2 * std::numbers::pi / 60.0;

// The raw value a field's encoding gives an engineering value (OD contents).
std::uint64_t raw_of(const PdoField& field, double value) {
  PdoField f = field;
  f.offset = 0;
  std::array<std::uint8_t, 8> b{};
  write_field(f, value, b, ByteOrder::Little);
  return from_le(std::span<const std::uint8_t>(b.data(), size_of(f.type)));
}

}  // namespace

// ---- FirstOrderPlant ------------------------------------------------------------

FirstOrderPlant::FirstOrderPlant(double time_constant_s, double coast_time_constant_s, double amps_per_radps2,
                                 double idle_current_a)
    : tau_(time_constant_s), coast_tau_(coast_time_constant_s), amps_per_accel_(amps_per_radps2), idle_a_(idle_current_a) {}

void FirstOrderPlant::command(double target, PowerStage stage, std::int64_t now_ns) {
  const bool on = stage != PowerStage::Off;
  if (stage == PowerStage::QuickStop) target = 0;
  std::lock_guard lock(mutex_);
  if (last_ns_ == 0) {
    last_ns_ = now_ns;
    return;
  }
  const double dt = static_cast<double>(now_ns - last_ns_) * 1e-9;
  last_ns_ = now_ns;
  if (dt <= 0) return;
  const double before = speed_;
  // Exact discretisation of dw/dt = (target - w) / tau over dt.
  if (on) {
    speed_ = target + (speed_ - target) * std::exp(-dt / tau_);
  } else {
    speed_ *= std::exp(-dt / coast_tau_);
  }
  position_ += 0.5 * (before + speed_) * dt;
  current_ = on ? idle_a_ + amps_per_accel_ * std::abs(speed_ - before) / dt : 0.0;
}

double FirstOrderPlant::speed_radps() const {
  std::lock_guard lock(mutex_);
  return speed_;
}
double FirstOrderPlant::position_rad() const {
  std::lock_guard lock(mutex_);
  return position_;
}
double FirstOrderPlant::current_a() const {
  std::lock_guard lock(mutex_);
  return current_;
}
double FirstOrderPlant::temperature_c() const { return 35.0; }
std::uint16_t FirstOrderPlant::fault() const {
  std::lock_guard lock(mutex_);
  return fault_;
}
void FirstOrderPlant::set_fault(std::uint16_t code) {
  std::lock_guard lock(mutex_);
  fault_ = code;
}
void FirstOrderPlant::set_speed(double motor_radps) {
  std::lock_guard lock(mutex_);
  speed_ = motor_radps;
}

// ---- the object dictionary ---------------------------------------------------------

class VirtualDrive::Dictionary final : public ObjectDictionary {
 public:
  struct Entry {
    std::size_t size = 0;  // bytes; 0 = visible string
    bool readable = true;
    bool writable = false;
    std::uint64_t value = 0;
    std::uint64_t initial = 0;
    std::string text;
    std::function<std::uint64_t()> get;                     // live value (statusword, actual velocity)
    std::function<std::uint32_t(std::uint64_t)> on_write;  // validates and applies; abort code or 0
  };

  explicit Dictionary(VirtualDrive& d) : d_(d) {}

  Entry& add(ObjectAddress a, std::size_t size, bool writable, std::uint64_t initial = 0) {
    Entry& e = entries_[a];
    e.size = size;
    e.writable = writable;
    e.value = e.initial = initial;
    return e;
  }
  Entry* find(ObjectAddress a) {
    auto it = entries_.find(a);
    return it == entries_.end() ? nullptr : &it->second;
  }
  std::uint64_t value(ObjectAddress a) {
    Entry* e = find(a);
    if (e == nullptr) return 0;
    return e->get ? e->get() : e->value;
  }
  // Resets the objects in [lo, hi] to their power-on values.
  void reset(std::uint16_t lo, std::uint16_t hi) {
    for (auto& [a, e] : entries_) {
      if (a.index >= lo && a.index <= hi) e.value = e.initial;
    }
  }

  std::uint32_t read(ObjectAddress a, std::vector<std::uint8_t>& out) override {
    Entry* e = find(a);
    if (e == nullptr) return missing(a);
    if (!e->readable) return abort_code::kWriteOnly;
    if (e->size == 0) {
      out.assign(e->text.begin(), e->text.end());
    } else {
      out = le_bytes(e->get ? e->get() : e->value, e->size);
    }
    return 0;
  }

  std::uint32_t write(ObjectAddress a, std::span<const std::uint8_t> data) override {
    if (auto it = d_.refused_.find(a); it != d_.refused_.end()) return it->second;
    Entry* e = find(a);
    if (e == nullptr) return missing(a);
    if (!e->writable) return abort_code::kReadOnly;
    if (e->size == 0) {
      if (data.size() > 64) return abort_code::kLengthTooHigh;
      e->text.assign(data.begin(), data.end());
      return 0;
    }
    if (data.size() < e->size) return abort_code::kLengthTooLow;
    if (data.size() > e->size) return abort_code::kLengthTooHigh;
    const std::uint64_t v = from_le(data);
    if (e->on_write) {
      if (const std::uint32_t code = e->on_write(v); code != 0) return code;
    }
    e->value = v;
    return 0;
  }

 private:
  std::uint32_t missing(ObjectAddress a) const {
    for (const auto& [k, e] : entries_) {
      if (k.index == a.index) return abort_code::kNoSubindex;
    }
    return abort_code::kNoObject;
  }

  VirtualDrive& d_;
  std::map<ObjectAddress, Entry> entries_;
};

// ---- VirtualDrive ------------------------------------------------------------------

VirtualDrive::VirtualDrive(DriveConfig config, DrivePlant& plant)
    : config_(std::move(config)), profile_(*config_.profile), plant_(plant), od_(std::make_unique<Dictionary>(*this)) {
  sdo_ = std::make_unique<SdoServer>(config_.node, *od_);
  const bool is402 = profile_.kind == DriveKind::Cia402;
  // CiA 301 communication objects.
  od_->add({0x1000, 0}, 4, false, is402 ? 0x00020192u : 0u);  // device type: CiA 402 servo drive, or none (Curtis)
  od_->add({0x1001, 0}, 1, false).get = [this] { return std::uint64_t{fault_code_ != 0 ? 0x01u : 0u}; };
  {
    auto& name = od_->add({0x1008, 0}, 0, false);
    name.text = "chassis virtual drive (" + profile_.name + ")";
  }
  const auto hb_ms = static_cast<std::uint64_t>(profile_.configure_heartbeat ? 0 : profile_.heartbeat_period_ns / 1'000'000);
  od_->add({0x1017, 0}, 2, true, hb_ms).on_write = [this](std::uint64_t v) {
    heartbeat_ = PeriodicSchedule(static_cast<std::int64_t>(v) * 1'000'000, now_ns_ + static_cast<std::int64_t>(v) * 1'000'000);
    return 0u;
  };
  od_->add({0x1018, 0}, 1, false, 1);
  od_->add({0x1018, 1}, 4, false, 0);  // vendor id: none, it is not a real product

  if (is402) {
    od_->add({0x6040, 0}, 2, true).on_write = [this](std::uint64_t v) {
      device_.apply(static_cast<std::uint16_t>(v));
      return 0u;
    };
    od_->add({0x6041, 0}, 2, false).get = [this] { return std::uint64_t{device_.statusword()}; };
    od_->add({0x6060, 0}, 1, true, 0).on_write = [](std::uint64_t v) {
      // Only profile velocity (3) is implemented; "no mode" (0) is accepted too.
      return v == 3 || v == 0 ? 0u : abort_code::kInvalidValue;
    };
    od_->add({0x6061, 0}, 1, false).get = [this] { return od_->value({0x6060, 0}); };
    od_->add({0x605A, 0}, 2, true, 2).on_write = [this](std::uint64_t v) {
      const auto code = static_cast<std::int16_t>(v);
      if (code < 0 || code > 8) return abort_code::kInvalidValue;
      device_.set_quick_stop_option(code);
      return 0u;
    };
    od_->add({0x6007, 0}, 2, true, 1).on_write = [](std::uint64_t v) {
      return static_cast<std::int16_t>(v) >= 0 && static_cast<std::int16_t>(v) <= 3 ? 0u : abort_code::kInvalidValue;
    };
    od_->add({0x603F, 0}, 2, false).get = [this] { return std::uint64_t{fault_code_}; };
  }
  // The objects the profile's fields name, bound to what they mean.
  auto bind = [&](const PdoField& f, bool receive) {
    if (!f.object) return;
    Dictionary::Entry* e = od_->find(*f.object);
    if (e == nullptr) e = &od_->add(*f.object, size_of(f.type), receive);
    if (!receive && !e->get) e->get = [this, &f] { return raw_of(f, signal_value(f)); };
  };
  for (const auto& p : profile_.rpdos) {
    for (const auto& f : p.fields) bind(f, true);
  }
  for (const auto& p : profile_.tpdos) {
    for (const auto& f : p.fields) bind(f, false);
  }

  // PDOs: those the master configures get their CiA 301 objects, disabled
  // until it does; the others are fixed, as a VCL program defines them.
  auto add_pdo = [&](const PdoLayout& layout, bool receive) {
    Pdo p;
    p.layout = &layout;
    p.receive = receive;
    p.configurable = layout.configure;
    if (!p.configurable) {
      p.valid = true;
      p.cob_id = layout.cob_id.resolve(config_.node);
      p.type = layout.transmission == Transmission::Sync ? static_cast<std::uint8_t>(layout.sync_every) : 255;
      p.event_ms = static_cast<std::uint16_t>(layout.period_ns / 1'000'000);
      for (const auto& f : layout.fields) p.map.push_back({f.object.value_or(ObjectAddress{}), &f, f.offset});
    }
    pdos_.push_back(std::move(p));
  };
  for (const auto& p : profile_.rpdos) add_pdo(p, true);
  for (const auto& p : profile_.tpdos) add_pdo(p, false);

  for (std::size_t i = 0; i < pdos_.size(); ++i) {
    Pdo& pdo = pdos_[i];
    if (!pdo.configurable) continue;
    const int n = pdo.layout->number;
    const auto comm = static_cast<std::uint16_t>((pdo.receive ? 0x1400 : 0x1800) + n - 1);
    const auto map = static_cast<std::uint16_t>((pdo.receive ? 0x1600 : 0x1A00) + n - 1);
    const std::uint32_t default_id = pdo.layout->cob_id.resolve(config_.node) | 0x80000000u;
    od_->add({comm, 0}, 1, false, 5);
    od_->add({comm, 1}, 4, true, default_id).on_write = [this, i, map](std::uint64_t v) -> std::uint32_t {
      Pdo& p = pdos_[i];
      const bool valid = (v & 0x80000000u) == 0;
      const auto id = static_cast<std::uint32_t>(v & 0x1FFFFFFFu);
      // CiA 301 §7.5.2.35: the COB-ID may change only while the PDO is invalid.
      if (p.valid && valid && id != p.cob_id) return abort_code::kInvalidValue;
      if (valid && (id > 0x7FF || (v & 0x20000000u) != 0)) return abort_code::kInvalidValue;
      if (valid) {
        // Take the mapping as it stands now.
        p.map.clear();
        std::size_t at = 0;
        const auto count = od_->value({map, 0});
        for (std::uint8_t k = 1; k <= count; ++k) {
          const auto entry = static_cast<std::uint32_t>(od_->value({map, k}));
          const ObjectAddress obj{static_cast<std::uint16_t>(entry >> 16), static_cast<std::uint8_t>(entry >> 8)};
          const PdoField* f = nullptr;
          for (const auto& pf : p.layout->fields) {
            if (pf.object && *pf.object == obj) f = &pf;
          }
          if (f == nullptr) {
            // Mapped an object we know but the profile does not describe: find any field that names it.
            for (const auto& layouts : {&profile_.rpdos, &profile_.tpdos}) {
              for (const auto& l : *layouts) {
                for (const auto& pf : l.fields) {
                  if (pf.object && *pf.object == obj) f = &pf;
                }
              }
            }
          }
          if (f == nullptr) return abort_code::kCannotMap;
          p.map.push_back({obj, f, at});
          at += size_of(f->type);
        }
      }
      p.valid = valid;
      p.cob_id = id;
      p.sync_count = 0;
      p.next_event_ns = now_ns_;
      return 0;
    };
    od_->add({comm, 2}, 1, true, 255).on_write = [this, i](std::uint64_t v) -> std::uint32_t {
      if (v > 240 && v < 252) return abort_code::kInvalidValue;  // reserved
      pdos_[i].type = static_cast<std::uint8_t>(v);
      return 0;
    };
    od_->add({comm, 5}, 2, true, 0).on_write = [this, i](std::uint64_t v) -> std::uint32_t {
      pdos_[i].event_ms = static_cast<std::uint16_t>(v);
      return 0;
    };
    od_->add({map, 0}, 1, true, 0).on_write = [this, i, map](std::uint64_t v) -> std::uint32_t {
      if (pdos_[i].valid) return abort_code::kDeviceState;  // disable the PDO first
      if (v > 8) return abort_code::kInvalidValue;
      std::size_t bits = 0;
      for (std::uint8_t k = 1; k <= v; ++k) {
        const auto entry = od_->value({map, k});
        if (entry == 0) return abort_code::kCannotMap;
        bits += entry & 0xFF;
      }
      return bits <= 64 ? 0u : abort_code::kPdoLength;
    };
    for (std::uint8_t k = 1; k <= 8; ++k) {
      od_->add({map, k}, 4, true, 0).on_write = [this, i, map](std::uint64_t v) -> std::uint32_t {
        if (od_->value({map, 0}) != 0) return abort_code::kDeviceState;  // set the count to 0 first
        if (v == 0) return 0;
        const ObjectAddress obj{static_cast<std::uint16_t>(v >> 16), static_cast<std::uint8_t>(v >> 8)};
        Dictionary::Entry* e = od_->find(obj);
        if (e == nullptr || e->size == 0) return abort_code::kCannotMap;
        if ((v & 0xFF) != 8 * e->size) return abort_code::kLengthMismatch;
        if (pdos_[i].receive ? !e->writable : !e->readable) return abort_code::kCannotMap;
        return 0;
      };
    }
  }
}

VirtualDrive::~VirtualDrive() = default;

void VirtualDrive::refuse_write(ObjectAddress a, std::uint32_t code) { refused_[a] = code; }

std::int8_t VirtualDrive::mode_of_operation() const {
  return static_cast<std::int8_t>(od_->value({0x6060, 0}));
}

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
  const auto hb = static_cast<std::int64_t>(od_->value({0x1017, 0})) * 1'000'000;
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
    if (p.receive && p.configurable && p.valid) deadline_ns = std::int64_t{p.event_ms} * 1'000'000;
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
      const std::int64_t period = std::int64_t{p.event_ms} * 1'000'000;
      p.next_event_ns += period * (1 + (now_ns - p.next_event_ns) / period);
    }
  }
  if (auto r = sdo_->poll(now_ns)) out.push_back(*r);
}

// ---- VirtualDriveNetwork -------------------------------------------------------------

VirtualDriveNetwork::VirtualDriveNetwork(std::unique_ptr<can::Bus> bus, std::int64_t cycle_ns)
    : bus_(std::move(bus)), cycle_ns_(cycle_ns) {}

VirtualDriveNetwork::~VirtualDriveNetwork() { stop(); }

VirtualDrive& VirtualDriveNetwork::add(DriveConfig config, DrivePlant& plant) {
  std::lock_guard lock(mutex_);
  drives_.push_back(std::make_unique<VirtualDrive>(std::move(config), plant));
  return *drives_.back();
}

void VirtualDriveNetwork::send(std::vector<can::Frame>& out) {
  for (const auto& f : out) bus_->send(f);
  out.clear();
}

void VirtualDriveNetwork::start() {
  {
    std::lock_guard lock(mutex_);
    std::vector<can::Frame> out;
    for (auto& d : drives_) d->power_on(clock::monotonic_ns(), out);
    send(out);
  }
  stop_ = false;
  thread_ = std::thread([this] { run(); });
}

void VirtualDriveNetwork::stop() {
  stop_ = true;
  if (thread_.joinable()) {
    bus_->wake();
    thread_.join();
  }
}

void VirtualDriveNetwork::with(
    const std::function<void(std::vector<std::unique_ptr<VirtualDrive>>&, std::int64_t, std::vector<can::Frame>&)>& fn) {
  std::lock_guard lock(mutex_);
  std::vector<can::Frame> out;
  fn(drives_, clock::monotonic_ns(), out);
  send(out);
}

can::BusStats VirtualDriveNetwork::bus_stats() const {
  std::lock_guard lock(mutex_);
  return bus_->stats();
}

void VirtualDriveNetwork::run() {
  std::array<can::Frame, 64> in{};
  std::vector<can::Frame> out;
  std::int64_t next = clock::monotonic_ns();
  while (!stop_) {
    const std::int64_t now = clock::monotonic_ns();
    const std::size_t n = bus_->receive(in, std::max<std::int64_t>(0, next - now));
    std::lock_guard lock(mutex_);
    const std::int64_t t = clock::monotonic_ns();
    for (std::size_t i = 0; i < n; ++i) {
      for (auto& d : drives_) d->on_frame(in[i], t, out);
    }
    if (t >= next) {
      for (auto& d : drives_) d->poll(t, out);
      next += cycle_ns_ * (1 + (t - next) / cycle_ns_);
    }
    send(out);
  }
}

}  // namespace chassis::canopen
