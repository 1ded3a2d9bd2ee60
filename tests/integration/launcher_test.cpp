// chassis-launch with real services: precise errors for bad deployment files,
// restart per policy, and nothing left behind after Ctrl-C.
#include <gtest/gtest.h>
#include <signal.h>

#include <regex>
#include <set>
#include <fstream>
#include <thread>

#include "chassis/core/exit_code.hpp"
#include "chassis/testing/process.hpp"

namespace chassis {
namespace {

using namespace std::chrono_literals;
using testing::Process;

using testing::distributor_config;

std::string deployment(std::string_view services) {
  return "name: launcher-test\nhosts:\n  local: {address: 127.0.0.1}\nservices:\n" + std::string(services);
}

// The pids the launcher reports as started ("started NAME (pid N)").
std::vector<int> started_pids(const std::string& out) {
  std::vector<int> pids;
  const std::regex re(R"(started \S+ \(pid (\d+)\))");
  for (auto it = std::sregex_iterator(out.begin(), out.end(), re); it != std::sregex_iterator(); ++it) {
    pids.push_back(std::stoi((*it)[1]));
  }
  return pids;
}

bool alive(int pid) { return kill(pid, 0) == 0; }

TEST(Launcher, UnknownKeyNamesFileLineAndKey) {
  testing::TempDir dir;
  dir.write("d.yaml", distributor_config());
  const auto file = dir.write("deploy.yaml", deployment("  distributor:\n    host: local\n    config: d.yaml\n"
                                                        "    restrat: always\n"));
  Process p({testing::bin("chassis-launch"), file, "--check"});
  EXPECT_EQ(p.wait(10s), exit_code::kConfig) << p.output();
  EXPECT_NE(p.output().find(file + ":8: services.distributor.restrat: unknown key (did you mean 'restart'?)"),
            std::string::npos)
      << p.output();
}

TEST(Launcher, BadValuesAreNamed) {
  testing::TempDir dir;
  dir.write("d.yaml", distributor_config());
  struct Case {
    std::string services;
    std::string expected;
  } cases[] = {
      {"  distributor:\n    host: nowhere\n    config: d.yaml\n", ":5: services.distributor: host 'nowhere'"},
      {"  distributor:\n    host: local\n    config: missing.yaml\n", "missing.yaml' does not exist"},
      {"  nonesuch:\n    host: local\n", "executable 'nonesuch' not found"},
      {"  distributor:\n    host: local\n    config: d.yaml\n    restart: sometimes\n",
       ":8: services.distributor.restart: expected one of"},
      {"  distributor:\n    host: local\n    config: d.yaml\n    priority: 120\n",
       ":8: services.distributor.priority: expected"},
      {"  a:\n    executable: distributor\n    host: local\n    depends_on: [b]\n"
       "  b:\n    executable: distributor\n    host: local\n    depends_on: [a]\n",
       "dependency cycle"},
  };
  for (const auto& c : cases) {
    const auto file = dir.write("deploy.yaml", deployment(c.services));
    Process p({testing::bin("chassis-launch"), file, "--check"});
    EXPECT_EQ(p.wait(10s), exit_code::kConfig) << c.services << p.output();
    EXPECT_NE(p.output().find(c.expected), std::string::npos) << c.expected << "\n" << p.output();
  }
}

TEST(Launcher, RestartsACrashedServiceAndLeavesNothingBehindAfterCtrlC) {
  const auto iso = testing::isolate_dds();
  testing::TempDir dir;
  dir.write("d.yaml", distributor_config());
  const auto file = dir.write(
      "deploy.yaml",
      deployment("  distributor:\n    host: local\n    config: d.yaml\n    restart: on-failure\n"
                 "    restart_delay_ms: 100\n"
                 "  second:\n    executable: distributor\n    host: local\n    config: d.yaml\n"
                 "    depends_on: [distributor]\n"));
  Process launch({testing::bin("chassis-launch"), file, "--log-dir", dir.path() + "/logs", "--no-color"}, iso.env());
  ASSERT_TRUE(launch.wait_for_output("launch ready", 30s)) << launch.output();
  auto pids = started_pids(launch.output());
  ASSERT_EQ(pids.size(), 2u) << launch.output();
  // Dependencies first: distributor, then second (run under --name second).
  EXPECT_NE(launch.output().find("[second] "), std::string::npos);
  EXPECT_NE(launch.output().find("--name second"), std::string::npos);

  // A crash (SIGKILL) is restarted per its policy.
  kill(pids[0], SIGKILL);
  ASSERT_TRUE(launch.wait_for_output("restarting distributor in 100 ms (restart 1 of 3)", 10s)) << launch.output();
  const auto until = std::chrono::steady_clock::now() + 20s;
  while (started_pids(launch.output()).size() < 3 && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(50ms);
  }
  pids = started_pids(launch.output());
  ASSERT_EQ(pids.size(), 3u) << launch.output();
  EXPECT_TRUE(alive(pids[2]));

  // Ctrl-C: everything stops, nothing is left.
  launch.signal(SIGINT);
  EXPECT_EQ(launch.wait(15s), exit_code::kOk) << launch.output();
  for (int pid : pids) EXPECT_FALSE(alive(pid)) << "pid " << pid << " survived\n" << launch.output();
  // Logs were kept per service.
  std::ifstream log(dir.path() + "/logs/distributor.log");
  std::string first;
  std::getline(log, first);
  EXPECT_FALSE(first.empty());
}

TEST(Launcher, ServiceThatNeverComesUpFailsTheLaunchWithItsLog) {
  testing::TempDir dir;
  dir.write("bad.yaml", "vehicle: /nonexistent.yaml\n");
  const auto file = dir.write("deploy.yaml", deployment("  distributor:\n    host: local\n    config: bad.yaml\n"
                                                        "    max_restarts: 1\n    restart_delay_ms: 50\n"));
  Process launch({testing::bin("chassis-launch"), file, "--log-dir", dir.path() + "/logs", "--no-color"},
                 testing::isolate_dds().env());
  EXPECT_EQ(launch.wait(30s), exit_code::kFailure) << launch.output();
  EXPECT_NE(launch.output().find("exited with status 78"), std::string::npos) << launch.output();
  EXPECT_NE(launch.output().find("/nonexistent.yaml"), std::string::npos) << launch.output();
}

// `required: false` (a view such as the bridge, whose port another stack may
// hold): failing to come up leaves the rest of the host running.
TEST(Launcher, ANotRequiredServiceThatCannotStartLeavesTheHostRunning) {
  const auto iso = testing::isolate_dds();
  testing::TempDir dir;
  dir.write("d.yaml", distributor_config());
  dir.write("bad.yaml", "vehicle: /nonexistent.yaml\n");
  const auto file = dir.write(
      "deploy.yaml",
      deployment("  view:\n    executable: distributor\n    host: local\n    config: bad.yaml\n"
                 "    required: false\n    restart: never\n"
                 "  distributor:\n    host: local\n    config: d.yaml\n    depends_on: [view]\n"));
  Process launch({testing::bin("chassis-launch"), file, "--log-dir", dir.path() + "/logs", "--no-color"}, iso.env());
  ASSERT_TRUE(launch.wait_for_output("launch ready", 30s)) << launch.output();
  EXPECT_NE(launch.output().find("view is not required: the host runs on without it"), std::string::npos)
      << launch.output();
  EXPECT_NE(launch.output().find("1 of 2 services up"), std::string::npos) << launch.output();
  const auto pids = started_pids(launch.output());
  ASSERT_EQ(pids.size(), 2u) << launch.output();
  std::this_thread::sleep_for(500ms);
  EXPECT_TRUE(alive(pids[1])) << launch.output();
  launch.signal(SIGINT);
  EXPECT_EQ(launch.wait(15s), exit_code::kOk) << launch.output();
}

}  // namespace
}  // namespace chassis
