// A fuzz target over its seeds and its corpus folder (tests/fuzz/corpus/NAME:
// what the fuzzer found once, fixed since), as an ordinary unit test: in the
// normal build, without clang, every such input stays harmless. Seeds the
// target generates itself (chassis_fuzz_write_seeds) are written to a
// temporary folder and replayed too.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

namespace fs = std::filesystem;

std::vector<fs::path> inputs_under(const fs::path& p) {
  std::vector<fs::path> out;
  if (fs::is_regular_file(p)) return {p};
  if (!fs::is_directory(p)) return out;
  for (const auto& e : fs::recursive_directory_iterator(p)) {
    if (e.is_regular_file()) out.push_back(e.path());
  }
  return out;
}

void run(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // As the fuzzer would see it: at most -max_len bytes.
  if (bytes.size() > CHASSIS_FUZZ_MAX_LEN) bytes.resize(CHASSIS_FUZZ_MAX_LEN);
  EXPECT_EQ(LLVMFuzzerTestOneInput(bytes.data(), bytes.size()), 0) << p;
}

}  // namespace

// Named after the target (CHASSIS_FUZZ_SUITE), so ctest tells the targets apart.
TEST(CHASSIS_FUZZ_SUITE, EverySeedAndFoundInputRunsClean) {
  std::size_t n = 0;
  std::stringstream seeds(CHASSIS_FUZZ_SEEDS);
  for (std::string s; std::getline(seeds, s, '|');) {
    for (const auto& p : inputs_under(s)) {
      run(p);
      ++n;
    }
  }
  if (chassis_fuzz_write_seeds != nullptr) {
    char tmpl[] = "/tmp/fuzz_seeds_XXXXXX";
    const fs::path dir = ::mkdtemp(tmpl);
    chassis_fuzz_write_seeds(dir.c_str());
    const auto generated = inputs_under(dir);
    EXPECT_FALSE(generated.empty()) << "the target writes no seeds";
    for (const auto& p : generated) {
      run(p);
      ++n;
    }
    fs::remove_all(dir);
  }
  EXPECT_GE(n, 3u) << "the seeds are missing";
  RecordProperty("inputs", static_cast<int>(n));
}
