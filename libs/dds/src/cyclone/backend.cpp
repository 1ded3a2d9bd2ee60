// Cyclone DDS 0.10 (C API) behind the chassis::dds API.
//
// Typed endpoints use idlc's topic descriptors; raw endpoints use the
// opaque-bytes sertype of raw_sertype.cpp under the same type name, so they
// match typed endpoints of any vendor.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>

#include <array>
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
#include <sstream>

#include "../backend.hpp"
#include "chassis/core/clock.hpp"
#include "raw_sertype.hpp"
#include "type_ops.hpp"

namespace chassis::dds::detail {
namespace {

std::string rc_text(dds_return_t rc) { return std::string(dds_strretcode(rc)) + " (" + std::to_string(rc) + ")"; }

dds_duration_t to_cyclone(std::chrono::nanoseconds d) { return d.count() > 0 ? d.count() : DDS_INFINITY; }
std::chrono::nanoseconds from_cyclone(dds_duration_t d) {
  return d == DDS_INFINITY ? std::chrono::nanoseconds{0} : std::chrono::nanoseconds{d};
}

struct QosHandle {
  dds_qos_t* q = dds_create_qos();
  ~QosHandle() { dds_delete_qos(q); }
  QosHandle() = default;
  QosHandle(const QosHandle&) = delete;
  QosHandle& operator=(const QosHandle&) = delete;
};

void apply(dds_qos_t* q, const Qos& qos) {
  dds_qset_reliability(q, qos.reliability == Reliability::Reliable ? DDS_RELIABILITY_RELIABLE
                                                                     : DDS_RELIABILITY_BEST_EFFORT,
                       DDS_MSECS(100));
  dds_qset_durability(q, qos.durability == Durability::TransientLocal ? DDS_DURABILITY_TRANSIENT_LOCAL
                                                                        : DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, qos.depth);
  if (qos.durability == Durability::TransientLocal) {
    // Cyclone keeps a late joiner's history per the durability-service
    // history (default: last 1), not the writer's own history depth.
    dds_qset_durability_service(q, 0, DDS_HISTORY_KEEP_LAST, qos.depth, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED,
                                DDS_LENGTH_UNLIMITED);
  }
  dds_qset_deadline(q, to_cyclone(qos.deadline));
  dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, to_cyclone(qos.liveliness_lease));
  // XCDR1 for @final types: what Fast DDS 2.9 sends and expects.
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(q, 1, &xcdr1);
}

Qos qos_from(const dds_qos_t* q) {
  Qos out;
  dds_reliability_kind_t rel{};
  dds_duration_t blocking{};
  if (dds_qget_reliability(q, &rel, &blocking)) {
    out.reliability = rel == DDS_RELIABILITY_RELIABLE ? Reliability::Reliable : Reliability::BestEffort;
  }
  dds_durability_kind_t dur{};
  if (dds_qget_durability(q, &dur)) {
    out.durability = dur == DDS_DURABILITY_VOLATILE ? Durability::Volatile : Durability::TransientLocal;
  }
  dds_history_kind_t hk{};
  int32_t depth = 1;
  if (dds_qget_history(q, &hk, &depth) && hk == DDS_HISTORY_KEEP_LAST) out.depth = depth;
  dds_duration_t d{};
  if (dds_qget_deadline(q, &d)) out.deadline = from_cyclone(d);
  dds_liveliness_kind_t lk{};
  if (dds_qget_liveliness(q, &lk, &d)) out.liveliness_lease = from_cyclone(d);
  return out;
}

std::vector<std::string> partitions_from(const dds_qos_t* q) {
  std::vector<std::string> out;
  uint32_t n = 0;
  char** ps = nullptr;
  if (dds_qget_partition(q, &n, &ps)) {
    for (uint32_t i = 0; i < n; ++i) {
      out.emplace_back(ps[i]);
      dds_free(ps[i]);
    }
    dds_free(ps);
  }
  return out;
}

std::string guid_hex(const dds_guid_t& g) {
  std::ostringstream o;
  o << std::hex;
  for (auto b : g.v) o << (b >> 4) << (b & 0xf);
  return o.str();
}

#ifndef CHASSIS_CYCLONE_SECURITY_DIR
#error "CHASSIS_CYCLONE_SECURITY_DIR must be defined by the build"
#endif

// DDS Security through the participant's QoS properties: the three builtin
// plugins by path (Debian keeps them apart from libddsc) and the identity's
// files.
void apply_security(dds_qos_t* q, const SecurityFiles& f) {
  auto file_uri = [](const std::string& path) { return "file:" + absolute_path(path); };
  const std::string dir = CHASSIS_CYCLONE_SECURITY_DIR;
  struct Plugin {
    const char* kind;
    const char* library;
    const char* init;
    const char* finalize;
  };
  for (const Plugin& p : {Plugin{"auth", "dds_security_auth", "init_authentication", "finalize_authentication"},
                          Plugin{"crypto", "dds_security_crypto", "init_crypto", "finalize_crypto"},
                          Plugin{"access", "dds_security_ac", "init_access_control", "finalize_access_control"}}) {
    const std::string prefix = std::string("dds.sec.") + p.kind + ".library.";
    dds_qset_prop(q, (prefix + "path").c_str(), (dir + "/lib" + p.library + ".so").c_str());
    dds_qset_prop(q, (prefix + "init").c_str(), p.init);
    dds_qset_prop(q, (prefix + "finalize").c_str(), p.finalize);
  }
  dds_qset_prop(q, "dds.sec.auth.identity_ca", file_uri(f.identity_ca).c_str());
  dds_qset_prop(q, "dds.sec.auth.identity_certificate", file_uri(f.certificate).c_str());
  dds_qset_prop(q, "dds.sec.auth.private_key", file_uri(f.private_key).c_str());
  if (!f.crl.empty()) dds_qset_prop(q, "org.eclipse.cyclonedds.sec.auth.crl", file_uri(f.crl).c_str());
  dds_qset_prop(q, "dds.sec.access.permissions_ca", file_uri(f.permissions_ca).c_str());
  dds_qset_prop(q, "dds.sec.access.governance", file_uri(f.governance).c_str());
  dds_qset_prop(q, "dds.sec.access.permissions", file_uri(f.permissions).c_str());
}

// Every sample a built-in topic reader holds, taken in loans of 16.
template <class F>
void take_builtin(dds_entity_t rd, F&& each) {
  void* samples[16] = {};
  dds_sample_info_t infos[16];
  while (true) {
    const dds_return_t n = dds_take(rd, samples, infos, 16, 16);
    if (n <= 0) break;
    for (dds_return_t i = 0; i < n; ++i) each(samples[i], infos[i]);
    dds_return_loan(rd, samples, n);
  }
}

// One Cyclone domain per domain id and process, created with our XML and
// deleted with the last participant on it.
class DomainRegistry {
 public:
  static void acquire(std::uint32_t id, const std::string& xml) {
    std::lock_guard lock(mutex());
    auto& e = entries()[id];
    if (e.refs++ == 0) {
      e.handle = dds_create_domain(id, xml.empty() ? nullptr : xml.c_str());
      if (e.handle < 0 && e.handle != DDS_RETCODE_PRECONDITION_NOT_MET) {
        const dds_return_t rc = e.handle;
        entries().erase(id);
        throw Error("Cyclone DDS rejected its configuration for domain " + std::to_string(id) + ": " +
                    rc_text(rc));
      }
    }
  }
  static void release(std::uint32_t id) {
    std::lock_guard lock(mutex());
    auto it = entries().find(id);
    if (it == entries().end()) return;
    if (--it->second.refs == 0) {
      if (it->second.handle > 0) dds_delete(it->second.handle);
      entries().erase(it);
    }
  }

