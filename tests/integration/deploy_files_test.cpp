// Every deployment shipped in deploy/ is valid for every one of its hosts:
// `chassis-launch FILE --check` and `--check --host H`, and for those over
// several computers the per-host DDS configuration is written.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>

#include "chassis/core/exit_code.hpp"
#include "chassis/testing/process.hpp"

namespace chassis {
namespace {

using namespace std::chrono_literals;
using testing::Process;

std::vector<std::string> shipped_deployments() {
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(testing::source_path("deploy"))) {
    if (e.path().extension() == ".yaml") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

TEST(DeployFiles, EveryShippedDeploymentChecksOnEveryHost) {
  const auto files = shipped_deployments();
  // All simulated; two hosts; joystick; CAN gateway; replay; mixed vendors; three hosts.
  EXPECT_GE(files.size(), 7u);
  for (const auto& file : files) {
    Process all({testing::bin("chassis-launch"), file, "--check"});
    ASSERT_EQ(all.wait(20s), exit_code::kOk) << file << "\n" << all.output();
    std::vector<std::string> hosts;
    const std::string out = all.output();
    const std::regex host_line(R"(host '([^']+)' \()");
    for (auto it = std::sregex_iterator(out.begin(), out.end(), host_line); it != std::sregex_iterator(); ++it) {
      hosts.push_back((*it)[1]);
    }
    ASSERT_FALSE(hosts.empty()) << file << "\n" << out;
    const bool multi = out.find("DDS configuration generated for it") != std::string::npos;
    for (const auto& h : hosts) {
      Process one({testing::bin("chassis-launch"), file, "--check", "--host", h});
      EXPECT_EQ(one.wait(20s), exit_code::kOk) << file << " --host " << h << "\n" << one.output();
      EXPECT_NE(one.output().find("host '" + h + "'"), std::string::npos) << one.output();
      if (multi) {
        testing::TempDir dir;
        Process dds({testing::bin("chassis-launch"), file, "--host", h, "--write-dds-config", dir.path()});
        EXPECT_EQ(dds.wait(20s), exit_code::kOk) << dds.output();
        EXPECT_TRUE(std::filesystem::exists(dir.path() + "/cyclonedds.xml"));
        EXPECT_TRUE(std::filesystem::exists(dir.path() + "/fastdds.xml"));
      }
    }
    RecordProperty(std::filesystem::path(file).filename().string(), std::to_string(hosts.size()) + " hosts");
  }
}

TEST(DeployFiles, AnUnknownHostIsRefusedWithTheListOfHosts) {
  Process p({testing::bin("chassis-launch"), testing::source_path("deploy/three_hosts.yaml"), "--check", "--host",
             "elsewhere"});
  EXPECT_EQ(p.wait(20s), exit_code::kConfig) << p.output();
  EXPECT_NE(p.output().find("no host 'elsewhere' (hosts: controller, planning, logging)"), std::string::npos)
      << p.output();
}

}  // namespace
}  // namespace chassis
