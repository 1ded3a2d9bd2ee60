// Time units: the stack keeps time as int64 nanoseconds (chassis/core/clock.hpp);
// configuration files and messages speak milliseconds and seconds. These are the
// one set of conversions between them.
#pragma once

#include <cmath>
#include <cstdint>

namespace chassis::units {

inline constexpr std::int64_t kNsPerUs = 1'000;
inline constexpr std::int64_t kNsPerMs = 1'000'000;
inline constexpr std::int64_t kNsPerS = 1'000'000'000;

// Rounded to the nearest nanosecond: 0.1 ms is 100000 ns, not 99999.
inline std::int64_t ms_to_ns(double ms) { return static_cast<std::int64_t>(std::llround(ms * 1e6)); }
inline std::int64_t s_to_ns(double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); }
inline double ns_to_ms(std::int64_t ns) { return static_cast<double>(ns) * 1e-6; }
inline double ns_to_s(std::int64_t ns) { return static_cast<double>(ns) * 1e-9; }
// Whole milliseconds, rounded up: a wait of 1 ns is a wait of 1 ms, never 0.
inline std::int64_t ns_to_ms_ceil(std::int64_t ns) { return (ns + kNsPerMs - 1) / kNsPerMs; }

}  // namespace chassis::units
