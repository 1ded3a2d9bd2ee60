// chassis::mcap: the records, CRCs, chunk and message indexes and summary
// offsets of the MCAP specification, checked on the bytes; and what a reader
// does with files that are truncated, corrupt or not MCAP at all.
#include "chassis/mcap/mcap.hpp"
#include "chassis/mcap/records.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "chassis/core/clock.hpp"
#include "chassis/testing/process.hpp"

namespace chassis::mcap {
namespace {

std::vector<std::uint8_t> slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}
void spit(const std::string& p, std::span<const std::uint8_t> b) {
  std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}
std::uint64_t u64_at(const std::vector<std::uint8_t>& b, std::uint64_t off) {
  std::uint64_t v;
  std::memcpy(&v, b.data() + off, 8);
  return v;
}
std::uint32_t u32_at(const std::vector<std::uint8_t>& b, std::uint64_t off) {
  std::uint32_t v;
  std::memcpy(&v, b.data() + off, 4);
  return v;
}

struct Written {
  std::uint16_t channel;
  std::uint64_t log_time;
  std::vector<std::uint8_t> data;
};

// Messages of varying sizes on three channels, one without a schema.
std::vector<Written> write_file(const std::string& path, WriterOptions o, int n = 500) {
  Writer w(path, o);
  const auto s1 = w.add_schema("chassis::A", "omgidl", "module chassis { @final struct A { double x; }; };\n");
  const auto s2 = w.add_schema("chassis::B", "omgidl", "module chassis { @final struct B { int32 y; }; };\n");
  const std::uint16_t ch[3] = {w.add_channel(s1, "a", "cdr", {{"qos", "reliable"}}), w.add_channel(s2, "b", "cdr", {}),
                               w.add_channel(0, "raw", "cdr", {{"type_name", "x::Unknown"}})};
  std::vector<Written> out;
  std::mt19937 rng(7);
  for (int i = 0; i < n; ++i) {
    Written m{ch[i % 3], 1'000'000'000ULL + static_cast<std::uint64_t>(i) * 1000, {}};
    m.data.resize(4 + rng() % 300);
    for (auto& b : m.data) b = static_cast<std::uint8_t>(rng());
    Message msg{m.channel, static_cast<std::uint32_t>(i), m.log_time, m.log_time - 5, m.data};
    w.write(msg);
    if (i == 10) w.write_metadata({"event", {{"note", "hello"}}});
    out.push_back(std::move(m));
  }
  w.close();
  return out;
}

std::vector<Written> read_all(Reader& r) {
  std::vector<Written> got;
  r.read_messages([&](const MessageView& v) {
    got.push_back({v.channel.id, v.message.log_time, {v.message.data.begin(), v.message.data.end()}});
    return true;
  });
  return got;
}

TEST(Crc32, MatchesTheCheckValueAndContinues) {
  const std::string s = "123456789";
  const std::span<const std::uint8_t> b(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
  EXPECT_EQ(crc32(b), 0xCBF43926u);  // CRC-32/ISO-HDLC check value
  EXPECT_EQ(crc32(b.subspan(4), crc32(b.first(4))), 0xCBF43926u);
  EXPECT_EQ(crc32({}), 0u);
  std::vector<std::uint8_t> big(100003);
  for (std::size_t i = 0; i < big.size(); ++i) big[i] = static_cast<std::uint8_t>(i * 31 + 7);
  // Bytewise reference, to check the slicing-by-8 path.
  std::uint32_t c = 0xFFFFFFFFu;
  for (auto x : big) {
    c ^= x;
    for (int k = 0; k < 8; ++k) c = (c & 1) != 0 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
  }
  EXPECT_EQ(crc32(big), ~c);
}

class RoundTrip : public ::testing::TestWithParam<Compression> {};

TEST_P(RoundTrip, MessagesIndexesSummaryAndCrcs) {
  testing::TempDir dir;
  const std::string path = dir.path() + "/t.mcap";
  WriterOptions o;
  o.compression = GetParam();
  o.chunk_size_bytes = 8 * 1024;
  const auto written = write_file(path, o);

  Reader r(path);
  EXPECT_TRUE(r.has_summary());
  EXPECT_FALSE(r.damage());
  EXPECT_TRUE(r.warnings().empty());
  ASSERT_EQ(r.schemas().size(), 2u);
  ASSERT_EQ(r.channels().size(), 3u);
  EXPECT_EQ(r.channels().at(1).metadata.at("qos"), "reliable");
  EXPECT_EQ(r.schemas().at(r.channels().at(2).schema_id).name, "chassis::B");
  EXPECT_EQ(r.channels().at(3).schema_id, 0);
  const auto got = read_all(r);
  ASSERT_EQ(got.size(), written.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].channel, written[i].channel) << i;
    EXPECT_EQ(got[i].log_time, written[i].log_time) << i;
    EXPECT_EQ(got[i].data, written[i].data) << i;
  }
  const auto& st = r.statistics();
  EXPECT_EQ(st.message_count, written.size());
  EXPECT_EQ(st.schema_count, 2);
  EXPECT_EQ(st.channel_count, 3u);
  EXPECT_EQ(st.metadata_count, 1u);
  EXPECT_EQ(st.message_start_time, written.front().log_time);
  EXPECT_EQ(st.message_end_time, written.back().log_time);
  EXPECT_EQ(st.channel_message_counts.at(1), 167u);
  EXPECT_EQ(st.chunk_count, r.chunk_indexes().size());
  EXPECT_GT(r.chunk_indexes().size(), 5u);  // 8 KiB chunks
  ASSERT_EQ(r.metadata().size(), 1u);
  EXPECT_EQ(r.metadata()[0].metadata.at("note"), "hello");

  // Chunk indexes: each points at a Chunk record whose message indexes point
  // at the messages in it, with their log times.
  const auto bytes = slurp(path);
  std::uint64_t indexed = 0;
  for (const auto& ci : r.chunk_indexes()) {
    ASSERT_EQ(bytes[ci.chunk_start_offset], 0x06);
    EXPECT_EQ(u64_at(bytes, ci.chunk_start_offset + 1) + 9, ci.chunk_length);
    EXPECT_EQ(ci.compression, std::string(wire_name(GetParam())));
    // Message indexes follow the chunk directly and fill message_index_length.
    EXPECT_EQ(ci.message_index_offsets.begin()->second, ci.chunk_start_offset + ci.chunk_length);
    const auto recs = r.chunk_records(ci);
    EXPECT_EQ(recs.size(), ci.uncompressed_size);
    std::uint64_t mi_bytes = 0;
    for (const auto& [ch, entries] : r.message_index(ci)) {
      mi_bytes += 9 + 2 + 4 + entries.size() * 16;
      for (const auto& e : entries) {
        ASSERT_LT(e.offset + 9 + 22, recs.size());
        EXPECT_EQ(recs[e.offset], 0x05);
        std::uint16_t id;
        std::memcpy(&id, recs.data() + e.offset + 9, 2);
        EXPECT_EQ(id, ch);
        std::uint64_t t;
        std::memcpy(&t, recs.data() + e.offset + 9 + 6, 8);
        EXPECT_EQ(t, e.log_time);
        EXPECT_GE(t, ci.message_start_time);
        EXPECT_LE(t, ci.message_end_time);
        ++indexed;
      }
    }
    EXPECT_EQ(mi_bytes, ci.message_index_length);
  }
  EXPECT_EQ(indexed, written.size());

  // Footer, summary offsets, summary CRC and data-section CRC, on the bytes.
  const std::uint64_t n = bytes.size();
  ASSERT_EQ(std::memcmp(bytes.data() + n - 8, kMagic, 8), 0);
  const std::uint64_t footer = n - 8 - 29;
  ASSERT_EQ(bytes[footer], 0x02);
  const std::uint64_t summary_start = u64_at(bytes, footer + 9);
  const std::uint64_t summary_offset_start = u64_at(bytes, footer + 17);
  EXPECT_EQ(u32_at(bytes, footer + 25),
            crc32(std::span<const std::uint8_t>(bytes).subspan(summary_start, footer + 25 - summary_start)));
  // The DataEnd record sits right before the summary and carries the CRC of
  // everything before it.
  const std::uint64_t data_end = summary_start - 13;
  ASSERT_EQ(bytes[data_end], 0x0F);
  EXPECT_EQ(u32_at(bytes, data_end + 9), crc32(std::span<const std::uint8_t>(bytes).first(data_end)));
  std::vector<std::uint8_t> groups;
  for (std::uint64_t off = summary_offset_start; off < footer; off += 9 + u64_at(bytes, off + 1)) {
    ASSERT_EQ(bytes[off], 0x0E);
    const std::uint8_t op = bytes[off + 9];
    const std::uint64_t start = u64_at(bytes, off + 10), len = u64_at(bytes, off + 18);
    groups.push_back(op);
    // Every record in the group has the group's opcode, and the group ends exactly.
    std::uint64_t p = start;
    while (p < start + len) {
      EXPECT_EQ(bytes[p], op) << "group " << int(op) << " at " << p;
      p += 9 + u64_at(bytes, p + 1);
    }
    EXPECT_EQ(p, start + len);
  }
  EXPECT_EQ(groups, (std::vector<std::uint8_t>{0x03, 0x04, 0x0B, 0x08, 0x0D}));
}

INSTANTIATE_TEST_SUITE_P(Compressions, RoundTrip, ::testing::Values(Compression::None, Compression::Zstd, Compression::Lz4),
                         [](const auto& i) { return std::string(to_string(i.param)); });

TEST(Writer, ChunkIntervalClosesAnIdleChunk) {
  testing::TempDir dir;
  WriterOptions o;
  o.chunk_interval_ns = 50'000'000;
  Writer w(dir.path() + "/p.mcap", o);
  const auto ch = w.add_channel(0, "t", "cdr", {});
  const std::uint8_t b[8] = {0, 1, 0, 0, 1, 2, 3, 4};
  w.write({ch, 1, 10, 10, b});
  const auto before = w.file_size();
  EXPECT_GT(w.pending_bytes(), 0u);
  const std::int64_t now = clock::monotonic_ns();
  w.poll(now);  // just opened: stays open
  EXPECT_EQ(w.file_size(), before);
  w.poll(now + 60'000'000);
  EXPECT_GT(w.file_size(), before);
  EXPECT_EQ(w.pending_bytes(), 0u);
  // What is on disk now is a readable (unclosed) file holding the message.
  Reader r(w.path());
  EXPECT_FALSE(r.has_summary());
  ASSERT_TRUE(r.damage());
  EXPECT_EQ(r.damage()->offset, w.file_size());
  EXPECT_EQ(r.statistics().message_count, 1u);
}

TEST(Reader, TruncatedFileReadsUpToTheLastCompleteChunk) {
  testing::TempDir dir;
  const std::string path = dir.path() + "/full.mcap";
  WriterOptions o;
  o.chunk_size_bytes = 4096;
  const auto written = write_file(path, o);
  Reader full(path);
  const auto bytes = slurp(path);
  const auto& chunks = full.chunk_indexes();
  ASSERT_GT(chunks.size(), 4u);
  // Cut in the middle of chunk 3.
  const auto& c3 = chunks[3];
  const std::uint64_t cut = c3.chunk_start_offset + c3.chunk_length / 2;
  const std::string part = dir.path() + "/part.mcap";
  spit(part, std::span<const std::uint8_t>(bytes).first(cut));
  Reader r(part);
  EXPECT_FALSE(r.has_summary());
  ASSERT_TRUE(r.damage());
  EXPECT_EQ(r.damage()->offset, c3.chunk_start_offset);
  EXPECT_NE(r.damage()->what.find("truncated"), std::string::npos) << r.damage()->what;
  std::uint64_t expected = 0;
  for (int i = 0; i < 3; ++i) {
    for (const auto& [ch, e] : full.message_index(chunks[i])) expected += e.size();
  }
  const auto got = read_all(r);
  ASSERT_EQ(got.size(), expected);
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i].data, written[i].data);

  // recover: the readable part with a summary and indexes.
  const auto rep = recover(part, dir.path() + "/rec.mcap", {});
  EXPECT_EQ(rep.messages, expected);
  EXPECT_EQ(rep.chunks, 3u);
  EXPECT_EQ(rep.readable_until, c3.chunk_start_offset);
  Reader rec(dir.path() + "/rec.mcap");
  EXPECT_TRUE(rec.has_summary());
  EXPECT_EQ(rec.statistics().message_count, expected);
  EXPECT_EQ(rec.channels().size(), 3u);
  EXPECT_EQ(rec.metadata().size(), 1u);
  EXPECT_EQ(read_all(rec).size(), expected);
}