 private:
  struct Entry {
    dds_entity_t handle = 0;
    int refs = 0;
  };
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  static std::map<std::uint32_t, Entry>& entries() {
    static std::map<std::uint32_t, Entry> e;
    return e;
  }
};

// Aligned, zeroed scratch space for one vendor (C) sample.
class SampleBuffer {
 public:
  explicit SampleBuffer(std::size_t n = 0) : blocks_((n + sizeof(Block) - 1) / sizeof(Block)) {}
  void* data() { return blocks_.data(); }

 private:
  struct alignas(std::max_align_t) Block {
    unsigned char b[16];
  };
  std::vector<Block> blocks_;
};

// Frees what a C sample's pointers hold and zeroes it, so that the next
// dds_take allocates afresh (it reallocates non-null pointers).
void free_contents(const cyclone::TypeOps& ops, void* sample) {
  dds_sample_free(sample, ops.descriptor, DDS_FREE_CONTENTS);
  std::memset(sample, 0, ops.size);
}

class CycloneParticipant;

class CycloneWriter final : public WriterBackend {
 public:
  CycloneWriter(std::shared_ptr<CycloneParticipant> owner, const cyclone::TypeOps* ops, WriterEvents events)
      : owner_(std::move(owner)), ops_(ops), events_(std::move(events)), vendor_(ops ? ops->size : 0) {}
  ~CycloneWriter() override {
    guard_.close();
    if (writer_ > 0) dds_delete(writer_);
    if (topic_ > 0) dds_delete(topic_);
  }

