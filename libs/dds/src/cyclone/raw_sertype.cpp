// Opaque-bytes sertype for Cyclone DDS 0.10. Every sample is kept exactly as
// it travels (the RTPS serialized payload, encapsulation header first), so the
// logger's recordings hold the bytes the writer sent and replay sends them back
// unchanged. The topics are keyless (every project type is), which keeps the
// key-related operations trivial.
#include "raw_sertype.hpp"

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/ddsi_sertype.h>
#include <dds/ddsi/q_radmin.h>

#include <cstdio>
#include <cstring>
#include <new>

namespace chassis::dds::cyclone {
namespace {

struct RawType {
  ddsi_sertype c;  // must be first: Cyclone hands us ddsi_sertype pointers
};

struct RawData {
  ddsi_serdata c;  // must be first
  std::vector<std::uint8_t> bytes;
};

RawData* as_raw(ddsi_serdata* d) { return reinterpret_cast<RawData*>(d); }
const RawData* as_raw(const ddsi_serdata* d) { return reinterpret_cast<const RawData*>(d); }

RawData* new_data(const ddsi_sertype* type, ddsi_serdata_kind kind, std::size_t size) {
  auto* d = new RawData();
  ddsi_serdata_init(&d->c, type, kind);
  d->c.hash = type->serdata_basehash;  // keyless: one instance
  d->bytes.resize(size);
  return d;
}

// --- serdata operations -----------------------------------------------------

bool eqkey(const ddsi_serdata*, const ddsi_serdata*) { return true; }

uint32_t get_size(const ddsi_serdata* d) { return static_cast<uint32_t>(as_raw(d)->bytes.size()); }

ddsi_serdata* from_ser(const ddsi_sertype* type, ddsi_serdata_kind kind, const nn_rdata* frag, size_t size) {
  RawData* d = new_data(type, kind, size);
  // Reassemble the fragment chain; fragments may overlap, so copy only what
  // extends past what is already there.
  uint32_t off = 0;
  for (; frag != nullptr; frag = frag->nextfrag) {
    if (frag->maxp1 <= off) continue;
    const auto* payload = NN_RMSG_PAYLOADOFF(frag->rmsg, NN_RDATA_PAYLOAD_OFF(frag));
    const std::size_t n = frag->maxp1 - off;
    if (off + n > size) break;
    std::memcpy(d->bytes.data() + off, payload + (off - frag->min), n);
    off = frag->maxp1;
  }
  return &d->c;
}

ddsi_serdata* from_ser_iov(const ddsi_sertype* type, ddsi_serdata_kind kind, ddsrt_msg_iovlen_t niov,
                           const ddsrt_iovec_t* iov, size_t size) {
  RawData* d = new_data(type, kind, size);
  std::size_t off = 0;
  for (ddsrt_msg_iovlen_t i = 0; i < niov && off < size; ++i) {
    const std::size_t n = std::min<std::size_t>(iov[i].iov_len, size - off);
    std::memcpy(d->bytes.data() + off, iov[i].iov_base, n);
    off += n;
  }
  return &d->c;
}

ddsi_serdata* from_keyhash(const ddsi_sertype* type, const ddsi_keyhash*) {
  // A dispose/unregister carrying only a key hash: keyless, so nothing to keep.
  return &new_data(type, SDK_KEY, 0)->c;
}

// dds_write on a raw writer passes a std::vector<std::uint8_t>*.
ddsi_serdata* from_sample(const ddsi_sertype* type, ddsi_serdata_kind kind, const void* sample) {
  const auto* v = static_cast<const std::vector<std::uint8_t>*>(sample);
  RawData* d = new_data(type, kind, kind == SDK_DATA ? v->size() : 0);
  if (kind == SDK_DATA) std::memcpy(d->bytes.data(), v->data(), v->size());
  return &d->c;
}

void to_ser(const ddsi_serdata* d, size_t off, size_t sz, void* buf) {
  std::memcpy(buf, as_raw(d)->bytes.data() + off, sz);
}

ddsi_serdata* to_ser_ref(const ddsi_serdata* d, size_t off, size_t sz, ddsrt_iovec_t* ref) {
  ref->iov_base = const_cast<std::uint8_t*>(as_raw(d)->bytes.data()) + off;
  ref->iov_len = static_cast<ddsrt_iov_len_t>(sz);
  return ddsi_serdata_ref(d);
}

void to_ser_unref(ddsi_serdata* d, const ddsrt_iovec_t*) { ddsi_serdata_unref(d); }

bool to_sample(const ddsi_serdata* d, void* sample, void**, void*) {
  auto* v = static_cast<std::vector<std::uint8_t>*>(sample);
  *v = as_raw(d)->bytes;
  return true;
}

ddsi_serdata* to_untyped(const ddsi_serdata* d) {
  RawData* u = new_data(d->type, SDK_KEY, 0);
  u->c.type = nullptr;  // untyped, as the interface requires
  return &u->c;
}

bool untyped_to_sample(const ddsi_sertype*, const ddsi_serdata*, void* sample, void**, void*) {
  static_cast<std::vector<std::uint8_t>*>(sample)->clear();
  return true;
}

void free_data(ddsi_serdata* d) { delete as_raw(d); }

size_t print(const ddsi_sertype*, const ddsi_serdata* d, char* buf, size_t size) {
  return static_cast<size_t>(std::snprintf(buf, size, "raw(%zu bytes)", as_raw(d)->bytes.size()));
}

void get_keyhash(const ddsi_serdata*, ddsi_keyhash* buf, bool) { std::memset(buf, 0, sizeof *buf); }

// --- sertype operations -----------------------------------------------------

void free_type(ddsi_sertype* t) {
  ddsi_sertype_fini(t);
  delete reinterpret_cast<RawType*>(t);
}

// Samples of a raw type are std::vector<std::uint8_t>; Cyclone only asks for
// them when an application takes typed samples, which a raw reader never does.
void zero_samples(const ddsi_sertype*, void* samples, size_t count) {
  auto* v = static_cast<std::vector<std::uint8_t>*>(samples);
  for (size_t i = 0; i < count; ++i) v[i].clear();
}

void realloc_samples(void** ptrs, const ddsi_sertype*, void* old, size_t oldcount, size_t count) {
  auto* fresh = new std::vector<std::uint8_t>[count];
  auto* prev = static_cast<std::vector<std::uint8_t>*>(old);
  for (size_t i = 0; i < std::min(oldcount, count); ++i) fresh[i] = std::move(prev[i]);
  delete[] prev;
  for (size_t i = 0; i < count; ++i) ptrs[i] = &fresh[i];
}

void free_samples(const ddsi_sertype*, void** ptrs, size_t count, dds_free_op_t op) {
  if (count == 0 || ptrs == nullptr || ptrs[0] == nullptr) return;
  auto* first = static_cast<std::vector<std::uint8_t>*>(ptrs[0]);
  if (op & DDS_FREE_ALL_BIT) {
    delete[] first;
  } else {
    for (size_t i = 0; i < count; ++i) static_cast<std::vector<std::uint8_t>*>(ptrs[i])->clear();
  }
}

bool equal(const ddsi_sertype*, const ddsi_sertype*) { return true; }  // same ops and name already checked
uint32_t hash(const ddsi_sertype*) { return 0x5a5a5a5au; }

const ddsi_serdata_ops& serdata_ops() {
  static const ddsi_serdata_ops ops = [] {
    ddsi_serdata_ops o{};
    o.eqkey = eqkey;
    o.get_size = get_size;
    o.from_ser = from_ser;
    o.from_ser_iov = from_ser_iov;
    o.from_keyhash = from_keyhash;
    o.from_sample = from_sample;
    o.to_ser = to_ser;
    o.to_ser_ref = to_ser_ref;
    o.to_ser_unref = to_ser_unref;
    o.to_sample = to_sample;
    o.to_untyped = to_untyped;
    o.untyped_to_sample = untyped_to_sample;
    o.free = free_data;
    o.print = print;
    o.get_keyhash = get_keyhash;
    return o;
  }();
  return ops;
}

const ddsi_sertype_ops& sertype_ops() {
  static const ddsi_sertype_ops ops = [] {
    ddsi_sertype_ops o{};
    o.version = ddsi_sertype_v0;
    o.free = free_type;
    o.zero_samples = zero_samples;
    o.realloc_samples = realloc_samples;
    o.free_samples = free_samples;
    o.equal = equal;
    o.hash = hash;
    return o;
  }();
  return ops;
}

}  // namespace

ddsi_sertype* make_raw_sertype(const std::string& type_name) {
  auto* t = new RawType();
  ddsi_sertype_init(&t->c, type_name.c_str(), &sertype_ops(), &serdata_ops(), true);
  t->c.allowed_data_representation = DDS_DATA_REPRESENTATION_FLAG_XCDR1;
  return &t->c;
}

ddsi_serdata* make_raw_serdata(const ddsi_sertype* type, std::span<const std::uint8_t> cdr) {
  RawData* d = new_data(type, SDK_DATA, cdr.size());
  if (!cdr.empty()) std::memcpy(d->bytes.data(), cdr.data(), cdr.size());  // data() of empty ones may be null
  return &d->c;
}

void copy_serdata(const ddsi_serdata* d, std::vector<std::uint8_t>& out) {
  const uint32_t n = ddsi_serdata_size(d);
  out.resize(n);
  ddsi_serdata_to_ser(d, 0, n, out.data());
  // Cyclone's own serializer pads a payload to a multiple of 4 and says so in
  // the two low bits of the encapsulation options (XTypes 7.6.3.1.2); Fast
  // CDR (and chassis::dds::serialize) does not. Dropping the padding gives
  // the same bytes for a sample whichever vendor wrote it.
  if (n >= 4) {
    const std::uint32_t pad = out[3] & 0x3u;
    if (pad <= n - 4) {
      out.resize(n - pad);
      out[3] = static_cast<std::uint8_t>(out[3] & ~0x3u);
    }
  }
}

}  // namespace chassis::dds::cyclone