TEST(Reader, CorruptChunkIsAnErrorAtItsOffsetAndRecoverDropsOnlyIt) {
  testing::TempDir dir;
  const std::string path = dir.path() + "/c.mcap";
  WriterOptions o;
  o.chunk_size_bytes = 4096;
  write_file(path, o);
  std::uint64_t total = 0, in_c2 = 0;
  ChunkIndex c2;
  {
    Reader r(path);
    c2 = r.chunk_indexes()[2];
    total = r.statistics().message_count;
    for (const auto& [ch, e] : r.message_index(c2)) in_c2 += e.size();
  }
  auto bytes = slurp(path);
  bytes[c2.chunk_start_offset + c2.chunk_length - 20] ^= 0x5A;  // inside the compressed records
  // Also break the summary's CRC, so the reader must scan.
  bytes[bytes.size() - 8 - 29 - 5] ^= 0xFF;
  spit(path, bytes);
  Reader r(path);
  EXPECT_FALSE(r.has_summary());
  ASSERT_FALSE(r.warnings().empty());
  try {
    read_all(r);
    FAIL() << "corrupt chunk read without error";
  } catch (const Error& e) {
    EXPECT_EQ(e.offset(), static_cast<std::int64_t>(c2.chunk_start_offset)) << e.what();
    EXPECT_NE(std::string(e.what()).find("offset " + std::to_string(c2.chunk_start_offset)), std::string::npos);
  }
  const auto rep = recover(path, dir.path() + "/r.mcap", {});
  EXPECT_EQ(rep.chunks_dropped, 1u);
  EXPECT_EQ(rep.messages, total - in_c2);
  ASSERT_FALSE(rep.problems.empty());
  EXPECT_EQ(rep.problems[0].offset, c2.chunk_start_offset);
}

