// dds_latency: round-trip latency of a WheelState through chassis::dds, one
// sample in flight at a time, the way `ddsperf ping` / `ddsperf pong` measure
// Cyclone DDS on its own (tests/bench/dds_latency.sh runs both side by side).
//
//   dds_latency pong --vendor V [--qos Q] [--cpu K] [--timeout-ms T]
//       echoes every WheelState of bench/latency/ping on bench/latency/pong,
//       from its reader callback, unchanged (Writer::write_unstamped). Exits on
//       SIGTERM/SIGINT, when the ping that was matched goes away, or after T.
//   dds_latency ping --vendor V [--qos Q] [--samples N] [--warmup W] [--rate-hz R] [--cpu K] [--timeout-ms T]
//       sends a ping until the first pong comes back (so both directions are
//       matched end to end, which "matched" on one side does not promise across
//       vendors), then W + N round trips. Each pong's callback takes the time
//       and writes the next ping: nothing polls or sleeps in the measured path.
//       With --rate-hz the main thread sends a ping every 1/R s instead (if
//       the previous pong is back), like `ddsperf ping RHz`: the latency of a
//       periodic stream rather than of back-to-back round trips.
//       Prints one line (microseconds; late = periods skipped because the
//       previous pong was not back yet):
//         rtt_us count=N min=.. p50=.. p90=.. p99=.. max=.. mean=.. vendor=V rate_hz=R late=L
//   dds_latency size
//       prints the serialized size of the ping sample without its 4-byte
//       encapsulation header: the `size` to give `ddsperf ping` for the same
//       bytes on the wire per sample.
//
// QoS (--qos, the same on both sides): `reliable` (default), Qos::setpoint()
// (reliable, volatile, keep-last 8) on both topics — the profile of the
// command path; ddsperf's ping/pong is reliable keep-last 1, and with one
// sample in flight the depth never comes into play. `best-effort`,
// Qos::state() (best-effort keep-last 1) — the profile WheelState itself
// travels with in the stack; compare with `ddsperf -u`. A ping lost on
// best-effort ends the run as a stall (exit 2): none is expected on loopback.
// Domain and partition come from CHASSIS_DDS_DOMAIN / CHASSIS_DDS_PARTITION.
// Exit codes: 0 measured, 2 timed out (no pong, or a stall of one second),
// 64 bad arguments, 70 DDS error.
#include <sched.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "chassis/cli/cli.hpp"
#include "chassis/core/clock.hpp"
#include "chassis/core/exit_code.hpp"
#include "chassis/dds/dds.hpp"

namespace dds = chassis::dds;
namespace msg = chassis::msg;
namespace clk = chassis::clock;
namespace cli = chassis::cli;
namespace exit_code = chassis::exit_code;

