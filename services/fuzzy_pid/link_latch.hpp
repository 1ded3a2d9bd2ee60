// The stops that only an operator's reset releases (docs/safety.md,
// docs/architecture.md §5: recovery only on an explicit reset), in fuzzy_pid's loop:
//
// - at start: a started or restarted controller does not move the vehicle
//   by itself, whatever targets are waiting — zero command and its e-stop
//   until an operator's reset received after it is up;
// - when the wheel targets go stale while the drive chain was enabled — the
//   planner or distributor died, or the network to the computer they run on
//   was cut — the controller ramps the wheels to zero as for any stale
//   targets; the latch then keeps it there when targets arrive again, so the
//   vehicle does not resume by itself when the link comes back;
// - likewise when the wheel state goes stale while enabled (the vehicle
//   interface died or restarted, or its link was cut).
//
// Only the operator's reset (the rising edge of OperatorInput.reset from an
// operator console, as for the CAN gateway's faults) releases it, and only
// once the vehicle is at rest, the wheel state is fresh and the targets say
// stop. The controller's bumpless transfer (controller.hpp) then starts the
// wheels from what they do.
//
// Threads: before_cycle/after_cycle run in the RT loop (no allocation, no
// lock); request_reset on a DDS listener thread; take_reset_outcome on
// the publisher thread.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>

#include "controller.hpp"

namespace chassis::fuzzy_pid {

// Conditions of the latch, beside controller.hpp's (which use the low bits).
enum LatchCondition : std::uint32_t {
  kTargetsLost = 1u << 8,     // latched: the targets were lost while enabled
  kLatchedAtRest = 1u << 9,   // latched and the ramp has reached zero: the e-stop is engaged
  kStartLatched = 1u << 10,   // latched since start: no operator reset since this process came up
  kStateLost = 1u << 11,      // latched: the wheel state was lost while enabled
};

class TargetsLostLatch {
 public:
  struct Config {
    bool enabled = true;  // targets lost while enabled latch (the service: latch_on_targets_lost)
    std::int64_t targets_timeout_ns = 0;  // the controller's timeouts.wheel_targets_ms
    // A wheel reference above this counts as moving (about 1 cm/s at the rim).
    double moving_radps = 0.05;
    std::int64_t state_timeout_ns = 0;    // timeouts.wheel_state_ms; 0: not checked on release
    bool at_start = false;       // latched from the first cycle (the service: latch_at_start)
    bool on_state_lost = false;  // wheel state lost while enabled latches too (latch_on_state_lost)
  };
  explicit TargetsLostLatch(const Config& c) : config_(c), latched_(c.at_start), started_(c.at_start) {}

  // RT loop, before Controller::cycle: applies a pending reset, and while
  // latched hides the targets, so the controller ramps to zero and stays there.
  void before_cycle(Inputs& in, std::int64_t now_ns, const std::array<double, 4>& reference) noexcept;
  // RT loop, after it: latches on the cycle the targets go stale if the chain
  // was enabled or moving, and adds the latch's conditions to out.conditions.
  void after_cycle(const Inputs& in, Outputs& out, const std::array<double, 4>& reference) noexcept;

  // DDS listener: an operator's reset (authority.hpp's ResetButton has
  // judged who pressed it).
  void request_reset() noexcept { reset_requested_.store(true, std::memory_order_release); }

  enum class Outcome : int { None, Released, RefusedTargets, RefusedMoving, RefusedState };
  // Publisher thread: what became of the last reset while latched.
  Outcome take_reset_outcome() noexcept { return static_cast<Outcome>(outcome_.exchange(0)); }

  [[nodiscard]] bool latched() const noexcept { return latched_; }

 private:
  Config config_;
  bool latched_ = false;
  bool started_ = false;     // latched since start (kStartLatched)
  bool state_lost_ = false;  // latched by lost wheel state (kStateLost), else by lost targets
  bool armed_ = false;  // the last fresh targets had the chain enabled or moving
  std::atomic<bool> reset_requested_{false};
  std::atomic<int> outcome_{0};
};

}  // namespace chassis::fuzzy_pid