  bool write(const void* sample) override {
    if (ops_ == nullptr) return false;
    std::lock_guard lock(mutex_);
    ops_->to_vendor(sample, vendor_.data());
    const bool ok = dds_write(writer_, vendor_.data()) == DDS_RETCODE_OK;
    if (ops_->dynamic) free_contents(*ops_, vendor_.data());
    return ok;
  }

  bool write_raw(std::span<const std::uint8_t> cdr) override {
    if (raw_type_ == nullptr || cdr.size() < 4) return false;
    return dds_writecdr(writer_, cyclone::make_raw_serdata(raw_type_, cdr)) == DDS_RETCODE_OK;
  }

  std::int32_t matched() const override { return matched_.load(); }

  static void on_matched(dds_entity_t, const dds_publication_matched_status_t s, void* arg) {
    auto* self = static_cast<CycloneWriter*>(arg);
    self->matched_.store(static_cast<std::int32_t>(s.current_count));
    self->guard_.run([&] {
      if (self->events_.matched) self->events_.matched({static_cast<std::int32_t>(s.current_count), s.current_count_change});
    });
  }
  static void on_deadline(dds_entity_t, const dds_offered_deadline_missed_status_t s, void* arg) {
    auto* self = static_cast<CycloneWriter*>(arg);
    self->guard_.run([&] {
      if (self->events_.deadline_missed) {
        self->events_.deadline_missed({static_cast<std::int32_t>(s.total_count), s.total_count_change});
      }
    });
  }
  static void on_liveliness_lost(dds_entity_t, const dds_liveliness_lost_status_t, void* arg) {
    auto* self = static_cast<CycloneWriter*>(arg);
    self->guard_.run([&] {
      if (self->events_.liveliness_lost) self->events_.liveliness_lost();
    });
  }

  dds_entity_t writer_ = 0;
  dds_entity_t topic_ = 0;
  const ddsi_sertype* raw_type_ = nullptr;

 private:
  std::shared_ptr<CycloneParticipant> owner_;
  const cyclone::TypeOps* ops_;
  WriterEvents events_;
  SampleBuffer vendor_;
  std::mutex mutex_;
  std::atomic<std::int32_t> matched_{0};
  CallbackGuard guard_;
};

class CycloneReader final : public ReaderBackend {
 public:
  CycloneReader(std::shared_ptr<CycloneParticipant> owner, const cyclone::TypeOps* ops, std::optional<msg::TypeId> id,
                SampleCallback on_sample, RawCallback on_raw, ReaderEvents events)
      : owner_(std::move(owner)),
        ops_(ops),
        on_sample_(std::move(on_sample)),
        on_raw_(std::move(on_raw)),
        events_(std::move(events)),
        vendor_(ops ? ops->size : 0),
        neutral_(id) {}
  ~CycloneReader() override {
    guard_.close();
    if (reader_ > 0) dds_delete(reader_);
    if (topic_ > 0) dds_delete(topic_);
  }

  bool take(void* sample, SampleInfo* info) override { return take_from(reader_, sample, info); }
  bool take_raw(std::vector<std::uint8_t>& cdr, SampleInfo* info) override { return take_raw_from(reader_, cdr, info); }

