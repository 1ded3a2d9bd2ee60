// Vendor selection and the thin, vendor-neutral front of the DDS API.
#include <cerrno>
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "backend.hpp"
#include "chassis/core/clock.hpp"
#include "chassis/dds/dds.hpp"

#ifndef CHASSIS_DEFAULT_DEPLOY_DIR
#error "CHASSIS_DEFAULT_DEPLOY_DIR must be defined by the build"
#endif

namespace chassis::dds {

std::string_view to_string(Vendor v) {
  switch (v) {
    case Vendor::FastDds: return "fastdds";
    case Vendor::CycloneDds: return "cyclonedds";
  }
  return "?";
}

std::optional<Vendor> parse_vendor(std::string_view s) {
  if (s == "fastdds") return Vendor::FastDds;
  if (s == "cyclonedds") return Vendor::CycloneDds;
  return std::nullopt;
}

namespace {

std::string format_duration(std::chrono::nanoseconds d) {
  const auto ns = d.count();
  std::ostringstream o;
  if (ns % 1'000'000 == 0) {
    o << ns / 1'000'000 << "ms";
  } else if (ns % 1000 == 0) {
    o << ns / 1000 << "us";
  } else {
    o << ns << "ns";
  }
  return o.str();
}

}  // namespace

std::string to_string(const Qos& q) {
  std::ostringstream o;
  o << (q.reliability == Reliability::Reliable ? "reliable" : "best_effort") << ' '
    << (q.durability == Durability::TransientLocal ? "transient_local" : "volatile") << " depth=" << q.depth;
  if (q.deadline.count() > 0) o << " deadline=" << format_duration(q.deadline);
  if (q.liveliness_lease.count() > 0) o << " liveliness=" << format_duration(q.liveliness_lease);
  return o.str();
}

ParticipantOptions ParticipantOptions::from_environment(std::string name) {
  ParticipantOptions o;
  o.name = std::move(name);
  if (const char* v = std::getenv("CHASSIS_DDS"); v != nullptr && *v != '\0') {
    auto vendor = parse_vendor(v);
    if (!vendor) {
      throw Error(std::string("CHASSIS_DDS: expected 'fastdds' or 'cyclonedds', got '") + v + "'");
    }
    o.vendor = *vendor;
  }
  if (const char* v = std::getenv("CHASSIS_DDS_DOMAIN"); v != nullptr && *v != '\0') {
    char* end = nullptr;
    errno = 0;
    const long d = std::strtol(v, &end, 10);
    // 232 is the highest domain id whose RTPS ports fit in 16 bits.
    if (errno != 0 || end == v || *end != '\0' || d < 0 || d > 232) {
      throw Error(std::string("CHASSIS_DDS_DOMAIN: expected an integer 0..232, got '") + v + "'");
    }
    o.domain_id = static_cast<std::uint32_t>(d);
  }
  if (const char* v = std::getenv("CHASSIS_DDS_PARTITION"); v != nullptr) o.partition = v;
  if (const char* v = std::getenv("CHASSIS_DDS_CONFIG"); v != nullptr) o.vendor_config = v;
  if (const char* v = std::getenv("CHASSIS_DDS_CONFIG_DIR"); v != nullptr) o.vendor_config_dir = v;
  if (const char* v = std::getenv("CHASSIS_DDS_SECURITY"); v != nullptr && *v != '\0') {
    o.security = SecurityFiles::in_directory(v);
  }
  return o;
}

std::string_view vendor_config_name(Vendor v) {
  switch (v) {
    case Vendor::FastDds: return "fastdds.xml";
    case Vendor::CycloneDds: return "cyclonedds.xml";
  }
  return "?";
}

std::string shipped_vendor_config(Vendor v) {
  std::string dir = CHASSIS_DEFAULT_DEPLOY_DIR;
  if (const char* d = std::getenv("CHASSIS_DEPLOY_DIR"); d != nullptr && *d != '\0') dir = d;
  return dir + "/dds/" + std::string(vendor_config_name(v));
}

Participant::Participant(ParticipantOptions options) {
  if (options.domain_id > 232) {
    throw Error("domain id " + std::to_string(options.domain_id) + " out of range 0..232");
  }
  // Checked here, with messages that name the file: the vendors refuse bad
  // files too, but hardly say which or why.
  std::optional<IdentityInfo> identity;
  if (options.security) identity = check_security_files(*options.security);
  switch (options.vendor) {
    case Vendor::FastDds: impl_ = detail::make_fastdds_participant(options); break;
    case Vendor::CycloneDds: impl_ = detail::make_cyclone_participant(options); break;
  }
  impl_->identity = std::move(identity);
}

const std::optional<IdentityInfo>& Participant::identity() const { return impl_->identity; }

std::string_view Participant::identity_of(const std::array<std::uint8_t, 16>& guid) const {
  return impl_->identity_of(guid);
}

Participant::~Participant() = default;
Participant::Participant(Participant&&) noexcept = default;
Participant& Participant::operator=(Participant&&) noexcept = default;

const ParticipantOptions& Participant::options() const { return impl_->options(); }

void Participant::watch_discovery(std::function<void(const DiscoveredEndpoint&)> on_endpoint) {
  impl_->watch_discovery(std::move(on_endpoint));
}

void Participant::watch_participants(std::function<void(const DiscoveredParticipant&)> on_participant) {
  impl_->watch_participants(std::move(on_participant));
}

RawWriter::RawWriter(const Participant& p, std::string_view topic, std::string_view type_name, const Qos& qos,
                     WriterEvents events) {
  detail::EndpointType type{std::string(type_name), std::nullopt, true};
  for (const auto& t : msg::kTopicTypes) {
    if (t.name == type_name) type.id = t.id;
  }
  impl_ = detail::make_writer(p, topic, type, qos, std::move(events));
}

RawReader::RawReader(const Participant& p, std::string_view topic, std::string_view type_name, const Qos& qos,
                     Callback on_sample, ReaderEvents events) {
  detail::EndpointType type{std::string(type_name), std::nullopt, true};
  for (const auto& t : msg::kTopicTypes) {
    if (t.name == type_name) type.id = t.id;
  }
  impl_ = detail::make_reader(p, topic, type, qos, {}, std::move(on_sample), std::move(events));
}

std::vector<std::uint8_t> serialize(msg::TypeId id, const void* sample) { return detail::fastdds_serialize(id, sample); }

bool deserialize(msg::TypeId id, std::span<const std::uint8_t> cdr, void* sample) {
  return detail::fastdds_deserialize(id, cdr, sample);
}

namespace detail {
namespace {

// Both vendors must accept every name, so only what the DDS specification
// allows everywhere: letters, digits, '_' and '/' as a separator.
void check_topic_name(std::string_view topic) {
  if (topic.empty()) throw Error("empty topic name");
  for (char c : topic) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '/';
    if (!ok) {
      throw Error("topic name '" + std::string(topic) + "': character '" + std::string(1, c) +
                  "' is not allowed (letters, digits, '_' and '/' only)");
    }
  }
}

}  // namespace

void WriterDeleter::operator()(WriterBackend* w) const { delete w; }
void ReaderDeleter::operator()(ReaderBackend* r) const { delete r; }

WriterPtr make_writer(const Participant& p, std::string_view topic, const EndpointType& type, const Qos& qos,
                      WriterEvents events) {
  check_topic_name(topic);
  if (qos.depth < 1) throw Error("writer on '" + std::string(topic) + "': history depth must be >= 1");
  return p.backend()->create_writer(topic, type, qos, std::move(events));
}

ReaderPtr make_reader(const Participant& p, std::string_view topic, const EndpointType& type, const Qos& qos,
                      SampleCallback on_sample, RawCallback on_raw, ReaderEvents events) {
  check_topic_name(topic);
  if (qos.depth < 1) throw Error("reader on '" + std::string(topic) + "': history depth must be >= 1");
  return p.backend()->create_reader(topic, type, qos, std::move(on_sample), std::move(on_raw), std::move(events));
}

bool write(WriterBackend& w, const void* sample) { return w.write(sample); }
bool write_raw(WriterBackend& w, std::span<const std::uint8_t> cdr) { return w.write_raw(cdr); }
bool take(ReaderBackend& r, void* sample, SampleInfo* info) { return r.take(sample, info); }
bool take_raw(ReaderBackend& r, std::vector<std::uint8_t>& cdr, SampleInfo* info) { return r.take_raw(cdr, info); }
std::int32_t matched(const WriterBackend& w) { return w.matched(); }
std::int32_t matched(const ReaderBackend& r) { return r.matched(); }
std::int64_t wall_clock_ns() { return clock::wall_ns(); }

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot read DDS vendor configuration '" + path + "'");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string absolute_path(const std::string& path) {
  return path.empty() || path[0] == '/' ? path : std::filesystem::absolute(path).string();
}

std::string resolve_vendor_config(const ParticipantOptions& options, const char* vendor_env) {
  if (!options.vendor_config.empty()) return options.vendor_config;
  if (!options.vendor_config_dir.empty()) {
    // A directory made for this host: falling back to another file would put
    // the process on the wrong interface, silently apart from its peers.
    const std::string path = options.vendor_config_dir + "/" + std::string(vendor_config_name(options.vendor));
    if (std::ifstream(path).good()) return path;
    throw Error("CHASSIS_DDS_CONFIG_DIR '" + options.vendor_config_dir + "' has no " +
                std::string(vendor_config_name(options.vendor)) + " (chassis-launch writes one per vendor)");
  }
  if (const char* v = std::getenv(vendor_env); v != nullptr && *v != '\0') return {};
  return shipped_vendor_config(options.vendor);
}

}  // namespace detail
}  // namespace chassis::dds
