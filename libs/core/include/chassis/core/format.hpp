// printf into a std::string, for messages built off the real-time path
// (configuration errors, diagnostics text): format("%.0f ms", 12.4) is "12 ms".
#pragma once

#include <string>

namespace chassis {

std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

}  // namespace chassis
