// The Foxglove bridge (services/bridge) on a live sim stack (sim,
// distributor, fuzzy_pid, planner), tried with real clients: Foxglove's own
// protocol client and decoders under Node.js (tests/js/bridge_client.mjs,
// bridge_slow.mjs) and Debian's Chromium for the status page
// (tests/js/status_page.mjs). Two bridges: `bridge` with client publish on,
// `bridge_off` with it off (the default).
//
// The tests share one stack and run in order: the ones that kill services
// come last.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <mutex>
#include <regex>
#include <set>
#include <thread>

#include "chassis/core/clock.hpp"
#include "chassis/core/exit_code.hpp"
#include "chassis/dds/dds.hpp"
#include "chassis/service/estop.hpp"
#include "chassis/service/topics.hpp"
#include "chassis/testing/process.hpp"

namespace chassis {
namespace {

using namespace std::chrono_literals;
using testing::Process;

std::string js(std::string_view script) { return testing::source_path("tests/js/" + std::string(script)); }

// The port a bridge printed ("bridge port N").
int port_of(Process& p) {
  if (!p.wait_for_output("bridge port ", 20s)) return 0;
  std::smatch m;
  const std::string out = p.output();
  return std::regex_search(out, m, std::regex("bridge port ([0-9]+)")) ? std::stoi(m[1]) : 0;
}

std::int64_t rss_kib(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stoll(line.substr(6));
  }
  return -1;
}

// The last line of `out` that starts with `prefix`, without it.
std::string last_line(const std::string& out, const std::string& prefix) {
  std::string found;
  std::size_t at = 0;
  while ((at = out.find(prefix, at)) != std::string::npos) {
    if (at == 0 || out[at - 1] == '\n') {
      const auto end = out.find('\n', at);
      found = out.substr(at + prefix.size(), end == std::string::npos ? std::string::npos : end - at - prefix.size());
    }
    ++at;
  }
  return found;
}

class BridgeStack : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (const auto why = testing::js_clients_missing(); !why.empty()) {
      skip_ = why;
      return;
    }
    iso_ = new testing::DdsIsolation(testing::isolate_dds());
    dir_ = new testing::TempDir();
    auto env = iso_->env();
    env["CHASSIS_OPERATORS"] = "bridge";  // the client-publishing bridge is the operator console here
    for (const auto& [name, cfg] : std::vector<std::pair<std::string, std::string>>{
             {"sim", "deploy/sim/sim.yaml"},
             {"distributor", "deploy/config/distributor.yaml"},
             {"fuzzy_pid", "deploy/config/fuzzy_pid.yaml"},
             {"planner", "deploy/config/planner.yaml"}}) {
      configs_[name] = testing::source_path(cfg);
      procs_[name] = std::make_unique<Process>(
          std::vector<std::string>{testing::bin(name), "--config", configs_[name]}, env);
    }
    const auto on = dir_->write("bridge.yaml", "address: 127.0.0.1\nport: 0\nclient_publish: true\nvehicle: " +
                                                   testing::source_path("deploy/vehicles/table1.yaml") + "\n");
    const auto off = dir_->write("bridge_off.yaml", "address: 127.0.0.1\nport: 0\n");
    procs_["bridge"] = std::make_unique<Process>(std::vector<std::string>{testing::bin("bridge"), "--config", on}, env);
    procs_["bridge_off"] = std::make_unique<Process>(
        std::vector<std::string>{testing::bin("bridge"), "--config", off, "--name", "bridge_off"}, env);
    for (auto& [name, p] : procs_) {
      if (!p->wait_for_output(" ready", 30s)) {
        skip_ = "";
        failed_ = name + " did not start: " + p->output();
        return;
      }
    }
    port_on_ = port_of(*procs_["bridge"]);
    port_off_ = port_of(*procs_["bridge_off"]);
    schema_ = dir_->write("operator_input.idl", std::string(msg::TypeTraits<msg::OperatorInput>::idl));
  }

  static void TearDownTestSuite() {
    for (const char* n : {"bridge", "bridge_off", "planner", "fuzzy_pid", "distributor", "sim"}) {
      if (procs_.contains(n) && procs_[n]) procs_[n]->stop();
    }
    procs_.clear();
    delete dir_;
    delete iso_;
    testing::clean_fastdds_shm();
  }

  void SetUp() override {
    if (!skip_.empty()) GTEST_SKIP() << skip_;
    ASSERT_TRUE(failed_.empty()) << failed_;
    ASSERT_GT(port_on_, 0);
    ASSERT_GT(port_off_, 0);
  }

  static std::string url(int port) { return "ws://127.0.0.1:" + std::to_string(port); }

  dds::ParticipantOptions options(const std::string& name) const {
    dds::ParticipantOptions o;
    o.domain_id = iso_->domain;
    o.partition = iso_->partition;
    o.name = name;
    return o;
  }

  static inline std::string skip_, failed_, schema_;
  static inline testing::DdsIsolation* iso_ = nullptr;
  static inline testing::TempDir* dir_ = nullptr;
  static inline std::map<std::string, std::unique_ptr<Process>> procs_;
  static inline std::map<std::string, std::string> configs_;
  static inline int port_on_ = 0, port_off_ = 0;
};

