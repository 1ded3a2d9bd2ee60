// What logger_bench and bridge_bench share: the paced WheelState stream they
// publish, and reading back what the recorder made of it. A sample's index
// in the run is its position_rad[0], so every receiver can tell the measured
// samples from the tail that follows them.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>
#include <thread>

#include "chassis/dds/dds.hpp"
#include "chassis/mcap/mcap.hpp"

namespace chassis::bench {

// Publishes `n` WheelState samples at `rate` per second in 1 ms batches,
// then a tail of 2000 that no receiver counts (it flushes write batches).
// Returns the seconds the measured samples took.
inline double publish_wheel_stream(dds::Writer<msg::WheelState>& w, long rate, long n) {
  using namespace std::chrono_literals;
  msg::WheelState s{};
  for (int i = 0; i < 4; ++i) s.speed_radps[i] = 1.0 + i;
  const long per_ms = std::max(1L, rate / 1000);
  const auto t0 = std::chrono::steady_clock::now();
  long sent = 0;
  for (long ms = 0; sent < n; ++ms) {
    for (long k = 0; k < per_ms && sent < n; ++k) {
      s.position_rad[0] = static_cast<double>(sent);
      w.write(s);
      ++sent;
    }
    std::this_thread::sleep_until(t0 + std::chrono::milliseconds(ms + 1));
  }
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (long k = 0; k < 2000; ++k) {
    s.position_rad[0] = static_cast<double>(n + k);
    w.write(s);
    if (k % 100 == 0) std::this_thread::sleep_for(1ms);
  }
  return took;
}

// The measured samples of a recording: how many, their log-time span, the file's size.
struct Recorded {
  std::uint64_t count = 0, first_ns = 0, last_ns = 0, file_bytes = 0;
  [[nodiscard]] double rate() const {
    return count > 1 ? static_cast<double>(count - 1) / (static_cast<double>(last_ns - first_ns) * 1e-9) : 0.0;
  }
};
inline Recorded read_wheel_stream(const std::string& file, long n) {
  Recorded r;
  try {
    mcap::Reader reader(file);
    reader.read_messages([&](const mcap::MessageView& v) {
      auto m = dds::deserialize<msg::WheelState>(v.message.data);
      if (!m || m->position_rad[0] >= static_cast<double>(n)) return true;
      if (r.count++ == 0) r.first_ns = v.message.log_time;
      r.last_ns = v.message.log_time;
      return true;
    });
    r.file_bytes = reader.file_size();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", file.c_str(), e.what());
  }
  return r;
}

}  // namespace chassis::bench
