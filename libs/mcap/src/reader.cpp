// The MCAP reader: summary first (footer -> summary section), a linear scan
// of the data section when there is no valid summary (a file whose writer
// was killed), and messages always by a linear pass in file order. The
// records themselves are parsed by records.cpp; recover() (recover.cpp)
// builds on the public scan().
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "chassis/mcap/records.hpp"
#include "codec.hpp"

namespace chassis::mcap {

namespace {

constexpr std::uint64_t kFooterRecord = kRecordHeadBytes + 20;  // head + u64 + u64 + u32

std::string hex(std::uint8_t v) {
  char b[8];
  std::snprintf(b, sizeof b, "0x%02x", v);
  return b;
}

constexpr std::uint8_t op(Opcode o) { return static_cast<std::uint8_t>(o); }

}  // namespace

struct Reader::Impl {
  std::string path;
  int fd = -1;
  const std::uint8_t* base = nullptr;
  std::uint64_t size = 0;
  std::string profile, library;
  std::uint64_t data_start = 0;  // first record after the Header
  std::map<std::uint16_t, Schema> schemas;
  std::map<std::uint16_t, Channel> channels;
  std::vector<ChunkIndex> chunk_indexes;
  std::vector<MetadataIndex> metadata_indexes;
  std::optional<std::vector<Metadata>> metadata;
  Statistics stats;
  bool stats_valid = false;
  bool has_summary = false;
  std::optional<Damage> damage;
  std::vector<std::string> warnings;

  [[nodiscard]] std::span<const std::uint8_t> file() const { return {base, static_cast<std::size_t>(size)}; }

  // A record of the file at `off`, all of it before `limit`.
  std::optional<RecordView> record_at(std::uint64_t off, std::uint64_t limit, std::string* why) const {
    return mcap::record_at(file(), off, limit, off, why);
  }

  void open() {
    fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw Error(path, -1, std::string("cannot open: ") + std::strerror(errno));
    struct stat st {};
    if (fstat(fd, &st) != 0) throw Error(path, -1, std::string("cannot stat: ") + std::strerror(errno));
    if (!S_ISREG(st.st_mode)) throw Error(path, -1, "not a regular file");
    size = static_cast<std::uint64_t>(st.st_size);
    if (size < 8) throw not_mcap();
    void* m = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0);
    if (m == MAP_FAILED) throw Error(path, -1, std::string("cannot map the file: ") + std::strerror(errno));
    base = static_cast<const std::uint8_t*>(m);
    if (std::memcmp(base, kMagic, 8) != 0) throw not_mcap();
    std::string why;
    auto h = record_at(8, size, &why);
    if (!h) throw Error(path, 8, "no complete Header record after the magic: " + why);
    if (h->opcode != op(Opcode::Header)) {
      throw Error(path, 8, "expected the Header record (opcode 0x01), found opcode " + hex(h->opcode));
    }
    const Header header = parse_header(*h, path);
    profile = header.profile;
    library = header.library;
    data_start = h->end();
    if (!read_summary()) index_data_section();
  }

  [[nodiscard]] Error not_mcap() const {
    return Error(path, 0, "not an MCAP file: it does not start with the MCAP magic bytes (89 4D 43 41 50 30 0D 0A)");
  }

