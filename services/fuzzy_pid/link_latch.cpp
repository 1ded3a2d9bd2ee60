#include "link_latch.hpp"

#include <algorithm>
#include <cmath>

namespace chassis::fuzzy_pid {
namespace {

bool any_above(const std::array<double, 4>& v, double limit) noexcept {
  return std::any_of(v.begin(), v.end(), [&](double x) { return std::abs(x) > limit; });
}

}  // namespace

void TargetsLostLatch::before_cycle(Inputs& in, std::int64_t now_ns, const std::array<double, 4>& reference) noexcept {
  if (!config_.enabled && !config_.at_start && !config_.on_state_lost) return;
  if (reset_requested_.exchange(false, std::memory_order_acq_rel) && latched_) {
    const bool fresh = in.targets.received_ns != 0 && now_ns - in.targets.received_ns <= config_.targets_timeout_ns;
    const bool targets_stop = !in.targets.msg.enable || !any_above(in.targets.msg.speed_radps, config_.moving_radps);
    const bool state_fresh =
        in.state.received_ns != 0 && (config_.state_timeout_ns <= 0 || now_ns - in.state.received_ns <= config_.state_timeout_ns);
    Outcome o = Outcome::Released;
    // Released into fresh targets that say stop, from rest, with the wheels
    // measured: nothing jumps.
    if (!fresh || !targets_stop) {
      o = Outcome::RefusedTargets;
    } else if (!state_fresh) {
      o = Outcome::RefusedState;
    } else if (any_above(reference, 0.0)) {
      o = Outcome::RefusedMoving;
    } else {
      latched_ = false;
      started_ = false;
      state_lost_ = false;
      armed_ = false;
    }
    outcome_.store(static_cast<int>(o), std::memory_order_release);
  }
  if (latched_) in.targets.received_ns = 0;  // as if never received: the controller's stale ramp
}

void TargetsLostLatch::after_cycle(const Inputs& in, Outputs& out, const std::array<double, 4>& reference) noexcept {
  if (!config_.enabled && !config_.at_start && !config_.on_state_lost) return;
  const bool stale = (out.conditions & kTargetsStale) != 0;
  if (!latched_) {
    if (config_.on_state_lost && armed_ && (out.conditions & kStateStale) != 0 && in.state.received_ns != 0) {
      latched_ = true;
      state_lost_ = true;
    } else if (!stale) {
      armed_ = in.targets.msg.enable || any_above(reference, config_.moving_radps);
    } else if (config_.enabled && armed_ && in.targets.received_ns != 0) {
      latched_ = true;
    }
  }
  if (latched_) {
    out.conditions |= started_ ? kStartLatched : state_lost_ ? kStateLost : kTargetsLost;
    if (!any_above(reference, 0.0)) out.conditions |= kLatchedAtRest;
  }
}

}  // namespace chassis::fuzzy_pid
