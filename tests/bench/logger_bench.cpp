// logger_bench: sustained recording rate of WheelState-sized samples, with a
// plain subscriber that only counts on the same stream in the same run.
//
//   logger_bench [--rates 20000,50000,100000] [--seconds 5] [--compression zstd]
//                [--vendor cyclonedds|fastdds] [--depth N] [--out DIR]
//
// For each rate: starts a counting subscriber (logger_bench count) and the
// real recorder (build/bin/logger record), waits until both have matched the
// publisher, publishes WheelState samples at that rate for the given time
// (reliable, keep-last --depth, default 100000, paced in 1 ms batches), stops both, and reads
// the recording back. Prints one line per rate: published, recorded, counted,
// loss, and each side's receive rate. Domain 230 and a per-run partition keep
// it away from anything else on the machine.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <cstring>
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

using namespace std::chrono_literals;
namespace cs = chassis;
namespace dds = chassis::dds;

namespace {

const char* kTopic = "bench/wheel_state";
// Reliable, and a writer history deep enough (about a second at 100 kHz) to
// ride out a receiver that the scheduler parks for a while on 2 busy cores.
int g_depth = 100000;
dds::Qos bench_qos() { return dds::Qos::setpoint().with_depth(g_depth); }

dds::ParticipantOptions options(const std::string& name) {
  auto o = dds::ParticipantOptions::from_environment(name);
  return o;
}

// The plain subscriber: a typed reader whose callback only counts.
int count_mode(int expect, int timeout_ms) {
  // Only samples 0..expect-1 count: the publisher sends a tail after them
  // that flushes the last write batch.
  dds::Participant p(options("bench_count"));
  std::atomic<std::int64_t> n{0}, first{0}, last{0};
  dds::Reader<cs::msg::WheelState> r(p, kTopic, bench_qos(), [&](const cs::msg::WheelState& s, const dds::SampleInfo&) {
    if (s.position_rad[0] >= expect) return;
    const auto t = cs::clock::wall_ns();
    if (n.fetch_add(1) == 0) first = t;
    last = t;
  });
  std::printf("ready\n");
  std::fflush(stdout);
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  std::int64_t seen = -1;
  auto quiet_since = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() < end && n.load() < expect) {
    std::this_thread::sleep_for(20ms);
    if (n.load() != seen) {
      seen = n.load();
      quiet_since = std::chrono::steady_clock::now();
    } else if (seen > 0 && std::chrono::steady_clock::now() - quiet_since > 3s) {
      break;  // the stream ended short of `expect`
    }
  }
  std::printf("count %" PRId64 " %" PRId64 " %" PRId64 "\n", n.load(), first.load(), last.load());
  std::fflush(stdout);
  return cs::exit_code::kOk;
}

}  // namespace

