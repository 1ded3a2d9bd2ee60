// chassis::mcap — an MCAP writer and reader (MCAP format specification,
// major version 0: https://mcap.dev/spec), written for the logger.
//
// What the logger needs and nothing more: schemas, channels and messages in
// compressed, indexed chunks (zstd, lz4 or none), metadata records, the
// summary (schemas, channels, statistics, chunk and metadata indexes, summary
// offsets) and the CRCs the format defines. A file is readable up to its
// last complete chunk whenever the writer stops, even by SIGKILL: every
// chunk and its message indexes go to the kernel in one write() as soon as
// the chunk closes, and the chunk interval bounds how long a chunk stays open.
//
// Errors are mcap::Error with the file and the byte offset of the problem:
//   run.mcap: offset 10342: chunk uses unknown compression 'brotli' (known: none, zstd, lz4)
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace chassis::mcap {

class Error : public std::runtime_error {
 public:
  // offset < 0: the problem concerns the whole file.
  Error(const std::string& file, std::int64_t offset, const std::string& message);
  [[nodiscard]] std::int64_t offset() const noexcept { return offset_; }

 private:
  std::int64_t offset_;
};

enum class Compression { None, Zstd, Lz4 };
// MCAP's spelling in the Chunk record: "", "zstd", "lz4".
std::string_view wire_name(Compression c);
// "none" (or ""), "zstd", "lz4"; nullopt for anything else.
std::optional<Compression> parse_compression(std::string_view name);
std::string_view to_string(Compression c);  // "none", "zstd", "lz4"

// CRC-32 (ISO-HDLC, the zlib polynomial), as MCAP uses it; `crc` continues a
// previous call's result.
std::uint32_t crc32(std::span<const std::uint8_t> data, std::uint32_t crc = 0);

enum class Opcode : std::uint8_t {
  Header = 0x01,
  Footer = 0x02,
  Schema = 0x03,
  Channel = 0x04,
  Message = 0x05,
  Chunk = 0x06,
  MessageIndex = 0x07,
  ChunkIndex = 0x08,
  Attachment = 0x09,
  AttachmentIndex = 0x0A,
  Statistics = 0x0B,
  Metadata = 0x0C,
  MetadataIndex = 0x0D,
  SummaryOffset = 0x0E,
  DataEnd = 0x0F,
};

inline constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

using KeyValues = std::map<std::string, std::string>;

struct Schema {
  std::uint16_t id = 0;  // 0 is not a valid schema id
  std::string name;
  std::string encoding;  // "omgidl"
  std::string data;      // the IDL text
};

struct Channel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;  // 0: no schema
  std::string topic;
  std::string message_encoding;  // "cdr"
  KeyValues metadata;
};

struct Message {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0;      // ns; the logger: receive time
  std::uint64_t publish_time = 0;  // ns; the logger: DDS source timestamp
  std::span<const std::uint8_t> data;
};

struct Metadata {
  std::string name;
  KeyValues metadata;
};

struct Statistics {
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0;
  std::uint32_t attachment_count = 0;
  std::uint32_t metadata_count = 0;
  std::uint32_t chunk_count = 0;
  std::uint64_t message_start_time = 0;
  std::uint64_t message_end_time = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};

struct ChunkIndex {
  std::uint64_t message_start_time = 0;
  std::uint64_t message_end_time = 0;
  std::uint64_t chunk_start_offset = 0;  // of the Chunk record's opcode
  std::uint64_t chunk_length = 0;        // whole record, opcode and length included
  std::map<std::uint16_t, std::uint64_t> message_index_offsets;  // channel -> MessageIndex record offset
  std::uint64_t message_index_length = 0;  // all MessageIndex records after the chunk
  std::string compression;                 // wire name
  std::uint64_t compressed_size = 0;       // the records field
  std::uint64_t uncompressed_size = 0;
};

struct MessageIndexEntry {
  std::uint64_t log_time = 0;
  std::uint64_t offset = 0;  // into the chunk's uncompressed records
};

struct WriterOptions {
  Compression compression = Compression::Zstd;
  int compression_level = 1;  // zstd level; lz4: 0 fast, > 0 high-compression level
  // A chunk closes when its uncompressed records reach this size ...
  std::uint64_t chunk_size_bytes = 1 << 20;
  // ... or when poll() finds it open longer than this: the most a SIGKILL can lose.
  std::int64_t chunk_interval_ns = 1'000'000'000;
  std::string profile;  // "" : no well-known profile (omgidl schemas, cdr messages)
  std::string library = "chassis::mcap";
};

// Writes one MCAP file. Not thread-safe: one writer thread owns it.
class Writer {
 public:
  Writer(const std::string& path, WriterOptions options);
  ~Writer();  // closes the file if close() was not called (errors are logged, not thrown)
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // Schemas and channels go to the data section at once (outside chunks), so
  // a reader of a truncated file meets them before any chunk that uses them.
  std::uint16_t add_schema(std::string_view name, std::string_view encoding, std::string_view data);
  std::uint16_t add_channel(std::uint16_t schema_id, std::string_view topic, std::string_view message_encoding,
                            const KeyValues& metadata);
  void write(const Message& m);
  // A Metadata record in the data section (closes the open chunk first so the
  // record's position in the file matches its place in time).
  void write_metadata(const Metadata& m);

