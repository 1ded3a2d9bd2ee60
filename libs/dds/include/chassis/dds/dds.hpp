// The one DDS API of the stack. Services see participants, typed writers and
// readers, raw (serialized) writers and readers, QoS profiles and the status
// events a safety layer needs; which vendor carries the traffic (Fast DDS or
// Cyclone DDS) is chosen per process at run time and named nowhere above this.
//
// Threading: reader callbacks and status events run on the vendor's listener
// thread. Keep them short; hand data to a real-time loop through
// chassis::rt's lock-free buffers, never by blocking. A Writer is used from
// one thread at a time (it numbers the samples it stamps).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "chassis/dds/qos.hpp"
#include "chassis/dds/security.hpp"
#include "chassis/msg/types.hpp"

namespace chassis::dds {

enum class Vendor { FastDds, CycloneDds };
std::string_view to_string(Vendor v);                  // "fastdds", "cyclonedds"
std::optional<Vendor> parse_vendor(std::string_view);  // accepts those names

// Raised for anything that stops an entity from being created: bad options,
// an unreadable vendor configuration, a vendor error (with its return code).
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ParticipantOptions {
  Vendor vendor = Vendor::CycloneDds;
  std::uint32_t domain_id = 0;
  std::string partition;  // empty: the default partition
  std::string name;       // "<service>@<host>"; stamped into every header's `source`
  // Which vendor XML (Fast DDS profiles file / Cyclone config) is used, first
  // match wins:
  //   1. `vendor_config`, a file for this vendor;
  //   2. `vendor_config_dir`/<vendor>.xml (vendor_config_name()): a directory
  //      holding both vendors' files, as chassis-launch generates per host —
  //      it must hold the file, or creating the participant fails;
  //   3. the user's FASTRTPS_DEFAULT_PROFILES_FILE / CYCLONEDDS_URI, if set;
  //   4. the shipped deploy/dds/<vendor>.xml (shipped_vendor_config()).
  std::string vendor_config;
  std::string vendor_config_dir;
  // DDS Security: set, the participant authenticates with these files and is
  // subject to their governance and permissions, or is not created at all
  // (never an unsecured participant instead); unset, no security.
  std::optional<SecurityFiles> security;

  // CHASSIS_DDS (vendor), CHASSIS_DDS_DOMAIN, CHASSIS_DDS_PARTITION,
  // CHASSIS_DDS_CONFIG, CHASSIS_DDS_CONFIG_DIR and CHASSIS_DDS_SECURITY (an
  // identity directory, SecurityFiles::in_directory) from the environment,
  // over the defaults above. Throws Error naming the variable when a value is
  // invalid.
  static ParticipantOptions from_environment(std::string name);
};

// "fastdds.xml" / "cyclonedds.xml": the vendor's file in deploy/dds/ and in a
// `vendor_config_dir`.
std::string_view vendor_config_name(Vendor v);
// The shipped single-host configuration, deploy/dds/<vendor>.xml
// (CHASSIS_DEPLOY_DIR overrides where deploy/ is): what multi-host
// configurations are derived from.
std::string shipped_vendor_config(Vendor v);

// Per-sample metadata.
struct SampleInfo {
  std::int64_t source_stamp_ns = 0;  // DDS source timestamp (writer's wall clock)
  std::int64_t receive_stamp_ns = 0; // wall clock when this process took it
  // The GUID of the writer that sent it (12-byte participant prefix, 4-byte
  // entity id).
  std::array<std::uint8_t, 16> writer_guid{};
  // Under DDS Security: "<service>@<host>", the CN of the certificate the
  // writer's participant authenticated with, from its GUID prefix (which the
  // vendors bind to the certificate's subject, security.hpp) and the
  // keystore's peers.pem. Empty without security, and for a writer whose
  // GUID matches no identity there: refuse it then, do not fall back to
  // header.source. Points into the participant: valid while it lives.
  std::string_view writer_identity;