  // From the reader Cyclone passes to the listener: data can arrive while
  // dds_create_reader() is still running, before reader_ is set.
  bool take_from(dds_entity_t reader, void* sample, SampleInfo* info) {
    if (ops_ == nullptr || raw_) return false;
    std::lock_guard lock(mutex_);
    while (true) {
      void* ptrs[1] = {vendor_.data()};
      dds_sample_info_t si;
      if (dds_take(reader, ptrs, &si, 1, 1) <= 0) return false;
      if (!si.valid_data) continue;
      ops_->from_vendor(vendor_.data(), sample);
      if (ops_->dynamic) free_contents(*ops_, vendor_.data());
      if (info != nullptr) *info = to_info(reader, si);
      return true;
    }
  }

  bool take_raw_from(dds_entity_t reader, std::vector<std::uint8_t>& cdr, SampleInfo* info) {
    if (!raw_) return false;
    std::lock_guard lock(mutex_);
    while (true) {
      ddsi_serdata* sd = nullptr;
      dds_sample_info_t si;
      if (dds_takecdr(reader, &sd, 1, &si, DDS_ANY_STATE) <= 0) return false;
      const bool valid = si.valid_data;
      if (valid) cyclone::copy_serdata(sd, cdr);
      ddsi_serdata_unref(sd);
      if (!valid) continue;
      if (info != nullptr) *info = to_info(reader, si);
      return true;
    }
  }

  std::int32_t matched() const override { return matched_.load(); }

  static void on_data(dds_entity_t reader, void* arg) {
    auto* self = static_cast<CycloneReader*>(arg);
    self->guard_.run([&] {
      SampleInfo info;
      if (self->on_sample_) {
        while (self->take_from(reader, self->neutral_.data(), &info)) self->on_sample_(self->neutral_.data(), info);
      } else if (self->on_raw_) {
        while (self->take_raw_from(reader, self->raw_bytes_, &info)) self->on_raw_(self->raw_bytes_, info);
      }
    });
  }
  static void on_matched(dds_entity_t, const dds_subscription_matched_status_t s, void* arg) {
    auto* self = static_cast<CycloneReader*>(arg);
    self->matched_.store(static_cast<std::int32_t>(s.current_count));
    self->guard_.run([&] {
      if (self->events_.matched) self->events_.matched({static_cast<std::int32_t>(s.current_count), s.current_count_change});
    });
  }
  static void on_deadline(dds_entity_t, const dds_requested_deadline_missed_status_t s, void* arg) {
    auto* self = static_cast<CycloneReader*>(arg);
    self->guard_.run([&] {
      if (self->events_.deadline_missed) {
        self->events_.deadline_missed({static_cast<std::int32_t>(s.total_count), s.total_count_change});
      }
    });
  }
  static void on_liveliness(dds_entity_t, const dds_liveliness_changed_status_t s, void* arg) {
    auto* self = static_cast<CycloneReader*>(arg);
    self->guard_.run([&] {
      if (self->events_.liveliness_changed) {
        self->events_.liveliness_changed({static_cast<std::int32_t>(s.alive_count),
                                          static_cast<std::int32_t>(s.not_alive_count), s.alive_count_change,
                                          s.not_alive_count_change});
      }
    });
  }

  dds_entity_t reader_ = 0;
  dds_entity_t topic_ = 0;
  bool raw_ = false;
  const ParticipantBackend* participant_ = nullptr;  // owner_, for the writer's identity

 private:
  // Under mutex_.
  SampleInfo to_info(dds_entity_t reader, const dds_sample_info_t& si) {
    SampleInfo out;
    out.source_stamp_ns = si.source_timestamp;
    out.receive_stamp_ns = clock::wall_ns();
    out.writer_guid = writer_guid(reader, si.publication_handle);
    out.writer_identity = participant_->identity_of(out.writer_guid);

    out.writer_key = si.publication_handle;  // the writer's instance handle in this participant
    return out;
  }

  // The GUID of the writer behind a publication handle, asked of Cyclone
  // once per writer.
  std::array<std::uint8_t, 16> writer_guid(dds_entity_t reader, dds_instance_handle_t h) {
    auto it = writer_guids_.find(h);
    if (it != writer_guids_.end()) return it->second;
    std::array<std::uint8_t, 16> guid{};
    if (dds_builtintopic_endpoint_t* ep = dds_get_matched_publication_data(reader, h); ep != nullptr) {
      std::memcpy(guid.data(), ep->key.v, guid.size());
      dds_builtintopic_free_endpoint(ep);
      writer_guids_.emplace(h, guid);  // a writer that is not matched (yet) is asked again
    }
    return guid;
  }

