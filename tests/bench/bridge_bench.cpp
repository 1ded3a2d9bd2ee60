// bridge_bench: how much of a WheelState stream the Foxglove bridge forwards
// to one local WebSocket client, and the latency it adds, beside a plain
// counting subscriber and the recorder on the same stream in the same run.
//
//   bridge_bench [--rates 20000] [--seconds 10] [--vendor cyclonedds|fastdds] [--out DIR]
//                [--fifo PRIO [--recorder-normal]] [--bridge-config YAML]
//
// Per rate: starts a counting subscriber (bridge_bench count: a typed reader
// whose callback only counts and notes the latency from the sample's
// header.stamp_ns), the recorder (build/bin/logger record) and the bridge
// (build/bin/bridge, the topic in the `state` class like chassis/wheel_state,
// the shipped flow-control settings otherwise), connects a WebSocket client
// (websocketpp) that subscribes to the topic, waits until the publisher has
// matched all three readers, and publishes WheelState at the rate for the
// given time (reliable, keep-last 100 000, in 1 ms batches, as logger_bench).
// Then per receiver: samples received, rate = (received - 1) / (last - first
// receive time); and the latencies:
//   added       the bridge's DDS reception (the frame's timestamp, live) to
//               the WebSocket frame arriving at the client;
//   publish→ws  the sample's header.stamp_ns to the frame arriving;
//   publish→dds the same stamp to the counting subscriber's callback.
// One machine, one clock: CLOCK_REALTIME throughout. Domain 231 and a
// per-run partition keep it apart from anything else.
#include <nlohmann/json.hpp>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <iterator>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "chassis/cli/cli.hpp"
#include "chassis/core/clock.hpp"
#include "chassis/core/exit_code.hpp"
#include "chassis/dds/dds.hpp"
#include "chassis/mcap/mcap.hpp"
#include "chassis/testing/process.hpp"
#include "wheel_stream.hpp"
#include "ws_client.hpp"

using namespace std::chrono_literals;
namespace cs = chassis;
namespace dds = chassis::dds;

