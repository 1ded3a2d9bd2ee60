// Health over DDS on one machine: chassis-launch and every service report
// themselves (idl/health.idl), chassis-status shows them against the
// deployment — a missing service, a restart — and a host whose clock is off
// is flagged by the launcher and by chassis-status.
#include <gtest/gtest.h>
#include <signal.h>

#include <atomic>
#include <regex>
#include <thread>

#include "chassis/core/clock.hpp"
#include "chassis/core/exit_code.hpp"
#include "chassis/dds/dds.hpp"
#include "chassis/service/topics.hpp"
#include "chassis/testing/process.hpp"

namespace chassis {
namespace {

using namespace std::chrono_literals;
using testing::Process;

using testing::distributor_config;

struct Run {
  int rc;
  std::string out;
};

Run status(const std::map<std::string, std::string>& env, std::vector<std::string> args) {
  std::vector<std::string> argv{testing::bin("chassis-status"), "--no-color", "--for", "3"};
  argv.insert(argv.end(), args.begin(), args.end());
  Process p(argv, env);
  const int rc = p.wait(30s);
  return {rc, p.output()};
}

int count(const std::string& text, const std::string& needle) {
  int n = 0;
  for (auto pos = text.find(needle); pos != std::string::npos; pos = text.find(needle, pos + 1)) ++n;
  return n;
}

TEST(Health, StatusShowsServicesAMissingOneAndARestart) {
  const auto iso = testing::isolate_dds();
  testing::TempDir dir;
  dir.write("d.yaml", distributor_config());
  const auto file = dir.write("deploy.yaml",
                              "name: health\nhosts:\n  local: {address: 127.0.0.1}\nservices:\n"
                              "  distributor: {host: local, config: d.yaml, restart_delay_ms: 100}\n"
                              "  second: {host: local, executable: distributor, config: d.yaml}\n"
                              "  absent: {host: local, executable: distributor, config: d.yaml}\n");
  Process launch({testing::bin("chassis-launch"), file, "--skip", "absent", "--log-dir", dir.path() + "/logs",
                  "--no-color", "--quiet"},
                 iso.env());
  ASSERT_TRUE(launch.wait_for_output("launch ready", 30s)) << launch.output();

  // Against the file, the service left out is missing; told so, all is well.
  auto r = status(iso.env(), {"--deployment", file});
  EXPECT_EQ(r.rc, 1) << r.out;
  EXPECT_NE(r.out.find("local/absent: not heard"), std::string::npos) << r.out;
  r = status(iso.env(), {"--deployment", file, "--skip", "absent"});
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_TRUE(std::regex_search(r.out, std::regex(R"(distributor\s+up\s+up\s+\d+\s+\S+\s+0\s+cyclonedds)"))) << r.out;
  EXPECT_TRUE(std::regex_search(r.out, std::regex(R"(second\s+up\s+up)"))) << r.out;
  EXPECT_NE(r.out.find("host local 127.0.0.1 (this host)  launcher pid "), std::string::npos) << r.out;
  // Without the file: what the launcher runs.
  r = status(iso.env(), {});
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("host local"), std::string::npos) << r.out;

  // A crash: restarted per its policy, and the status says so.
  const std::smatch m = [&] {
    static std::string out;
    out = launch.output();
    std::smatch s;
    std::regex_search(out, s, std::regex(R"(started distributor \(pid (\d+)\))"));
    return s;
  }();
  ASSERT_EQ(m.size(), 2u) << launch.output();
  kill(std::stoi(m[1].str()), SIGKILL);
  const auto until = std::chrono::steady_clock::now() + 20s;
  while (count(launch.output(), "started distributor") < 2 && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(50ms);
  }
  ASSERT_EQ(count(launch.output(), "started distributor"), 2) << launch.output();
  std::this_thread::sleep_for(1s);
  r = status(iso.env(), {"--deployment", file, "--skip", "absent"});
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_TRUE(std::regex_search(r.out, std::regex(R"(distributor\s+up\s+up\s+\d+\s+\S+\s+1\s)"))) << r.out;

  launch.signal(SIGINT);
  EXPECT_EQ(launch.wait(15s), exit_code::kOk) << launch.output();
}

TEST(Health, AHostWhoseClockIsOffIsFlaggedByTheLauncherAndTheStatus) {
  const auto iso = testing::isolate_dds();
  testing::TempDir dir;
  dir.write("d.yaml", distributor_config());
  const auto file = dir.write("deploy.yaml",
                              "name: clocks\nhosts:\n  local: {address: 127.0.0.1}\nclock: {max_offset_ms: 5}\n"
                              "services:\n  distributor: {host: local, config: d.yaml}\n");
  Process launch({testing::bin("chassis-launch"), file, "--log-dir", dir.path() + "/logs", "--no-color", "--quiet"},
                 iso.env());
  ASSERT_TRUE(launch.wait_for_output("launch ready", 30s)) << launch.output();

  // Another "host" whose clock runs 50 ms ahead: its reports carry stamps
  // from that clock (written unstamped, stamped here by hand).
  dds::ParticipantOptions o;
  o.domain_id = iso.domain;
  o.partition = iso.partition;
  o.name = "chassis-launch@far";
  dds::Participant p(o);
  auto launcher_writer = topics::writer(p, topics::launcher_status);
  auto service_writer = topics::writer(p, topics::service_status);
  std::atomic<bool> done{false};
  std::thread far([&] {
    std::uint64_t seq = 0;
    while (!done) {
      msg::LauncherStatus l{};
      l.header.source = "chassis-launch@far";
      l.header.seq = ++seq;
      l.header.stamp_ns = clock::wall_ns() + 50'000'000;
      l.host = "far";
      l.pid = 1;
      l.start_stamp_ns = l.header.stamp_ns;
      launcher_writer.write_unstamped(l);
      msg::ServiceStatus s{};
      s.header = l.header;
      s.header.source = "ghost@far";
      s.service = "ghost";
      s.host = "far";
      s.pid = 2;
      s.state = msg::ServiceState::Ready;
      s.vendor = "cyclonedds";
      service_writer.write_unstamped(s);
      std::this_thread::sleep_for(200ms);
    }
  });
  EXPECT_TRUE(launch.wait_for_output("WARNING: host far's clock is +", 20s)) << launch.output();
  const auto r = status(iso.env(), {});
  done = true;
  far.join();
  EXPECT_EQ(r.rc, 1) << r.out;
  EXPECT_TRUE(std::regex_search(r.out, std::regex(R"(far: clock \+(49|50)\.\d ms from this host's \(limit 5\.0 ms\))")))
      << r.out;
  // Our own host: within the limit.
  EXPECT_TRUE(std::regex_search(r.out, std::regex(R"(host local.*clock [+-]0\.\d\d ms)"))) << r.out;

  launch.signal(SIGINT);
  EXPECT_EQ(launch.wait(15s), exit_code::kOk) << launch.output();
}

}  // namespace
}  // namespace chassis