namespace {

constexpr const char* kPingTopic = "bench/latency/ping";
constexpr const char* kPongTopic = "bench/latency/pong";
// The ping participant's name is stamped into every sample's header.source,
// so it fixes the sample size; `size` mode uses the same one.
constexpr const char* kPingName = "dds_latency_ping";
constexpr const char* kPongName = "dds_latency_pong";


struct Args {
  std::string mode;
  dds::Vendor vendor = dds::Vendor::CycloneDds;
  std::int64_t samples = 10000;
  std::int64_t warmup = 1000;
  std::int64_t rate_hz = 0;  // 0: the next ping as soon as the pong is back
  std::optional<int> cpu;
  std::int64_t timeout_ms = 60000;
  dds::Qos qos = dds::Qos::setpoint();
};

// The command line, or the exit code to return at once (--help, a usage error).
std::variant<Args, int> parse(int argc, char** argv) {
  Args a;
  std::string vendor = "cyclonedds", qos = "reliable";
  std::optional<std::int64_t> timeout_ms;
  int cpu = -1;
  cli::App app("dds_latency", "dds_latency — DDS round trips, ping against pong, as ddsperf measures them",
               "size prints the ping sample's serialized size (for ddsperf's -s).");
  app.add_option("mode", a.mode, "ping, pong or size")->type_name("MODE")->required()->check(cli::one_of({"ping", "pong", "size"}));
  app.add_option("--vendor", vendor, "fastdds or cyclonedds")->type_name("V")->check(cli::one_of({"fastdds", "cyclonedds"}));
  app.add_option("--qos", qos, "reliable (the setpoint profile) or best-effort (the state profile)")
      ->type_name("Q")
      ->check(cli::one_of({"reliable", "best-effort"}));
  app.add_option("--samples", a.samples, "timed round trips (default 10000)")->type_name("N")->check(cli::at_least(1));
  app.add_option("--warmup", a.warmup, "round trips before timing (default 1000)")->type_name("N")->check(cli::at_least(0));
  app.add_option("--rate-hz", a.rate_hz, "paced pings per second (default: the next as soon as the pong is back)")
      ->type_name("R")
      ->check(cli::at_least(1));
  app.add_option("--cpu", cpu, "pin every thread to CPU K")->type_name("K")->check(cli::at_least(0));
  app.add_option("--timeout-ms", timeout_ms, "give up after T (default 60000; pong 120000)")->type_name("T")->check(cli::at_least(1));
  if (auto code = app.parse_command_line(argc, argv)) return *code;
  a.vendor = *dds::parse_vendor(vendor);
  a.qos = qos == "reliable" ? dds::Qos::setpoint() : dds::Qos::state();
  a.timeout_ms = timeout_ms.value_or(a.mode == "pong" ? 120000 : 60000);
  if (cpu >= 0) a.cpu = cpu;
  return a;
}

// Pins the calling thread, and so every thread the vendor starts after it.
void pin_to_cpu(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  if (sched_setaffinity(0, sizeof set, &set) != 0) {
    std::fprintf(stderr, "dds_latency: --cpu %d: %s (this machine has %ld CPUs)\n", cpu, std::strerror(errno),
                 sysconf(_SC_NPROCESSORS_ONLN));
    std::exit(exit_code::kUsage);
  }
}

// SIGTERM/SIGINT end a run, SIGUSR1 is the "finished" wake-up from a listener
// thread. Blocked here, before any vendor thread exists, so every thread
// inherits the mask and only sigtimedwait() in main ever receives them.
sigset_t wait_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGUSR1);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  return set;
}

// Waits up to `ns` for one of the blocked signals; 0 on timeout.
int wait_signal(const sigset_t& set, std::int64_t ns) {
  timespec t = clk::to_timespec(std::max<std::int64_t>(ns, 0));
  while (true) {
    const int sig = sigtimedwait(&set, nullptr, &t);
    if (sig >= 0) return sig;
    if (errno == EAGAIN) return 0;
    if (errno != EINTR) return 0;
  }
}

dds::Participant make_participant(const Args& a, const char* name) {
  auto o = dds::ParticipantOptions::from_environment(name);
  o.vendor = a.vendor;
  return dds::Participant(o);
}

// A WheelState as the gateway publishes it: every field set.
msg::WheelState ping_sample() {
  msg::WheelState s{};
  for (std::size_t i = 0; i < 4; ++i) {
    s.speed_radps[i] = 10.5 + static_cast<double>(i);
    s.position_rad[i] = 1234.25 * static_cast<double>(i + 1);
    s.current_a[i] = 42.5F;
    s.temperature_c[i] = 38.0F;
    s.status[i] = 0x0101;
    s.fault_code[i] = 0;
  }
  return s;
}

int run_size() {
  msg::WheelState s = ping_sample();
  s.header.stamp_ns = clk::wall_ns();
  s.header.seq = 1;
  s.header.source = kPingName;
  std::printf("%zu\n", dds::serialize(s).size() - 4);
  return exit_code::kOk;
}

int run_pong(const Args& a) {
  const sigset_t sigs = wait_signals();
  auto p = make_participant(a, kPongName);
  dds::Writer<msg::WheelState> echo(p, kPongTopic, a.qos);
  std::atomic<std::int64_t> echoed{0};
  std::atomic<bool> failed{false};
  dds::ReaderEvents ev;
  std::atomic<bool> was_matched{false};
  ev.matched = [&](const dds::MatchedStatus& s) {
    if (s.current > 0) was_matched = true;
    // The ping went away: nothing left to answer.
    if (s.current == 0 && was_matched) kill(getpid(), SIGTERM);
  };
  // The callback is the only writer: the vendor delivers one sample at a time.
  dds::Reader<msg::WheelState> in(
      p, kPingTopic, a.qos,
      [&](const msg::WheelState& m, const dds::SampleInfo&) {
        if (echo.write_unstamped(m)) {
          echoed.fetch_add(1, std::memory_order_relaxed);
        } else {
          failed.store(true, std::memory_order_relaxed);
        }
      },
      ev);
  std::printf("pong ready vendor=%s qos=\"%s\"\n", std::string(dds::to_string(a.vendor)).c_str(),
              dds::to_string(a.qos).c_str());
  std::fflush(stdout);
  const int sig = wait_signal(sigs, a.timeout_ms * 1'000'000);
  std::printf("pong echoed=%lld%s%s\n", static_cast<long long>(echoed.load()),
              failed.load() ? " (some writes refused)" : "", sig == 0 ? " (timeout)" : "");
  std::fflush(stdout);
  return failed.load() ? exit_code::kSoftware : exit_code::kOk;
}

