// rt_loop_bench: chassis::rt::PeriodicLoop measured the way cyclictest
// measures itself — an empty body on an absolute-deadline loop, wake-up
// latency = actual wake - deadline — and reported in cyclictest's format
// (`-h` histogram and `# Min/Avg/Max Latencies` lines) so that one parser and
// one percentile rule serve both (see rt_vs_cyclictest.sh).
//
//   rt_loop_bench --period-us 1000 --duration-s 60 --priority 80 [--cpu N]
//                 [--histogram] [--no-dma-latency]
#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <thread>

#include "chassis/cli/cli.hpp"
#include "chassis/core/exit_code.hpp"
#include "chassis/rt/periodic_loop.hpp"

namespace {

using chassis::rt::CycleContext;
using chassis::rt::Distribution;
using chassis::rt::kHistogramBins;
using chassis::rt::LoopOptions;
using chassis::rt::PeriodicLoop;

struct Arguments {
  long period_us = 1000;
  long duration_s = 60;
  int priority = 80;
  int cpu = -1;
  bool histogram = false;
  bool dma_latency = true;
};

// An integer option within [lo, hi].
CLI::Option* integer(CLI::Option* o, long lo, long hi) {
  return o->check(chassis::cli::in_range(static_cast<double>(lo), static_cast<double>(hi)));
}

// The command line, or the exit code to return at once (--help, a usage error).
std::optional<int> parse(int argc, char** argv, Arguments& a) {
  chassis::cli::App app("rt_loop_bench", "rt_loop_bench — the RT loop's wake-up latency, measured as cyclictest does");
  integer(app.add_option("--period-us", a.period_us, "loop period in microseconds (default 1000)")->type_name("N"), 1,
          10'000'000);
  integer(app.add_option("--duration-s", a.duration_s, "run time in seconds; cycles = duration / period (default 60)")
              ->type_name("N"),
          1, 86'400);
  integer(app.add_option("--priority", a.priority, "SCHED_FIFO priority, 0 = normal scheduling (default 80)")
              ->type_name("0..99"),
          0, 99);
  integer(app.add_option("--cpu", a.cpu, "pin the loop thread to this cpu (default: not pinned)")->type_name("N"), 0, 1023);
  app.add_flag("--histogram", a.histogram, "print the 1 us latency histogram, as cyclictest -h 2000 does");
  bool no_dma = false;
  app.add_flag("--no-dma-latency", no_dma, "do not hold /dev/cpu_dma_latency at 0 us (cyclictest --laptop)");
  if (auto code = app.parse_command_line(argc, argv)) return code;
  a.dma_latency = !no_dma;
  return std::nullopt;
}

// What cyclictest does by default: a PM QoS request that keeps the CPUs out
// of deep idle states while the file is held open. Without it the two tools
// would not measure the same machine.
int hold_dma_latency_zero() {
  const int fd = open("/dev/cpu_dma_latency", O_RDWR);
  if (fd < 0) {
    std::printf("# /dev/cpu_dma_latency not available (%s): idle states unrestricted\n", std::strerror(errno));
    return -1;
  }
  const std::int32_t zero = 0;
  if (write(fd, &zero, sizeof zero) != static_cast<ssize_t>(sizeof zero)) {
    std::printf("# /dev/cpu_dma_latency not set (%s)\n", std::strerror(errno));
    close(fd);
    return -1;
  }
  std::printf("# /dev/cpu_dma_latency set to 0us\n");
  return fd;
}

std::atomic<bool> g_interrupted{false};

void on_signal(int) { g_interrupted.store(true); }

long us(std::int64_t ns) { return static_cast<long>(ns / 1000); }

void print_histogram(const Distribution& d) {
  std::printf("# Histogram\n");
  for (std::size_t i = 0; i < kHistogramBins; ++i) {
    std::printf("%06zu %06llu\n", i, static_cast<unsigned long long>(d.bins[i]));
  }
}

}  // namespace

int main(int argc, char** argv) {
  Arguments args;
  if (auto code = parse(argc, argv, args)) return *code;
  const std::uint64_t cycles =
      static_cast<std::uint64_t>(args.duration_s) * 1'000'000ULL / static_cast<std::uint64_t>(args.period_us);

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const int dma_fd = args.dma_latency ? hold_dma_latency_zero() : -1;

  LoopOptions options;
  options.name = "rt_loop_bench";
  options.period_ns = args.period_us * 1000;
  options.priority = args.priority;
  if (args.cpu >= 0) {
    options.cpus = {args.cpu};
  }
  options.lock_memory = true;  // cyclictest -m
  options.stack_prefault_bytes = 64 * 1024;
  options.heap_reserve_bytes = 1 << 20;

  try {
    PeriodicLoop loop(options);
    loop.start([&loop, cycles](const CycleContext& c) {
      if (c.cycle + 1 >= cycles) {
        loop.request_stop();
      }
    });
    while (loop.running()) {
      if (g_interrupted.load()) {
        loop.request_stop();
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    loop.stop();
    const auto s = loop.snapshot();
    const auto& lat = s.wake_latency;
    const auto overflows = lat.bins[kHistogramBins];

    std::printf("# rt_loop_bench: period %ld us, %llu cycles, %s, cpu %s, memory %s\n", args.period_us,
                static_cast<unsigned long long>(s.cycles),
                s.realtime ? ("SCHED_FIFO " + std::to_string(s.priority)).c_str() : "SCHED_OTHER",
                args.cpu >= 0 ? std::to_string(args.cpu).c_str() : "any", s.memory_locked ? "locked" : "not locked");
    if (args.histogram) {
      print_histogram(lat);
    }
    std::printf("# Total: %09llu\n", static_cast<unsigned long long>(lat.count - overflows));
    std::printf("# Min Latencies: %05ld\n", us(lat.min_ns));
    std::printf("# Avg Latencies: %08.3f\n", lat.mean_ns() / 1000.0);
    std::printf("# Max Latencies: %05ld\n", us(lat.max_ns));
    std::printf("# Histogram Overflows: %05llu\n", static_cast<unsigned long long>(overflows));
    std::printf("# Overruns: %llu\n", static_cast<unsigned long long>(s.overruns));
    std::printf("# Skipped periods: %llu\n", static_cast<unsigned long long>(s.skipped_periods));
    std::printf(
        "latency us: min %ld  avg %.1f  p50 %ld  p99 %ld  max %ld   overruns %llu   compute us: p50 %ld  p99 %ld  max "
        "%ld\n",
        us(lat.min_ns), lat.mean_ns() / 1000.0, us(lat.p50_ns()), us(lat.p99_ns()), us(lat.max_ns),
        static_cast<unsigned long long>(s.overruns), us(s.compute.p50_ns()), us(s.compute.p99_ns()),
        us(s.compute.max_ns));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rt_loop_bench: %s\n", e.what());
    return chassis::exit_code::kFailure;
  }
  if (dma_fd >= 0) {
    close(dma_fd);
  }
  return g_interrupted.load() ? chassis::exit_code::kInterrupted : chassis::exit_code::kOk;
}
