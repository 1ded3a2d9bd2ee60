// A recording read by the libraries Foxglove Studio itself uses (@mcap/core,
// @foxglove/omgidl-parser, @foxglove/omgidl-serialization): every message of
// every channel decodes to the values that were published. Needs Node.js and
// the packages of tests/js (tools/test.sh runs `npm ci` there); skips with a
// message when either is missing.
#include <gtest/gtest.h>

#include <filesystem>
#include <thread>

#include "chassis/core/exit_code.hpp"
#include "chassis/testing/process.hpp"

namespace chassis {
namespace {

using namespace std::chrono_literals;
using testing::Process;

class LoggerJs : public ::testing::TestWithParam<const char*> {
 protected:
  void TearDown() override { testing::clean_fastdds_shm(); }
};

TEST_P(LoggerJs, FoxgloveLibrariesDecodeEveryMessageToThePublishedValues) {
  if (const auto why = testing::js_clients_missing(); !why.empty()) GTEST_SKIP() << why;
  const std::string node = testing::find_node();
  const std::string js = testing::source_path("tests/js");
  const auto iso = testing::isolate_dds();
  testing::TempDir dir;
  const std::string file = dir.path() + "/foxglove.mcap", expected = dir.path() + "/expected.jsonl";
  Process rec({testing::bin("logger"), "record", "-o", file, "--topics", "test/*", "--compression", GetParam(),
               "--chunk-size-kib", "32", "--quiet"},
              iso.env());
  ASSERT_TRUE(rec.wait_for_output("logger ready", 20s)) << rec.output();
  std::this_thread::sleep_for(500ms);
  Process traffic({testing::test_bin("logger_traffic"), "patterns", "--for-ms", "3000", "--rate-hz", "20", "--expected",
                   expected},
                  iso.env());
  ASSERT_EQ(traffic.wait(30s), exit_code::kOk) << traffic.output();
  std::this_thread::sleep_for(500ms);
  ASSERT_EQ(rec.stop(), 0) << rec.output();
  Process check({node, js + "/decode_recording.mjs", file, expected, "--min-per-channel", "20"});
  const int rc = check.wait(60s);
  EXPECT_TRUE(check.wait_for_output(rc == 0 ? "every value as published" : "\n", 3s));
  EXPECT_EQ(rc, 0) << check.output();
  std::printf("%s", check.output().c_str());
}

INSTANTIATE_TEST_SUITE_P(Compression, LoggerJs, ::testing::Values("zstd", "lz4", "none"));

}  // namespace
}  // namespace chassis