  bool read_summary() {
    if (size < data_start + kFooterRecord + 8) return false;
    if (std::memcmp(base + size - 8, kMagic, 8) != 0) return false;
    const std::uint64_t footer_at = size - 8 - kFooterRecord;
    std::string why;
    auto f = record_at(footer_at, size - 8, &why);
    if (!f || f->opcode != op(Opcode::Footer) || f->content.size() != 20) {
      warnings.push_back("trailing magic without a Footer record before it; scanning the data section");
      return false;
    }
    const Footer footer = parse_footer(*f, path);
    if (footer.summary_start == 0) return false;  // a closed file without a summary: scan it
    if (footer.summary_start < data_start || footer.summary_start > footer_at ||
        (footer.summary_offset_start != 0 &&
         (footer.summary_offset_start < footer.summary_start || footer.summary_offset_start > footer_at))) {
      warnings.push_back("footer points outside the file (summary at " + std::to_string(footer.summary_start) +
                         "); scanning the data section");
      return false;
    }
    if (footer.summary_crc != 0) {
      const std::uint32_t got =
          crc32(file().subspan(footer.summary_start, footer_at + kRecordHeadBytes + 16 - footer.summary_start));
      if (got != footer.summary_crc) {
        warnings.push_back("summary CRC mismatch at offset " + std::to_string(footer.summary_start) +
                           "; scanning the data section instead");
        return false;
      }
    }
    const std::uint64_t end = footer.summary_offset_start != 0 ? footer.summary_offset_start : footer_at;
    try {
      std::map<std::uint16_t, Schema> s;
      std::map<std::uint16_t, Channel> ch;
      std::vector<ChunkIndex> ci;
      std::vector<MetadataIndex> mi;
      Statistics st;
      bool have_stats = false;
      for (std::uint64_t off = footer.summary_start; off < end;) {
        auto r = record_at(off, end, &why);
        if (!r) throw Error(path, static_cast<std::int64_t>(off), "summary: " + why);
        switch (static_cast<Opcode>(r->opcode)) {
          case Opcode::Schema: {
            auto x = parse_schema(*r, path);
            s[x.id] = std::move(x);
            break;
          }
          case Opcode::Channel: {
            auto x = parse_channel(*r, path);
            ch[x.id] = std::move(x);
            break;
          }
          case Opcode::Statistics: st = parse_statistics(*r, path), have_stats = true; break;
          case Opcode::ChunkIndex: {
            auto x = parse_chunk_index(*r, path);
            if (x.chunk_start_offset > size || x.chunk_length > size - x.chunk_start_offset) {
              throw Error(path, static_cast<std::int64_t>(r->at),
                          "ChunkIndex record: chunk index points past the end of the file");
            }
            ci.push_back(std::move(x));
            break;
          }
          case Opcode::MetadataIndex: mi.push_back(parse_metadata_index(*r, path)); break;
          default: break;  // attachment indexes and records we do not use
        }
        off = r->end();
      }
      schemas = std::move(s);
      channels = std::move(ch);
      chunk_indexes = std::move(ci);
      metadata_indexes = std::move(mi);
      stats = st;
      stats_valid = have_stats;
      has_summary = true;
      return true;
    } catch (const Error& e) {
      warnings.push_back(std::string(e.what()) + "; scanning the data section instead");
      return false;
    }
  }

  // The data section without a summary: schemas, channels, metadata and the
  // chunks' own headers, up to DataEnd or the first unreadable record, which
  // sets `damage` (the end of what scan() and read_messages() walk).
  void index_data_section() {
    std::vector<Metadata> md;
    std::string why;
    std::uint64_t off = data_start;
    while (true) {
      if (off == size) {
        damage = Damage{off, "file ends without a DataEnd record, summary or footer (the writer did not close it)"};
        break;
      }
      auto r = record_at(off, size, &why);
      if (!r) {
        damage = Damage{off, why};
        break;
      }
      if (!known_opcode(r->opcode) && r->opcode < 0x80) {
        damage = Damage{off, "unknown record opcode " + hex(r->opcode) + ": the data is corrupt from here on"};
        break;
      }
      try {
        switch (static_cast<Opcode>(r->opcode)) {
          case Opcode::Schema: {
            auto x = parse_schema(*r, path);
            schemas[x.id] = std::move(x);
            break;
          }
          case Opcode::Channel: {
            auto x = parse_channel(*r, path);
            channels[x.id] = std::move(x);
            break;
          }
          case Opcode::Chunk: chunk_indexes.push_back(parse_chunk(*r, path).index); break;
          case Opcode::Metadata: md.push_back(parse_metadata(*r, path)); break;
          case Opcode::Header:
          case Opcode::Footer:
            throw Error(path, static_cast<std::int64_t>(off),
                        std::string(opcode_name(r->opcode)) + " record inside the data section");
          default: break;
        }
      } catch (const Error& e) {
        damage = Damage{off, e.what()};
        break;
      }
      if (r->opcode == op(Opcode::DataEnd)) break;
      off = r->end();
    }
    metadata = std::move(md);
  }