TEST(Reader, NotAnMcapFile) {
  testing::TempDir dir;
  const auto p = dir.write("x.mcap", "#ROSBAG V2.0\nnot mcap at all");
  try {
    Reader r(p);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.offset(), 0);
    EXPECT_NE(std::string(e.what()).find("not an MCAP file"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Reader(dir.write("empty.mcap", "")), Error);
  EXPECT_THROW(Reader(dir.path() + "/missing.mcap"), Error);
  EXPECT_THROW(Reader(dir.path()), Error);  // a directory
}

// Hand-built files for what our writer never produces.
struct Raw {
  std::vector<std::uint8_t> b{kMagic, kMagic + 8};
  void u8(std::uint8_t v) { b.push_back(v); }
  template <class T>
  void le(T v) {
    std::uint8_t x[sizeof(T)];
    std::memcpy(x, &v, sizeof(T));
    b.insert(b.end(), x, x + sizeof(T));
  }
  void str(std::string_view s) {
    le<std::uint32_t>(static_cast<std::uint32_t>(s.size()));
    b.insert(b.end(), s.begin(), s.end());
  }
  std::size_t begin(std::uint8_t op) {
    u8(op);
    const auto at = b.size();
    le<std::uint64_t>(0);
    return at;
  }
  void end(std::size_t at) {
    const std::uint64_t n = b.size() - at - 8;
    std::memcpy(b.data() + at, &n, 8);
  }
  void header() {
    const auto r = begin(0x01);
    str("");
    str("test");
    end(r);
  }
  void channel(std::uint16_t id, std::uint16_t schema, std::string_view topic) {
    const auto r = begin(0x04);
    le<std::uint16_t>(id);
    le<std::uint16_t>(schema);
    str(topic);
    str("cdr");
    le<std::uint32_t>(0);
    end(r);
  }
  void message(std::uint16_t ch) {
    const auto r = begin(0x05);
    le<std::uint16_t>(ch);
    le<std::uint32_t>(0);
    le<std::uint64_t>(5);
    le<std::uint64_t>(5);
    str("abcd");
    end(r);
  }
};

TEST(Reader, UnknownCompressionIsAClearError) {
  testing::TempDir dir;
  Raw f;
  f.header();
  f.channel(1, 0, "t");
  const std::size_t chunk_at = f.b.size();
  const auto r = f.begin(0x06);
  f.le<std::uint64_t>(5);
  f.le<std::uint64_t>(5);
  f.le<std::uint64_t>(4);
  f.le<std::uint32_t>(0);
  f.str("brotli");
  f.le<std::uint64_t>(4);
  f.str("");  // 4 bytes of "compressed" data: a zero length
  f.end(r);
  const auto de = f.begin(0x0F);
  f.le<std::uint32_t>(0);
  f.end(de);
  const std::string p = dir.path() + "/u.mcap";
  spit(p, f.b);
  Reader rd(p);
  try {
    read_all(rd);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.offset(), static_cast<std::int64_t>(chunk_at));
    EXPECT_NE(std::string(e.what()).find("unknown compression 'brotli'"), std::string::npos) << e.what();
  }
}

