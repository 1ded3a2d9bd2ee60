// A periodic loop on absolute CLOCK_MONOTONIC deadlines, in its own thread at
// SCHED_FIFO priority, with its memory locked and pre-faulted before the first
// cycle — the shape of a realtime_tools / cyclictest loop, packaged once so
// that fuzzy_pid (docs/architecture.md §2) and anything else periodic share it.
//
//   chassis::rt::PeriodicLoop loop({.name = "fuzzy_pid", .period_ns = 1'000'000,
//                                   .priority = 80, .cpus = {1}, .lock_memory = true});
//   loop.start([&](const chassis::rt::CycleContext& c) { controller.step(c); });
//   ...
//   auto s = loop.snapshot();   // any thread, never blocks the loop
//   loop.stop();
//
// Without permission for SCHED_FIFO or mlockall, start() prints one message on
// stderr saying what was refused and how to grant it, and the loop runs anyway
// at normal priority; snapshot().realtime tells which happened.
#pragma once

#include <pthread.h>

#include <atomic>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "chassis/rt/loop_stats.hpp"

namespace chassis::rt {

struct LoopOptions {
  std::string name{};                     // required; thread name (first 15 chars) and messages
  std::int64_t period_ns = 0;             // required, > 0
  int priority = 0;                       // SCHED_FIFO 1..99; 0 = do not ask for real time
  std::vector<int> cpus{};                // CPU affinity of the loop thread; empty = inherit
  bool lock_memory = false;               // mlockall(MCL_CURRENT | MCL_FUTURE), process-wide
  std::size_t stack_prefault_bytes = 0;   // stack touched at thread start
  std::size_t heap_reserve_bytes = 0;     // heap malloc'd, touched and kept by the allocator
};

// What the body is told each cycle.
struct CycleContext {
  std::uint64_t cycle = 0;     // invocations since start(), from 0
  std::uint64_t tick = 0;      // deadline_ns == epoch + tick * period; more than +1 after an overrun
  std::int64_t deadline_ns = 0;  // CLOCK_MONOTONIC
  std::int64_t wake_ns = 0;      // CLOCK_MONOTONIC, when the loop thread actually woke
};

template <class Body>
concept LoopBody = std::invocable<Body&, const CycleContext&>;

class PeriodicLoop {
 public:
  // Checks the options; throws std::invalid_argument naming the bad field.
  explicit PeriodicLoop(LoopOptions options);
  // Stops the loop; an exception the body threw is dropped here (call stop()
  // first to receive it).
  ~PeriodicLoop();

  PeriodicLoop(const PeriodicLoop&) = delete;
  PeriodicLoop& operator=(const PeriodicLoop&) = delete;

  // Starts the loop thread with `body` (moved or copied in; pass std::ref to
  // keep it outside). The body is called directly by a loop instantiated for
  // its type, so it can be inlined — no std::function in the cycle.
  // Returns once the thread has been set up: snapshot().realtime is known.
  // Throws std::logic_error if already running, std::invalid_argument for a
  // CPU this process cannot use, std::runtime_error if the thread or its
  // heap reserve cannot be had. A refused SCHED_FIFO or mlockall is not an
  // error: see the file comment.
  template <LoopBody Body>
  void start(Body&& body) {
    using Stored = std::decay_t<Body>;
    BodyPtr stored(new Stored(std::forward<Body>(body)),
                   [](void* p) noexcept { delete static_cast<Stored*>(p); });
    launch(&PeriodicLoop::run<Stored>, std::move(stored));
  }

  // Ask the loop to end after the current cycle; safe from the body itself.
  void request_stop() noexcept { stop_requested_.store(true, std::memory_order_release); }

  // request_stop() and join: returns within one period plus the body's
  // running time. Rethrows an exception that ended the body. No-op if not started.
  void stop();

  // True from start() until the loop thread has left its loop (stop, or the
  // body threw).
  bool running() const noexcept { return running_.load(std::memory_order_acquire); }

  // Any thread, lock-free; consistent (cycles == histogram totals).
  LoopSnapshot snapshot() const;

  // Any thread: the loop zeroes its statistics at the end of its next cycle.
  void request_reset() noexcept { stats_.request_reset(); }

  const LoopOptions& options() const noexcept { return options_; }

 private:
  using BodyPtr = std::unique_ptr<void, void (*)(void*) noexcept>;
  using Entry = void (*)(PeriodicLoop&, void* body);

  template <class Body>
  static void run(PeriodicLoop& self, void* body) {
    Body& b = *static_cast<Body*>(body);
    CycleContext context;
    while (self.wait_for_next_cycle(context)) {
      b(static_cast<const CycleContext&>(context));
      self.finish_cycle(context);
    }
  }

  void launch(Entry entry, BodyPtr body);
  static void* thread_main(void* self) noexcept;
  bool set_up_loop_thread() noexcept;
  void join_thread() noexcept;

  // The loop itself: sleep until the next deadline (false once a stop is
  // requested), then account for the cycle and choose the next deadline.
  bool wait_for_next_cycle(CycleContext& context) noexcept;
  void finish_cycle(const CycleContext& context) noexcept;

  LoopOptions options_;
  LoopStatistics stats_;

  Entry entry_ = nullptr;
  BodyPtr body_{nullptr, nullptr};
  pthread_t thread_{};
  bool thread_joinable_ = false;

  std::atomic<bool> stop_requested_{false};
  std::atomic<bool> running_{false};
  std::atomic<bool> realtime_{false};
  std::atomic<int> granted_priority_{0};
  std::atomic<bool> memory_locked_{false};
  std::atomic<std::int64_t> epoch_ns_{0};

  // Set-up hand-shake between start() and the new thread.
  std::atomic<int> setup_state_{0};  // 0 pending, 1 ready, 2 failed
  std::string setup_error_;

  // Loop-thread state.
  std::uint64_t cycle_ = 0;
  std::uint64_t next_tick_ = 1;
  std::int64_t epoch_cache_ns_ = 0;
  std::exception_ptr failure_;
};

}  // namespace chassis::rt
