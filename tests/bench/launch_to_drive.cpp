// launch_to_drive: the time from `chassis-launch deploy/sim.yaml` until the
// simulated vehicle drives, unsecured and under DDS Security, in
// interleaved rounds of one run (docs/benchmarks.md).
//
//   launch_to_drive [--rounds N] [--vendor cyclonedds|fastdds]
//
// Each round starts the whole stack twice — without security, then with a
// keystore that chassis-security provisions once at the start — with teleop
// playing a scenario that asks for 0.5 m/s from its first instant (teleop
// waits until the planner listens, so the time includes every service's
// start, discovery and, secured, every handshake). The clock starts when the
// launcher is started and stops at the first true pose faster than
// 0.05 m/s, read by an observer participant that joined before the launch.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "chassis/cli/cli.hpp"
#include "chassis/core/clock.hpp"
#include "chassis/core/exit_code.hpp"
#include "chassis/dds/dds.hpp"
#include "chassis/service/topics.hpp"
#include "chassis/testing/keystore.hpp"

namespace cs = chassis;
using namespace std::chrono_literals;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? NAN : v[v.size() / 2];
}

// One launch; seconds from the launcher's start to motion, or NAN.
double run_once(const std::string& vendor, const cs::testing::Keystore* ks, const std::string& teleop_config,
                const std::string& log_dir, std::uint32_t domain) {
  cs::dds::ParticipantOptions o;
  o.vendor = *cs::dds::parse_vendor(vendor);
  o.domain_id = domain;
  o.name = "observer@local";
  if (ks != nullptr) o.security = cs::dds::SecurityFiles::in_directory(ks->identity("observer@local"));
  cs::dds::Participant p(o);
  std::atomic<std::int64_t> moved_ns{0};
  auto r = cs::topics::reader(p, cs::topics::true_pose, [&](const cs::msg::Odometry& t, const cs::dds::SampleInfo&) {
    if (moved_ns == 0 && std::hypot(t.vx_mps, t.vy_mps) > 0.05) moved_ns = cs::clock::monotonic_ns();
  });
  std::vector<std::string> argv{cs::testing::bin("chassis-launch"), cs::testing::source_path("deploy/sim.yaml"),
                                "--quiet", "--no-color", "--log-dir", log_dir, "--config-for", "teleop=" + teleop_config,
                                "--arg-for", "recorder=-o", "--arg-for", "recorder=" + log_dir + "/run.mcap"};
  if (ks != nullptr) argv.insert(argv.end(), {"--keystore", ks->path()});
  const std::int64_t start_ns = cs::clock::monotonic_ns();
  cs::testing::Process launch(argv, {{"CHASSIS_DDS", vendor}, {"CHASSIS_DDS_DOMAIN", std::to_string(domain)}});
  for (int i = 0; i < 600 && moved_ns == 0 && launch.running(); ++i) std::this_thread::sleep_for(50ms);
  launch.stop(10s);
  if (moved_ns == 0) {
    std::fprintf(stderr, "launch_to_drive: the vehicle did not move (%s%s):\n%s\n", vendor.c_str(),
                 ks != nullptr ? ", secured" : "", launch.output().c_str());
    return NAN;
  }
  return static_cast<double>(moved_ns - start_ns) / 1e9;
}

}  // namespace

int main(int argc, char** argv) {
  int rounds = 5;
  std::string vendor = "cyclonedds";
  cs::cli::App app("launch_to_drive", "the time from launch until the simulated stack drives, unsecured and secured");
  app.add_option("--rounds", rounds, "interleaved rounds")->check(cs::cli::in_range(1, 100));
  app.add_option("--vendor", vendor, "cyclonedds or fastdds")->check(cs::cli::one_of({"cyclonedds", "fastdds"}));
  if (auto code = app.parse_command_line(argc, argv)) return *code;
  cs::testing::TempDir dir;
  const std::string scenario = dir.write("go.yaml", "name: go\nsteps:\n  - {at_s: 0, mode: omni, vx_mps: 0.5, vy_mps: 0, "
                                                    "wz_radps: 0}\nend_s: 60\n");
  const std::string teleop = dir.write("teleop.yaml", "source: scenario\nrate_hz: 50\nscenario:\n  file: " + scenario +
                                                          "\n  wait_for_reader: true\n  wait_timeout_ms: 30000\n"
                                                          "  at_end: exit\n");
  cs::testing::Keystore ks(cs::testing::source_path("deploy/sim.yaml"));
  ks.add("observer@local", {}, {"sim/true_pose"});

  std::printf("# launch_to_drive: vendor %s, %d rounds, nproc %u, load %s", vendor.c_str(), rounds,
              std::thread::hardware_concurrency(), [] {
                static char buf[64] = "?";
                if (FILE* f = std::fopen("/proc/loadavg", "r")) {
                  if (std::fgets(buf, sizeof buf, f) == nullptr) buf[0] = '\0';
                  std::fclose(f);
                }
                return buf;
              }());
  std::printf("%-6s %12s %12s %8s\n", "round", "unsecured_s", "secured_s", "ratio");
  std::vector<double> plain, secured;
  const std::uint32_t domain = 221;
  for (int r = 1; r <= rounds; ++r) {
    const double a = run_once(vendor, nullptr, teleop, dir.path() + "/logs-plain-" + std::to_string(r), domain);
    const double b = run_once(vendor, &ks, teleop, dir.path() + "/logs-secured-" + std::to_string(r), domain + 1);
    std::printf("%-6d %12.2f %12.2f %8.2f\n", r, a, b, b / a);
    std::fflush(stdout);
    if (!std::isnan(a)) plain.push_back(a);
    if (!std::isnan(b)) secured.push_back(b);
  }
  const double mp = median(plain), ms = median(secured);
  std::printf("median %12.2f %12.2f %8.2f\n", mp, ms, ms / mp);
  const bool all = plain.size() == static_cast<std::size_t>(rounds) && secured.size() == static_cast<std::size_t>(rounds);
  return all ? cs::exit_code::kOk : cs::exit_code::kFailure;
}