class Pinger {
 public:
  Pinger(const Args& a, dds::Participant& p)
      : total_(a.warmup + a.samples),
        warmup_(a.warmup),
        paced_(a.rate_hz > 0),
        writer_(p, kPingTopic, a.qos),
        reader_(p, kPongTopic, a.qos, [this](const msg::WheelState& m, const dds::SampleInfo&) { on_pong(m); }) {
    rtt_ns_.reserve(static_cast<std::size_t>(a.samples));
    sample_ = ping_sample();
  }

  // Before the measurement: one ping from the main thread; a pong for any of
  // them says the whole loop is matched.
  void handshake_ping() { send(); }
  [[nodiscard]] bool got_pong() const { return got_pong_.load(); }

  void start() {
    measuring_.store(true);
    send();
  }
  // Paced mode: the next ping, unless the last one is still out.
  bool send_if_idle() {
    if (received_.load(std::memory_order_acquire) != static_cast<std::int64_t>(measured_sent_)) return false;
    ++measured_sent_;
    send();
    return true;
  }
  [[nodiscard]] std::int64_t done_count() const { return received_.load(std::memory_order_relaxed); }
  [[nodiscard]] bool finished() const { return received_.load() >= total_; }
  [[nodiscard]] bool write_failed() const { return write_failed_.load(); }
  // Only after finished(): the callback no longer touches it.
  std::vector<std::int64_t>& rtt_ns() { return rtt_ns_; }

 private:
  void send() {
    // The first measured ping (main thread) can still be returning from its
    // write when its pong's callback sends the next one.
    std::lock_guard lock(write_mutex_);
    t_send_ns_.store(clk::monotonic_ns(), std::memory_order_relaxed);
    expected_seq_.store(++sent_, std::memory_order_release);  // Writer::write numbers 1, 2, ...
    if (!writer_.write(sample_)) write_failed_.store(true);
  }

  void on_pong(const msg::WheelState& m) {
    const std::int64_t now = clk::monotonic_ns();
    got_pong_.store(true);
    if (!measuring_.load(std::memory_order_relaxed)) return;
    // A late echo of a handshake ping, or of nothing we wait for.
    if (m.header.seq != expected_seq_.load(std::memory_order_acquire)) return;
    const std::int64_t rtt = now - t_send_ns_.load(std::memory_order_relaxed);
    const std::int64_t n = received_.load(std::memory_order_relaxed) + 1;
    if (n > warmup_) rtt_ns_.push_back(rtt);  // reserved: never reallocates
    if (n < total_) {
      received_.store(n, std::memory_order_release);
      if (!paced_) send();
    } else {
      received_.store(n, std::memory_order_release);
      kill(getpid(), SIGUSR1);
    }
  }

  const std::int64_t total_;
  const std::int64_t warmup_;
  const bool paced_;
  std::uint64_t measured_sent_ = 1;  // main thread only: start() sent the first
  dds::Writer<msg::WheelState> writer_;
  msg::WheelState sample_{};
  std::mutex write_mutex_;
  std::uint64_t sent_ = 0;
  std::atomic<std::int64_t> t_send_ns_{0};
  std::atomic<std::uint64_t> expected_seq_{0};
  std::atomic<bool> got_pong_{false};
  std::atomic<bool> measuring_{false};
  std::atomic<bool> write_failed_{false};
  std::atomic<std::int64_t> received_{0};
  std::vector<std::int64_t> rtt_ns_;
  // Last: destroyed first, so no callback runs into the members above.
  dds::Reader<msg::WheelState> reader_;
};