TEST_F(BridgeStack, AFoxgloveClientListsSubscribesAndDecodesEveryMessageAsPublished) {
  const auto expected = dir_->path() + "/expected.jsonl";
  const std::string require =
      "chassis/wheel_state,chassis/wheel_targets,chassis/body_setpoint,chassis/motor_commands,chassis/odometry,"
      "chassis/controller_state,chassis/loop_stats,chassis/estop,chassis/health/service,sim/true_pose";
  // What flows at rest (ControllerState and EStop only while driving and once engaged).
  const std::string flowing =
      "chassis/wheel_state,chassis/wheel_targets,chassis/body_setpoint,chassis/motor_commands,chassis/odometry,"
      "chassis/loop_stats,chassis/health/service,sim/true_pose";
  Process client({testing::find_node(), js("bridge_client.mjs"), "check", url(port_on_), "--expected", expected,
                  "--require", require, "--require-messages", flowing, "--layout", testing::source_path("deploy/foxglove/chassis_layout.json"),
                  "--seconds", "7"});
  ASSERT_TRUE(client.wait_for_output("OK layout", 30s)) << client.output();
  Process traffic({testing::test_bin("logger_traffic"), "patterns", "--for-ms", "4000", "--rate-hz", "20", "--expected",
                   expected},
                  iso_->env());
  ASSERT_EQ(traffic.wait(30s), 0) << traffic.output();
  EXPECT_EQ(client.wait(30s), 0) << client.output();
  std::printf("%s", client.output().c_str());
}

TEST_F(BridgeStack, ClientPublishDrivesTheVehicleUnderTheOperatorRules) {
  Process client({testing::find_node(), js("bridge_client.mjs"), "drive", url(port_on_), "--schema", schema_});
  EXPECT_EQ(client.wait(60s), 0) << client.output();
  std::printf("%s", client.output().c_str());
}

