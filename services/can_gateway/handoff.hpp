// From can_gateway's I/O thread to a normal-priority thread, as fuzzy_pid
// hands its outputs on: the core's events through a lock-free ring, its
// WheelState through a triple buffer (the newest wins), a semaphore to wake
// the other side. The I/O thread never waits, allocates or locks here; a full
// ring drops the event and counts it. The Publisher thread turns what comes
// through into text (Narrator) and calls Outputs: DDS in the service.
#pragma once

#include <semaphore.h>

#include <atomic>
#include <cstdint>
#include <thread>

#include "chassis/rt/spsc_ring.hpp"
#include "chassis/rt/triple_buffer.hpp"
#include "events.hpp"

namespace chassis::can_gateway {

class Handoff final : public EventSink {
 public:
  Handoff();
  ~Handoff() override;
  Handoff(const Handoff&) = delete;
  Handoff& operator=(const Handoff&) = delete;

  // ---- the I/O thread ----
  void event(const Event& e) override;
  void wheel_state(const msg::WheelState& s) override;

  // ---- the publisher thread ----
  // Waits up to `timeout_ns` for something to come through, then hands over
  // everything that did: the events in order, then the newest WheelState.
  template <class OnEvent, class OnState>
  void drain(std::int64_t timeout_ns, OnEvent&& on_event, OnState&& on_state) {
    wait(timeout_ns);
    while (events_.try_pop(scratch_)) on_event(scratch_);
    if (states_.update()) on_state(states_.front());
  }
  void wake();  // a drain() returns at once
  [[nodiscard]] std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

 private:
  void wait(std::int64_t timeout_ns);

  rt::SpscRing<Event, 256> events_;
  rt::TripleBuffer<msg::WheelState> states_;
  sem_t ready_{};
  std::atomic<std::uint64_t> dropped_{0};
  Event scratch_{};  // the publisher's
};

// The thread that drains a Handoff into Outputs: every event narrated, each
// WheelState published, and a diagnostic when events were dropped.
class Publisher {
 public:
  Publisher(Handoff& handoff, const Narrator& narrator, Outputs& out);
  ~Publisher();  // a last drain, then the thread stops
  Publisher(const Publisher&) = delete;
  Publisher& operator=(const Publisher&) = delete;

 private:
  void run();
  void drain_once(std::int64_t timeout_ns);

  Handoff& handoff_;
  const Narrator& narrator_;
  Outputs& out_;
  std::uint64_t dropped_reported_ = 0;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace chassis::can_gateway