TEST(Reader, ChannelWithAMissingSchemaIsAClearError) {
  testing::TempDir dir;
  Raw f;
  f.header();
  f.channel(1, 7, "chassis/wheel_state");
  f.message(1);
  const std::string p = dir.path() + "/s.mcap";
  spit(p, f.b);
  Reader rd(p);
  ASSERT_EQ(rd.channels().size(), 1u);
  try {
    read_all(rd);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("channel 1 ('chassis/wheel_state') refers to schema 7, which the file does not contain"),
              std::string::npos)
        << e.what();
  }
}

TEST(Reader, GarbageAfterTheHeaderIsDamageNotACrash) {
  testing::TempDir dir;
  std::mt19937 rng(3);
  for (int trial = 0; trial < 200; ++trial) {
    Raw f;
    f.header();
    f.channel(1, 0, "t");
    f.message(1);
    const std::size_t n = rng() % 64;
    for (std::size_t i = 0; i < n; ++i) f.u8(static_cast<std::uint8_t>(rng()));
    const std::string p = dir.path() + "/g.mcap";
    spit(p, f.b);
    try {
      Reader rd(p);
      rd.read_messages([](const MessageView&) { return true; });
    } catch (const Error&) {
      // a clear error is fine; anything else (a crash, another exception) is not
    }
  }
}