  std::shared_ptr<CycloneParticipant> owner_;
  const cyclone::TypeOps* ops_;
  SampleCallback on_sample_;
  RawCallback on_raw_;
  ReaderEvents events_;
  SampleBuffer vendor_;
  NeutralSample neutral_;
  std::vector<std::uint8_t> raw_bytes_;
  std::map<dds_instance_handle_t, std::array<std::uint8_t, 16>> writer_guids_;  // under mutex_
  std::mutex mutex_;
  std::atomic<std::int32_t> matched_{0};
  CallbackGuard guard_;
};

class CycloneParticipant final : public ParticipantBackend {
 public:
  explicit CycloneParticipant(const ParticipantOptions& options) : ParticipantBackend(options) {
    const std::string path = resolve_vendor_config(options, "CYCLONEDDS_URI");
    std::string config;
    if (!path.empty()) {
      config = read_file(path);
    } else if (const char* uri = std::getenv("CYCLONEDDS_URI"); uri != nullptr) {
      // dds_create_domain() does not read CYCLONEDDS_URI (only a domain that
      // dds_create_participant() creates implicitly does): given nothing, it
      // runs on Cyclone's defaults. The variable takes the same syntax.
      config = uri;
    }
    DomainRegistry::acquire(options.domain_id, config);
    QosHandle pq;
    dds_qset_entity_name(pq.q, options.name.empty() ? "chassis" : options.name.c_str());
    if (options.security) apply_security(pq.q, *options.security);
    participant_ = dds_create_participant(options.domain_id, pq.q, nullptr);
    if (participant_ < 0) {
      DomainRegistry::release(options.domain_id);
      throw Error("Cyclone DDS could not create a " + std::string(options.security ? "secured " : "") +
                  "participant on domain " + std::to_string(options.domain_id) + ": " + rc_text(participant_) +
                  (options.security ? " (its security plugins refused the identity's files; see the lines above)"
                                    : ""));
    }
    QosHandle gq;
    if (!options.partition.empty()) dds_qset_partition1(gq.q, options.partition.c_str());
    publisher_ = dds_create_publisher(participant_, gq.q, nullptr);
    subscriber_ = dds_create_subscriber(participant_, gq.q, nullptr);
    if (publisher_ < 0 || subscriber_ < 0) {
      dds_delete(participant_);
      DomainRegistry::release(options.domain_id);
      throw Error("Cyclone DDS could not create a publisher/subscriber (partition '" + options.partition + "')");
    }
  }

  ~CycloneParticipant() override {
    {
      std::lock_guard lock(discovery_mutex_);
      on_discovery_ = nullptr;
      on_participant_ = nullptr;
    }
    dds_delete(participant_);  // deletes every contained entity, waiting for listeners
    DomainRegistry::release(options().domain_id);
  }

  WriterPtr create_writer(std::string_view topic, const EndpointType& type, const Qos& qos,
                          WriterEvents events) override {
    const cyclone::TypeOps* ops = (!type.raw && type.id) ? &cyclone::type_ops(*type.id) : nullptr;
    if (!type.raw && ops == nullptr) throw Error("typed writer on '" + std::string(topic) + "' needs a known type");
    auto w = std::make_unique<CycloneWriter>(self(), ops, std::move(events));
    w->topic_ = make_topic(topic, type, type.raw, &w->raw_type_);
    QosHandle q;
    apply(q.q, qos);
    dds_listener_t* l = dds_create_listener(w.get());
    dds_lset_publication_matched(l, &CycloneWriter::on_matched);
    dds_lset_offered_deadline_missed(l, &CycloneWriter::on_deadline);
    dds_lset_liveliness_lost(l, &CycloneWriter::on_liveliness_lost);
    w->writer_ = dds_create_writer(publisher_, w->topic_, q.q, l);
    dds_delete_listener(l);
    if (w->writer_ < 0) {
      throw Error("Cyclone DDS could not create a writer on '" + std::string(topic) + "' (" + to_string(qos) +
                  "): " + rc_text(w->writer_));
    }
    return WriterPtr(w.release());
  }

