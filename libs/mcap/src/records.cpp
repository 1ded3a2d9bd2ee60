// The record parsers (chassis/mcap/records.hpp): field by field after the
// MCAP specification's "Records" section, every read bounds-checked by Cursor.
#include "chassis/mcap/records.hpp"

#include <cstdio>
#include <cstring>

#include "codec.hpp"

namespace chassis::mcap {

namespace {

std::string hex(std::uint8_t v) {
  char b[8];
  std::snprintf(b, sizeof b, "0x%02x", v);
  return b;
}

detail::Cursor cursor(const RecordView& r, const std::string& file, std::string_view what) {
  return detail::Cursor(r.content, file, r.at, what);
}

}  // namespace

std::string_view opcode_name(std::uint8_t op) {
  switch (static_cast<Opcode>(op)) {
    case Opcode::Header: return "Header";
    case Opcode::Footer: return "Footer";
    case Opcode::Schema: return "Schema";
    case Opcode::Channel: return "Channel";
    case Opcode::Message: return "Message";
    case Opcode::Chunk: return "Chunk";
    case Opcode::MessageIndex: return "MessageIndex";
    case Opcode::ChunkIndex: return "ChunkIndex";
    case Opcode::Attachment: return "Attachment";
    case Opcode::AttachmentIndex: return "AttachmentIndex";
    case Opcode::Statistics: return "Statistics";
    case Opcode::Metadata: return "Metadata";
    case Opcode::MetadataIndex: return "MetadataIndex";
    case Opcode::SummaryOffset: return "SummaryOffset";
    case Opcode::DataEnd: return "DataEnd";
  }
  return "unknown";
}

bool known_opcode(std::uint8_t op) { return op >= 0x01 && op <= 0x0F; }

std::optional<RecordView> record_at(std::span<const std::uint8_t> data, std::uint64_t off, std::uint64_t limit,
                                    std::uint64_t at, std::string* why) {
  // Written so that no sum can wrap: `off` may come from a corrupt index.
  if (limit > data.size() || off > limit || limit - off < kRecordHeadBytes) {
    *why = "truncated: " + std::to_string(off > limit ? 0 : limit - off) +
           " bytes left, too few for a record header";
    return std::nullopt;
  }
  RecordView r;
  r.opcode = data[off];
  r.offset = off;
  r.at = at;
  std::uint64_t len = 0;
  std::memcpy(&len, data.data() + off + 1, 8);
  const std::uint64_t left = limit - off - kRecordHeadBytes;
  if (len > left) {
    *why = "truncated: " + std::string(opcode_name(r.opcode)) + " record (opcode " + hex(r.opcode) + ") of " +
           std::to_string(len) + " bytes runs past the end of the data (" + std::to_string(left) + " bytes left)";
    return std::nullopt;
  }
  r.content = data.subspan(off + kRecordHeadBytes, len);
  return r;
}

Header parse_header(const RecordView& r, const std::string& file) {
  auto c = cursor(r, file, "Header record");
  Header h;
  h.profile = c.str();
  h.library = c.str();
  return h;
}

Footer parse_footer(const RecordView& r, const std::string& file) {
  auto c = cursor(r, file, "Footer record");
  Footer f;
  f.summary_start = c.u64();
  f.summary_offset_start = c.u64();
  f.summary_crc = c.u32();
  return f;
}

Schema parse_schema(const RecordView& r, const std::string& file) {
  auto c = cursor(r, file, "Schema record");
  Schema s;
  s.id = c.u16();
  s.name = c.str();
  s.encoding = c.str();
  s.data = c.str();
  if (s.id == 0) c.fail("schema id 0 is reserved for 'no schema'");
  return s;
}

Channel parse_channel(const RecordView& r, const std::string& file) {
  auto c = cursor(r, file, "Channel record");
  Channel ch;
  ch.id = c.u16();
  ch.schema_id = c.u16();
  ch.topic = c.str();
  ch.message_encoding = c.str();
  ch.metadata = c.map();
  return ch;
}

Message parse_message(const RecordView& r, const std::string& file) {
  auto c = cursor(r, file, "Message record");
  Message m;
  m.channel_id = c.u16();
  m.sequence = c.u32();
  m.log_time = c.u64();
  m.publish_time = c.u64();
  m.data = c.rest();
  return m;
}

Metadata parse_metadata(const RecordView& r, const std::string& file) {
  auto c = cursor(r, file, "Metadata record");
  Metadata m;
  m.name = c.str();
  m.metadata = c.map();
  return m;
}

ChunkView parse_chunk(const RecordView& r, const std::string& file) {
  auto c = cursor(r, file, "Chunk record");
  ChunkView h;
  h.index.message_start_time = c.u64();
  h.index.message_end_time = c.u64();
  h.index.uncompressed_size = c.u64();
  h.crc = c.u32();
  h.index.compression = c.str();
  const std::uint64_t n = c.u64();
  h.records = c.bytes(n);
  h.index.compressed_size = n;
  h.index.chunk_start_offset = r.offset;
  h.index.chunk_length = r.end() - r.offset;
  return h;
}

Statistics parse_statistics(const RecordView& r, const std::string& file) {
  auto c = cursor(r, file, "Statistics record");
  Statistics s;
  s.message_count = c.u64();
  s.schema_count = c.u16();
  s.channel_count = c.u32();
  s.attachment_count = c.u32();
  s.metadata_count = c.u32();
  s.chunk_count = c.u32();
  s.message_start_time = c.u64();
  s.message_end_time = c.u64();
  auto m = c.sub(c.u32());
  while (!m.done()) {
    const std::uint16_t ch = m.u16();
    s.channel_message_counts[ch] = m.u64();
  }
  return s;
}

ChunkIndex parse_chunk_index(const RecordView& r, const std::string& file) {
  auto c = cursor(r, file, "ChunkIndex record");
  ChunkIndex x;
  x.message_start_time = c.u64();
  x.message_end_time = c.u64();
  x.chunk_start_offset = c.u64();
  x.chunk_length = c.u64();
  auto m = c.sub(c.u32());
  while (!m.done()) {
    const std::uint16_t ch = m.u16();
    x.message_index_offsets[ch] = m.u64();
  }
  x.message_index_length = c.u64();
  x.compression = c.str();
  x.compressed_size = c.u64();
  x.uncompressed_size = c.u64();
  return x;
}

MetadataIndex parse_metadata_index(const RecordView& r, const std::string& file) {
  auto c = cursor(r, file, "MetadataIndex record");
  MetadataIndex x;
  x.offset = c.u64();
  x.length = c.u64();
  return x;
}

std::pair<std::uint16_t, std::vector<MessageIndexEntry>> parse_message_index(const RecordView& r,
                                                                             const std::string& file) {
  auto c = cursor(r, file, "MessageIndex record");
  std::pair<std::uint16_t, std::vector<MessageIndexEntry>> out;
  out.first = c.u16();
  auto arr = c.sub(c.u32());
  while (!arr.done()) {
    MessageIndexEntry e;
    e.log_time = arr.u64();
    e.offset = arr.u64();
    out.second.push_back(e);
  }
  return out;
}

void decompress_chunk(const ChunkView& h, std::vector<std::uint8_t>& out, const std::string& file) {
  detail::decompress(h.index.compression, h.records, h.index.uncompressed_size, out, file, h.index.chunk_start_offset);
  if (h.crc != 0) {
    const std::uint32_t got = crc32(out);
    if (got != h.crc) {
      char b[96];
      std::snprintf(b, sizeof b, "chunk CRC mismatch: records have CRC 0x%08x, the chunk says 0x%08x", got, h.crc);
      throw Error(file, static_cast<std::int64_t>(h.index.chunk_start_offset), b);
    }
  }
}

void throw_chunk_framing(std::span<const std::uint8_t> records, std::uint64_t off, std::uint64_t chunk_offset,
                         const std::string& file) {
  const auto at = static_cast<std::int64_t>(chunk_offset);
  if (records.size() - off < kRecordHeadBytes) throw Error(file, at, "chunk records end in the middle of a record");
  throw Error(file, at, "record at chunk offset " + std::to_string(off) + " runs past the chunk's end");
}

}  // namespace chassis::mcap
