// A simulated drive's object dictionary, as the constructor builds it: the
// CiA 301 communication objects, CiA 402's, the objects the profile's fields
// name bound to what they mean, and the PDO communication and mapping
// objects with the rules a master's writes must follow.
#include <array>

#include "chassis/canopen_sim/virtual_drive.hpp"
#include "dictionary.hpp"

namespace chassis::canopen_sim {

using namespace canopen;

namespace {

// The raw value a field's encoding gives an engineering value (OD contents).
std::uint64_t raw_of(const PdoField& field, double value) {
  PdoField f = field;
  f.offset = 0;
  std::array<std::uint8_t, 8> b{};
  write_field(f, value, b, ByteOrder::Little);
  return from_le(std::span<const std::uint8_t>(b.data(), size_of(f.type)));
}

}  // namespace

VirtualDrive::VirtualDrive(DriveConfig config, DrivePlant& plant)
    : config_(std::move(config)), profile_(*config_.profile), plant_(plant), od_(std::make_unique<Dictionary>()) {
  sdo_ = std::make_unique<SdoServer>(config_.node, *od_);
  add_communication_objects();
  if (profile_.kind == DriveKind::Cia402) add_cia402_objects();
  bind_profile_objects();
  add_pdos();
  for (std::size_t i = 0; i < pdos_.size(); ++i) {
    if (pdos_[i].configurable) add_pdo_objects(i);
  }
}

VirtualDrive::~VirtualDrive() = default;

void VirtualDrive::add_communication_objects() {
  const bool is402 = profile_.kind == DriveKind::Cia402;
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
}

void VirtualDrive::add_cia402_objects() {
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
void VirtualDrive::bind_profile_objects() {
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
}

// PDOs: those the master configures get their CiA 301 objects, disabled
// until it does; the others are fixed, as a VCL program defines them.
void VirtualDrive::add_pdos() {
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
}

void VirtualDrive::add_pdo_objects(std::size_t i) {
  Pdo& pdo = pdos_[i];
  const int n = pdo.layout->number;
  const auto comm = static_cast<std::uint16_t>((pdo.receive ? 0x1400 : 0x1800) + n - 1);
  const auto map = static_cast<std::uint16_t>((pdo.receive ? 0x1600 : 0x1A00) + n - 1);
  const std::uint32_t default_id = pdo.layout->cob_id.resolve(config_.node) | 0x80000000u;
  od_->add({comm, 0}, 1, false, 5);
  od_->add({comm, 1}, 4, true, default_id).on_write = [this, i, map](std::uint64_t v) { return on_pdo_cob_id(i, map, v); };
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

std::uint32_t VirtualDrive::on_pdo_cob_id(std::size_t i, std::uint16_t map, std::uint64_t v) {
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
}

void VirtualDrive::refuse_write(ObjectAddress a, std::uint32_t code) { od_->refuse_write(a, code); }

std::int8_t VirtualDrive::mode_of_operation() const {
  return static_cast<std::int8_t>(od_->value({0x6060, 0}));
}

}  // namespace chassis::canopen_sim
