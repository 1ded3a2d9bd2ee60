#include "io_loop.hpp"

#include <algorithm>
#include <array>
#include <ctime>

#include "chassis/core/clock.hpp"

namespace chassis::can_gateway {
namespace {
using clock::monotonic_ns;
// The stop flag is looked at least this often.
constexpr std::int64_t kMaxSleepNs = 2'000'000;
}  // namespace

void IoLoop::post_command(const msg::MotorCommands& c, std::int64_t received_ns) {
  {
    std::lock_guard lock(command_writer_);
    commands_.write({c, received_ns});
  }
  bus_.wake();
}

void IoLoop::post_reset() {
  reset_ = true;
  bus_.wake();
}

void IoLoop::post_external_stop(bool engaged, const std::string& reason) {
  {
    std::lock_guard lock(reason_mutex_);
    external_reason_ = reason;
  }
  external_stop_ = engaged;
  bus_.wake();
}

void IoLoop::run(const std::atomic<bool>& stop) {
  std::array<can::Frame, 64> frames{};
  std::int64_t next = monotonic_ns();
  bool stopped = false;
  while (!stop.load(std::memory_order_relaxed)) {
    std::int64_t now = monotonic_ns();
    bool act = now >= next;
    if (commands_.update()) {
      gateway_.command(commands_.front().command, commands_.front().received_ns);
      act = true;  // a new command goes out at once, if the rate allows
    }
    if (reset_.exchange(false)) gateway_.reset(now);
    if (const bool e = external_stop_.load(); e != stopped) {
      std::lock_guard lock(reason_mutex_);
      gateway_.external_stop(e, external_reason_);
      stopped = e;
      act = true;
    }
    if (act) next = gateway_.tick(now);
    const std::int64_t wait = std::clamp<std::int64_t>(next - monotonic_ns(), 0, kMaxSleepNs);
    const std::size_t n = bus_.receive(frames, wait);
    if (n > 0) {
      now = monotonic_ns();
      gateway_.on_frames(std::span<const can::Frame>(frames.data(), n), now);
      next = gateway_.tick(now);  // a complete set of TPDOs publishes WheelState at once
    }
  }
  gateway_.shutdown(monotonic_ns());
}

}  // namespace chassis::can_gateway
