// The one clock of the stack (docs/architecture.md §4): wall-clock nanoseconds for source
// timestamps, so recordings from several hosts line up (chrony/PTP keep
// CLOCK_REALTIME in step); CLOCK_MONOTONIC for deadlines, timeouts and loop
// timing, which must not jump when the wall clock is corrected.
#pragma once

#include <cstdint>
#include <ctime>

namespace chassis::clock {

inline std::int64_t to_ns(const timespec& t) { return std::int64_t{t.tv_sec} * 1'000'000'000 + t.tv_nsec; }

inline timespec to_timespec(std::int64_t ns) {
  timespec t{};
  t.tv_sec = static_cast<time_t>(ns / 1'000'000'000);
  t.tv_nsec = static_cast<long>(ns % 1'000'000'000);
  if (t.tv_nsec < 0) {
    t.tv_nsec += 1'000'000'000;
    --t.tv_sec;
  }
  return t;
}

// CLOCK_REALTIME, ns since the epoch: header.stamp_ns, recordings.
inline std::int64_t wall_ns() {
  timespec t{};
  clock_gettime(CLOCK_REALTIME, &t);
  return to_ns(t);
}

// CLOCK_MONOTONIC, ns since boot: deadlines, timeouts, periods.
inline std::int64_t monotonic_ns() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return to_ns(t);
}

inline double ns_to_s(std::int64_t ns) { return static_cast<double>(ns) * 1e-9; }

}  // namespace chassis::clock