  // Which DDS writer sent it: opaque, the same for every sample of one writer
  // and different between writers as this reader sees them (a restarted
  // process is a new writer); 0 unknown. Unlike header.source, which the
  // writer fills in, the vendor sets it (libs/service's EStopMonitor tells a
  // release by the writer that engaged from one written under its name).
  std::uint64_t writer_key = 0;
};

struct MatchedStatus {
  std::int32_t current = 0;  // peers matched now
  std::int32_t change = 0;   // since the last event (+ matched, - unmatched)
};
struct LivelinessStatus {
  std::int32_t alive = 0;      // writers currently alive
  std::int32_t not_alive = 0;  // writers whose lease ran out (e.g. a killed process)
  std::int32_t alive_change = 0;
  std::int32_t not_alive_change = 0;
};
struct DeadlineStatus {
  std::int32_t total = 0;  // deadline misses so far
  std::int32_t change = 0;
};

struct ReaderEvents {
  std::function<void(const MatchedStatus&)> matched;
  std::function<void(const DeadlineStatus&)> deadline_missed;     // no sample within the deadline
  std::function<void(const LivelinessStatus&)> liveliness_changed;
};
struct WriterEvents {
  std::function<void(const MatchedStatus&)> matched;
  std::function<void(const DeadlineStatus&)> deadline_missed;     // we did not write within the deadline
  std::function<void()> liveliness_lost;
};

// An endpoint seen on the domain, from the vendor's built-in discovery.
struct DiscoveredEndpoint {
  enum class Kind { Writer, Reader };
  Kind kind = Kind::Writer;
  bool alive = true;  // false: it went away
  std::string topic;
  std::string type_name;
  std::vector<std::string> partitions;
  Qos qos;
  std::string guid;  // hex, unique per endpoint
};

// A participant seen on the domain, from the vendor's discovery.
struct DiscoveredParticipant {
  std::string guid;      // hex of its 12-byte GUID prefix
  std::string name;      // the name it announces ("<service>@<host>"), if any
  // Under DDS Security, the identity it authenticated as (peers.pem), if
  // any (Participant::identity_of).
  std::string identity;
  bool alive = true;     // false: it went away
  // It tried to join and failed authentication or access control. Only Fast
  // DDS reports such participants; Cyclone DDS keeps them to itself.
  bool refused = false;
};

namespace detail {
class ParticipantBackend;
class WriterBackend;
class ReaderBackend;
}  // namespace detail

class Participant {
 public:
  explicit Participant(ParticipantOptions options);
  ~Participant();
  Participant(Participant&&) noexcept;
  Participant& operator=(Participant&&) noexcept;

  [[nodiscard]] const ParticipantOptions& options() const;
  [[nodiscard]] Vendor vendor() const { return options().vendor; }
  [[nodiscard]] const std::string& name() const { return options().name; }

  // Whether this participant runs under DDS Security, and as whom.
  [[nodiscard]] bool secure() const { return options().security.has_value(); }
  [[nodiscard]] const std::optional<IdentityInfo>& identity() const;
  // With security on, the identity (CN) whose certificate gives a
  // participant this GUID prefix (SampleInfo::writer_identity); empty
  // otherwise.
  [[nodiscard]] std::string_view identity_of(const std::array<std::uint8_t, 16>& guid) const;

  // Calls `on_endpoint` for every writer and reader of every topic on the
  // domain (past and future, including this participant's own) from the
  // vendor's discovery thread. One callback per participant; calling this again
  // replaces it.
  void watch_discovery(std::function<void(const DiscoveredEndpoint&)> on_endpoint);
  // The same for participants (other processes' and this one), from the
  // vendor's discovery thread; calling it again replaces the callback.
  void watch_participants(std::function<void(const DiscoveredParticipant&)> on_participant);

  // For the endpoint classes.
  [[nodiscard]] const std::shared_ptr<detail::ParticipantBackend>& backend() const { return impl_; }

 private:
  std::shared_ptr<detail::ParticipantBackend> impl_;
};

// Type-erased base of the typed endpoints; not used directly.
namespace detail {
using SampleCallback = std::function<void(const void* sample, const SampleInfo&)>;
using RawCallback = std::function<void(std::span<const std::uint8_t> cdr, const SampleInfo&)>;

// What an endpoint carries: one of the project's topic types, or (raw) any
// type by name, as serialized CDR with its 4-byte encapsulation header.
struct EndpointType {
  std::string type_name;
  std::optional<msg::TypeId> id;  // set when the type is one of idl/'s
  bool raw = false;               // serialized samples instead of typed ones
};

bool write(WriterBackend&, const void* sample);
bool write_raw(WriterBackend&, std::span<const std::uint8_t> cdr);
bool take(ReaderBackend&, void* sample, SampleInfo* info);
bool take_raw(ReaderBackend&, std::vector<std::uint8_t>& cdr, SampleInfo* info);
std::int32_t matched(const WriterBackend&);
std::int32_t matched(const ReaderBackend&);

struct WriterDeleter {
  void operator()(WriterBackend*) const;
};
struct ReaderDeleter {
  void operator()(ReaderBackend*) const;
};
using WriterPtr = std::unique_ptr<WriterBackend, WriterDeleter>;
using ReaderPtr = std::unique_ptr<ReaderBackend, ReaderDeleter>;

WriterPtr make_writer(const Participant&, std::string_view topic, const EndpointType&, const Qos&, WriterEvents);
ReaderPtr make_reader(const Participant&, std::string_view topic, const EndpointType&, const Qos&, SampleCallback,
                      RawCallback, ReaderEvents);
std::int64_t wall_clock_ns();
}  // namespace detail

template <msg::TopicType T>
class Writer {
 public:
  Writer() = default;
  Writer(const Participant& p, std::string_view topic, const Qos& qos, WriterEvents events = {})
      : impl_(detail::make_writer(p, topic, {std::string(msg::TypeTraits<T>::name), msg::TypeTraits<T>::id}, qos,
                                  std::move(events))),
        source_(p.name()) {}

