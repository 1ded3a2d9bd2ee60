// Fast DDS 2.9 behind the chassis::dds API.
//
// Every topic type is registered through one TopicDataType, ChassisType, that
// wraps fastddsgen's type support for the project's types and can also carry
// raw serialized payloads — so typed and raw endpoints share a registered type
// in one participant, and a type this build does not know is still recorded.
#include <fastdds/dds/core/status/StatusMask.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/common/SerializedPayload.h>

#include <array>
#include <cstring>
#include <atomic>
#include <map>
#include <set>
#include <mutex>
#include <sstream>

#include "../backend.hpp"
#include "chassis/core/clock.hpp"
#include "chassis/core/log.hpp"
#include "type_ops.hpp"

namespace chassis::dds::detail {
namespace {

namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
using eprosima::fastrtps::types::ReturnCode_t;

// Largest raw sample of a type this build does not know.
constexpr std::uint32_t kRawMaxBytes = 64 * 1024;

// What ChassisType::serialize/deserialize receive as `data`: either a
// fastddsgen sample or raw bytes, chosen per endpoint.
struct Envelope {
  const void* typed_in = nullptr;        // vendor sample to serialise
  std::span<const std::uint8_t> raw_in;  // or bytes to send as they are
  void* typed_out = nullptr;             // vendor sample to fill on take
  std::vector<std::uint8_t>* raw_out = nullptr;  // or bytes to fill
};

class ChassisType final : public fdds::TopicDataType {
 public:
  ChassisType(const std::string& name, const fastdds::TypeOps* ops) {
    setName(name.c_str());
    if (ops != nullptr) inner_.reset(ops->create_type());
    m_typeSize = inner_ ? inner_->m_typeSize : kRawMaxBytes + 4;
    m_isGetKeyDefined = false;  // every project type is keyless
    // A TypeInformation from Fast DDS 2.9 makes Cyclone drop the endpoint
    // (docs/architecture.md §7), so none is sent.
    auto_fill_type_information(false);
    auto_fill_type_object(false);
  }

  bool serialize(void* data, rtps::SerializedPayload_t* payload) override {
    auto* e = static_cast<Envelope*>(data);
    if (e->typed_in != nullptr) return inner_->serialize(const_cast<void*>(e->typed_in), payload);
    if (e->raw_in.size() < 4 || e->raw_in.size() > payload->max_size) return false;
    std::memcpy(payload->data, e->raw_in.data(), e->raw_in.size());
    payload->length = static_cast<std::uint32_t>(e->raw_in.size());
    // Byte 1 of the encapsulation header: 0 = big endian, 1 = little endian.
    payload->encapsulation = (e->raw_in[1] & 1) != 0 ? CDR_LE : CDR_BE;
    return true;
  }

  bool deserialize(rtps::SerializedPayload_t* payload, void* data) override {
    auto* e = static_cast<Envelope*>(data);
    if (e->raw_out != nullptr) {
      e->raw_out->assign(payload->data, payload->data + payload->length);
      return true;
    }
    return inner_ && inner_->deserialize(payload, e->typed_out);
  }

  std::function<uint32_t()> getSerializedSizeProvider(void* data) override {
    auto* e = static_cast<Envelope*>(data);
    if (e->typed_in != nullptr) return inner_->getSerializedSizeProvider(const_cast<void*>(e->typed_in));
    const auto n = static_cast<std::uint32_t>(e->raw_in.size());
    return [n] { return n; };
  }

  bool getKey(void*, rtps::InstanceHandle_t*, bool) override { return false; }
  void* createData() override { return new Envelope(); }
  void deleteData(void* data) override { delete static_cast<Envelope*>(data); }