  // Every data-section record in file order, up to DataEnd or the damage.
  void scan(const std::function<bool(const RecordView&)>& f) const {
    std::string why;
    const std::uint64_t limit = damage ? damage->offset : size;
    for (std::uint64_t off = data_start; off < limit;) {
      auto r = record_at(off, limit, &why);
      if (!r) throw Error(path, static_cast<std::int64_t>(off), why);
      if (r->opcode == op(Opcode::DataEnd)) return;
      if (!known_opcode(r->opcode) && r->opcode < 0x80) {
        throw Error(path, static_cast<std::int64_t>(off), "unknown record opcode " + hex(r->opcode));
      }
      if (!f(*r)) return;
      off = r->end();
    }
  }

  const Schema* schema_of(const Channel& ch, std::uint64_t at) const {
    if (ch.schema_id == 0) return nullptr;
    auto it = schemas.find(ch.schema_id);
    if (it == schemas.end()) {
      throw Error(path, static_cast<std::int64_t>(at),
                  "channel " + std::to_string(ch.id) + " ('" + ch.topic + "') refers to schema " +
                      std::to_string(ch.schema_id) + ", which the file does not contain");
    }
    return &it->second;
  }

  // A Schema or Channel met while reading messages: the first definition of an id wins.
  void define(const RecordView& r) {
    if (r.opcode == op(Opcode::Schema)) {
      auto x = parse_schema(r, path);
      schemas.try_emplace(x.id, std::move(x));
    } else {
      auto x = parse_channel(r, path);
      channels.try_emplace(x.id, std::move(x));
    }
  }

  // The Chunk record a chunk index points at.
  RecordView chunk_at(const ChunkIndex& c) const {
    std::string why;
    auto r = record_at(c.chunk_start_offset, size, &why);
    if (!r || r->opcode != op(Opcode::Chunk)) {
      throw Error(path, static_cast<std::int64_t>(c.chunk_start_offset), "chunk index points at no Chunk record");
    }
    return *r;
  }
};

Reader::Reader(const std::string& path) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->open();
}

Reader::~Reader() {
  if (impl_->base != nullptr) ::munmap(const_cast<std::uint8_t*>(impl_->base), impl_->size);
  if (impl_->fd >= 0) ::close(impl_->fd);
}

const std::string& Reader::path() const { return impl_->path; }
std::uint64_t Reader::file_size() const { return impl_->size; }
const std::string& Reader::profile() const { return impl_->profile; }
const std::string& Reader::library() const { return impl_->library; }
bool Reader::has_summary() const { return impl_->has_summary; }
const std::optional<Damage>& Reader::damage() const { return impl_->damage; }
const std::vector<std::string>& Reader::warnings() const { return impl_->warnings; }
const std::map<std::uint16_t, Schema>& Reader::schemas() const { return impl_->schemas; }
const std::map<std::uint16_t, Channel>& Reader::channels() const { return impl_->channels; }
const std::vector<ChunkIndex>& Reader::chunk_indexes() const { return impl_->chunk_indexes; }

void Reader::scan(const std::function<bool(const RecordView&)>& f) const { impl_->scan(f); }

const Statistics& Reader::statistics() {
  auto& d = *impl_;
  if (d.stats_valid) return d.stats;
  Statistics s;
  s.schema_count = static_cast<std::uint16_t>(d.schemas.size());
  s.channel_count = static_cast<std::uint32_t>(d.channels.size());
  s.chunk_count = static_cast<std::uint32_t>(d.chunk_indexes.size());
  s.metadata_count = static_cast<std::uint32_t>(metadata().size());
  read_messages([&](const MessageView& v) {
    const auto t = v.message.log_time;
    if (s.message_count == 0) s.message_start_time = s.message_end_time = t;
    s.message_start_time = std::min(s.message_start_time, t);
    s.message_end_time = std::max(s.message_end_time, t);
    ++s.message_count;
    ++s.channel_message_counts[v.channel.id];
    return true;
  });
  d.stats = s;
  d.stats_valid = true;
  return d.stats;
}

