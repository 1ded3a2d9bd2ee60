// chassis::rt: the periodic loop's logic (absolute deadlines, overrun skip,
// stop, statistics, the fallback without RT permission) and the hand-off
// buffers. Nothing here asserts how tight the timing is — the machine is
// shared and noisy; latency figures come from tests/bench/rt_loop_bench.
#include <gtest/gtest.h>
#include <linux/capability.h>
#include <malloc.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <alloca.h>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "chassis/core/clock.hpp"
#include "chassis/rt/periodic_loop.hpp"
#include "chassis/rt/spsc_ring.hpp"
#include "chassis/rt/triple_buffer.hpp"

namespace chassis::rt {
namespace {

using namespace std::chrono_literals;

constexpr std::int64_t kMs = 1'000'000;

// Waits (bounded) until `done()` holds; false on timeout.
template <class Predicate>
bool wait_until(Predicate done, std::chrono::milliseconds timeout = 10s) {
  const auto give_up = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > give_up) {
      return false;
    }
    std::this_thread::sleep_for(1ms);
  }
  return true;
}

std::uint64_t histogram_total(const Distribution& d) {
  return std::accumulate(d.bins.begin(), d.bins.end(), std::uint64_t{0});
}

// ThreadSanitizer (a separate, non-CI build used to check the lock-free code)
// replaces malloc, ignoring mallopt, and turns mlockall into a no-op that
// succeeds; the tests that look at those two skip there.
#if defined(__SANITIZE_THREAD__)
constexpr bool kUnderThreadSanitizer = true;
#else
constexpr bool kUnderThreadSanitizer = false;
#endif

// ---------------------------------------------------------------- options ---

TEST(PeriodicLoopOptions, RejectsMissingOrBadValues) {
  EXPECT_THROW(PeriodicLoop({.name = "", .period_ns = kMs}), std::invalid_argument);
  EXPECT_THROW(PeriodicLoop({.name = "t", .period_ns = 0}), std::invalid_argument);
  EXPECT_THROW(PeriodicLoop({.name = "t", .period_ns = -5}), std::invalid_argument);
  EXPECT_THROW(PeriodicLoop({.name = "t", .period_ns = kMs, .priority = 100}), std::invalid_argument);
  EXPECT_THROW(PeriodicLoop({.name = "t", .period_ns = kMs, .priority = -1}), std::invalid_argument);
  EXPECT_THROW(PeriodicLoop({.name = "t", .period_ns = kMs, .cpus = {-1}}), std::invalid_argument);
  try {
    PeriodicLoop loop({.name = "ctl", .period_ns = kMs, .priority = 120});
    FAIL() << "priority 120 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("priority"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("120"), std::string::npos) << e.what();
  }
}