  // Stamps msg.header (wall-clock time, the next sequence number, the
  // participant's name) and publishes it. False if the vendor refused. A ROS
  // type (no MessageHeader) is published as given: its own header, if any,
  // is the caller's to fill.
  bool write(T& msg) {
    if constexpr (msg::TypeTraits<T>::stamped) {
      msg.header.stamp_ns = detail::wall_clock_ns();
      msg.header.seq = ++seq_;
      msg.header.source = source_;
    }
    return detail::write(*impl_, &msg);
  }
  // Publishes msg exactly as given (relays and tests).
  bool write_unstamped(const T& msg) { return detail::write(*impl_, &msg); }

  [[nodiscard]] std::int32_t matched() const { return detail::matched(*impl_); }
  [[nodiscard]] explicit operator bool() const { return impl_ != nullptr; }

 private:
  detail::WriterPtr impl_;
  msg::String<31> source_;
  std::uint64_t seq_ = 0;
};

template <msg::TopicType T>
class Reader {
 public:
  using Callback = std::function<void(const T&, const SampleInfo&)>;

  Reader() = default;
  // With a callback, every sample is delivered to it on the listener thread;
  // without one, samples wait for take().
  Reader(const Participant& p, std::string_view topic, const Qos& qos, Callback on_sample = {},
         ReaderEvents events = {}) {
    detail::SampleCallback cb;
    if (on_sample) {
      cb = [f = std::move(on_sample)](const void* s, const SampleInfo& i) { f(*static_cast<const T*>(s), i); };
    }
    impl_ = detail::make_reader(p, topic, {std::string(msg::TypeTraits<T>::name), msg::TypeTraits<T>::id}, qos,
                                std::move(cb), {}, std::move(events));
  }

  // The oldest sample not yet taken, if any (non-blocking).
  std::optional<T> take(SampleInfo* info = nullptr) {
    T out{};
    if (!detail::take(*impl_, &out, info)) return std::nullopt;
    return out;
  }

  [[nodiscard]] std::int32_t matched() const { return detail::matched(*impl_); }
  [[nodiscard]] explicit operator bool() const { return impl_ != nullptr; }

 private:
  detail::ReaderPtr impl_;
};

// Serialized samples of any type, known to this build or not: what the
// logger records and replays. `cdr` is the payload as on the wire, starting
// with its 4-byte encapsulation header.
class RawWriter {
 public:
  RawWriter() = default;
  RawWriter(const Participant& p, std::string_view topic, std::string_view type_name, const Qos& qos,
            WriterEvents events = {});
  bool write(std::span<const std::uint8_t> cdr) { return detail::write_raw(*impl_, cdr); }
  [[nodiscard]] std::int32_t matched() const { return detail::matched(*impl_); }

 private:
  detail::WriterPtr impl_;
};

class RawReader {
 public:
  using Callback = std::function<void(std::span<const std::uint8_t> cdr, const SampleInfo&)>;
  RawReader() = default;
  RawReader(const Participant& p, std::string_view topic, std::string_view type_name, const Qos& qos,
            Callback on_sample = {}, ReaderEvents events = {});
  bool take(std::vector<std::uint8_t>& cdr, SampleInfo* info = nullptr) { return detail::take_raw(*impl_, cdr, info); }
  [[nodiscard]] std::int32_t matched() const { return detail::matched(*impl_); }

 private:
  detail::ReaderPtr impl_;
};

// Serialization without a participant (XCDR1, little endian, with the
// encapsulation header), byte-identical to what a writer puts on the wire.
std::vector<std::uint8_t> serialize(msg::TypeId id, const void* sample);
bool deserialize(msg::TypeId id, std::span<const std::uint8_t> cdr, void* sample);

template <msg::TopicType T>
std::vector<std::uint8_t> serialize(const T& sample) {
  return serialize(msg::TypeTraits<T>::id, &sample);
}
template <msg::TopicType T>
std::optional<T> deserialize(std::span<const std::uint8_t> cdr) {
  T out{};
  if (!deserialize(msg::TypeTraits<T>::id, cdr, &out)) return std::nullopt;
  return out;
}

}  // namespace chassis::dds