namespace {

const char* kTopic = "bench/wheel_state";
dds::Qos bench_qos() { return dds::Qos::setpoint().with_depth(100000); }

// User + system CPU time of a process so far (s).
double cpu_seconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto close = stat.rfind(')');
  if (close == std::string::npos) return 0;
  std::istringstream fields(stat.substr(close + 2));
  std::string f;
  unsigned long long utime = 0, stime = 0;
  for (int i = 3; i <= 15 && fields >> f; ++i) {
    if (i == 14) utime = std::stoull(f);
    if (i == 15) stime = std::stoull(f);
  }
  return static_cast<double>(utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

double percentile(std::vector<std::int64_t> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5);
  return static_cast<double>(v[std::min(i, v.size() - 1)]) * 1e-3;  // µs
}

// A receiver's tally: samples of the measured run only (position_rad[0] < expect).
struct Tally {
  std::mutex m;
  std::int64_t n = 0, first = 0, last = 0;
  std::vector<std::int64_t> from_publish, added;  // ns
  void note(std::int64_t now, std::int64_t stamp, std::int64_t bridge_ns) {
    std::lock_guard l(m);
    if (n++ == 0) first = now;
    last = now;
    from_publish.push_back(now - stamp);
    if (bridge_ns != 0) added.push_back(now - bridge_ns);
  }
  [[nodiscard]] double rate() const {
    return n > 1 ? static_cast<double>(n - 1) / (static_cast<double>(last - first) * 1e-9) : 0.0;
  }
};

int count_mode(long expect) {
  dds::Participant p(dds::ParticipantOptions::from_environment("bench_count"));
  Tally t;
  dds::Reader<cs::msg::WheelState> r(p, kTopic, bench_qos(), [&](const cs::msg::WheelState& s, const dds::SampleInfo&) {
    if (s.position_rad[0] >= static_cast<double>(expect)) return;
    t.note(cs::clock::wall_ns(), s.header.stamp_ns, 0);
  });
  std::printf("ready\n");
  std::fflush(stdout);
  std::int64_t seen = -1;
  auto quiet_since = std::chrono::steady_clock::now();
  const auto end = quiet_since + 120s;
  while (std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(20ms);
    std::lock_guard l(t.m);
    if (t.n >= expect) break;
    if (t.n != seen) {
      seen = t.n;
      quiet_since = std::chrono::steady_clock::now();
    } else if (seen > 0 && std::chrono::steady_clock::now() - quiet_since > 3s) {
      break;
    }
  }
  std::lock_guard l(t.m);
  std::printf("count %" PRId64 " %.1f %.1f %.1f\n", t.n, t.rate(), percentile(t.from_publish, 0.5),
              percentile(t.from_publish, 0.99));
  std::fflush(stdout);
  return cs::exit_code::kOk;
}

std::vector<long> parse_rates(const std::string& s) {
  std::vector<long> out;
  for (std::size_t a = 0, b; a < s.size(); a = b + 1) {
    b = s.find(',', a);
    if (b == std::string::npos) b = s.size();
    out.push_back(std::stol(s.substr(a, b - a)));
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::string(argv[1]) == "count") return count_mode(std::stol(argv[2]));
  cs::cli::App app("bridge_bench",
                   "the Foxglove bridge's forwarding rate and added latency, beside a counting subscriber and the "
                   "recorder on the same WheelState stream",
                   "Prints one Markdown table row per rate (docs/benchmarks.md, \"Foxglove bridge\").");
  std::string rates = "20000", vendor = "cyclonedds", out_dir = "/tmp", extra_config;
  double seconds = 10;
  int fifo = 0;
  bool recorder_normal = false;
  app.add_option("--rates", rates, "comma-separated sample rates (1/s)");
  app.add_option("--seconds", seconds, "publishing time per rate")->check(CLI::Range(1.0, 600.0));
  app.add_option("--vendor", vendor, "DDS vendor of every process")->check(cs::cli::one_of({"cyclonedds", "fastdds"}));
  app.add_option("--out", out_dir, "where the recordings and the bridge's configuration go")->check(CLI::ExistingDirectory);
  app.add_option("--fifo", fifo,
                 "run this tool and every process it starts under SCHED_FIFO at this priority (needs root)")
      ->check(CLI::Range(1, 99));
  app.add_flag("--recorder-normal", recorder_normal,
               "under --fifo, start the recorder at normal priority (SCHED_OTHER through chrt), as deploy/sim.yaml "
               "runs it: its compression then no longer holds a core at the bridge's priority");
  app.add_option("--bridge-config", extra_config,
                 "YAML lines added to the bridge's configuration, e.g. 'queue_depth: {state: 64}'");
  if (auto code = app.parse_command_line(argc, argv)) return *code;

  if (fifo > 0) {
    sched_param sp{};
    sp.sched_priority = fifo;
    if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0) {
      std::perror("bridge_bench: SCHED_FIFO");
      return cs::exit_code::kUnavailable;
    }
  }
  const std::string partition = "bench-" + std::to_string(getpid());
  setenv("CHASSIS_DDS_DOMAIN", "231", 1);
  setenv("CHASSIS_DDS_PARTITION", partition.c_str(), 1);
  setenv("CHASSIS_DDS", vendor.c_str(), 1);
  const std::string cfg = out_dir + "/bridge_bench.yaml";
  {
    std::ofstream f(cfg);
    f << "address: 127.0.0.1\nport: 0\ntopics: [\"" << kTopic << "\"]\npriorities: {\"" << kTopic << "\": state}\n" << extra_config << "\n";
  }
  std::printf("| target msg/s | published | subscriber msg/s | recorder msg/s | bridge→client msg/s | bridge / subscriber | "
              "added p50 / p99 (µs) | publish→ws p50 / p99 (µs) | publish→dds p50 / p99 (µs) | recorded / forwarded / counted | "
              "bridge CPU µs/msg |\n");
  std::printf("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const long rate : parse_rates(rates)) {
    const long n_total = static_cast<long>(static_cast<double>(rate) * seconds);
    const std::string file = out_dir + "/bridge_bench_" + std::to_string(rate) + ".mcap";
    cs::testing::Process counter({cs::testing::bin("bridge_bench"), "count", std::to_string(n_total)});
    std::vector<std::string> rec_argv{cs::testing::bin("logger"), "record", "-o", file, "--topics", kTopic, "--quiet",
                                      "--reader-depth", "4096"};
    if (recorder_normal && fifo > 0) rec_argv.insert(rec_argv.begin(), {"/usr/bin/chrt", "--other", "0"});
    cs::testing::Process rec(rec_argv);
    cs::testing::Process bridge({cs::testing::bin("bridge"), "--config", cfg, "--name", "bench_bridge"});
    if (!counter.wait_for_output("ready", 20s) || !rec.wait_for_output("logger ready", 20s) ||
        !bridge.wait_for_output("bridge ready", 20s)) {
      std::fprintf(stderr, "start-up failed\n%s\n%s\n%s\n", counter.output().c_str(), rec.output().c_str(),
                   bridge.output().c_str());
      return cs::exit_code::kFailure;
    }
    std::smatch m;
    const std::string bout = bridge.output();
    std::regex_search(bout, m, std::regex("bridge port ([0-9]+)"));
    const std::string url = "ws://127.0.0.1:" + m[1].str();

    dds::Participant p(dds::ParticipantOptions::from_environment("bench_pub"));
    dds::Writer<cs::msg::WheelState> w(p, kTopic, bench_qos());

    Tally ws;
    std::atomic<bool> subscribed{false};
    cs::bench::WsClient client;
    client.on_text = [&](const std::string& text) {
      const auto j = nlohmann::json::parse(text, nullptr, false);
      if (j.is_discarded() || j.value("op", "") != "advertise") return;
      for (const auto& c : j["channels"]) {
        if (c.value("topic", "") != kTopic || subscribed.exchange(true)) continue;
        client.send_text(nlohmann::json{{"op", "subscribe"}, {"subscriptions", {{{"id", 1}, {"channelId", c["id"]}}}}}.dump());
      }
    };
    client.on_binary = [&](const std::uint8_t* d, std::size_t n) {
      const auto now = cs::clock::wall_ns();
      if (n < 13 || d[0] != 1) return;
      std::int64_t bridge_ns = 0;
      for (int i = 7; i >= 0; --i) bridge_ns = (bridge_ns << 8) | d[5 + i];
      const auto s = dds::deserialize<cs::msg::WheelState>(std::span(d + 13, n - 13));
      if (!s || s->position_rad[0] >= static_cast<double>(n_total)) return;
      ws.note(now, s->header.stamp_ns, bridge_ns);
    };
    try {
      client.connect(url, "foxglove.websocket.v1");
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s\n", e.what());
      return cs::exit_code::kFailure;
    }
    const auto until = std::chrono::steady_clock::now() + 20s;
    while (w.matched() < 3 && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(10ms);
    if (w.matched() < 3) {
      std::fprintf(stderr, "the publisher matched %d of its 3 readers\n%s\n", w.matched(), bridge.output().c_str());
      return cs::exit_code::kFailure;
    }
    std::this_thread::sleep_for(1s);
    const double cpu0 = cpu_seconds(bridge.pid());
    const long sent = n_total;
    cs::bench::publish_wheel_stream(w, rate, n_total);
    counter.wait(60s);
    std::this_thread::sleep_for(1s);
    const double bridge_cpu = cpu_seconds(bridge.pid()) - cpu0;
    client.close();
    bridge.stop();
    rec.stop(30s);

    long counted = 0;
    double sub_rate = 0, dds_p50 = 0, dds_p99 = 0;
    const auto out = counter.output();
    if (const auto at = out.find("count "); at != std::string::npos) {
      std::sscanf(out.c_str() + at, "count %ld %lf %lf %lf", &counted, &sub_rate, &dds_p50, &dds_p99);
    }
    const auto rec_read = cs::bench::read_wheel_stream(file, n_total);
    if (rec_read.count == 0) std::fprintf(stderr, "%s\n", rec.output().c_str());
    const std::uint64_t recorded = rec_read.count;
    const double rec_rate = rec_read.rate();
    std::lock_guard l(ws.m);
    std::printf("| %ld | %ld | %.0f | %.0f | %.0f | **%.3f** | %.0f / **%.0f** | %.0f / %.0f | %.0f / %.0f | %" PRIu64
                " / %" PRId64 " / %ld | %.1f |\n",
                rate, sent, sub_rate, rec_rate, ws.rate(), sub_rate > 0 ? ws.rate() / sub_rate : 0.0,
                percentile(ws.added, 0.5), percentile(ws.added, 0.99), percentile(ws.from_publish, 0.5),
                percentile(ws.from_publish, 0.99), dds_p50, dds_p99, recorded, ws.n, counted,
                ws.n > 0 ? bridge_cpu * 1e6 / static_cast<double>(ws.n) : 0.0);
    std::fflush(stdout);
    std::remove(file.c_str());
  }
  return cs::exit_code::kOk;
}
