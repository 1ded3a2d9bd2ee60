// A fuzz target over its seed corpus and any crash reproducers kept there, as
// an ordinary unit test: what the fuzzer once found stays fixed, in the
// normal build, without clang. Each target's test defines
//   CHASSIS_FUZZ_CORPUS     its corpus folder, relative to the source tree
//   CHASSIS_FUZZ_SUITE      the test suite's name
//   CHASSIS_FUZZ_MIN_SEEDS  how many inputs at least (a missing corpus fails)
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#ifndef CHASSIS_FUZZ_CORPUS
#define CHASSIS_FUZZ_CORPUS "tests/fuzz/corpus"
#endif
#ifndef CHASSIS_FUZZ_SUITE
#define CHASSIS_FUZZ_SUITE CanFrameFuzzCorpus
#endif
#ifndef CHASSIS_FUZZ_MIN_SEEDS
#define CHASSIS_FUZZ_MIN_SEEDS 3
#endif

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

TEST(CHASSIS_FUZZ_SUITE, EveryInputRunsClean) {
  const std::filesystem::path dir = std::string(CHASSIS_SOURCE_DIR) + "/" CHASSIS_FUZZ_CORPUS;
  std::size_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    std::ifstream in(e.path(), std::ios::binary);
    const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(LLVMFuzzerTestOneInput(bytes.data(), bytes.size()), 0) << e.path();
    ++n;
  }
  EXPECT_GE(n, std::size_t{CHASSIS_FUZZ_MIN_SEEDS}) << "the seed corpus is missing";
}