  ReaderPtr create_reader(std::string_view topic, const EndpointType& type, const Qos& qos, SampleCallback on_sample,
                          RawCallback on_raw, ReaderEvents events) override {
    const bool raw = type.raw;
    const cyclone::TypeOps* ops = (!raw && type.id) ? &cyclone::type_ops(*type.id) : nullptr;
    if (!raw && ops == nullptr) throw Error("typed reader on '" + std::string(topic) + "' needs a known type");
    auto r = std::make_unique<CycloneReader>(self(), ops, type.id, std::move(on_sample), std::move(on_raw),
                                             std::move(events));
    r->raw_ = raw;
    r->participant_ = this;
    const ddsi_sertype* unused = nullptr;
    r->topic_ = make_topic(topic, type, raw, &unused);
    QosHandle q;
    apply(q.q, qos);
    dds_listener_t* l = dds_create_listener(r.get());
    dds_lset_data_available(l, &CycloneReader::on_data);
    dds_lset_subscription_matched(l, &CycloneReader::on_matched);
    dds_lset_requested_deadline_missed(l, &CycloneReader::on_deadline);
    dds_lset_liveliness_changed(l, &CycloneReader::on_liveliness);
    r->reader_ = dds_create_reader(subscriber_, r->topic_, q.q, l);
    dds_delete_listener(l);
    if (r->reader_ < 0) {
      throw Error("Cyclone DDS could not create a reader on '" + std::string(topic) + "' (" + to_string(qos) +
                  "): " + rc_text(r->reader_));
    }
    return ReaderPtr(r.release());
  }

  void watch_discovery(std::function<void(const DiscoveredEndpoint&)> cb) override {
    {
      std::lock_guard lock(discovery_mutex_);
      on_discovery_ = std::move(cb);
      if (builtin_started_) {
        if (on_discovery_) {
          for (const auto& [handle, e] : known_) on_discovery_(e);
        }
        return;
      }
      builtin_started_ = true;
    }
    // Readers of the built-in topics get every endpoint already known, then
    // each change, through their listeners. Created without the lock: their
    // listeners take it, on Cyclone's threads as well as on this one, and a
    // receive thread waiting for it while this thread waits inside
    // dds_create_reader for that thread was a deadlock (a recorder that
    // never came up). Each topic has its own listener, so the kind does not
    // depend on an entity handle that is not stored yet.
    auto make = [&](dds_entity_t topic, void (*on_data)(dds_entity_t, void*)) {
      dds_listener_t* l = dds_create_listener(this);
      dds_lset_data_available(l, on_data);
      const dds_entity_t r = dds_create_reader(participant_, topic, nullptr, l);
      dds_delete_listener(l);
      return r;
    };
    const dds_entity_t pub = make(DDS_BUILTIN_TOPIC_DCPSPUBLICATION, &CycloneParticipant::on_builtin_writers);
    const dds_entity_t sub = make(DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, &CycloneParticipant::on_builtin_readers);
    if (pub < 0 || sub < 0) throw Error("Cyclone DDS could not read its built-in topics");
  }

  void watch_participants(std::function<void(const DiscoveredParticipant&)> cb) override {
    {
      std::lock_guard lock(discovery_mutex_);
      on_participant_ = std::move(cb);
      if (participants_started_) {
        if (on_participant_) {
          for (const auto& [handle, p] : participants_) on_participant_(p);
        }
        return;
      }
      participants_started_ = true;
    }
    // As in watch_discovery: created without the lock its listener takes.
    dds_listener_t* l = dds_create_listener(this);
    dds_lset_data_available(l, &CycloneParticipant::on_builtin_participants);
    const dds_entity_t r = dds_create_reader(participant_, DDS_BUILTIN_TOPIC_DCPSPARTICIPANT, nullptr, l);
    dds_delete_listener(l);
    if (r < 0) throw Error("Cyclone DDS could not read its built-in participant topic: " + rc_text(r));
  }

