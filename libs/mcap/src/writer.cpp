// The MCAP writer. Layout (spec "File Structure"):
//   Magic Header [Schema|Channel|Metadata|Chunk MessageIndex*]* DataEnd
//   Summary(Schema* Channel* Statistics ChunkIndex* MetadataIndex*) SummaryOffset* Footer Magic
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>

#include "chassis/core/clock.hpp"
#include "codec.hpp"

namespace chassis::mcap {

Error::Error(const std::string& file, std::int64_t offset, const std::string& message)
    : std::runtime_error(offset < 0 ? file + ": " + message
                                    : file + ": offset " + std::to_string(offset) + ": " + message),
      offset_(offset) {}

namespace {

using clock::monotonic_ns;

}  // namespace

struct Writer::Impl {
  std::string path;
  WriterOptions options;
  int fd = -1;
  std::uint64_t offset = 0;    // bytes in the file
  std::uint32_t data_crc = 0;  // of everything before DataEnd
  detail::Compressor compressor;

  std::vector<Schema> schemas;
  std::vector<Channel> channels;
  std::vector<ChunkIndex> chunk_indexes;
  struct MetaIndex {
    std::uint64_t offset, length;
    std::string name;
  };
  std::vector<MetaIndex> metadata_indexes;
  Statistics stats;

  // The open chunk.
  detail::Bytes chunk;
  std::map<std::uint16_t, std::vector<MessageIndexEntry>> chunk_index_entries;
  std::uint64_t chunk_start = 0, chunk_end = 0;
  std::int64_t chunk_opened_ns = 0;
  detail::Bytes out;  // staging for one write()

  Impl(std::string p, WriterOptions o)
      : path(std::move(p)), options(std::move(o)), compressor(options.compression, options.compression_level) {}

  void write_out(bool data_section = true) {
    std::size_t done = 0;
    while (done < out.buf.size()) {
      const ssize_t n = ::write(fd, out.buf.data() + done, out.buf.size() - done);
      if (n < 0) {
        if (errno == EINTR) continue;
        throw Error(path, static_cast<std::int64_t>(offset + done), std::string("write failed: ") + std::strerror(errno));
      }
      done += static_cast<std::size_t>(n);
    }
    if (data_section) data_crc = crc32(out.buf, data_crc);
    offset += out.buf.size();
    out.clear();
  }

  static void encode(detail::Bytes& b, const Schema& s) {
    const auto r = b.begin_record(Opcode::Schema);
    b.u16(s.id);
    b.str(s.name);
    b.str(s.encoding);
    b.str(s.data);  // bytes with a u32 length, like a string
    b.end_record(r);
  }
  static void encode(detail::Bytes& b, const Channel& c) {
    const auto r = b.begin_record(Opcode::Channel);
    b.u16(c.id);
    b.u16(c.schema_id);
    b.str(c.topic);
    b.str(c.message_encoding);
    b.map(c.metadata);
    b.end_record(r);
  }