// A client's OperatorInput that breaks the topic's door rule (50 m/s, beyond
// the vehicle's 3.15; a NaN stick) is answered, counted and never published:
// nothing of it reaches chassis/operator_input, and the planner never sees it.
TEST_F(BridgeStack, ARefusedClientInputNeverReachesTheOperatorTopic) {
  dds::Participant p(options("bridge_stack_test@local"));
  std::mutex m;
  int from_bridge = 0, bad = 0;
  auto inputs = topics::reader(p, topics::operator_input, [&](const msg::OperatorInput& in, const dds::SampleInfo&) {
    if (in.header.source.view().rfind("bridge@", 0) != 0) return;
    std::lock_guard l(m);
    ++from_bridge;
    const double v[] = {in.stick_x, in.stick_y, in.stick_yaw, in.vx_mps, in.vy_mps, in.wz_radps};
    for (double x : v) {
      if (!std::isfinite(x) || std::abs(x) > 3.2) ++bad;
    }
    if (in.deadman) ++bad;  // the client only ever sent refused inputs with the deadman held
  });
  std::uint64_t refused_before = 0, refused_after = 0;
  bool status_before = false;
  std::set<std::string> keys;
  dds::Reader<msg::BridgeStatus> bridges(p, topics::bridge_status.name, dds::Qos::latched().with_depth(8),
                                         [&](const msg::BridgeStatus& b, const dds::SampleInfo&) {
                                           if (b.header.source.view().rfind("bridge@", 0) != 0) return;
                                           std::lock_guard l(m);
                                           if (!status_before) refused_before = b.refused;
                                           status_before = true;
                                           refused_after = b.refused;
                                         });
  auto diagnostics = topics::reader(p, topics::diagnostics, [&](const msg::Diagnostic& d, const dds::SampleInfo&) {
    if (d.header.source.view().rfind("bridge@", 0) != 0 || d.level != msg::DiagnosticLevel::Error) return;
    std::lock_guard l(m);
    keys.insert(d.key.str());
  });
  const auto until = std::chrono::steady_clock::now() + 10s;
  while (std::chrono::steady_clock::now() < until) {
    {
      std::lock_guard l(m);
      if (status_before) break;
    }
    std::this_thread::sleep_for(50ms);
  }
  ASSERT_TRUE(status_before) << "no BridgeStatus from the client-publishing bridge";
  Process client({testing::find_node(), js("bridge_client.mjs"), "absurd", url(port_on_), "--schema", schema_});
  EXPECT_EQ(client.wait(60s), 0) << client.output();
  std::printf("%s", client.output().c_str());
  std::this_thread::sleep_for(1500ms);  // the next BridgeStatus (every second)
  std::lock_guard l(m);
  EXPECT_EQ(bad, 0) << "refused inputs reached chassis/operator_input (" << from_bridge << " samples from the bridge)";
  // ~40 sent, 10 answers a second at most, every one counted.
  EXPECT_GE(refused_after - refused_before, 30u);
  EXPECT_TRUE(keys.contains("operator_input.velocity_range"));
  EXPECT_TRUE(keys.contains("operator_input.not_finite"));
  std::printf("refused inputs: %llu counted; %d samples from the bridge on chassis/operator_input (its release when "
              "the client closed), %d of them with a refused value\n",
              static_cast<unsigned long long>(refused_after - refused_before), from_bridge, bad);
}

TEST_F(BridgeStack, WithClientPublishOffOperatorInputIsRefused) {
  Process client({testing::find_node(), js("bridge_client.mjs"), "refused", url(port_off_), "--schema", schema_});
  EXPECT_EQ(client.wait(60s), 0) << client.output();
  std::printf("%s", client.output().c_str());
}

