// chassis::mcap record parsers: one function per record the library reads,
// each turning a RecordView (as Reader::scan meets it, or as a chunk holds it)
// into its struct. Every field is bounds-checked; a record too short for its
// fields, or with a length prefix running past its end, is an Error naming the
// file and the record's offset (RecordView::at). The reader, recover() and the
// fuzz targets use these, so there is one parser per record type.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "chassis/mcap/mcap.hpp"

namespace chassis::mcap {

inline constexpr std::uint64_t kRecordHeadBytes = 9;  // opcode + u64 length

// The record whose opcode is at `offset` in `data`, if all of it lies before
// `limit` (<= data.size()); otherwise nullopt, with `why` saying what is
// missing. `at` is the offset errors about it name: `offset` for a record of
// the file, the chunk's own offset for a record inside a chunk.
std::optional<RecordView> record_at(std::span<const std::uint8_t> data, std::uint64_t offset, std::uint64_t limit,
                                    std::uint64_t at, std::string* why);

// The Header's fields.
struct Header {
  std::string profile;
  std::string library;
};
// The Footer's fields.
struct Footer {
  std::uint64_t summary_start = 0;
  std::uint64_t summary_offset_start = 0;
  std::uint32_t summary_crc = 0;
};
// A Chunk record's fixed fields; `records` is the compressed payload (a view
// into the file).
struct ChunkView {
  ChunkIndex index;  // as the chunk itself describes it (no message index offsets)
  std::uint32_t crc = 0;
  std::span<const std::uint8_t> records;
};
struct MetadataIndex {
  std::uint64_t offset = 0;
  std::uint64_t length = 0;
};

// `file` names the file in errors.
Header parse_header(const RecordView& r, const std::string& file);
Footer parse_footer(const RecordView& r, const std::string& file);
Schema parse_schema(const RecordView& r, const std::string& file);
Channel parse_channel(const RecordView& r, const std::string& file);
Message parse_message(const RecordView& r, const std::string& file);  // data: a view into r.content
Metadata parse_metadata(const RecordView& r, const std::string& file);
ChunkView parse_chunk(const RecordView& r, const std::string& file);
Statistics parse_statistics(const RecordView& r, const std::string& file);
ChunkIndex parse_chunk_index(const RecordView& r, const std::string& file);
MetadataIndex parse_metadata_index(const RecordView& r, const std::string& file);
// A MessageIndex record: its channel and entries.
std::pair<std::uint16_t, std::vector<MessageIndexEntry>> parse_message_index(const RecordView& r,
                                                                             const std::string& file);

// The chunk's records decompressed into `out` and checked against its CRC
// (when it has one). Throws Error at the chunk's offset for an unknown
// compression, damaged compressed data or a CRC mismatch.
void decompress_chunk(const ChunkView& c, std::vector<std::uint8_t>& out, const std::string& file);

// Calls f(const RecordView&) for each record in a chunk's decompressed
// records, in order, until f returns false. Offsets are into `records`;
// errors name the chunk's offset (`chunk_offset`). Throws Error when the
// records end in the middle of one. (A template: it runs once per message.)
[[noreturn]] void throw_chunk_framing(std::span<const std::uint8_t> records, std::uint64_t off,
                                      std::uint64_t chunk_offset, const std::string& file);
template <class F>
void for_each_chunk_record(std::span<const std::uint8_t> records, std::uint64_t chunk_offset, const std::string& file,
                           F&& f) {
  std::string why;
  for (std::uint64_t off = 0; off < records.size();) {
    const auto r = record_at(records, off, records.size(), chunk_offset, &why);
    if (!r) throw_chunk_framing(records, off, chunk_offset, file);
    if (!f(*r)) return;
    off = r->end();
  }
}

std::string_view opcode_name(std::uint8_t opcode);  // "Schema", ..., "unknown"
bool known_opcode(std::uint8_t opcode);             // one the specification defines (0x01..0x0F)

}  // namespace chassis::mcap