  // Closes the open chunk if it has been open longer than the chunk interval.
  // `monotonic_now_ns`: CLOCK_MONOTONIC. Call it regularly from the writer thread.
  void poll(std::int64_t monotonic_now_ns);
  void flush_chunk();
  // Data End, summary, summary offsets, footer, magic; then the file is closed.
  void close();
  [[nodiscard]] bool is_open() const;

  [[nodiscard]] const std::string& path() const;
  [[nodiscard]] std::uint64_t file_size() const;  // bytes written to the file so far
  [[nodiscard]] std::uint64_t pending_bytes() const;  // in the open chunk, uncompressed
  [[nodiscard]] const Statistics& statistics() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// What a reader found wrong with a file it could still partly read.
struct Damage {
  std::uint64_t offset = 0;
  std::string what;
};

struct MessageView {
  const Channel& channel;
  const Schema* schema;  // nullptr: the channel has no schema
  Message message;
  std::uint64_t chunk_offset;  // offset of the chunk it came from (0: not in a chunk)
};

struct ReadOptions {
  std::uint64_t start_time = 0;                    // log_time >= start_time
  std::uint64_t end_time = UINT64_MAX;             // log_time < end_time
  std::function<bool(const Channel&)> channel_filter;  // empty: every channel
};

// One record as it lies in a file, or in a chunk's decompressed records:
// what Reader::scan hands out, and what the parsers of
// chassis/mcap/records.hpp take.
struct RecordView {
  std::uint8_t opcode = 0;
  std::uint64_t offset = 0;  // of its opcode: in the file, or in the chunk's records
  std::span<const std::uint8_t> content;
  std::uint64_t at = 0;  // the file offset errors about it name (a chunk's records: the chunk's)
  [[nodiscard]] std::uint64_t end() const { return offset + 9 + content.size(); }
};

// Reads a file: through its summary when it has a valid one, otherwise by
// scanning the data section up to the first incomplete or broken record.
// Messages come in file order (the order the writer received them).

class Reader {
 public:
  explicit Reader(const std::string& path);
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  [[nodiscard]] const std::string& path() const;
  [[nodiscard]] std::uint64_t file_size() const;
  [[nodiscard]] const std::string& profile() const;
  [[nodiscard]] const std::string& library() const;
  [[nodiscard]] bool has_summary() const;  // a footer and a valid summary were found
  // Where a scan stopped early: truncated or corrupt bytes from that offset on.
  [[nodiscard]] const std::optional<Damage>& damage() const;
  // Problems that did not stop reading (a summary that failed its CRC, ...).
  [[nodiscard]] const std::vector<std::string>& warnings() const;

  [[nodiscard]] const std::map<std::uint16_t, Schema>& schemas() const;
  [[nodiscard]] const std::map<std::uint16_t, Channel>& channels() const;
  // From the summary; for a file without one, counted by a scan (which
  // decompresses every chunk) the first time it is asked for.
  [[nodiscard]] const Statistics& statistics();
  [[nodiscard]] const std::vector<ChunkIndex>& chunk_indexes() const;
  [[nodiscard]] const std::vector<Metadata>& metadata();

  // Calls f for each message until f returns false. Throws Error for a chunk
  // that cannot be read (unknown compression, CRC mismatch, bad framing) and
  // for a channel that refers to a schema the file does not contain.
  void read_messages(const std::function<bool(const MessageView&)>& f, const ReadOptions& options = {});

  // The MessageIndex records that follow one chunk (from its ChunkIndex).
  [[nodiscard]] std::map<std::uint16_t, std::vector<MessageIndexEntry>> message_index(const ChunkIndex& c) const;
  // The chunk's records, decompressed and CRC-checked.
  [[nodiscard]] std::vector<std::uint8_t> chunk_records(const ChunkIndex& c) const;

  // The data section record by record, in file order: from the first record
  // after the Header to DataEnd (not included) or, in a file without a valid
  // summary, to where damage() says the data stops. Calls f until it returns
  // false. Records are handed out as they lie, chunks unopened: the parsers in
  // chassis/mcap/records.hpp read them (recover() is built on this). Throws
  // Error for a record that cannot be framed or has an unknown opcode.
  void scan(const std::function<bool(const RecordView&)>& f) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct RecoverReport {
  std::uint64_t messages = 0;
  std::uint64_t chunks = 0;
  std::uint64_t chunks_dropped = 0;  // framing intact but contents unreadable
  std::vector<Damage> problems;      // every chunk dropped and where the scan stopped
  std::uint64_t readable_until = 0;  // offset after the last record used
};

// Rewrites whatever can be read of `in` (a file without a summary, truncated
// or partly corrupt) as a complete file `out` with a summary and indexes.
RecoverReport recover(const std::string& in, const std::string& out, WriterOptions options);

}  // namespace chassis::mcap