const std::vector<Metadata>& Reader::metadata() {
  auto& d = *impl_;
  if (!d.metadata) {
    std::vector<Metadata> out;
    std::string why;
    for (const auto& mi : d.metadata_indexes) {
      auto r = d.record_at(mi.offset, d.size, &why);
      if (!r || r->opcode != op(Opcode::Metadata)) {
        throw Error(d.path, static_cast<std::int64_t>(mi.offset), "metadata index points at no Metadata record");
      }
      out.push_back(parse_metadata(*r, d.path));
    }
    d.metadata = std::move(out);
  }
  return *d.metadata;
}

void Reader::read_messages(const std::function<bool(const MessageView&)>& f, const ReadOptions& o) {
  auto& d = *impl_;
  std::vector<std::uint8_t> buf;
  bool go_on = true;
  auto deliver = [&](const RecordView& r, std::uint64_t chunk_offset) {
    const Message m = parse_message(r, d.path);
    auto it = d.channels.find(m.channel_id);
    if (it == d.channels.end()) {
      throw Error(d.path, static_cast<std::int64_t>(r.at),
                  "message refers to channel " + std::to_string(m.channel_id) + ", which the file does not define");
    }
    if (m.log_time < o.start_time || m.log_time >= o.end_time) return;
    if (o.channel_filter && !o.channel_filter(it->second)) return;
    const Schema* s = d.schema_of(it->second, r.at);
    go_on = f(MessageView{it->second, s, m, chunk_offset});
  };
  d.scan([&](const RecordView& r) {
    switch (static_cast<Opcode>(r.opcode)) {
      case Opcode::Schema:
      case Opcode::Channel: d.define(r); break;
      case Opcode::Message: deliver(r, 0); break;
      case Opcode::Chunk: {
        const auto h = parse_chunk(r, d.path);
        if (h.index.message_end_time < o.start_time || h.index.message_start_time >= o.end_time) break;
        decompress_chunk(h, buf, d.path);
        for_each_chunk_record(buf, r.offset, d.path, [&](const RecordView& inner) {
          switch (static_cast<Opcode>(inner.opcode)) {
            case Opcode::Schema:
            case Opcode::Channel: d.define(inner); break;
            case Opcode::Message: deliver(inner, r.offset); break;
            default:
              throw Error(d.path, static_cast<std::int64_t>(r.offset),
                          "chunk holds a " + std::string(opcode_name(inner.opcode)) + " record (opcode " +
                              hex(inner.opcode) + "); only Schema, Channel and Message belong in a chunk");
          }
          return go_on;
        });
        break;
      }
      default: break;
    }
    return go_on;
  });
}

std::map<std::uint16_t, std::vector<MessageIndexEntry>> Reader::message_index(const ChunkIndex& c) const {
  auto& d = *impl_;
  std::map<std::uint16_t, std::vector<MessageIndexEntry>> out;
  std::string why;
  for (const auto& [ch, off] : c.message_index_offsets) {
    auto r = d.record_at(off, d.size, &why);
    if (!r || r->opcode != op(Opcode::MessageIndex)) {
      throw Error(d.path, static_cast<std::int64_t>(off), "chunk index points at no MessageIndex record");
    }
    auto [id, entries] = parse_message_index(*r, d.path);
    if (id != ch) {
      throw Error(d.path, static_cast<std::int64_t>(off),
                  "MessageIndex record: message index for channel " + std::to_string(id) + ", expected " +
                      std::to_string(ch));
    }
    out[ch] = std::move(entries);
  }
  return out;
}

std::vector<std::uint8_t> Reader::chunk_records(const ChunkIndex& c) const {
  auto& d = *impl_;
  std::vector<std::uint8_t> out;
  decompress_chunk(parse_chunk(d.chunk_at(c), d.path), out, d.path);
  return out;
}

}  // namespace chassis::mcap