 private:
  std::unique_ptr<fdds::TopicDataType> inner_;
};

eprosima::fastrtps::Duration_t to_duration(std::chrono::nanoseconds d) {
  if (d.count() <= 0) return eprosima::fastrtps::c_TimeInfinite;
  return {static_cast<std::int32_t>(d.count() / 1'000'000'000), static_cast<std::uint32_t>(d.count() % 1'000'000'000)};
}

std::chrono::nanoseconds from_duration(const eprosima::fastrtps::Duration_t& d) {
  if (d == eprosima::fastrtps::c_TimeInfinite) return std::chrono::nanoseconds{0};
  return std::chrono::nanoseconds{std::int64_t{d.seconds} * 1'000'000'000 + d.nanosec};
}

fdds::DataRepresentationQosPolicy& representation(fdds::DataWriterQos& q) { return q.representation(); }
fdds::DataRepresentationQosPolicy& representation(fdds::DataReaderQos& q) {
  return q.type_consistency().representation;
}

template <class EntityQos>
void apply_common(EntityQos& q, const Qos& qos) {
  // XCDR1 on the wire: what Cyclone expects for @final types.
  representation(q).m_value.clear();
  representation(q).m_value.push_back(fdds::XCDR_DATA_REPRESENTATION);
  q.reliability().kind =
      qos.reliability == Reliability::Reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
  q.durability().kind = qos.durability == Durability::TransientLocal ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS
                                                                      : fdds::VOLATILE_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = qos.depth;
  q.deadline().period = to_duration(qos.deadline);
  q.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
  q.liveliness().lease_duration = to_duration(qos.liveliness_lease);
  if (qos.liveliness_lease.count() > 0) {
    // Assert three times per lease, so one lost announcement is no false alarm.
    q.liveliness().announcement_period = to_duration(qos.liveliness_lease / 3);
  }
  q.resource_limits().max_samples = qos.depth;
  q.resource_limits().max_instances = 1;
  q.resource_limits().max_samples_per_instance = qos.depth;
}

std::string guid_hex(const rtps::GUID_t& g) {
  std::ostringstream o;
  o << std::hex;
  for (auto b : g.guidPrefix.value) o << (b >> 4) << (b & 0xf);
  for (auto b : g.entityId.value) o << (b >> 4) << (b & 0xf);
  return o.str();
}

template <class RtpsQos>
Qos qos_from_discovery(const RtpsQos& q) {
  Qos out;
  out.reliability =
      q.m_reliability.kind == fdds::RELIABLE_RELIABILITY_QOS ? Reliability::Reliable : Reliability::BestEffort;
  out.durability = q.m_durability.kind == fdds::VOLATILE_DURABILITY_QOS ? Durability::Volatile
                                                                        : Durability::TransientLocal;
  out.deadline = from_duration(q.m_deadline.period);
  out.liveliness_lease = from_duration(q.m_liveliness.lease_duration);
  return out;  // history depth is not announced by RTPS discovery
}

// DDS Security through the participant's property policy: the builtin
// plugins (compiled into Debian's libfastrtps) and the identity's files.
void apply_security(fdds::DomainParticipantQos& q, const SecurityFiles& f) {
  auto& props = q.properties().properties();
  auto file_uri = [](const std::string& path) { return "file://" + absolute_path(path); };
  auto set = [&](const std::string& name, const std::string& value) { props.emplace_back(name, value); };
  const std::string auth = "dds.sec.auth.builtin.PKI-DH.";
  const std::string access = "dds.sec.access.builtin.Access-Permissions.";
  set("dds.sec.auth.plugin", "builtin.PKI-DH");
  set(auth + "identity_ca", file_uri(f.identity_ca));
  set(auth + "identity_certificate", file_uri(f.certificate));
  set(auth + "private_key", file_uri(f.private_key));
  if (!f.crl.empty()) set(auth + "identity_crl", file_uri(f.crl));
  set("dds.sec.access.plugin", "builtin.Access-Permissions");
  set(access + "permissions_ca", file_uri(f.permissions_ca));
  set(access + "governance", file_uri(f.governance));
  set(access + "permissions", file_uri(f.permissions));
  set("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

class FastParticipant;

class FastWriter final : public WriterBackend, public fdds::DataWriterListener {
 public:
  FastWriter(std::shared_ptr<FastParticipant> owner, const fastdds::TypeOps* ops, WriterEvents events)
      : owner_(std::move(owner)), ops_(ops), events_(std::move(events)) {
    if (ops_ != nullptr) vendor_sample_ = ops_->create_sample();
  }
  ~FastWriter() override;

  bool write(const void* sample) override {
    if (ops_ == nullptr) return false;
    std::lock_guard lock(write_mutex_);
    ops_->to_vendor(sample, vendor_sample_);
    Envelope e;
    e.typed_in = vendor_sample_;
    return writer_->write(&e);
  }

  bool write_raw(std::span<const std::uint8_t> cdr) override {
    Envelope e;
    e.raw_in = cdr;
    return writer_->write(&e);
  }

  std::int32_t matched() const override { return matched_.load(); }

  void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& s) override {
    matched_.store(s.current_count);
    guard_.run([&] {
      if (events_.matched) events_.matched({s.current_count, s.current_count_change});
    });
  }
  void on_offered_deadline_missed(fdds::DataWriter*, const fdds::OfferedDeadlineMissedStatus& s) override {
    guard_.run([&] {
      if (events_.deadline_missed) events_.deadline_missed(
            {static_cast<std::int32_t>(s.total_count), static_cast<std::int32_t>(s.total_count_change)});
    });
  }
  void on_liveliness_lost(fdds::DataWriter*, const fdds::LivelinessLostStatus&) override {
    guard_.run([&] {
      if (events_.liveliness_lost) events_.liveliness_lost();
    });
  }

  fdds::DataWriter* writer_ = nullptr;
  fdds::Topic* topic_ = nullptr;

 private:
  std::shared_ptr<FastParticipant> owner_;
  const fastdds::TypeOps* ops_;
  WriterEvents events_;
  void* vendor_sample_ = nullptr;
  std::mutex write_mutex_;  // the vendor sample is reused between writes
  std::atomic<std::int32_t> matched_{0};
  CallbackGuard guard_;
};

class FastReader final : public ReaderBackend, public fdds::DataReaderListener {
 public:
  FastReader(std::shared_ptr<FastParticipant> owner, const fastdds::TypeOps* ops, std::optional<msg::TypeId> id,
             SampleCallback on_sample, RawCallback on_raw, ReaderEvents events)
      : owner_(std::move(owner)),
        ops_(ops),
        on_sample_(std::move(on_sample)),
        on_raw_(std::move(on_raw)),
        events_(std::move(events)) {
    if (ops_ != nullptr) {
      vendor_sample_ = ops_->create_sample();
      neutral_ = NeutralSample(id);
    }
  }
  ~FastReader() override;

  bool take(void* sample, SampleInfo* info) override { return take_from(reader_, sample, info); }
  bool take_raw(std::vector<std::uint8_t>& cdr, SampleInfo* info) override { return take_raw_from(reader_, cdr, info); }

  std::int32_t matched() const override { return matched_.load(); }

  // Takes from the reader the vendor passes in: data can arrive while
  // create_datareader() is still running, before reader_ is set.
  void on_data_available(fdds::DataReader* reader) override {
    guard_.run([&] {
      SampleInfo info;
      if (on_sample_) {
        // The neutral sample buffer belongs to this listener: the callback
        // gets a reference that is valid for its duration.
        while (take_from(reader, neutral_.data(), &info)) on_sample_(neutral_.data(), info);
      } else if (on_raw_) {
        while (take_raw_from(reader, raw_, &info)) on_raw_(raw_, info);
      }
    });
  }
  void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& s) override {
    matched_.store(s.current_count);
    guard_.run([&] {
      if (events_.matched) events_.matched({s.current_count, s.current_count_change});
    });
  }
  void on_requested_deadline_missed(fdds::DataReader*, const fdds::RequestedDeadlineMissedStatus& s) override {
    guard_.run([&] {
      if (events_.deadline_missed) events_.deadline_missed(
            {static_cast<std::int32_t>(s.total_count), static_cast<std::int32_t>(s.total_count_change)});
    });
  }
  void on_liveliness_changed(fdds::DataReader*, const fdds::LivelinessChangedStatus& s) override {
    guard_.run([&] {
      if (events_.liveliness_changed) {
        events_.liveliness_changed({s.alive_count, s.not_alive_count, s.alive_count_change, s.not_alive_count_change});
      }
    });
  }

  fdds::DataReader* reader_ = nullptr;
  fdds::Topic* topic_ = nullptr;
  const ParticipantBackend* participant_ = nullptr;  // owner_, for the writer's identity

 private:
  bool take_from(fdds::DataReader* reader, void* sample, SampleInfo* info) {
    if (ops_ == nullptr || reader == nullptr) return false;
    std::lock_guard lock(take_mutex_);
    while (true) {
      Envelope e;
      e.typed_out = vendor_sample_;
      fdds::SampleInfo si;
      if (reader->take_next_sample(&e, &si) != ReturnCode_t::RETCODE_OK) return false;
      if (!si.valid_data) continue;
      ops_->from_vendor(vendor_sample_, sample);
      if (info != nullptr) *info = to_info(si);
      return true;
    }
  }

  bool take_raw_from(fdds::DataReader* reader, std::vector<std::uint8_t>& cdr, SampleInfo* info) {
    if (reader == nullptr) return false;
    std::lock_guard lock(take_mutex_);
    while (true) {
      Envelope e;
      e.raw_out = &cdr;
      fdds::SampleInfo si;
      if (reader->take_next_sample(&e, &si) != ReturnCode_t::RETCODE_OK) return false;
      if (!si.valid_data) continue;
      if (info != nullptr) *info = to_info(si);
      return true;
    }
  }

  SampleInfo to_info(const fdds::SampleInfo& si) const {
    SampleInfo out;
    out.source_stamp_ns = si.source_timestamp.to_ns();
    out.receive_stamp_ns = clock::wall_ns();
    const rtps::GUID_t& g = si.sample_identity.writer_guid();
    std::memcpy(out.writer_guid.data(), g.guidPrefix.value, 12);
    std::memcpy(out.writer_guid.data() + 12, g.entityId.value, 4);
    out.writer_identity = participant_->identity_of(out.writer_guid);
    // FNV-1a over the writer's GUID (prefix and entity id).
    std::uint64_t h = 1469598103934665603ULL;
    auto mix = [&](const auto& bytes) {
      for (auto b : bytes) h = (h ^ static_cast<std::uint8_t>(b)) * 1099511628211ULL;
    };
    mix(g.guidPrefix.value);
    mix(g.entityId.value);
    out.writer_key = h;
    return out;
  }

  std::shared_ptr<FastParticipant> owner_;
  const fastdds::TypeOps* ops_;
  SampleCallback on_sample_;
  RawCallback on_raw_;
  ReaderEvents events_;
  void* vendor_sample_ = nullptr;
  NeutralSample neutral_;
  std::vector<std::uint8_t> raw_;
  std::mutex take_mutex_;
  std::atomic<std::int32_t> matched_{0};
  CallbackGuard guard_;
};

class FastParticipant final : public ParticipantBackend, public fdds::DomainParticipantListener {
 public:
  explicit FastParticipant(const ParticipantOptions& options) : ParticipantBackend(options) {
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    fdds::DomainParticipantQos pqos = fdds::PARTICIPANT_QOS_DEFAULT;
    const std::string xml = resolve_vendor_config(options, "FASTRTPS_DEFAULT_PROFILES_FILE");
    {
      // The factory is a process-wide singleton; profiles load once per file.
      static std::mutex m;
      static std::map<std::string, bool> loaded;
      std::lock_guard lock(m);
      if (xml.empty()) {
        factory->load_profiles();
      } else if (!loaded[xml]) {
        (void)read_file(xml);  // a clear error for a missing file, before Fast DDS's own
        if (factory->load_XML_profiles_file(xml) != ReturnCode_t::RETCODE_OK) {
          throw Error("Fast DDS rejected its XML profiles file '" + xml + "'");
        }
        loaded[xml] = true;
      }
      factory->get_default_participant_qos(pqos);
      if (!xml.empty() && factory->get_participant_qos_from_profile("chassis", pqos) != ReturnCode_t::RETCODE_OK) {
        throw Error("'" + xml + "' has no <participant profile_name=\"chassis\">");
      }
    }
    pqos.name(options.name.empty() ? "chassis" : options.name);
    if (options.security) apply_security(pqos, *options.security);
    // Data events go to the readers' own listeners, not to this one
    // (docs/architecture.md §7: the default mask swallows them).
    participant_ = factory->create_participant(static_cast<fdds::DomainId_t>(options.domain_id), pqos, this,
                                               fdds::StatusMask::none());
    if (participant_ == nullptr) {
      throw Error("Fast DDS could not create a " + std::string(options.security ? "secured " : "") +
                  "participant on domain " + std::to_string(options.domain_id) +
                  (options.security ? " (its security plugins refused the identity's files; see the lines above)"
                                    : ""));
    }
    fdds::PublisherQos pubq = fdds::PUBLISHER_QOS_DEFAULT;
    fdds::SubscriberQos subq = fdds::SUBSCRIBER_QOS_DEFAULT;
    if (!options.partition.empty()) {
      pubq.partition().push_back(options.partition.c_str());
      subq.partition().push_back(options.partition.c_str());
    }
    publisher_ = participant_->create_publisher(pubq);
    subscriber_ = participant_->create_subscriber(subq);
    if (publisher_ == nullptr || subscriber_ == nullptr) {
      throw Error("Fast DDS could not create a publisher/subscriber (partition '" + options.partition + "')");
    }
  }

  ~FastParticipant() override {
    {
      std::lock_guard lock(discovery_mutex_);
      on_discovery_ = nullptr;
      on_participant_ = nullptr;
    }
    participant_->set_listener(nullptr);
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }

  WriterPtr create_writer(std::string_view topic, const EndpointType& type, const Qos& qos,
                          WriterEvents events) override {
    const fastdds::TypeOps* ops = type.id ? &fastdds::type_ops(*type.id) : nullptr;
    auto w = std::make_unique<FastWriter>(self(), ops, std::move(events));
    // The publisher's default, not a copy of DATAWRITER_QOS_DEFAULT: only the
    // former carries the XML's default data_writer profile (Fast DDS applies
    // it when it is handed the DATAWRITER_QOS_DEFAULT object itself).
    fdds::DataWriterQos wq = publisher_->get_default_datawriter_qos();
    apply_common(wq, qos);
    std::lock_guard lock(entities_mutex_);
    w->topic_ = acquire_topic(topic, type);
    w->writer_ = publisher_->create_datawriter(w->topic_, wq, w.get(), fdds::StatusMask::all());
    if (w->writer_ == nullptr) {
      // ~FastWriter releases the topic (after this lock is released).
      throw Error("Fast DDS could not create a writer on '" + std::string(topic) + "' (" + to_string(qos) + ")");
    }
    return WriterPtr(w.release());
  }

  ReaderPtr create_reader(std::string_view topic, const EndpointType& type, const Qos& qos, SampleCallback on_sample,
                          RawCallback on_raw, ReaderEvents events) override {
    const fastdds::TypeOps* ops = type.id ? &fastdds::type_ops(*type.id) : nullptr;
    if (on_sample && ops == nullptr) throw Error("typed reader on '" + std::string(topic) + "' needs a known type");
    auto r = std::make_unique<FastReader>(self(), ops, type.id, std::move(on_sample), std::move(on_raw),
                                          std::move(events));
    r->participant_ = this;
    fdds::DataReaderQos rq = subscriber_->get_default_datareader_qos();  // as for writers
    apply_common(rq, qos);
    std::lock_guard lock(entities_mutex_);
    r->topic_ = acquire_topic(topic, type);
    r->reader_ = subscriber_->create_datareader(r->topic_, rq, r.get(), fdds::StatusMask::all());
    if (r->reader_ == nullptr) {
      // ~FastReader releases the topic (after this lock is released).
      throw Error("Fast DDS could not create a reader on '" + std::string(topic) + "' (" + to_string(qos) + ")");
    }
    return ReaderPtr(r.release());
  }

  // Also for an endpoint whose creation failed half-way (no topic or no
  // vendor entity yet).
  void destroy(FastWriter& w) {
    std::lock_guard lock(entities_mutex_);
    if (w.writer_ != nullptr) {
      w.writer_->set_listener(nullptr);
      publisher_->delete_datawriter(w.writer_);
    }
    if (w.topic_ != nullptr) release_topic(w.topic_);
  }

  void destroy(FastReader& r) {
    std::lock_guard lock(entities_mutex_);
    if (r.reader_ != nullptr) {
      r.reader_->set_listener(nullptr);
      subscriber_->delete_datareader(r.reader_);
    }
    if (r.topic_ != nullptr) release_topic(r.topic_);
  }

  void watch_discovery(std::function<void(const DiscoveredEndpoint&)> cb) override {
    {
      std::lock_guard lock(discovery_mutex_);
      on_discovery_ = std::move(cb);
    }
    // Endpoints discovered before the callback was installed are reported
    // again: Fast DDS only notifies changes, so keep what was seen.
    std::vector<DiscoveredEndpoint> seen;
    {
      std::lock_guard lock(discovery_mutex_);
      for (const auto& [guid, e] : known_) seen.push_back(e);
    }
    std::lock_guard lock(discovery_mutex_);
    if (on_discovery_) {
      for (const auto& e : seen) on_discovery_(e);
    }
  }

  void watch_participants(std::function<void(const DiscoveredParticipant&)> cb) override {
    std::lock_guard lock(discovery_mutex_);
    on_participant_ = std::move(cb);
    if (on_participant_) {
      for (const auto& [guid, p] : participants_) on_participant_(p);
    }
  }

  void on_participant_discovery(fdds::DomainParticipant*, rtps::ParticipantDiscoveryInfo&& info) override {
    using S = rtps::ParticipantDiscoveryInfo;
    DiscoveredParticipant p = participant_of(info.info.m_guid.guidPrefix);
    p.name = info.info.m_participantName.to_string();
    p.alive = info.status == S::DISCOVERED_PARTICIPANT || info.status == S::CHANGED_QOS_PARTICIPANT;
    report(std::move(p));
  }

  // A participant that failed authentication (UNAUTHORIZED) never shows up
  // in discovery: this is the only word of it.
  void onParticipantAuthentication(fdds::DomainParticipant*, rtps::ParticipantAuthenticationInfo&& info) override {
    if (info.status != rtps::ParticipantAuthenticationInfo::UNAUTHORIZED_PARTICIPANT) return;
    DiscoveredParticipant p = participant_of(info.guid.guidPrefix);
    p.refused = true;
    report(std::move(p));
  }

  void on_publisher_discovery(fdds::DomainParticipant*, rtps::WriterDiscoveryInfo&& info) override {
    const bool gone = info.status == rtps::WriterDiscoveryInfo::REMOVED_WRITER;
    report(DiscoveredEndpoint::Kind::Writer, !gone, info.info.topicName().to_string(),
           info.info.typeName().to_string(), info.info.m_qos.m_partition, qos_from_discovery(info.info.m_qos),
           guid_hex(info.info.guid()));
  }

  void on_subscriber_discovery(fdds::DomainParticipant*, rtps::ReaderDiscoveryInfo&& info) override {
    const bool gone = info.status == rtps::ReaderDiscoveryInfo::REMOVED_READER;
    report(DiscoveredEndpoint::Kind::Reader, !gone, info.info.topicName().to_string(),
           info.info.typeName().to_string(), info.info.m_qos.m_partition, qos_from_discovery(info.info.m_qos),
           guid_hex(info.info.guid()));
  }

 private:
  std::shared_ptr<FastParticipant> self() { return std::static_pointer_cast<FastParticipant>(shared_from_this()); }


  DiscoveredParticipant participant_of(const rtps::GuidPrefix_t& prefix) const {
    DiscoveredParticipant p;
    std::array<std::uint8_t, 16> guid{};
    std::memcpy(guid.data(), prefix.value, 12);
    std::ostringstream o;
    o << std::hex;
    for (std::size_t i = 0; i < 12; ++i) o << (guid[i] >> 4) << (guid[i] & 0xf);
    p.guid = o.str();
    p.identity = std::string(identity_of(guid));
    return p;
  }

  void report(DiscoveredParticipant p) {
    std::lock_guard lock(discovery_mutex_);
    if (p.alive && !p.refused) {
      participants_[p.guid] = p;
    } else {
      participants_.erase(p.guid);
    }
    if (on_participant_) on_participant_(p);
  }

  void report(DiscoveredEndpoint::Kind kind, bool alive, std::string topic, std::string type,
              const fdds::PartitionQosPolicy& partitions, Qos qos, std::string guid) {
    DiscoveredEndpoint e;
    e.kind = kind;
    e.alive = alive;
    e.topic = std::move(topic);
    e.type_name = std::move(type);
    for (auto it = partitions.begin(); it != partitions.end(); ++it) e.partitions.emplace_back(it->name());
    e.qos = qos;
    e.guid = std::move(guid);
    std::lock_guard lock(discovery_mutex_);
    if (alive) {
      known_[e.guid] = e;
    } else {
      known_.erase(e.guid);
    }
    if (on_discovery_) on_discovery_(e);
  }

  fdds::Topic* acquire_topic(std::string_view name, const EndpointType& type) {
    auto it = topics_.find(std::string(name));
    if (it != topics_.end()) {
      if (it->second.type_name != type.type_name) {
        throw Error("topic '" + std::string(name) + "' is already used with type '" + it->second.type_name +
                    "', not '" + type.type_name + "'");
      }
      ++it->second.refs;
      return it->second.topic;
    }
    if (!registered_types_.contains(type.type_name)) {
      const fastdds::TypeOps* ops = type.id ? &fastdds::type_ops(*type.id) : nullptr;
      fdds::TypeSupport ts(new ChassisType(type.type_name, ops));
      if (ts.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
        throw Error("Fast DDS could not register type '" + type.type_name + "'");
      }
      registered_types_.insert(type.type_name);
    }
    fdds::Topic* t = participant_->create_topic(std::string(name), type.type_name, fdds::TOPIC_QOS_DEFAULT);
    if (t == nullptr) throw Error("Fast DDS could not create topic '" + std::string(name) + "'");
    topics_[std::string(name)] = {t, type.type_name, 1};
    return t;
  }

  void release_topic(fdds::Topic* t) {
    for (auto it = topics_.begin(); it != topics_.end(); ++it) {
      if (it->second.topic == t && --it->second.refs == 0) {
        participant_->delete_topic(t);
        topics_.erase(it);
        return;
      }
    }
  }

  struct TopicEntry {
    fdds::Topic* topic;
    std::string type_name;
    int refs;
  };

  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  std::mutex entities_mutex_;
  std::map<std::string, TopicEntry> topics_;
  std::set<std::string> registered_types_;
  std::recursive_mutex discovery_mutex_;
  std::function<void(const DiscoveredEndpoint&)> on_discovery_;
  std::map<std::string, DiscoveredEndpoint> known_;
  std::function<void(const DiscoveredParticipant&)> on_participant_;
  std::map<std::string, DiscoveredParticipant> participants_;
};

FastWriter::~FastWriter() {
  guard_.close();
  owner_->destroy(*this);
  if (ops_ != nullptr) ops_->delete_sample(vendor_sample_);
}

FastReader::~FastReader() {
  guard_.close();
  owner_->destroy(*this);
  if (ops_ != nullptr) ops_->delete_sample(vendor_sample_);
}

}  // namespace

std::shared_ptr<ParticipantBackend> make_fastdds_participant(const ParticipantOptions& options) {
  return std::make_shared<FastParticipant>(options);
}

std::vector<std::uint8_t> fastdds_serialize(msg::TypeId id, const void* sample) {
  const auto& ops = fastdds::type_ops(id);
  std::unique_ptr<fdds::TopicDataType> type(ops.create_type());
  void* vendor = ops.create_sample();
  ops.to_vendor(sample, vendor);
  rtps::SerializedPayload_t payload(type->getSerializedSizeProvider(vendor)() + 4);
  const bool ok = type->serialize(vendor, &payload);
  ops.delete_sample(vendor);
  if (!ok) throw Error("serialisation failed");
  return {payload.data, payload.data + payload.length};
}

bool fastdds_deserialize(msg::TypeId id, std::span<const std::uint8_t> cdr, void* sample) {
  const auto& ops = fastdds::type_ops(id);
  std::unique_ptr<fdds::TopicDataType> type(ops.create_type());
  rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(cdr.size()));
  if (!cdr.empty()) std::memcpy(payload.data, cdr.data(), cdr.size());  // an empty span's data() may be null
  payload.length = static_cast<std::uint32_t>(cdr.size());
  void* vendor = ops.create_sample();
  bool ok = false;
  try {
    ok = type->deserialize(&payload, vendor);  // Fast CDR throws on a short buffer
  } catch (const std::exception&) {
    ok = false;
  }
  if (ok) ops.from_vendor(vendor, sample);
  ops.delete_sample(vendor);
  return ok;
}

}  // namespace chassis::dds::detail
