#include "io_loop.hpp"

#include <algorithm>

#include "chassis/core/clock.hpp"

namespace chassis::can_gateway {
namespace {

using clock::monotonic_ns;
// The stop flag is looked at least this often.
constexpr std::int64_t kMaxSleepNs = 2'000'000;

}  // namespace

void IoLoop::post_command(const msg::MotorCommands& c, std::int64_t received_ns) {
  {
    std::lock_guard lock(writers_);
    commands_.write({c, received_ns});
  }
  bus_.wake();
}

void IoLoop::post_reset() {
  reset_ = true;
  bus_.wake();
}

void IoLoop::post_external_stop(bool engaged, std::string_view reason) {
  Stop s;
  s.engaged = engaged;
  s.reason.assign(reason);
  {
    std::lock_guard lock(writers_);
    stops_.write(s);
  }
  bus_.wake();
}

void IoLoop::cycle() {
  std::int64_t now = monotonic_ns();
  bool act = now >= next_ns_;
  if (commands_.update()) {
    gateway_.command(commands_.front().command, commands_.front().received_ns);
    act = true;  // a new command goes out at once, if the rate allows
  }
  if (reset_.exchange(false)) gateway_.reset(now);
  if (stops_.update()) {
    gateway_.external_stop(stops_.front().engaged, stops_.front().reason.view());
    act = true;
  }
  if (act) next_ns_ = gateway_.tick(now);
  const std::int64_t wait = std::clamp<std::int64_t>(next_ns_ - monotonic_ns(), 0, kMaxSleepNs);
  const std::size_t n = bus_.receive(frames_, wait);
  if (n > 0) {
    now = monotonic_ns();
    gateway_.on_frames(std::span<const can::Frame>(frames_.data(), n), now);
    next_ns_ = gateway_.tick(now);  // a complete set of TPDOs publishes WheelState at once
  }
}

void IoLoop::run(const std::atomic<bool>& stop) {
  next_ns_ = monotonic_ns();
  while (!stop.load(std::memory_order_relaxed)) cycle();
  gateway_.shutdown(monotonic_ns());
}

}  // namespace chassis::can_gateway
