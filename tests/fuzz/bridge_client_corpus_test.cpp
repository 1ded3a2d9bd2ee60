// The bridge's client-input fuzz target over its seed corpus
// (tests/fuzz/bridge_corpus) and any reproducers kept there, as a unit test.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

TEST(BridgeClientFuzzCorpus, EveryInputRunsClean) {
  const std::filesystem::path dir = std::string(CHASSIS_SOURCE_DIR) + "/tests/fuzz/bridge_corpus";
  std::size_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    std::ifstream in(e.path(), std::ios::binary);
    const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(LLVMFuzzerTestOneInput(bytes.data(), bytes.size()), 0) << e.path();
    ++n;
  }
  EXPECT_GE(n, 6u) << "the seed corpus is missing";
}