// The public scan (what recover() is built on): every data-section record in
// file order, none after DataEnd, each parsed by the record parsers.
TEST(Reader, ScanHandsOutTheDataSectionRecordByRecord) {
  testing::TempDir dir;
  const std::string p = dir.path() + "/s.mcap";
  WriterOptions o;
  o.chunk_size_bytes = 4096;
  write_file(p, o, 200);
  Reader r(p);
  std::vector<std::uint8_t> ops;
  std::uint64_t last_end = 0, messages = 0;
  r.scan([&](const RecordView& rec) {
    EXPECT_GE(rec.offset, last_end);
    last_end = rec.end();
    ops.push_back(rec.opcode);
    if (rec.opcode == static_cast<std::uint8_t>(Opcode::Chunk)) {
      std::vector<std::uint8_t> buf;
      decompress_chunk(parse_chunk(rec, p), buf, p);
      for_each_chunk_record(buf, rec.offset, p, [&](const RecordView& inner) {
        if (inner.opcode == static_cast<std::uint8_t>(Opcode::Message)) {
          EXPECT_EQ(parse_message(inner, p).sequence, messages);
          ++messages;
        }
        EXPECT_EQ(inner.at, rec.offset);  // errors inside a chunk name the chunk
        return true;
      });
    }
    return true;
  });
  EXPECT_EQ(messages, 200u);
  ASSERT_GE(ops.size(), 5u);
  EXPECT_EQ(ops[0], static_cast<std::uint8_t>(Opcode::Schema));
  EXPECT_EQ(std::count(ops.begin(), ops.end(), static_cast<std::uint8_t>(Opcode::Chunk)),
            static_cast<std::ptrdiff_t>(r.chunk_indexes().size()));
  EXPECT_EQ(std::count(ops.begin(), ops.end(), static_cast<std::uint8_t>(Opcode::DataEnd)), 0);
  EXPECT_EQ(std::count(ops.begin(), ops.end(), static_cast<std::uint8_t>(Opcode::Footer)), 0);
  // Stopping early is honoured.
  int seen = 0;
  r.scan([&](const RecordView&) { return ++seen < 3; });
  EXPECT_EQ(seen, 3);
}

// A chunk index whose offset wraps past 2^64 when its length is added used to
// pass the bounds check and be read at that offset.
TEST(Reader, AChunkIndexPointingBeyondTheAddressSpaceIsRefused) {
  testing::TempDir dir;
  const std::string p = dir.path() + "/w.mcap";
  write_file(p, {}, 50);
  auto b = slurp(p);
  const std::uint64_t footer = b.size() - 8 - 29;
  const std::uint64_t summary_start = u64_at(b, footer + 9);
  std::memset(b.data() + footer + 9 + 16, 0, 4);  // summary CRC 0: not checked
  bool patched = false;
  for (std::uint64_t off = summary_start; off < footer && !patched;) {
    const std::uint64_t len = u64_at(b, off + 1);
    if (b[off] == static_cast<std::uint8_t>(Opcode::ChunkIndex)) {
      const std::uint64_t huge = ~std::uint64_t{0} - 3;
      std::memcpy(b.data() + off + 9 + 16, &huge, 8);  // chunk_start_offset
      patched = true;
    }
    off += 9 + len;
  }
  ASSERT_TRUE(patched);
  spit(p, b);
  Reader r(p);
  EXPECT_FALSE(r.has_summary());  // the summary is refused; the data section is scanned instead
  ASSERT_FALSE(r.warnings().empty());
  EXPECT_NE(r.warnings().front().find("chunk index points past the end of the file"), std::string::npos)
      << r.warnings().front();
  for (const auto& c : r.chunk_indexes()) EXPECT_NO_THROW((void)r.chunk_records(c));
  EXPECT_EQ(read_all(r).size(), 50u);
}

}  // namespace
}  // namespace chassis::mcap