TEST(PeriodicLoopOptions, CpuThisProcessCannotUseIsRejectedAtStart) {
  PeriodicLoop loop({.name = "badcpu", .period_ns = kMs, .cpus = {CPU_SETSIZE - 1}});
  try {
    loop.start([](const CycleContext&) {});
    FAIL() << "a loop pinned to cpu " << CPU_SETSIZE - 1 << " started";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cpus"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(loop.running());
}

// ------------------------------------------------------------------- loop ---

TEST(PeriodicLoop, RunsCyclesAndNeverFasterThanItsPeriod) {
  constexpr std::int64_t period = 2 * kMs;
  std::atomic<std::uint64_t> calls{0};
  std::atomic<bool> indices_contiguous{true};
  PeriodicLoop loop({.name = "count", .period_ns = period});
  const auto started = clock::monotonic_ns();
  loop.start([&](const CycleContext& c) {
    if (c.cycle != calls.load(std::memory_order_relaxed)) {
      indices_contiguous = false;
    }
    calls.fetch_add(1, std::memory_order_relaxed);
  });
  EXPECT_TRUE(loop.running());
  ASSERT_TRUE(wait_until([&] { return calls.load() >= 50; })) << "only " << calls.load() << " cycles in 10 s";
  loop.stop();
  const auto elapsed = clock::monotonic_ns() - started;
  const auto s = loop.snapshot();

  EXPECT_FALSE(loop.running());
  EXPECT_TRUE(indices_contiguous);
  EXPECT_EQ(s.cycles, calls.load());
  EXPECT_EQ(s.period_ns, period);
  // Deadlines are a fixed grid, so however the machine behaves no more ticks
  // can have passed than whole periods since start.
  EXPECT_LE(s.cycles + s.skipped_periods, static_cast<std::uint64_t>(elapsed / period) + 1);
}

TEST(PeriodicLoop, DeadlinesAreAbsoluteAndDoNotDrift) {
  constexpr std::int64_t period = 1 * kMs;
  constexpr std::size_t kCycles = 200;
  std::vector<CycleContext> seen(kCycles);  // allocated before the loop runs
  std::atomic<std::size_t> n{0};
  PeriodicLoop loop({.name = "grid", .period_ns = period});
  loop.start([&](const CycleContext& c) {
    const auto i = n.load(std::memory_order_relaxed);
    if (i < kCycles) {
      seen[i] = c;
      n.store(i + 1, std::memory_order_release);
    }
  });
  ASSERT_TRUE(wait_until([&] { return n.load(std::memory_order_acquire) == kCycles; }));
  loop.stop();
  const auto s = loop.snapshot();
  ASSERT_GT(s.epoch_ns, 0);

  for (std::size_t i = 0; i < kCycles; ++i) {
    SCOPED_TRACE("cycle " + std::to_string(i));
    EXPECT_EQ(seen[i].cycle, i);
    EXPECT_EQ(seen[i].deadline_ns, s.epoch_ns + static_cast<std::int64_t>(seen[i].tick) * period);
    EXPECT_GE(seen[i].wake_ns, seen[i].deadline_ns);
    if (i > 0) {
      EXPECT_GT(seen[i].tick, seen[i - 1].tick);
    }
  }
  // The grid starts one period after the epoch, and after K cycles the last
  // deadline is exactly K periods after it — plus whole periods for any
  // deadlines an overrun on this noisy machine made the loop skip.
  EXPECT_EQ(seen.front().tick, 1U);
  const auto& last = seen.back();
  const std::uint64_t skipped_in_range = last.tick - kCycles;
  EXPECT_LE(skipped_in_range, s.skipped_periods);
  EXPECT_EQ(last.deadline_ns, s.epoch_ns + static_cast<std::int64_t>(kCycles + skipped_in_range) * period);
  if (s.overruns == 0) {
    EXPECT_EQ(last.deadline_ns, s.epoch_ns + static_cast<std::int64_t>(kCycles) * period);
  }
}

TEST(PeriodicLoop, OverrunIsCountedAndSkipsToTheNextFutureDeadline) {
  constexpr std::int64_t period = 2 * kMs;
  constexpr std::uint64_t kSlowCycle = 5;
  std::vector<CycleContext> seen(20);
  std::atomic<std::size_t> n{0};
  std::int64_t slow_end_ns = 0;
  PeriodicLoop loop({.name = "overrun", .period_ns = period});
  loop.start([&](const CycleContext& c) {
    const auto i = n.load(std::memory_order_relaxed);
    if (i >= seen.size()) {
      return;
    }
    seen[i] = c;
    if (c.cycle == kSlowCycle) {
      // 2.5 periods of work: ends past the next two deadlines.
      std::this_thread::sleep_for(std::chrono::nanoseconds(period * 5 / 2));
      slow_end_ns = clock::monotonic_ns();
    }
    n.store(i + 1, std::memory_order_release);
  });
  ASSERT_TRUE(wait_until([&] { return n.load(std::memory_order_acquire) == seen.size(); }));
  loop.stop();
  const auto s = loop.snapshot();

  const auto& slow = seen[kSlowCycle];
  const auto& after = seen[kSlowCycle + 1];
  EXPECT_GE(s.overruns, 1U);
  EXPECT_GE(s.skipped_periods, 2U);
  // The missed deadlines are dropped, not run back to back ...
  EXPECT_GE(after.tick, slow.tick + 3);
  EXPECT_GT(after.deadline_ns, slow_end_ns);
  // ... and each one dropped is counted (how many depends on when the loop
  // read the clock after the body, which a preemption can delay).
  EXPECT_GE(s.skipped_periods, after.tick - slow.tick - 1);
  EXPECT_EQ(after.deadline_ns, s.epoch_ns + static_cast<std::int64_t>(after.tick) * period);
  // The body's 5 ms is beyond nothing: 1 µs bins to 2 ms, the rest overflows.
  EXPECT_GE(s.compute.bins[kHistogramBins], 1U);
  EXPECT_GE(s.compute.max_ns, period * 5 / 2);
  // Every tick is either a cycle or a skipped period.
  EXPECT_GE(seen.back().tick - seen.size(), 2U);
  EXPECT_LE(seen.back().tick - seen.size(), s.skipped_periods);
}

TEST(PeriodicLoop, StopReturnsPromptlyAndIsIdempotent) {
  PeriodicLoop loop({.name = "stop", .period_ns = 5 * kMs});
  std::atomic<int> calls{0};
  loop.start([&](const CycleContext&) { ++calls; });
  ASSERT_TRUE(wait_until([&] { return calls.load() >= 3; }));
  const auto before = std::chrono::steady_clock::now();
  loop.stop();
  // One period is the most a stop can wait; 2 s would mean it hangs.
  EXPECT_LT(std::chrono::steady_clock::now() - before, 2s);
  EXPECT_FALSE(loop.running());
  const int after_stop = calls.load();
  std::this_thread::sleep_for(20ms);
  EXPECT_EQ(calls.load(), after_stop) << "the body ran after stop() returned";
  loop.stop();  // again: nothing to do
}

TEST(PeriodicLoop, StopBeforeStartAndDestructorWhileRunningAreSafe) {
  {
    PeriodicLoop never({.name = "never", .period_ns = kMs});
    never.stop();
  }
  std::atomic<int> calls{0};
  {
    PeriodicLoop loop({.name = "dtor", .period_ns = kMs});
    loop.start([&](const CycleContext&) { ++calls; });
    ASSERT_TRUE(wait_until([&] { return calls.load() >= 2; }));
  }
  const int after = calls.load();
  std::this_thread::sleep_for(10ms);
  EXPECT_EQ(calls.load(), after);
}

TEST(PeriodicLoop, BodyCanEndTheLoopItself) {
  PeriodicLoop loop({.name = "self", .period_ns = kMs});
  std::atomic<std::uint64_t> last{0};
  loop.start([&](const CycleContext& c) {
    last = c.cycle;
    if (c.cycle == 9) {
      loop.request_stop();
    }
  });
  ASSERT_TRUE(wait_until([&] { return !loop.running(); }));
  EXPECT_EQ(last.load(), 9U);
  EXPECT_EQ(loop.snapshot().cycles, 10U);
  loop.stop();
}

TEST(PeriodicLoop, StartWhileStartedIsALogicErrorAndRestartWorks) {
  PeriodicLoop loop({.name = "restart", .period_ns = kMs});
  std::atomic<int> calls{0};
  loop.start([&](const CycleContext&) { ++calls; });
  EXPECT_THROW(loop.start([](const CycleContext&) {}), std::logic_error);
  loop.stop();

  std::atomic<std::uint64_t> first_cycle{99};
  loop.start([&](const CycleContext& c) {
    if (first_cycle.load() == 99) {
      first_cycle = c.cycle;
    }
  });
  ASSERT_TRUE(wait_until([&] { return loop.snapshot().cycles >= 3; }));
  loop.stop();
  EXPECT_EQ(first_cycle.load(), 0U) << "a restarted loop counts from 0 again";
}

TEST(PeriodicLoop, ExceptionFromTheBodyEndsTheLoopAndReachesStop) {
  PeriodicLoop loop({.name = "throws", .period_ns = kMs});
  loop.start([](const CycleContext& c) {
    if (c.cycle == 3) {
      throw std::runtime_error("wheel 2 encoder lost");
    }
  });
  ASSERT_TRUE(wait_until([&] { return !loop.running(); }));
  EXPECT_EQ(loop.snapshot().cycles, 3U);
  try {
    loop.stop();
    FAIL() << "stop() swallowed the body's exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "wheel 2 encoder lost");
  }
  loop.stop();  // reported once
}

TEST(PeriodicLoop, BodyHeldByReferenceIsNotCopied) {
  struct Counter {
    int calls = 0;
    void operator()(const CycleContext&) { ++calls; }
  } counter;
  PeriodicLoop loop({.name = "ref", .period_ns = kMs});
  loop.start(std::ref(counter));
  ASSERT_TRUE(wait_until([&] { return loop.snapshot().cycles >= 5; }));
  loop.stop();
  EXPECT_EQ(static_cast<std::uint64_t>(counter.calls), loop.snapshot().cycles);
}

TEST(PeriodicLoop, PinnedLoopRunsOnItsCpu) {
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  ASSERT_EQ(sched_getaffinity(0, sizeof allowed, &allowed), 0);
  int target = -1;
  for (int cpu = CPU_SETSIZE - 1; cpu >= 0 && target < 0; --cpu) {
    if (CPU_ISSET(cpu, &allowed)) {
      target = cpu;
    }
  }
  ASSERT_GE(target, 0);
  std::atomic<int> elsewhere{0};
  PeriodicLoop loop({.name = "pinned", .period_ns = kMs, .cpus = {target}});
  loop.start([&](const CycleContext&) {
    if (sched_getcpu() != target) {
      ++elsewhere;
    }
  });
  ASSERT_TRUE(wait_until([&] { return loop.snapshot().cycles >= 20; }));
  loop.stop();
  EXPECT_EQ(elsewhere.load(), 0);
}

// ------------------------------------------------------------- statistics ---

TEST(LoopStatistics, SnapshotsTakenWhileRunningAreConsistent) {
  PeriodicLoop loop({.name = "stats", .period_ns = 200'000});
  loop.start([](const CycleContext&) {});
  std::uint64_t previous = 0;
  int checked = 0;
  const auto until = std::chrono::steady_clock::now() + 300ms;
  while (std::chrono::steady_clock::now() < until) {
    const auto s = loop.snapshot();
    ASSERT_EQ(histogram_total(s.wake_latency), s.cycles);
    ASSERT_EQ(histogram_total(s.compute), s.cycles);
    ASSERT_EQ(s.wake_latency.count, s.cycles);
    ASSERT_GE(s.cycles, previous);
    if (s.cycles > 0) {
      ASSERT_LE(s.wake_latency.min_ns, s.wake_latency.max_ns);
      ASSERT_LE(static_cast<double>(s.wake_latency.min_ns), s.wake_latency.mean_ns());
      ASSERT_LE(s.wake_latency.mean_ns(), static_cast<double>(s.wake_latency.max_ns));
      ASSERT_LE(s.wake_latency.p50_ns(), s.wake_latency.p99_ns());
      ASSERT_LE(s.wake_latency.p99_ns(), s.wake_latency.max_ns);
      // A percentile is its bin's lower edge; the last bin (>= 2 ms) is open-ended,
      // so a p50 there bounds nothing (a stalled machine's first cycles land in it).
      if (s.wake_latency.p50_ns() < static_cast<std::int64_t>(kHistogramBins) * kHistogramBinNs) {
        ASSERT_GE(s.wake_latency.p50_ns() + kHistogramBinNs, s.wake_latency.min_ns);
      }
    }
    previous = s.cycles;
    ++checked;
  }
  loop.stop();
  EXPECT_GT(previous, 0U);
  EXPECT_GT(checked, 10);
}

TEST(LoopStatistics, ResetIsCarriedOutByTheLoop) {
  PeriodicLoop loop({.name = "reset", .period_ns = kMs});
  loop.start([](const CycleContext&) {});
  ASSERT_TRUE(wait_until([&] { return loop.snapshot().cycles >= 30; }));
  const auto before = loop.snapshot().cycles;
  loop.request_reset();
  ASSERT_TRUE(wait_until([&] { return loop.snapshot().cycles < before; })) << "the reset was never carried out";
  loop.stop();
  const auto s = loop.snapshot();
  EXPECT_EQ(histogram_total(s.wake_latency), s.cycles);
  EXPECT_EQ(histogram_total(s.compute), s.cycles);
  EXPECT_EQ(s.wake_latency.count, s.cycles);
}

TEST(LoopStatistics, PercentilesAreReadFromTheHistogram) {
  Distribution d;
  // 90 samples at 3 µs, 9 at 50 µs, 1 at 3 ms (overflow).
  d.bins[3] = 90;
  d.bins[50] = 9;
  d.bins[kHistogramBins] = 1;
  d.count = 100;
  EXPECT_EQ(d.p50_ns(), 3'000);
  EXPECT_EQ(d.percentile_ns(0.90), 3'000);
  EXPECT_EQ(d.percentile_ns(0.91), 50'000);
  EXPECT_EQ(d.p99_ns(), 50'000);
  EXPECT_EQ(d.percentile_ns(1.0), static_cast<std::int64_t>(kHistogramBins) * kHistogramBinNs);
  EXPECT_EQ(Distribution{}.p99_ns(), 0);
}

TEST(LoopStatistics, RecordFillsBinsCountersAndExtremes) {
  LoopStatistics stats;
  stats.record(1'500, 200, 0);      // bin 1
  stats.record(999, 10'000, 0);     // bin 0
  stats.record(2'500'000, 300, 3);  // overflow, an overrun that skipped 3
  LoopSnapshot s;
  stats.read(s);
  EXPECT_EQ(s.cycles, 3U);
  EXPECT_EQ(s.overruns, 1U);
  EXPECT_EQ(s.skipped_periods, 3U);
  EXPECT_EQ(s.wake_latency.bins[0], 1U);
  EXPECT_EQ(s.wake_latency.bins[1], 1U);
  EXPECT_EQ(s.wake_latency.bins[kHistogramBins], 1U);
  EXPECT_EQ(s.wake_latency.min_ns, 999);
  EXPECT_EQ(s.wake_latency.max_ns, 2'500'000);
  EXPECT_DOUBLE_EQ(s.wake_latency.mean_ns(), (1'500.0 + 999.0 + 2'500'000.0) / 3.0);
  EXPECT_EQ(s.compute.bins[10], 1U);
  EXPECT_EQ(s.compute.min_ns, 200);

  stats.request_reset();
  stats.read(s);
  EXPECT_EQ(s.cycles, 3U) << "a reset waits for the writer";
  stats.record(4'000, 4'000, 0);
  stats.read(s);
  EXPECT_EQ(s.cycles, 1U);
  EXPECT_EQ(s.overruns, 0U);
  EXPECT_EQ(s.wake_latency.min_ns, 4'000);
  EXPECT_EQ(histogram_total(s.wake_latency), 1U);
}

// ------------------------------------------- privileges, in child processes ---
//
// mlockall, mallopt and dropped capabilities are process-wide, so these run
// the loop in a forked child and look at its exit status and stderr.

struct ChildResult {
  int exit_code = -1;
  std::string stderr_text;
};

ChildResult run_in_child(const std::function<int()>& child) {
  int pipe_fds[2];
  if (pipe(pipe_fds) != 0) {
    throw std::runtime_error("pipe failed");
  }
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid < 0) {
    throw std::runtime_error("fork failed");
  }
  if (pid == 0) {
    close(pipe_fds[0]);
    dup2(pipe_fds[1], STDERR_FILENO);
    int code = 100;
    try {
      code = child();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "child threw: %s\n", e.what());
      code = 101;
    }
    std::fflush(stderr);
    _exit(code);
  }
  close(pipe_fds[1]);
  ChildResult result;
  char buffer[4096];
  ssize_t n = 0;
  while ((n = read(pipe_fds[0], buffer, sizeof buffer)) > 0) {
    result.stderr_text.append(buffer, static_cast<std::size_t>(n));
  }
  close(pipe_fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return result;
}

// Removes CAP_SYS_NICE and CAP_IPC_LOCK from this (single-threaded, forked)
// process and sets both limits to 0: what an ordinary user account without
// LimitRTPRIO/LimitMEMLOCK has.
bool drop_realtime_privileges() {
  const rlimit zero{0, 0};
  if (setrlimit(RLIMIT_RTPRIO, &zero) != 0 || setrlimit(RLIMIT_MEMLOCK, &zero) != 0) {
    return false;
  }
  __user_cap_header_struct header{_LINUX_CAPABILITY_VERSION_3, 0};
  __user_cap_data_struct data[_LINUX_CAPABILITY_U32S_3]{};
  if (syscall(SYS_capget, &header, data) != 0) {
    return false;
  }
  for (const int cap : {CAP_SYS_NICE, CAP_IPC_LOCK}) {
    const auto mask = ~(1U << (cap % 32));
    data[cap / 32].effective &= mask;
    data[cap / 32].permitted &= mask;
    data[cap / 32].inheritable &= mask;
  }
  return syscall(SYS_capset, &header, data) == 0;
}

std::size_t count_of(const std::string& haystack, const std::string& needle) {
  std::size_t n = 0;
  for (auto at = haystack.find(needle); at != std::string::npos; at = haystack.find(needle, at + 1)) {
    ++n;
  }
  return n;
}

TEST(PeriodicLoopPrivileges, WithoutPermissionItSaysSoOnceAndRunsAnyway) {
  if (kUnderThreadSanitizer) {
    GTEST_SKIP() << "ThreadSanitizer's mlockall always succeeds";
  }
  const auto result = run_in_child([] {
    if (!drop_realtime_privileges()) {
      return 10;
    }
    PeriodicLoop loop({.name = "unprivileged", .period_ns = kMs, .priority = 80, .lock_memory = true});
    loop.start([](const CycleContext&) {});
    if (!wait_until([&] { return loop.snapshot().cycles >= 50; })) {
      return 11;
    }
    const auto s = loop.snapshot();
    loop.stop();
    if (s.realtime || s.priority != 0) {
      return 12;
    }
    if (s.memory_locked) {
      return 13;
    }
    return 0;
  });
  ASSERT_NE(result.exit_code, 10) << "could not drop privileges in the child";
  ASSERT_EQ(result.exit_code, 0) << result.stderr_text;
  const auto& text = result.stderr_text;
  EXPECT_EQ(count_of(text, "WITHOUT real-time"), 1U) << text;
  EXPECT_NE(text.find("loop 'unprivileged'"), std::string::npos) << text;
  EXPECT_NE(text.find("SCHED_FIFO priority 80 was refused"), std::string::npos) << text;
  EXPECT_NE(text.find("CAP_SYS_NICE"), std::string::npos) << text;
  EXPECT_NE(text.find("RLIMIT_RTPRIO is 0"), std::string::npos) << text;
  EXPECT_NE(text.find("mlockall"), std::string::npos) << text;
  EXPECT_NE(text.find("setcap cap_sys_nice,cap_ipc_lock+ep"), std::string::npos) << text;
  EXPECT_NE(text.find("LimitRTPRIO=80"), std::string::npos) << text;
  EXPECT_NE(text.find("LimitMEMLOCK=infinity"), std::string::npos) << text;
}

TEST(PeriodicLoopPrivileges, WithoutRtAskedForThereIsNoMessage) {
  const auto result = run_in_child([] {
    if (!drop_realtime_privileges()) {
      return 10;
    }
    PeriodicLoop loop({.name = "plain", .period_ns = kMs});
    loop.start([](const CycleContext&) {});
    if (!wait_until([&] { return loop.snapshot().cycles >= 5; })) {
      return 11;
    }
    loop.stop();
    return loop.snapshot().realtime ? 12 : 0;
  });
  ASSERT_EQ(result.exit_code, 0) << result.stderr_text;
  EXPECT_EQ(result.stderr_text, "");
}

// A raw SCHED_FIFO thread, without the library: tells whether this machine
// grants real time at all, independently of the code under test.
bool machine_grants_sched_fifo(int priority) {
  pthread_attr_t attr;
  pthread_attr_init(&attr);
  sched_param param{};
  param.sched_priority = priority;
  pthread_attr_setinheritsched(&attr, PTHREAD_EXPLICIT_SCHED);
  pthread_attr_setschedpolicy(&attr, SCHED_FIFO);
  pthread_attr_setschedparam(&attr, &param);
  pthread_t thread;
  const int rc = pthread_create(&thread, &attr, [](void*) -> void* { return nullptr; }, nullptr);
  pthread_attr_destroy(&attr);
  if (rc == 0) {
    pthread_join(thread, nullptr);
  }
  return rc == 0;
}

TEST(PeriodicLoopPrivileges, WithPermissionItIsRealTimeAndQuiet) {
  const auto result = run_in_child([] {
    if (!machine_grants_sched_fifo(80)) {
      return 20;
    }
    PeriodicLoop loop({.name = "privileged", .period_ns = kMs, .priority = 80, .lock_memory = true,
                       .stack_prefault_bytes = 128 * 1024, .heap_reserve_bytes = 1 << 20});
    std::atomic<int> observed_policy{-1};
    loop.start([&](const CycleContext&) {
      int policy = 0;
      sched_param p{};
      pthread_getschedparam(pthread_self(), &policy, &p);
      observed_policy = policy;
    });
    if (!wait_until([&] { return loop.snapshot().cycles >= 20; })) {
      return 11;
    }
    const auto s = loop.snapshot();
    loop.stop();
    if (!s.realtime || s.priority != 80 || observed_policy.load() != SCHED_FIFO) {
      return 12;
    }
    return s.memory_locked ? 0 : 13;
  });
  if (result.exit_code == 20) {
    GTEST_SKIP() << "this machine refuses SCHED_FIFO 80 to a plain pthread (no CAP_SYS_NICE / RLIMIT_RTPRIO)";
  }
  ASSERT_EQ(result.exit_code, 0) << result.stderr_text;
  EXPECT_EQ(result.stderr_text, "") << "a granted loop must not complain";
}

// Minor page faults of the calling thread so far.
long thread_minor_faults() {
  rusage usage{};
  getrusage(RUSAGE_THREAD, &usage);
  return usage.ru_minflt;
}

// A first touch of `bytes` of fresh stack below this frame.
[[gnu::noinline]] long faults_touching_stack(std::size_t bytes) {
  const long before = thread_minor_faults();
  auto* p = static_cast<volatile unsigned char*>(alloca(bytes));
  for (std::size_t i = 0; i < bytes; i += 4096) {
    p[i] = 1;
  }
  return thread_minor_faults() - before;
}

// Pages of the heap/stack used inside the loop were faulted in before the
// first cycle. Measured with page-fault counters, not time: without memory
// locking (that would fault everything in anyway), so the pre-faulting alone
// is tested.
TEST(PeriodicLoopMemory, StackAndHeapAreFaultedInBeforeTheFirstCycle) {
  if (kUnderThreadSanitizer) {
    GTEST_SKIP() << "ThreadSanitizer's allocator ignores mallopt and the heap reserve";
  }
  constexpr std::size_t kStack = 256 * 1024;
  constexpr std::size_t kHeap = 4 << 20;
  const auto measure = [&](bool prefault) {
    return run_in_child([&] {
      PeriodicLoop loop({.name = "prefault", .period_ns = kMs,
                         .stack_prefault_bytes = prefault ? kStack + 64 * 1024 : 0,
                         .heap_reserve_bytes = prefault ? kHeap : 0});
      std::atomic<long> stack_faults{-1};
      std::atomic<long> heap_faults{-1};
      loop.start([&](const CycleContext& c) {
        if (c.cycle != 0) {
          return;
        }
        stack_faults = faults_touching_stack(kStack);
        const long before = thread_minor_faults();
        // What a careless body might do: a large block, used once.
        auto* block = static_cast<volatile unsigned char*>(std::malloc(kHeap / 2));
        for (std::size_t i = 0; i < kHeap / 2; i += 4096) {
          block[i] = 1;
        }
        heap_faults = thread_minor_faults() - before;
        std::free(const_cast<unsigned char*>(block));
      });
      if (!wait_until([&] { return heap_faults.load() >= 0; })) {
        return 99;
      }
      loop.stop();
      std::fprintf(stderr, "stack_faults=%ld heap_faults=%ld\n", stack_faults.load(), heap_faults.load());
      return 0;
    });
  };
  const auto parse = [](const std::string& text, const char* key) {
    const auto at = text.find(key);
    return at == std::string::npos ? -1L : std::stol(text.substr(at + std::strlen(key)));
  };
  const auto cold = measure(false);
  const auto warm = measure(true);
  ASSERT_EQ(cold.exit_code, 0) << cold.stderr_text;
  ASSERT_EQ(warm.exit_code, 0) << warm.stderr_text;
  const long cold_stack = parse(cold.stderr_text, "stack_faults=");
  const long cold_heap = parse(cold.stderr_text, "heap_faults=");
  const long warm_stack = parse(warm.stderr_text, "stack_faults=");
  const long warm_heap = parse(warm.stderr_text, "heap_faults=");
  // Without pre-faulting, each fresh 4 KiB page costs a fault; that the
  // counters see them is what makes the pre-faulted figures below mean something.
  if (cold_stack <= 32 || cold_heap <= 256) {
    GTEST_SKIP() << "fresh pages do not fault one by one here (transparent huge pages = always?): "
                 << cold.stderr_text;
  }
  EXPECT_LT(warm_stack, 4) << warm.stderr_text;
  EXPECT_LT(warm_heap, 8) << warm.stderr_text;
}

// ---------------------------------------------------------- triple buffer ---

TEST(TripleBuffer, LatestValueWins) {
  TripleBuffer<int> buffer(-1);
  EXPECT_FALSE(buffer.update());
  EXPECT_EQ(buffer.front(), -1);
  buffer.write(1);
  buffer.write(2);
  buffer.write(3);
  EXPECT_TRUE(buffer.update());
  EXPECT_EQ(buffer.front(), 3);
  EXPECT_FALSE(buffer.update()) << "nothing new since";
  EXPECT_EQ(buffer.front(), 3);
  buffer.write_buffer() = 4;
  buffer.publish();
  EXPECT_EQ(buffer.read(), 4);
  EXPECT_EQ(buffer.read(), 4);
}

TEST(TripleBuffer, ReaderNeverSeesATornOrOlderValue) {
  struct Sample {
    std::uint64_t sequence;
    std::array<std::uint64_t, 15> copies;  // a whole cache line and more
  };
  constexpr std::uint64_t kWrites = 2'000'000;
  TripleBuffer<Sample> buffer(Sample{0, {}});
  std::atomic<bool> writer_done{false};
  std::thread writer([&] {
    Sample s{};
    for (std::uint64_t i = 1; i <= kWrites; ++i) {
      s.sequence = i;
      s.copies.fill(i * 0x9E3779B97F4A7C15ULL);
      buffer.write(s);
    }
    writer_done = true;
  });
  std::uint64_t last = 0;
  std::uint64_t torn = 0;
  std::uint64_t backwards = 0;
  std::uint64_t updates = 0;
  for (;;) {
    const bool done = writer_done.load(std::memory_order_acquire);
    if (buffer.update()) {
      ++updates;
      const Sample& s = buffer.front();
      for (const auto c : s.copies) {
        torn += c != s.sequence * 0x9E3779B97F4A7C15ULL ? 1 : 0;
      }
      backwards += s.sequence <= last ? 1 : 0;
      last = s.sequence;
    }
    if (done && !buffer.update()) {
      break;
    }
  }
  writer.join();
  // The loop ends after an update() that saw nothing newer than writer_done.
  last = std::max(last, buffer.front().sequence);
  EXPECT_EQ(torn, 0U);
  EXPECT_EQ(backwards, 0U);
  EXPECT_EQ(last, kWrites) << "the newest value must reach the reader";
  EXPECT_GT(updates, 0U);
}

// ------------------------------------------------------------------- ring ---

TEST(SpscRing, FifoFullAndEmptyAcrossWrapAround) {
  SpscRing<int, 4> ring;
  int out = 0;
  EXPECT_EQ(ring.capacity(), 4U);
  EXPECT_FALSE(ring.try_pop(out));
  for (int round = 0; round < 5; ++round) {
    for (int i = 0; i < 4; ++i) {
      EXPECT_TRUE(ring.try_push(round * 10 + i));
    }
    EXPECT_FALSE(ring.try_push(99)) << "full at capacity";
    EXPECT_EQ(ring.size_approx(), 4U);
    for (int i = 0; i < 4; ++i) {
      ASSERT_TRUE(ring.try_pop(out));
      EXPECT_EQ(out, round * 10 + i);
    }
    EXPECT_FALSE(ring.try_pop(out));
    EXPECT_EQ(ring.size_approx(), 0U);
    // Offset the indices so that the next round wraps mid-ring.
    EXPECT_TRUE(ring.try_push(-1));
    ASSERT_TRUE(ring.try_pop(out));
    EXPECT_EQ(out, -1);
  }
}

TEST(SpscRing, MoveOnlyRecords) {
  SpscRing<std::unique_ptr<int>, 2> ring;
  EXPECT_TRUE(ring.try_push(std::make_unique<int>(7)));
  std::unique_ptr<int> out;
  ASSERT_TRUE(ring.try_pop(out));
  ASSERT_NE(out, nullptr);
  EXPECT_EQ(*out, 7);
}

TEST(SpscRing, TwoThreadsLoseNothingAndKeepOrder) {
  constexpr std::uint64_t kItems = 3'000'000;
  SpscRing<std::uint64_t, 256> ring;
  std::uint64_t producer_full = 0;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kItems;) {
      if (ring.try_push(i)) {
        ++i;
      } else {
        ++producer_full;
      }
    }
  });
  std::uint64_t expected = 0;
  std::uint64_t out_of_order = 0;
  std::uint64_t value = 0;
  while (expected < kItems) {
    if (ring.try_pop(value)) {
      out_of_order += value != expected ? 1 : 0;
      expected = value + 1;
    }
  }
  producer.join();
  EXPECT_EQ(out_of_order, 0U);
  EXPECT_EQ(expected, kItems);
  EXPECT_FALSE(ring.try_pop(value)) << "nothing beyond what was pushed";
}

}  // namespace
}  // namespace chassis::rt