// Nearest-rank percentile of sorted values.
std::int64_t percentile(const std::vector<std::int64_t>& sorted, double p) {
  const auto n = static_cast<double>(sorted.size());
  auto rank = static_cast<std::size_t>(std::max(1.0, std::ceil(p * n)));
  return sorted[std::min(rank, sorted.size()) - 1];
}

int run_ping(const Args& a) {
  const sigset_t sigs = wait_signals();
  auto p = make_participant(a, kPingName);
  Pinger pinger(a, p);
  const std::int64_t deadline = clk::monotonic_ns() + a.timeout_ms * 1'000'000;
  auto remaining_ms = [&] { return (deadline - clk::monotonic_ns()) / 1'000'000; };

  while (!pinger.got_pong()) {
    if (remaining_ms() <= 0) {
      std::fprintf(stderr, "dds_latency ping: no pong within %lld ms (is `dds_latency pong` running on domain %u?)\n",
                   static_cast<long long>(a.timeout_ms), p.options().domain_id);
      return exit_code::kFailure;
    }
    pinger.handshake_ping();
    const int sig = wait_signal(sigs, 20'000'000);
    if (sig == SIGTERM || sig == SIGINT) return exit_code::kFailure;
  }

  pinger.start();
  // Paced: wake every period to send; free-running: once a second to check.
  const std::int64_t period_ns = a.rate_hz > 0 ? 1'000'000'000 / a.rate_hz : 1'000'000'000;
  std::int64_t next_tick = clk::monotonic_ns() + period_ns;
  std::int64_t last_check = clk::monotonic_ns();
  std::int64_t last = -1;
  std::int64_t late = 0;
  while (!pinger.finished()) {
    const int sig = wait_signal(sigs, next_tick - clk::monotonic_ns());
    if (sig == SIGTERM || sig == SIGINT) return exit_code::kFailure;
    if (sig == SIGUSR1 || pinger.finished()) break;
    if (sig != 0) continue;
    next_tick += period_ns;
    // Woken late (a busy machine): resume the period from now instead of
    // sending a burst of catch-up pings.
    if (const std::int64_t now = clk::monotonic_ns(); next_tick < now) next_tick = now + period_ns;
    if (a.rate_hz > 0 && !pinger.send_if_idle()) ++late;
    if (clk::monotonic_ns() - last_check < 1'000'000'000 && remaining_ms() > 0) continue;
    last_check = clk::monotonic_ns();
    const std::int64_t now_count = pinger.done_count();
    if (now_count == last || remaining_ms() <= 0) {
      std::fprintf(stderr, "dds_latency ping: stalled after %lld of %lld round trips%s\n",
                   static_cast<long long>(now_count), static_cast<long long>(a.warmup + a.samples),
                   pinger.write_failed() ? " (a write was refused)" : " (a sample was lost)");
      return exit_code::kFailure;
    }
    last = now_count;
  }

  auto& rtt = pinger.rtt_ns();
  std::sort(rtt.begin(), rtt.end());
  double sum = 0;
  for (auto v : rtt) sum += static_cast<double>(v);
  auto us = [](std::int64_t ns) { return static_cast<double>(ns) / 1e3; };
  std::printf("rtt_us count=%zu min=%.2f p50=%.2f p90=%.2f p99=%.2f max=%.2f mean=%.2f vendor=%s rate_hz=%lld "
              "late=%lld\n",
              rtt.size(), us(rtt.front()), us(percentile(rtt, 0.50)), us(percentile(rtt, 0.90)),
              us(percentile(rtt, 0.99)), us(rtt.back()), sum / static_cast<double>(rtt.size()) / 1e3,
              std::string(dds::to_string(a.vendor)).c_str(), static_cast<long long>(a.rate_hz),
              static_cast<long long>(late));
  std::fflush(stdout);
  return exit_code::kOk;
}

}  // namespace

int main(int argc, char** argv) {
  const auto parsed = parse(argc, argv);
  if (const int* code = std::get_if<int>(&parsed)) return *code;
  const Args& a = std::get<Args>(parsed);
  if (a.cpu) pin_to_cpu(*a.cpu);
  try {
    if (a.mode == "size") return run_size();
    if (a.mode == "pong") return run_pong(a);
    return run_ping(a);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dds_latency: %s\n", e.what());
    return exit_code::kSoftware;
  }
}