  void flush_chunk() {
    if (chunk.size() == 0) return;
    const std::uint64_t chunk_offset = offset;
    const std::uint32_t crc = crc32(chunk.buf);
    const auto compressed = compressor.compress(chunk.buf);
    ChunkIndex ci;
    ci.message_start_time = chunk_start;
    ci.message_end_time = chunk_end;
    ci.chunk_start_offset = chunk_offset;
    ci.compression = std::string(wire_name(options.compression));
    ci.compressed_size = compressed.size();
    ci.uncompressed_size = chunk.size();

    const auto r = out.begin_record(Opcode::Chunk);
    out.u64(chunk_start);
    out.u64(chunk_end);
    out.u64(chunk.size());
    out.u32(crc);
    out.str(ci.compression);
    out.u64(compressed.size());
    out.raw(compressed);
    out.end_record(r);
    ci.chunk_length = out.size();

    for (auto& [channel, entries] : chunk_index_entries) {
      // Readers binary-search these by time.
      std::stable_sort(entries.begin(), entries.end(),
                       [](const MessageIndexEntry& a, const MessageIndexEntry& b) { return a.log_time < b.log_time; });
      ci.message_index_offsets[channel] = chunk_offset + out.size();
      const auto mr = out.begin_record(Opcode::MessageIndex);
      out.u16(channel);
      out.u32(static_cast<std::uint32_t>(entries.size() * 16));
      for (const auto& e : entries) {
        out.u64(e.log_time);
        out.u64(e.offset);
      }
      out.end_record(mr);
    }
    ci.message_index_length = out.size() - ci.chunk_length;
    // One write(): the chunk reaches the kernel whole, so a SIGKILL after
    // this line loses nothing of it.
    write_out();
    chunk_indexes.push_back(std::move(ci));
    ++stats.chunk_count;
    chunk.clear();
    chunk_index_entries.clear();
  }
};

Writer::Writer(const std::string& path, WriterOptions options)
    : impl_(std::make_unique<Impl>(path, std::move(options))) {
  auto& d = *impl_;
  if (d.options.chunk_size_bytes == 0) throw Error(path, -1, "chunk size must be > 0");
  d.fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (d.fd < 0) throw Error(path, -1, std::string("cannot create the file: ") + std::strerror(errno));
  d.out.raw(std::span<const std::uint8_t>(kMagic, 8));
  const auto r = d.out.begin_record(Opcode::Header);
  d.out.str(d.options.profile);
  d.out.str(d.options.library);
  d.out.end_record(r);
  d.write_out();
}

Writer::~Writer() {
  if (impl_ && impl_->fd >= 0) {
    try {
      close();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s\n", e.what());
      ::close(impl_->fd);
      impl_->fd = -1;
    }
  }
}

std::uint16_t Writer::add_schema(std::string_view name, std::string_view encoding, std::string_view data) {
  auto& d = *impl_;
  if (d.schemas.size() >= 0xFFFF) throw Error(d.path, -1, "more than 65535 schemas");
  Schema s{static_cast<std::uint16_t>(d.schemas.size() + 1), std::string(name), std::string(encoding), std::string(data)};
  Impl::encode(d.out, s);
  d.write_out();
  d.schemas.push_back(std::move(s));
  ++d.stats.schema_count;
  return d.schemas.back().id;
}

std::uint16_t Writer::add_channel(std::uint16_t schema_id, std::string_view topic, std::string_view message_encoding,
                                  const KeyValues& metadata) {
  auto& d = *impl_;
  if (schema_id > d.schemas.size()) {
    throw Error(d.path, -1, "channel '" + std::string(topic) + "' refers to schema " + std::to_string(schema_id) +
                                ", which was never added");
  }
  if (d.channels.size() >= 0xFFFF) throw Error(d.path, -1, "more than 65535 channels");
  Channel c{static_cast<std::uint16_t>(d.channels.size() + 1), schema_id, std::string(topic),
            std::string(message_encoding), metadata};
  Impl::encode(d.out, c);
  d.write_out();
  d.channels.push_back(std::move(c));
  ++d.stats.channel_count;
  return d.channels.back().id;
}

void Writer::write(const Message& m) {
  auto& d = *impl_;
  if (m.channel_id == 0 || m.channel_id > d.channels.size()) {
    throw Error(d.path, -1, "message for unknown channel " + std::to_string(m.channel_id));
  }
  if (d.chunk.size() == 0) {
    d.chunk_start = d.chunk_end = m.log_time;
    d.chunk_opened_ns = monotonic_ns();
  }
  d.chunk_index_entries[m.channel_id].push_back({m.log_time, d.chunk.size()});
  const auto r = d.chunk.begin_record(Opcode::Message);
  d.chunk.u16(m.channel_id);
  d.chunk.u32(m.sequence);
  d.chunk.u64(m.log_time);
  d.chunk.u64(m.publish_time);
  d.chunk.raw(m.data);
  d.chunk.end_record(r);
  d.chunk_start = std::min(d.chunk_start, m.log_time);
  d.chunk_end = std::max(d.chunk_end, m.log_time);

  auto& s = d.stats;
  if (s.message_count == 0) {
    s.message_start_time = s.message_end_time = m.log_time;
  } else {
    s.message_start_time = std::min(s.message_start_time, m.log_time);
    s.message_end_time = std::max(s.message_end_time, m.log_time);
  }
  ++s.message_count;
  ++s.channel_message_counts[m.channel_id];
  if (d.chunk.size() >= d.options.chunk_size_bytes) d.flush_chunk();
}

void Writer::write_metadata(const Metadata& m) {
  auto& d = *impl_;
  d.flush_chunk();
  const std::uint64_t at = d.offset;
  const auto r = d.out.begin_record(Opcode::Metadata);
  d.out.str(m.name);
  d.out.map(m.metadata);
  d.out.end_record(r);
  d.metadata_indexes.push_back({at, d.out.size(), m.name});
  d.write_out();
  ++d.stats.metadata_count;
}

void Writer::poll(std::int64_t monotonic_now_ns) {
  auto& d = *impl_;
  if (d.chunk.size() > 0 && monotonic_now_ns - d.chunk_opened_ns >= d.options.chunk_interval_ns) d.flush_chunk();
}

void Writer::flush_chunk() { impl_->flush_chunk(); }

bool Writer::is_open() const { return impl_->fd >= 0; }
const std::string& Writer::path() const { return impl_->path; }
std::uint64_t Writer::file_size() const { return impl_->offset; }
std::uint64_t Writer::pending_bytes() const { return impl_->chunk.size(); }
const Statistics& Writer::statistics() const { return impl_->stats; }

void Writer::close() {
  auto& d = *impl_;
  if (d.fd < 0) return;
  d.flush_chunk();
  {
    const auto r = d.out.begin_record(Opcode::DataEnd);
    d.out.u32(d.data_crc);
    d.out.end_record(r);
    d.write_out(false);
  }
  const std::uint64_t summary_start = d.offset;
  struct Group {
    Opcode op;
    std::uint64_t start, length;
  };
  std::vector<Group> groups;
  auto group = [&](Opcode op, auto&& body) {
    const std::size_t before = d.out.size();
    body();
    if (d.out.size() > before) groups.push_back({op, summary_start + before, d.out.size() - before});
  };
  group(Opcode::Schema, [&] {
    for (const auto& s : d.schemas) Impl::encode(d.out, s);
  });
  group(Opcode::Channel, [&] {
    for (const auto& c : d.channels) Impl::encode(d.out, c);
  });
  group(Opcode::Statistics, [&] {
    const auto& s = d.stats;
    const auto r = d.out.begin_record(Opcode::Statistics);
    d.out.u64(s.message_count);
    d.out.u16(s.schema_count);
    d.out.u32(s.channel_count);
    d.out.u32(s.attachment_count);
    d.out.u32(s.metadata_count);
    d.out.u32(s.chunk_count);
    d.out.u64(s.message_start_time);
    d.out.u64(s.message_end_time);
    const auto m = d.out.reserve32();
    for (const auto& [ch, n] : s.channel_message_counts) {
      d.out.u16(ch);
      d.out.u64(n);
    }
    d.out.patch32(m);
    d.out.end_record(r);
  });
  group(Opcode::ChunkIndex, [&] {
    for (const auto& c : d.chunk_indexes) {
      const auto r = d.out.begin_record(Opcode::ChunkIndex);
      d.out.u64(c.message_start_time);
      d.out.u64(c.message_end_time);
      d.out.u64(c.chunk_start_offset);
      d.out.u64(c.chunk_length);
      const auto m = d.out.reserve32();
      for (const auto& [ch, off] : c.message_index_offsets) {
        d.out.u16(ch);
        d.out.u64(off);
      }
      d.out.patch32(m);
      d.out.u64(c.message_index_length);
      d.out.str(c.compression);
      d.out.u64(c.compressed_size);
      d.out.u64(c.uncompressed_size);
      d.out.end_record(r);
    }
  });
  group(Opcode::MetadataIndex, [&] {
    for (const auto& m : d.metadata_indexes) {
      const auto r = d.out.begin_record(Opcode::MetadataIndex);
      d.out.u64(m.offset);
      d.out.u64(m.length);
      d.out.str(m.name);
      d.out.end_record(r);
    }
  });
  const std::uint64_t summary_offset_start = summary_start + d.out.size();
  for (const auto& g : groups) {
    const auto r = d.out.begin_record(Opcode::SummaryOffset);
    d.out.u8(static_cast<std::uint8_t>(g.op));
    d.out.u64(g.start);
    d.out.u64(g.length);
    d.out.end_record(r);
  }
  const bool has_summary = d.out.size() > 0;
  // The footer's length goes in before the CRC is taken over it.
  d.out.u8(static_cast<std::uint8_t>(Opcode::Footer));
  d.out.u64(20);
  d.out.u64(has_summary ? summary_start : 0);
  d.out.u64(groups.empty() ? 0 : summary_offset_start);
  // Summary CRC: from the summary's first byte through the footer's
  // summary_offset_start field (spec "Footer").
  d.out.u32(has_summary ? crc32(d.out.buf) : 0);
  d.out.raw(std::span<const std::uint8_t>(kMagic, 8));
  d.write_out(false);
  if (::fsync(d.fd) != 0 && errno != EINVAL) {
    const int e = errno;
    ::close(d.fd);
    d.fd = -1;
    throw Error(d.path, -1, std::string("fsync failed: ") + std::strerror(e));
  }
  ::close(d.fd);
  d.fd = -1;
}

}  // namespace chassis::mcap
