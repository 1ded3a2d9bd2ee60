// The interface each vendor implements. Internal to chassis::dds.
#pragma once

#include <cstdint>
#include <algorithm>
#include <functional>
#include <optional>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "chassis/dds/dds.hpp"

namespace chassis::dds::detail {

class WriterBackend {
 public:
  virtual ~WriterBackend() = default;
  virtual bool write(const void* sample) = 0;
  virtual bool write_raw(std::span<const std::uint8_t> cdr) = 0;
  [[nodiscard]] virtual std::int32_t matched() const = 0;
};

class ReaderBackend {
 public:
  virtual ~ReaderBackend() = default;
  virtual bool take(void* sample, SampleInfo* info) = 0;
  virtual bool take_raw(std::vector<std::uint8_t>& cdr, SampleInfo* info) = 0;
  [[nodiscard]] virtual std::int32_t matched() const = 0;
};

class ParticipantBackend : public std::enable_shared_from_this<ParticipantBackend> {
 public:
  explicit ParticipantBackend(ParticipantOptions options) : options_(std::move(options)) {}
  virtual ~ParticipantBackend() = default;
  ParticipantBackend(const ParticipantBackend&) = delete;
  ParticipantBackend& operator=(const ParticipantBackend&) = delete;

  [[nodiscard]] const ParticipantOptions& options() const { return options_; }
  // Set once, right after construction and before any endpoint exists, when
  // the options ask for security; read-only afterwards.
  std::optional<IdentityInfo> identity;
  // SampleInfo::writer_identity: the peer's CN, or empty.
  [[nodiscard]] std::string_view identity_of(const std::array<std::uint8_t, 16>& guid) const {
    if (!identity) return {};
    GuidPrefixBits bits{};
    std::copy_n(guid.begin(), bits.size(), bits.begin());
    auto it = identity->peers.find(bits);
    return it == identity->peers.end() ? std::string_view{} : std::string_view{it->second};
  }

  virtual WriterPtr create_writer(std::string_view topic, const EndpointType& type, const Qos& qos,
                                  WriterEvents events) = 0;
  virtual ReaderPtr create_reader(std::string_view topic, const EndpointType& type, const Qos& qos,
                                  SampleCallback on_sample, RawCallback on_raw, ReaderEvents events) = 0;
  virtual void watch_discovery(std::function<void(const DiscoveredEndpoint&)> cb) = 0;
  virtual void watch_participants(std::function<void(const DiscoveredParticipant&)> cb) = 0;

 private:
  ParticipantOptions options_;
};

std::shared_ptr<ParticipantBackend> make_fastdds_participant(const ParticipantOptions& options);
std::shared_ptr<ParticipantBackend> make_cyclone_participant(const ParticipantOptions& options);

// Vendor XML to apply, in the order ParticipantOptions documents: explicit
// file, the configuration directory's <vendor>.xml, the vendor's own
// environment variable, the shipped deploy/dds/<vendor>.xml. Empty when the
// user's variable is the one (the vendor then reads it itself). Throws Error
// if the configuration directory lacks the vendor's file.
std::string resolve_vendor_config(const ParticipantOptions& options, const char* vendor_env);
// An absolute path, for the vendors' "file:" URIs of the security files.
std::string absolute_path(const std::string& path);
std::string read_file(const std::string& path);

// Serialises listener callbacks against endpoint destruction: a callback that
// runs while its endpoint is being deleted must not touch freed state.
class CallbackGuard {
 public:
  template <class F>
  void run(F&& f) {
    std::lock_guard lock(mutex_);
    if (alive_) f();
  }
  void close() {
    std::lock_guard lock(mutex_);
    alive_ = false;
  }

 private:
  std::mutex mutex_;
  bool alive_ = true;
};

// One sample of a topic type for a reader's callbacks, constructed as that
// type: ROS types hold std::string and std::vector, which raw storage of the
// right size would not be. Empty for raw endpoints.
class NeutralSample {
 public:
  NeutralSample() = default;
  explicit NeutralSample(std::optional<msg::TypeId> id) {
    if (id) msg::visit_topic_type(*id, [&]<class T>() { p_ = Ptr(new T(), [](void* v) { delete static_cast<T*>(v); }); });
  }
  void* data() { return p_.get(); }

 private:
  using Ptr = std::unique_ptr<void, void (*)(void*)>;
  Ptr p_{nullptr, [](void*) {}};
};

// Vendor-neutral (de)serialisation, implemented with Fast CDR.
std::vector<std::uint8_t> fastdds_serialize(msg::TypeId id, const void* sample);
bool fastdds_deserialize(msg::TypeId id, std::span<const std::uint8_t> cdr, void* sample);

}  // namespace chassis::dds::detail
