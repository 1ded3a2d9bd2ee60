// printf into a std::string, for messages built off the real-time path
// (configuration errors, diagnostics text): format("%.0f ms", 12.4) is "12 ms".
#pragma once

#include <cstdint>
#include <string>

namespace chassis {

std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

// A moment in UTC as text, by strftime's format: format_utc(t, "%Y-%m-%d
// %H:%M UTC") is "2027-12-18 09:06 UTC". `unix_s`: seconds since the epoch.
std::string format_utc(std::int64_t unix_s, const char* strftime_format);

}  // namespace chassis
