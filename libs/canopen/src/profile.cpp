#include "chassis/canopen/profile.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "chassis/core/units.hpp"

namespace chassis::canopen {
namespace {

using config::Node;

using units::ms_to_ns;

// Plausible ranges, argued in deploy/drives/README.md.
constexpr config::InRange<double> kStartupTimeout_ms{10.0, 60'000.0};
constexpr config::InRange<double> kPeriod_ms{1.0, 65'535.0};  // what 0x1017 and an event timer (u16 ms) hold
constexpr config::InRange<double> kSilence_ms{1.0, 200'000.0};  // three 16-bit periods and some
constexpr config::InRange<double> kFieldValue{-1e10, 1e10};
// A start-up write or constant field: any value of the widest integer field type.
constexpr config::InRange<std::int64_t> kIntegerField{-(std::int64_t{1} << 31), (std::int64_t{1} << 32) - 1};
constexpr config::InRange<std::uint16_t> kWord{0, 0xFFFF};

std::optional<ObjectAddress> parse_object(std::string_view s) {
  const auto colon = s.find(':');
  if (colon == std::string_view::npos) return std::nullopt;
  auto hex = [](std::string_view t, std::uint32_t max) -> std::optional<std::uint32_t> {
    if (t.size() > 2 && t[0] == '0' && (t[1] == 'x' || t[1] == 'X')) t.remove_prefix(2);
    if (t.empty() || t.size() > 4) return std::nullopt;
    std::uint32_t v = 0;
    for (char c : t) {
      int d = -1;
      if (c >= '0' && c <= '9') d = c - '0';
      else if (c >= 'a' && c <= 'f') d = c - 'a' + 10;
      else if (c >= 'A' && c <= 'F') d = c - 'A' + 10;
      if (d < 0) return std::nullopt;
      v = v * 16 + static_cast<std::uint32_t>(d);
    }
    if (v > max) return std::nullopt;
    return v;
  };
  const auto index = hex(s.substr(0, colon), 0xFFFF);
  const auto sub = hex(s.substr(colon + 1), 0xFF);
  if (!index || !sub) return std::nullopt;
  return ObjectAddress{static_cast<std::uint16_t>(*index), static_cast<std::uint8_t>(*sub)};
}

ObjectAddress read_object(const Node& parent, std::string_view key) {
  const Node n = parent.at(key);
  const auto text = n.as<std::string>();
  const auto a = parse_object(text);
  if (!a) n.fail_expected("an object address INDEX:SUB in hex, like 0x6060:00");
  return *a;
}

FieldType read_type(const Node& parent, std::string_view key) {
  const Node n = parent.at(key);
  const auto t = parse_field_type(n.as<std::string>());
  if (!t) n.fail_expected("one of uint8, int8, uint16, int16, uint32, int32, float32");
  return *t;
}

// Which units a signal may be given in, and in which direction it flows.
struct SignalRule {
  Signal signal;
  bool to_drive;  // in an RPDO
  std::vector<Unit> units;
  bool integer_16 = false;  // a 16-bit word, no scaling
};
const std::vector<SignalRule>& rules() {
  static const std::vector<SignalRule> r = {
      {Signal::Controlword, true, {Unit::None}, true},
      {Signal::TargetVelocity, true, {Unit::Rpm, Unit::RadPerS, Unit::CountsPerS}},
      {Signal::Throttle, true, {Unit::Percent}},
      {Signal::Statusword, false, {Unit::None}, true},
      {Signal::ActualVelocity, false, {Unit::Rpm, Unit::RadPerS, Unit::CountsPerS}},
      {Signal::Position, false, {Unit::Counts, Unit::Rad, Unit::Rev}},
      {Signal::Current, false, {Unit::Ampere}},
      {Signal::Temperature, false, {Unit::DegC}},
      {Signal::MotorTemperature, false, {Unit::DegC}},
      {Signal::FaultCode, false, {Unit::None}},
  };
  return r;
}

PdoField read_field_node(const Node& n, std::size_t default_offset, bool receive) {
  PdoField f;
  if (auto s = n.child("signal")) {
    const auto text = s->as<std::string>();
    const auto sig = parse_signal(text);
    if (!sig) {
      s->fail_expected(
          "a signal: none, controlword, target_velocity, throttle (RPDO); statusword, actual_velocity, position, "
          "current, temperature, motor_temperature, fault_code (TPDO)");
    }
    f.signal = *sig;
  }
  f.name = n.get_or<std::string>("name", std::string(to_string(f.signal)));
  if (f.signal == Signal::None && !n.has("name")) n.fail("a field without a signal needs a name");
  f.type = read_type(n, "type");
  f.offset = n.get_or<std::size_t>("offset", default_offset, config::in_range<std::size_t>(0, 7));
  f.scale = n.get_or<double>("scale", 1.0, config::magnitude_in_range(1e-6, 1e6));
  f.bias = n.get_or<double>("bias", 0.0, config::in_range(-1e6, 1e6));
  if (auto u = n.child("unit")) {
    const auto unit = parse_unit(u->as<std::string>());
    if (!unit) u->fail_expected("a unit: 1, rpm, rad/s, counts/s, counts, rad, rev, %, A, V, degC, km/h");
    f.unit = *unit;
  }
  f.min = n.find<double>("min", kFieldValue);
  f.max = n.find<double>("max", kFieldValue);
  if (f.min && f.max && *f.min > *f.max) n.at("min").fail("min exceeds max (" + std::to_string(*f.max) + ")");
  if (n.has("value")) f.constant = n.get<std::int64_t>("value", kIntegerField);
  if (n.has("object")) f.object = read_object(n, "object");

  if (f.signal != Signal::None) {
    const auto& r = *std::find_if(rules().begin(), rules().end(), [&](const SignalRule& x) { return x.signal == f.signal; });
    if (r.to_drive != receive) {
      n.at("signal").fail(std::string("signal '") + std::string(to_string(f.signal)) + "' flows " +
                          (r.to_drive ? "to the drive: it belongs in an rpdo" : "from the drive: it belongs in a tpdo"));
    }
    if (std::find(r.units.begin(), r.units.end(), f.unit) == r.units.end()) {
      std::string allowed;
      for (auto u : r.units) allowed += (allowed.empty() ? "'" : ", '") + std::string(to_string(u)) + "'";
      (n.has("unit") ? n.at("unit") : n).fail(std::string("signal '") + std::string(to_string(f.signal)) +
                                               "' needs unit " + allowed + ", got '" + std::string(to_string(f.unit)) + "'");
    }
    if (r.integer_16 && (f.type != FieldType::U16 || f.scale != 1.0 || f.bias != 0.0)) {
      n.at("type").fail(std::string("signal '") + std::string(to_string(f.signal)) + "' is a 16-bit word: type uint16, no scale or bias");
    }
    if (f.signal == Signal::FaultCode && f.type == FieldType::F32) n.at("type").fail("a fault code is an integer type");
    if (f.constant) n.at("value").fail("a field with a signal cannot have a constant value");
  } else if (receive && !f.constant) {
    n.fail("field '" + f.name + "' in an rpdo needs a signal or a constant value (what else would be sent?)");
  }
  return f;
}

PdoLayout read_layout(const Node& n, bool receive) {
  PdoLayout p;
  p.name = n.get<std::string>("name");
  p.number = n.get_or<int>("number", 0, config::in_range(0, 4));
  {
    const Node c = n.at("cob_id");
    const auto id = parse_cob_id(c.as<std::string>());
    if (!id) c.fail_expected("an 11-bit COB-ID such as 0x226, or BASE + node such as '0x200 + node'");
    p.cob_id = *id;
  }
  p.configure = n.get_or<bool>("configure", false);
  const auto kind = n.get_enum_or<Transmission>("transmission", Transmission::Event,
                                                {{"sync", Transmission::Sync}, {"event", Transmission::Event}});
  p.transmission = kind;
  p.sync_every = n.get_or<int>("sync_every", 1, config::in_range(1, 240));
  if (n.has("sync_every") && kind != Transmission::Sync) n.at("sync_every").fail("sync_every applies to transmission: sync only");
  if (receive) {
    if (n.has("period_ms")) n.at("period_ms").fail("an rpdo is sent at the gateway's control rate (rate_hz), not on its own period");
    if (n.has("timeout_ms")) n.at("timeout_ms").fail("timeout_ms applies to tpdos (the drive's own watchdog is drive_watchdog_ms)");
  } else {
    if (kind == Transmission::Event) {
      p.period_ns = ms_to_ns(n.get<double>("period_ms", kPeriod_ms));
    } else if (n.has("period_ms")) {
      n.at("period_ms").fail("a sync tpdo comes with every sync_every-th SYNC; period_ms is for transmission: event");
    }
    if (auto t = n.find<double>("timeout_ms", kSilence_ms)) p.timeout_ns = ms_to_ns(*t);
  }
  std::size_t at = 0;
  const Node fields = n.at("fields");
  const auto items = fields.items();
  if (items.empty()) fields.fail("a PDO needs at least one field");
  for (const Node& item : items) {
    p.fields.push_back(read_field_node(item, at, receive));
    at = p.fields.back().offset + size_of(p.fields.back().type);
  }
  std::size_t end = 0;
  for (const auto& f : p.fields) end = std::max(end, f.offset + size_of(f.type));
  p.dlc = n.get_or<std::uint8_t>("dlc", static_cast<std::uint8_t>(std::min<std::size_t>(end, 8)),
                                 config::in_range<std::uint8_t>(0, 8));
  if (const auto why = check_layout(p); !why.empty()) n.fail(why);
  return p;
}

}  // namespace

std::string_view to_string(DriveKind k) { return k == DriveKind::Cia402 ? "cia402" : "vcl"; }

const PdoField* DriveProfile::rpdo_field(Signal s) const {
  for (const auto& p : rpdos) {
    if (const auto* f = p.find(s)) return f;
  }
  return nullptr;
}

const PdoField* DriveProfile::tpdo_field(Signal s) const {
  for (const auto& p : tpdos) {
    if (const auto* f = p.find(s)) return f;
  }
  return nullptr;
}

std::string DriveProfile::fault_name(std::uint16_t code) const {
  const auto it = fault_names.find(code);
  return it == fault_names.end() ? std::string() : it->second;
}

DriveProfile load_profile(const Node& root) {
  DriveProfile p;
  p.source = root.file();
  p.name = root.get<std::string>("name");
  p.kind = root.get_enum<DriveKind>("kind", {{"cia402", DriveKind::Cia402}, {"vcl", DriveKind::Vcl}});
  p.byte_order = root.get_enum_or<ByteOrder>("byte_order", ByteOrder::Little,
                                             {{"little", ByteOrder::Little}, {"big", ByteOrder::Big}});
  if (auto s = root.child("startup")) {
    p.reset_on_startup = s->get_or<bool>("reset_node", true);
    p.boot_timeout_ns = ms_to_ns(s->get_or<double>("boot_timeout_ms", 3000, kStartupTimeout_ms));
    p.enable_timeout_ns = ms_to_ns(s->get_or<double>("enable_timeout_ms", 2000, kStartupTimeout_ms));
    p.sdo_timeout_ns = ms_to_ns(s->get_or<double>("sdo_timeout_ms", 200, config::in_range(1.0, 10'000.0)));
    p.device_profile = s->find<std::uint16_t>("device_profile", kWord);
    if (auto w = s->child("writes")) {
      for (const Node& item : w->items()) {
        StartupWrite sw;
        sw.object = read_object(item, "object");
        sw.type = read_type(item, "type");
        if (sw.type == FieldType::F32) item.at("type").fail("start-up writes take integer types");
        sw.value = item.get<std::int64_t>("value", kIntegerField);
        sw.name = item.get_or<std::string>("name", to_string(sw.object));
        const auto n = size_of(sw.type);
        const bool fits = is_signed(sw.type)
                              ? sw.value >= -(std::int64_t{1} << (8 * n - 1)) && sw.value < (std::int64_t{1} << (8 * n - 1))
                              : sw.value >= 0 && sw.value < (std::int64_t{1} << (8 * n));
        if (!fits) item.at("value").fail("value does not fit in " + std::string(to_string(sw.type)));
        p.startup.push_back(sw);
      }
    }
  } else {
    p.boot_timeout_ns = ms_to_ns(3000);
    p.enable_timeout_ns = ms_to_ns(2000);
    p.sdo_timeout_ns = ms_to_ns(200);
  }
  {
    const Node h = root.at("heartbeat");
    const double period_ms = h.get<double>("period_ms", kPeriod_ms);
    p.heartbeat_period_ns = ms_to_ns(period_ms);
    p.configure_heartbeat = h.get_or<bool>("configure", false);
    if (p.configure_heartbeat && period_ms > 65535) h.at("period_ms").fail("0x1017 holds at most 65535 ms");
    p.heartbeat_timeout_ns = ms_to_ns(h.get_or<double>("timeout_ms", 3 * period_ms, kSilence_ms));
    if (p.heartbeat_timeout_ns <= p.heartbeat_period_ns) {
      h.at("timeout_ms").fail("the heartbeat timeout must exceed the heartbeat period (" + std::to_string(period_ms) +
                              " ms), or every on-time heartbeat would count as late");
    }
  }
  p.drive_watchdog_ns = ms_to_ns(root.get_or<double>("drive_watchdog_ms", 0, config::in_range(0.0, 65'535.0)));
  p.full_scale_rpm = root.find<double>("full_scale_rpm", config::in_range(1.0, 100'000.0));
  p.standstill_rpm = root.get_or<double>("standstill_rpm", 10, config::in_range(0.01, 1000.0));
  if (auto fc = root.child("fault_code")) {
    p.fault_code.kind = fc->get_enum<FaultCodeSource::Kind>(
        "source", {{"emcy_error_code", FaultCodeSource::Kind::EmcyErrorCode},
                   {"emcy_vendor", FaultCodeSource::Kind::EmcyVendor},
                   {"pdo", FaultCodeSource::Kind::Pdo}});
    if (p.fault_code.kind == FaultCodeSource::Kind::EmcyVendor) {
      p.fault_code.type = read_type(*fc, "type");
      if (p.fault_code.type == FieldType::F32) fc->at("type").fail("a fault code is an integer type");
      p.fault_code.offset = fc->get<std::size_t>("offset", config::in_range<std::size_t>(0, 4));
      if (p.fault_code.offset + size_of(p.fault_code.type) > 5) {
        fc->at("offset").fail("the field does not fit in the 5 manufacturer-specific bytes of an EMCY");
      }
    }
  }
  if (auto names = root.child("fault_names")) {
    for (const Node& item : names->items()) {
      p.fault_names[item.get<std::uint16_t>("code", kWord)] = item.get<std::string>("name");
    }
  }
  for (const Node& item : root.at("rpdo").items()) p.rpdos.push_back(read_layout(item, true));
  for (const Node& item : root.at("tpdo").items()) p.tpdos.push_back(read_layout(item, false));

  // Across PDOs: each signal once, each COB-ID once.
  std::set<Signal> seen;
  std::set<std::pair<std::uint32_t, bool>> ids;
  auto check = [&](const std::vector<PdoLayout>& list, const char* key) {
    const auto nodes = root.at(key).items();
    for (std::size_t i = 0; i < list.size(); ++i) {
      if (!ids.insert({list[i].cob_id.value, list[i].cob_id.plus_node}).second) {
        nodes[i].at("cob_id").fail("COB-ID " + to_string(list[i].cob_id) + " is used by another PDO of this profile");
      }
      const auto fields = nodes[i].at("fields").items();
      for (std::size_t k = 0; k < list[i].fields.size(); ++k) {
        const auto s = list[i].fields[k].signal;
        if (s != Signal::None && !seen.insert(s).second) {
          fields[k].at("signal").fail("signal '" + std::string(to_string(s)) + "' is carried by another field already");
        }
      }
    }
  };
  check(p.rpdos, "rpdo");
  check(p.tpdos, "tpdo");
  const Node rp = root.at("rpdo");
  const Node tp = root.at("tpdo");
  if (!p.rpdo_field(Signal::TargetVelocity) && !p.rpdo_field(Signal::Throttle)) {
    rp.fail("no rpdo field carries the command: give one signal target_velocity or throttle");
  }
  if (!p.tpdo_field(Signal::ActualVelocity)) tp.fail("no tpdo field carries signal actual_velocity: the wheel speed is what the controller needs");
  if (p.kind == DriveKind::Cia402) {
    if (!p.rpdo_field(Signal::Controlword)) rp.fail("a cia402 drive needs signal controlword (0x6040) in an rpdo");
    if (!p.tpdo_field(Signal::Statusword)) tp.fail("a cia402 drive needs signal statusword (0x6041) in a tpdo");
  }
  if (p.rpdo_field(Signal::Throttle) && !p.full_scale_rpm) {
    root.fail("a throttle command needs full_scale_rpm (the motor speed of 100 %) to turn wheel speeds into throttle");
  }
  if (p.fault_code.kind == FaultCodeSource::Kind::Pdo && !p.tpdo_field(Signal::FaultCode)) {
    root.at("fault_code").fail("source: pdo, but no tpdo field carries signal fault_code");
  }
  root.check_all_used();  // a profile is a document of its own
  return p;
}

std::shared_ptr<const DriveProfile> load_profile_file(const std::filesystem::path& path) {
  return std::make_shared<const DriveProfile>(load_profile(Node::load_file(path)));
}

std::vector<DriveConfig> load_drives(const Node& root, const std::filesystem::path& base_dir, std::size_t wheel_count) {
  std::map<std::string, std::shared_ptr<const DriveProfile>> profiles;
  auto profile = [&](const Node& parent) {
    const auto rel = parent.get<std::string>("profile");
    std::filesystem::path path(rel);
    if (path.is_relative()) path = base_dir / path;
    const auto key = path.lexically_normal().string();
    auto it = profiles.find(key);
    if (it == profiles.end()) it = profiles.emplace(key, load_profile_file(path)).first;
    return it->second;
  };
  std::shared_ptr<const DriveProfile> fallback;
  if (root.has("profile")) fallback = profile(root);
  std::vector<DriveConfig> out;
  const Node list = root.at("drives");
  std::set<int> wheels;
  std::set<int> nodes;
  for (const Node& d : list.items()) {
    DriveConfig c;
    c.name = d.get<std::string>("name");
    c.node = d.get<NodeId>("node_id", config::in_range<NodeId>(1, kMaxNodeId));
    c.wheel = d.get<int>("wheel", config::in_range(0, static_cast<int>(wheel_count) - 1));
    c.direction = d.get<int>("direction", config::one_of({-1, 1}));
    c.gear_ratio = d.get<double>("gear_ratio", config::in_range(0.1, 500.0));
    c.encoder_counts_per_rev = d.get_or<double>("encoder_counts_per_rev", 0, config::in_range(0.0, 1e8));
    if (d.has("profile")) {
      c.profile = profile(d);
    } else if (fallback) {
      c.profile = fallback;
    } else {
      d.fail("no profile: give one here or a default 'profile' at the top of the file");
    }
    if (!wheels.insert(c.wheel).second) d.at("wheel").fail("wheel " + std::to_string(c.wheel) + " has another drive already");
    if (!nodes.insert(c.node).second) d.at("node_id").fail("node id " + std::to_string(c.node) + " is used by another drive");
    auto needs_counts = [&](const std::vector<PdoLayout>& list) {
      for (const auto& p : list) {
        for (const auto& f : p.fields) {
          if (f.unit == Unit::Counts || f.unit == Unit::CountsPerS) return &f;
        }
      }
      return static_cast<const PdoField*>(nullptr);
    };
    const PdoField* counted = needs_counts(c.profile->rpdos);
    if (counted == nullptr) counted = needs_counts(c.profile->tpdos);
    if (counted != nullptr && c.encoder_counts_per_rev <= 0) {
      d.fail("profile '" + c.profile->name + "' gives field '" + counted->name +
             "' in encoder counts: this drive needs encoder_counts_per_rev > 0");
    }
    out.push_back(std::move(c));
  }
  if (out.size() != wheel_count) {
    list.fail("expected " + std::to_string(wheel_count) + " drives (one per wheel), got " + std::to_string(out.size()));
  }
  return out;
}

std::vector<DriveConfig> load_drives_file(const std::filesystem::path& path, std::size_t wheel_count) {
  const Node root = Node::load_file(path);
  auto drives = load_drives(root, path.parent_path(), wheel_count);
  root.check_all_used();
  return drives;
}

}  // namespace chassis::canopen
