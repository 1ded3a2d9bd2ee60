// The stop that a lost link latches (docs/architecture.md §5: recovery only on an explicit
// reset). When the wheel targets go stale while the drive chain was enabled
// — the planner or distributor died, or the network to the computer they run
// on was cut — the controller ramps the wheels to zero as for any stale
// targets; this latch then keeps it there when targets arrive again, so the
// vehicle does not resume by itself when the link comes back. Only the
// operator's reset (the rising edge of OperatorInput.reset, as for the CAN
// gateway's faults) releases it, and only once the vehicle is at rest and the
// targets say stop.
//
// Threads: before_cycle/after_cycle run in the RT loop (no allocation, no
// lock); on_operator_input on a DDS listener thread; take_reset_outcome on
// the publisher thread.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>

#include "controller.hpp"

namespace chassis::fuzzy_pid {

// Conditions of the latch, beside controller.hpp's (which use the low bits).
enum LatchCondition : std::uint32_t {
  kTargetsLost = 1u << 8,     // latched: the targets were lost while enabled
  kLatchedAtRest = 1u << 9,   // latched and the ramp has reached zero: the e-stop is engaged
};

class TargetsLostLatch {
 public:
  struct Config {
    bool enabled = true;
    std::int64_t targets_timeout_ns = 0;  // the controller's timeouts.wheel_targets_ms
    // A wheel reference above this counts as moving (about 1 cm/s at the rim).
    double moving_radps = 0.05;
  };
  explicit TargetsLostLatch(const Config& c) : config_(c) {}

  // RT loop, before Controller::cycle: applies a pending reset, and while
  // latched hides the targets, so the controller ramps to zero and stays there.
  void before_cycle(Inputs& in, std::int64_t now_ns, const std::array<double, 4>& reference) noexcept;
  // RT loop, after it: latches on the cycle the targets go stale if the chain
  // was enabled or moving, and adds the latch's conditions to out.conditions.
  void after_cycle(const Inputs& in, Outputs& out, const std::array<double, 4>& reference) noexcept;

  // DDS listener: the operator's reset button, per writer (a held button is one reset).
  void on_operator_input(const std::string& source, bool reset);

  enum class Outcome : int { None, Released, RefusedTargets, RefusedMoving };
  // Publisher thread: what became of the last reset while latched.
  Outcome take_reset_outcome() noexcept { return static_cast<Outcome>(outcome_.exchange(0)); }

  [[nodiscard]] bool latched() const noexcept { return latched_; }

 private:
  Config config_;
  bool latched_ = false;
  bool armed_ = false;  // the last fresh targets had the chain enabled or moving
  std::atomic<bool> reset_requested_{false};
  std::atomic<int> outcome_{0};
  std::mutex edges_mutex_;
  std::map<std::string, bool> reset_held_;  // by OperatorInput header.source
};

}  // namespace chassis::fuzzy_pid