 private:
  static void on_builtin_participants(dds_entity_t rd, void* arg) {
    auto* self = static_cast<CycloneParticipant*>(arg);
    std::lock_guard lock(self->discovery_mutex_);
    take_builtin(rd, [&](const void* sample, const dds_sample_info_t& info) {
      const auto* bp = static_cast<const dds_builtintopic_participant_t*>(sample);
      const dds_instance_handle_t h = info.instance_handle;
      DiscoveredParticipant p;
      if (info.valid_data) {
        std::array<std::uint8_t, 16> guid{};
        std::memcpy(guid.data(), bp->key.v, guid.size());
        p.guid = guid_hex(bp->key).substr(0, 24);
        p.identity = std::string(self->identity_of(guid));
        char* name = nullptr;
        if (bp->qos != nullptr && dds_qget_entity_name(bp->qos, &name) && name != nullptr) {
          p.name = name;
          dds_free(name);
        }
        p.alive = info.instance_state == DDS_IST_ALIVE;
      } else {
        auto it = self->participants_.find(h);
        if (it == self->participants_.end()) return;
        p = it->second;
        p.alive = false;
      }
      if (p.alive) {
        self->participants_[h] = p;
      } else {
        self->participants_.erase(h);
      }
      if (self->on_participant_) self->on_participant_(p);
    });
  }

  std::shared_ptr<CycloneParticipant> self() {
    return std::static_pointer_cast<CycloneParticipant>(shared_from_this());
  }

  dds_entity_t make_topic(std::string_view name, const EndpointType& type, bool raw, const ddsi_sertype** raw_type) {
    const std::string topic_name(name);
    dds_entity_t t = 0;
    if (!raw) {
      t = dds_create_topic(participant_, cyclone::type_ops(*type.id).descriptor, topic_name.c_str(), nullptr, nullptr);
    } else {
      ddsi_sertype* st = cyclone::make_raw_sertype(type.type_name);
      t = dds_create_topic_sertype(participant_, topic_name.c_str(), &st, nullptr, nullptr, nullptr);
      if (t < 0) {
        ddsi_sertype_unref(st);
      } else {
        *raw_type = st;  // the sertype the topic actually uses
      }
    }
    if (t < 0) {
      throw Error("Cyclone DDS could not create topic '" + topic_name + "' of type '" + type.type_name +
                  "': " + rc_text(t));
    }
    return t;
  }

  static void on_builtin_writers(dds_entity_t rd, void* arg) {
    static_cast<CycloneParticipant*>(arg)->on_builtin(rd, DiscoveredEndpoint::Kind::Writer);
  }
  static void on_builtin_readers(dds_entity_t rd, void* arg) {
    static_cast<CycloneParticipant*>(arg)->on_builtin(rd, DiscoveredEndpoint::Kind::Reader);
  }
  void on_builtin(dds_entity_t rd, DiscoveredEndpoint::Kind kind) {
    std::lock_guard lock(discovery_mutex_);
    take_builtin(rd, [&](const void* sample, const dds_sample_info_t& info) {
      const auto* ep = static_cast<const dds_builtintopic_endpoint_t*>(sample);
      const dds_instance_handle_t h = info.instance_handle;
      DiscoveredEndpoint e;
      if (info.valid_data) {
        e.kind = kind;
        e.alive = info.instance_state == DDS_IST_ALIVE;
        e.topic = ep->topic_name != nullptr ? ep->topic_name : "";
        e.type_name = ep->type_name != nullptr ? ep->type_name : "";
        if (ep->qos != nullptr) {
          e.qos = qos_from(ep->qos);
          e.partitions = partitions_from(ep->qos);
        }
        e.guid = guid_hex(ep->key);
      } else {
        auto it = known_.find(h);
        if (it == known_.end()) return;
        e = it->second;
        e.alive = false;
      }
      if (e.alive) {
        known_[h] = e;
      } else {
        known_.erase(h);
      }
      if (on_discovery_) on_discovery_(e);
    });
  }

  dds_entity_t participant_ = 0;
  dds_entity_t publisher_ = 0;
  dds_entity_t subscriber_ = 0;
  bool builtin_started_ = false;  // under discovery_mutex_
  std::recursive_mutex discovery_mutex_;
  std::function<void(const DiscoveredEndpoint&)> on_discovery_;
  std::map<dds_instance_handle_t, DiscoveredEndpoint> known_;
  bool participants_started_ = false;  // under discovery_mutex_
  std::function<void(const DiscoveredParticipant&)> on_participant_;
  std::map<dds_instance_handle_t, DiscoveredParticipant> participants_;
};

}  // namespace

std::shared_ptr<ParticipantBackend> make_cyclone_participant(const ParticipantOptions& options) {
  return std::make_shared<CycloneParticipant>(options);
}

}  // namespace chassis::dds::detail
