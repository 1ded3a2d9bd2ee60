#include "handoff.hpp"

#include <cerrno>

#include "chassis/core/clock.hpp"
#include "chassis/core/units.hpp"

namespace chassis::can_gateway {

Handoff::Handoff() { sem_init(&ready_, 0, 0); }

Handoff::~Handoff() { sem_destroy(&ready_); }

void Handoff::event(const Event& e) {
  if (!events_.try_push(e)) dropped_.fetch_add(1, std::memory_order_relaxed);
  sem_post(&ready_);
}

void Handoff::wheel_state(const msg::WheelState& s) {
  states_.write(s);
  sem_post(&ready_);
}

void Handoff::wake() { sem_post(&ready_); }

void Handoff::wait(std::int64_t timeout_ns) {
  // sem_timedwait's deadline is on CLOCK_REALTIME.
  const timespec until = clock::to_timespec(clock::wall_ns() + timeout_ns);
  while (sem_timedwait(&ready_, &until) != 0 && errno == EINTR) {
  }
  // Several posts for one batch: take them all, the batch is drained at once.
  while (sem_trywait(&ready_) == 0) {
  }
}

Publisher::Publisher(Handoff& handoff, const Narrator& narrator, Outputs& out)
    : handoff_(handoff), narrator_(narrator), out_(out), thread_([this] { run(); }) {}

Publisher::~Publisher() {
  stop_ = true;
  handoff_.wake();
  thread_.join();
  drain_once(0);  // what the I/O thread's shutdown said last
}

void Publisher::drain_once(std::int64_t timeout_ns) {
  handoff_.drain(
      timeout_ns, [&](const Event& e) { narrator_.narrate(e, out_); },
      [&](const msg::WheelState& s) {
        msg::WheelState copy = s;
        out_.wheel_state(copy);
      });
  if (const auto d = handoff_.dropped(); d != dropped_reported_) {
    out_.diagnostic(msg::DiagnosticLevel::Warn, "can.events_dropped", static_cast<std::uint32_t>(d - dropped_reported_),
                    std::to_string(d - dropped_reported_) + " events from the I/O thread dropped: the publisher fell behind (" +
                        std::to_string(d) + " so far)");
    dropped_reported_ = d;
  }
}

void Publisher::run() {
  while (!stop_.load()) drain_once(100 * units::kNsPerMs);
}

}  // namespace chassis::can_gateway
