// `logger info` checks every chunk (finding 7 of issue #11): a closed file
// whose summary is intact but one of whose chunks is damaged used to be
// reported "closed cleanly", while export and replay refused it.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "chassis/mcap/mcap.hpp"
#include "chassis/testing/process.hpp"
#include "inspect.hpp"

namespace chassis::logger {
namespace {

// A closed recording of several chunks, written with the library's Writer.
std::vector<mcap::ChunkIndex> write_recording(const std::string& file) {
  mcap::WriterOptions o;
  o.compression = mcap::Compression::Zstd;
  o.chunk_size_bytes = 2048;
  mcap::Writer w(file, o);
  const auto s = w.add_schema("chassis::EStop", "omgidl", "struct EStop { boolean engaged; };");
  const auto ch = w.add_channel(s, "chassis/estop", "cdr", {});
  std::vector<std::uint8_t> payload(64);
  for (std::uint32_t i = 0; i < 400; ++i) {
    for (std::size_t k = 0; k < payload.size(); ++k) payload[k] = static_cast<std::uint8_t>(i * 31 + k * 7);
    w.write({ch, i, 1'000'000'000ull + i * 1'000'000ull, 1'000'000'000ull + i * 1'000'000ull, payload});
  }
  w.close();
  return mcap::Reader(file).chunk_indexes();
}

std::string info_of(const std::string& file) {
  std::FILE* out = std::tmpfile();
  print_info(file, out);
  std::rewind(out);
  std::string text;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, out)) > 0;) text.append(buf, n);
  std::fclose(out);
  return text;
}

TEST(LoggerInfo, AnIntactFileIsClosedCleanly) {
  testing::TempDir dir;
  const auto file = dir.path() + "/ok.mcap";
  write_recording(file);
  const auto text = info_of(file);
  EXPECT_NE(text.find("summary:     yes (closed cleanly)"), std::string::npos) << text;
  EXPECT_EQ(text.find("damaged"), std::string::npos) << text;
}

TEST(LoggerInfo, ADamagedChunkIsNamedAndTheFileIsNotCalledClean) {
  testing::TempDir dir;
  const auto file = dir.path() + "/d.mcap";
  const auto chunks = write_recording(file);
  ASSERT_GE(chunks.size(), 4u);
  // One byte of chunk 3's compressed records flipped; the summary is untouched.
  std::vector<char> bytes;
  {
    std::ifstream in(file, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  bytes[chunks[2].chunk_start_offset + chunks[2].chunk_length - 20] ^= 0x40;
  std::ofstream(file, std::ios::binary | std::ios::trunc).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  ASSERT_TRUE(mcap::Reader(file).has_summary());

  const auto text = info_of(file);
  EXPECT_EQ(text.find("closed cleanly"), std::string::npos) << text;
  const std::string named = "damaged:     chunk 3 of " + std::to_string(chunks.size());
  EXPECT_NE(text.find(named), std::string::npos) << text;
  EXPECT_NE(text.find("offset " + std::to_string(chunks[2].chunk_start_offset)), std::string::npos) << text;
  EXPECT_NE(text.find("1 of " + std::to_string(chunks.size()) + " chunks are damaged"), std::string::npos) << text;
}

}  // namespace
}  // namespace chassis::logger