int main(int argc, char** argv) {
  namespace exit_code = cs::exit_code;
  std::vector<long> rates = {20000, 50000, 100000};
  std::string compression = "zstd", out_dir = "/tmp", vendor = "cyclonedds";
  double seconds = 5;
  int count_expect = 1, count_timeout_ms = 60000;
  cs::cli::App app("logger_bench", "logger_bench — the recorder's sustained rate beside a plain counting subscriber");
  app.add_option("--rates", rates, "publish rates to run, msg/s (default 20000,50000,100000)")->type_name("R,...")->delimiter(',');
  app.add_option("--seconds", seconds, "how long each rate runs (default 5)")->type_name("S")->check(cs::cli::positive());
  app.add_option("--compression", compression, "the recorder's compression (default zstd)")
      ->type_name("C")
      ->check(cs::cli::one_of({"zstd", "lz4", "none"}));
  app.add_option("--out", out_dir, "where the recordings go (removed after each rate; default /tmp)")->type_name("DIR");
  app.add_option("--vendor", vendor, "fastdds or cyclonedds (default cyclonedds)")
      ->type_name("V")
      ->check(cs::cli::one_of({"fastdds", "cyclonedds"}));
  app.add_option("--depth", g_depth, "the readers' keep-last depth")->type_name("N")->check(cs::cli::at_least(1));
  // The counting subscriber: this program run again by itself.
  auto* count = app.add_subcommand("count", "(internal) count samples until EXPECT arrived or TIMEOUT_MS passed");
  count->add_option("expect", count_expect, "how many samples to wait for")->type_name("EXPECT");
  count->add_option("timeout_ms", count_timeout_ms, "how long to wait")->type_name("TIMEOUT_MS");
  if (auto code = app.parse_command_line(argc, argv)) return *code;
  if (count->parsed()) return count_mode(count_expect, count_timeout_ms);
  const std::string partition = "bench-" + std::to_string(getpid());
  setenv("CHASSIS_DDS_DOMAIN", "230", 1);
  setenv("CHASSIS_DDS_PARTITION", partition.c_str(), 1);
  setenv("CHASSIS_DDS", vendor.c_str(), 1);
  const std::string self = cs::testing::bin("logger_bench");
  std::printf("| target msg/s | published | pub msg/s | recorded | recorder msg/s | counted | subscriber msg/s | loss rec/sub | ratio rec/sub | file |\n");
  std::printf("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const long rate : rates) {
    const long n_total = static_cast<long>(rate * seconds);
    const std::string file = out_dir + "/logger_bench_" + std::to_string(rate) + ".mcap";
    cs::testing::Process counter({self, "count", std::to_string(n_total), "120000"});
    cs::testing::Process rec({cs::testing::bin("logger"), "record", "-o", file, "--topics", kTopic, "--compression",
                              compression, "--quiet", "--reader-depth", "4096"});
    if (!counter.wait_for_output("ready", 20s) || !rec.wait_for_output("logger ready", 20s)) {
      std::fprintf(stderr, "start-up failed\n%s\n%s\n", counter.output().c_str(), rec.output().c_str());
      return exit_code::kFailure;
    }
    dds::Participant p(options("bench_pub"));
    dds::Writer<cs::msg::WheelState> w(p, kTopic, bench_qos());
    const auto until = std::chrono::steady_clock::now() + 20s;
    while (w.matched() < 2 && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(10ms);
    std::this_thread::sleep_for(1s);  // the readers' side of the match settles too
    const long sent = n_total;
    const double pub_s = cs::bench::publish_wheel_stream(w, rate, n_total);
    counter.wait(60s);
    std::this_thread::sleep_for(1s);
    rec.stop(30s);
    long counted = 0;
    long long c_first = 0, c_last = 0;
    const auto out = counter.output();
    const auto at = out.find("count ");
    if (at != std::string::npos) std::sscanf(out.c_str() + at, "count %ld %lld %lld", &counted, &c_first, &c_last);
    const auto rec_read = cs::bench::read_wheel_stream(file, n_total);
    if (rec_read.count == 0) std::fprintf(stderr, "%s\n", rec.output().c_str());
    const std::uint64_t recorded = rec_read.count, size = rec_read.file_bytes;
    const double rec_rate = rec_read.rate();
    const double sub_rate = counted > 1 ? static_cast<double>(counted - 1) / (static_cast<double>(c_last - c_first) * 1e-9) : 0;
    std::printf("| %ld | %ld | %.0f | %" PRIu64 " | %.0f | %ld | %.0f | %ld / %ld | %.3f | %.1f MiB |\n", rate, sent,
                static_cast<double>(sent) / pub_s, recorded, rec_rate, counted, sub_rate, sent - static_cast<long>(recorded),
                sent - counted, sub_rate > 0 ? rec_rate / sub_rate : 0.0, static_cast<double>(size) / 1048576.0);
    std::fflush(stdout);
    std::remove(file.c_str());
  }
  return exit_code::kOk;
}