TEST_F(BridgeStack, SlowClientsNeitherStarveANormalOneNorGrowTheBridge) {
  dds::Participant p(options("bridge_stack_test@local"));
  std::mutex m;
  std::int64_t counting_from = 0, counting_to = 0;
  std::uint64_t dds_wheel = 0;
  auto wheel = topics::reader(p, topics::wheel_state, [&](const msg::WheelState&, const dds::SampleInfo&) {
    std::lock_guard l(m);
    const auto now = clock::monotonic_ns();
    if (counting_from != 0 && now >= counting_from && (counting_to == 0 || now <= counting_to)) ++dds_wheel;
  });
  std::map<std::string, msg::BridgeStatus> status;
  struct Seen {
    std::uint32_t subscriptions = 0;
    std::uint64_t sent = 0, dropped = 0;
  };
  std::map<std::string, Seen> clients;  // bridge_off's, by peer, latest while connected
  dds::Reader<msg::BridgeStatus> bridges(p, topics::bridge_status.name, dds::Qos::latched().with_depth(8),
                                         [&](const msg::BridgeStatus& b, const dds::SampleInfo&) {
                                           std::lock_guard l(m);
                                           status[b.header.source.str()] = b;
                                           if (b.header.source.view().rfind("bridge_off@", 0) != 0) return;
                                           for (std::uint32_t i = 0; i < b.client_count; ++i) {
                                             const auto& c = b.clients[i];
                                             clients[c.peer.str()] = {c.subscriptions, c.sent, c.dropped};
                                           }
                                         });
  auto estop = topics::writer(p, topics::estop);

  // Bulk data beside the stack's own: every type on test/* at 100 Hz (about
  // 1 MB/s), what foxglove_bridge's users saw starve the small topics.
  const int seconds = 12;
  Process bulk({testing::test_bin("logger_traffic"), "patterns", "--for-ms", std::to_string((seconds + 15) * 1000),
                "--rate-hz", "100"},
               iso_->env());
  ASSERT_TRUE(bulk.wait_for_output("ready", 20s)) << bulk.output();
  std::this_thread::sleep_for(1s);
  const auto bridge_pid = procs_["bridge_off"]->pid();
  Process client({testing::find_node(), js("bridge_slow.mjs"), url(port_off_), "--seconds", std::to_string(seconds)});
  ASSERT_TRUE(client.wait_for_output("measuring", 30s)) << client.output();
  const auto rss_start = rss_kib(bridge_pid);
  {
    std::lock_guard l(m);
    counting_from = clock::monotonic_ns();
  }
  // An e-stop toggled every 250 ms: the normal client must see each one promptly.
  int published = 0;
  std::int64_t rss_max = rss_start;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(seconds) - 500ms;
  while (std::chrono::steady_clock::now() < until) {
    msg::EStop e{};
    e.engaged = published % 2 == 0;
    e.reason = "bridge slow-client test";
    estop.write(e);
    ++published;
    rss_max = std::max(rss_max, rss_kib(bridge_pid));
    std::this_thread::sleep_for(250ms);
  }
  msg::EStop released{};
  released.reason = "bridge slow-client test over";
  estop.write(released);
  ASSERT_EQ(client.wait(30s), 0) << client.output();
  bulk.stop();
  const double window_s = [&] {
    std::lock_guard l(m);
    counting_to = clock::monotonic_ns();
    return static_cast<double>(counting_to - counting_from) * 1e-9;
  }();

  const auto result = nlohmann::json::parse(last_line(client.output(), "result "));
  std::printf("%s", client.output().c_str());
  // WheelState at its rate for the normal client: the rate DDS delivers here.
  const double dds_rate = static_cast<double>(dds_wheel) / window_s;
  const double ws_rate = result["wheel_state"].get<double>() / result["seconds"].get<double>();
  std::printf("WheelState: %.1f/s through the bridge to the normal client, %.1f/s to a DDS reader (%.3f)\n", ws_rate,
              dds_rate, ws_rate / dds_rate);
  EXPECT_GT(dds_rate, 50.0);
  EXPECT_GE(ws_rate, 0.9 * dds_rate);
  // Every e-stop, promptly.
  const auto latencies = result["estop_latencies_ms"].get<std::vector<double>>();
  EXPECT_GE(static_cast<int>(latencies.size()), published - 2);
  double worst = 0;
  for (double l : latencies) worst = std::max(worst, l);
  std::printf("EStop: %zu of %d seen by the normal client, worst latency %.1f ms\n", latencies.size(), published, worst);
  EXPECT_LT(worst, 250.0);
  // The stalled client took almost nothing, the trickling one about its 10 kB/s.
  EXPECT_LT(result["trickle_read"].get<double>(), 30'000.0 * seconds);
  EXPECT_FALSE(result["normal_closed"].get<bool>());
  // Bounded memory: the queues have their budgets whatever the slow clients do.
  std::printf("bridge RSS: %lld KiB at the start, at most %lld KiB while they lagged\n", static_cast<long long>(rss_start),
              static_cast<long long>(rss_max));
  EXPECT_LT(rss_max - rss_start, 24 * 1024);

  // Drops counted and shown: the BridgeStatus, and chassis-status.
  std::this_thread::sleep_for(1500ms);
  {
    std::lock_guard l(m);
    const auto it = std::find_if(status.begin(), status.end(),
                                 [](const auto& kv) { return kv.first.rfind("bridge_off@", 0) == 0; });
    ASSERT_NE(it, status.end()) << "no BridgeStatus from bridge_off";
    EXPECT_GT(it->second.dropped, 0u);
    bool wheel_drops = false;
    for (std::uint32_t i = 0; i < it->second.channel_count; ++i) {
      wheel_drops = wheel_drops || (it->second.channel_stats[i].topic == topics::wheel_state.name &&
                                    it->second.channel_stats[i].dropped > 0);
      // (E-stops a slow client loses are its own queue's overflow with newer
      // ones while it reads nothing; that bulk never evicts them is
      // ClientQueues' rule, tests/unit/bridge_test.cpp.)
    }
    EXPECT_TRUE(wheel_drops) << "no WheelState drops counted for the slow clients";
    int slow_with_drops = 0;
    for (const auto& [peer, c] : clients) {
      std::printf("client %s: %u subscriptions, sent %llu, dropped %llu\n", peer.c_str(), c.subscriptions,
                  static_cast<unsigned long long>(c.sent), static_cast<unsigned long long>(c.dropped));
      if (c.subscriptions == 2) {
        EXPECT_LE(c.dropped, c.sent / 100) << "the normal client lost messages";
      } else if (c.dropped > 0) {
        ++slow_with_drops;
      }
    }
    EXPECT_EQ(slow_with_drops, 2) << "drops not counted for both slow clients";
  }
  Process cs({testing::bin("chassis-status"), "--for", "2", "--no-color"}, iso_->env());
  cs.wait(20s);
  const std::string line = last_line(cs.output(), "bridge: bridge_off@");
  EXPECT_NE(line.find("dropped"), std::string::npos) << cs.output();
  EXPECT_NE(line.find("chassis/wheel_state"), std::string::npos) << cs.output();
  std::printf("chassis-status: bridge: bridge_off@%s\n", line.c_str());
}

TEST_F(BridgeStack, DuringAReplayTheBridgeRunsOnTheRecordingsClock) {
  const auto file = dir_->path() + "/replayed.mcap";
  {
    Process rec({testing::bin("logger"), "record", "-o", file, "--topics", "test/*", "--quiet", "--name", "bridge_rec"},
                iso_->env());
    ASSERT_TRUE(rec.wait_for_output("bridge_rec ready", 20s)) << rec.output();
    std::this_thread::sleep_for(500ms);
    Process traffic({testing::test_bin("logger_traffic"), "patterns", "--for-ms", "3000", "--rate-hz", "20"}, iso_->env());
    ASSERT_EQ(traffic.wait(30s), 0) << traffic.output();
    std::this_thread::sleep_for(500ms);
    ASSERT_EQ(rec.stop(), 0) << rec.output();
  }
  // The recording's span, from `logger info`'s start and end times is what
  // the bridge must show; its log times are this machine's clock 3 s ago.
  const auto recorded_to = clock::wall_ns();
  const auto recorded_from = recorded_to - 6'000'000'000;
  std::this_thread::sleep_for(3s);  // so that the recording's clock and this one are apart
  Process client({testing::find_node(), js("bridge_client.mjs"), "replay", url(port_on_), "--from",
                  std::to_string(recorded_from), "--to", std::to_string(recorded_to), "--seconds", "6"});
  ASSERT_TRUE(client.wait_for_output("subscribed", 30s)) << client.output();
  Process replay({testing::bin("logger"), "replay", file, "--no-keyboard", "--quiet", "--delay", "1", "--name", "bridge_play"},
                 iso_->env());
  EXPECT_EQ(client.wait(40s), 0) << client.output();
  EXPECT_EQ(replay.wait(30s), 0) << replay.output();
  std::printf("%s", client.output().c_str());
}

TEST_F(BridgeStack, WithTheUsersCertificateItSpeaksTlsAndRefusesABadOne) {
  const auto key = dir_->path() + "/bridge.key", crt = dir_->path() + "/bridge.crt";
  const std::string make = "openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:P-256 -nodes -keyout " + key +
                           " -out " + crt + " -subj /CN=127.0.0.1 -addext subjectAltName=IP:127.0.0.1 -days 1 2>/dev/null";
  ASSERT_EQ(std::system(make.c_str()), 0) << make;
  const auto cfg = dir_->write("bridge_tls.yaml", "address: 127.0.0.1\nport: 0\ntls: {certificate: " + crt +
                                                      ", private_key: " + key + "}\n");
  Process tls({testing::bin("bridge"), "--config", cfg, "--name", "bridge_tls"}, iso_->env());
  ASSERT_TRUE(tls.wait_for_output("bridge_tls ready", 30s)) << tls.output();
  EXPECT_NE(tls.output().find("listening on wss://"), std::string::npos) << tls.output();
  const int port = port_of(tls);
  Process client({testing::find_node(), js("bridge_client.mjs"), "tls", "wss://127.0.0.1:" + std::to_string(port),
                  "--ca", crt});
  EXPECT_EQ(client.wait(30s), 0) << client.output();
  std::printf("%s", client.output().c_str());
  tls.stop();

  // A key that is not the certificate's: the bridge says so and does not start.
  const auto other = dir_->path() + "/other.key";
  ASSERT_EQ(std::system(("openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out " + other + " 2>/dev/null").c_str()), 0);
  const auto bad = dir_->write("bridge_bad.yaml", "address: 127.0.0.1\nport: 0\ntls: {certificate: " + crt +
                                                      ", private_key: " + other + "}\n");
  Process refused({testing::bin("bridge"), "--config", bad, "--name", "bridge_bad"}, iso_->env());
  EXPECT_EQ(refused.wait(30s), exit_code::kUnavailable) << refused.output();
  EXPECT_NE(refused.output().find("TLS private key"), std::string::npos) << refused.output();
}

TEST_F(BridgeStack, ChannelsGoAndComeBackWhenAServiceIsKilledAndRestarted) {
  Process client({testing::find_node(), js("bridge_client.mjs"), "watch", url(port_on_), "--seconds", "60"});
  ASSERT_TRUE(client.wait_for_output("flowing chassis/odometry 1", 30s)) << client.output();
  procs_["distributor"]->signal(SIGKILL);
  procs_["distributor"]->wait(5s);
  // Its writers go when their lease runs out.
  ASSERT_TRUE(client.wait_for_output("unadvertise chassis/odometry", 30s)) << client.output();
  const auto before = client.output().size();
  std::this_thread::sleep_for(2500ms);
  // The sim's WheelState kept flowing meanwhile, on the same connection.
  const std::string since = client.output().substr(before);
  std::smatch a, b;
  const std::regex wheel("chassis/wheel_state=([0-9]+)");
  ASSERT_TRUE(std::regex_search(since, a, wheel)) << since;
  const std::string later = since.substr(static_cast<std::size_t>(a.position(0) + a.length(0)));
  ASSERT_TRUE(std::regex_search(later, b, wheel)) << since;
  EXPECT_GT(std::stoll(b[1]), std::stoll(a[1]));

  procs_["distributor"] = std::make_unique<Process>(
      std::vector<std::string>{testing::bin("distributor"), "--config", configs_["distributor"]}, iso_->env());
  ASSERT_TRUE(procs_["distributor"]->wait_for_output(" ready", 30s)) << procs_["distributor"]->output();
  EXPECT_TRUE(client.wait_for_output("flowing chassis/odometry 2", 30s)) << client.output();
  EXPECT_TRUE(procs_["bridge"]->running());
  client.signal(SIGTERM);
  client.wait(10s);
  EXPECT_EQ(client.output().find("FAIL"), std::string::npos) << client.output();
  EXPECT_EQ(client.output().find("closed the connection"), std::string::npos) << client.output();
}

TEST_F(BridgeStack, TheStatusPageInABrowserShowsServicesEStopAndAKill) {
  dds::Participant p(options("bridge_stack_test_page@local"));
  service::EStopMonitor estop(p);
  // An e-stop of ours, so the page has someone to name.
  service::EStopSwitch button(p);
  button.engage("status page test");
  std::this_thread::sleep_for(1500ms);  // latched e-stops arrive, the page's next second renews
  Process page({testing::find_node(), js("status_page.mjs"), "http://127.0.0.1:" + std::to_string(port_on_) + "/",
                "--watch", "planner", "--seconds", "25"});
  ASSERT_TRUE(page.wait_for_output("verdict planner up", 40s)) << page.output();
  const auto seen = nlohmann::json::parse(last_line(page.output(), "page "));
  std::set<std::string> up;
  for (const auto& s : seen["services"]) {
    if (s["verdict"] == "up") up.insert(s["name"].get<std::string>());
  }
  for (const char* name : {"sim", "distributor", "fuzzy_pid", "planner", "bridge", "bridge_off"}) {
    EXPECT_TRUE(up.contains(name)) << name << " not shown up: " << seen.dump();
  }
  ASSERT_TRUE(estop.engaged());
  EXPECT_EQ(seen["estop"]["engaged"], "true") << seen.dump();
  EXPECT_EQ(seen["estop"]["text"], "E-STOP ENGAGED") << seen.dump();
  EXPECT_NE(seen["estop"]["by"].get<std::string>().find("bridge_stack_test_page@local: status page test"),
            std::string::npos)
      << seen.dump();
  // Readable on a phone: nothing wider than its screen.
  EXPECT_LE(seen["scroll_width"].get<int>(), seen["width"].get<int>()) << seen.dump();

  procs_["planner"]->signal(SIGKILL);
  EXPECT_TRUE(page.wait_for_output("verdict planner DOWN", 20s)) << page.output();
  button.release();
  page.signal(SIGTERM);
  page.wait(10s);
  std::printf("%s", page.output().c_str());
}

}  // namespace
}  // namespace chassis
