// The latched e-stop every service obeys (docs/safety.md, docs/architecture.md §5). Any process may
// engage it; it holds while the latest sample of any source says engaged,
// and a late-joining process learns the current state (transient-local).
//
// A release is applied when it comes from the DDS writer that engaged it (a
// late joiner reads both from the history), or — from another writer under
// the same source id: a restarted process, or a participant using another's
// name — only if an operator's reset has been seen since the engagement (or
// follows within kConfirmWindowNs). A release written under a name it does
// not belong to, with no reset, is refused (on_refused) and the stop holds.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "chassis/dds/dds.hpp"
#include "chassis/msg/types.hpp"
#include "chassis/service/authority.hpp"

namespace chassis::service {

class EStopMonitor {
 public:
  // `on_change` runs on the DDS listener thread when the combined state flips.
  // Samples from `ignore_source` (a header.source, usually this process's own
  // name) do not count: a process that latches its own e-stop until a reset
  // watches only the others'. `on_refused` (listener thread) hears of every
  // release that is not applied, with why. `operators` are who may reset
  // (authority.hpp; default: Operators::from_environment()). Under DDS
  // Security (p.secure()) a release or a reset from a writer without an
  // authenticated identity is refused, whatever `operators` say.
  explicit EStopMonitor(const dds::Participant& p, std::function<void(bool engaged, const std::string& why)> on_change = {},
                        std::string ignore_source = {}, std::function<void(const std::string& message)> on_refused = {},
                        std::optional<Operators> operators = std::nullopt);

  // Lock-free; safe to call from a real-time loop.
  [[nodiscard]] bool engaged() const noexcept { return engaged_.load(std::memory_order_acquire); }
  // Who engaged it and why, "" when released.
  [[nodiscard]] std::string reason() const;

  // How long a release may wait for the operator's reset that allows it
  // (the two travel on different topics, in either order).
  static constexpr std::int64_t kConfirmWindowNs = 2'000'000'000;

 private:
  struct Latch {
    msg::EStop latest{};
    std::uint64_t writer = 0;        // SampleInfo::writer_key of the sample that engaged it
    std::int64_t engaged_ns = 0;     // CLOCK_MONOTONIC when the engagement arrived
    std::int64_t pending_ns = 0;     // a release from another writer waits for a reset since then
  };
  void on_sample(const msg::EStop& e, const dds::SampleInfo& info);
  void on_input(const msg::OperatorInput& in, const dds::SampleInfo& info);
  // With mutex_ held in `lock` (and callback_mutex_ by the caller): the
  // combined state; unlocks, then runs the callbacks.
  void update(std::unique_lock<std::mutex>& lock, const std::vector<std::string>& refused);

  std::function<void(bool, const std::string&)> on_change_;
  std::string ignore_source_;
  std::function<void(const std::string&)> on_refused_;
  std::mutex callback_mutex_;
  mutable std::mutex mutex_;
  std::map<std::string, Latch> latest_;  // by header.source
  std::int64_t last_reset_ns_ = 0;       // CLOCK_MONOTONIC of the operator's last reset, 0 none
  bool secured_ = false;                 // the participant runs DDS Security: releases need an identity
  ResetButton reset_;
  std::atomic<bool> engaged_{false};
  dds::Reader<msg::EStop> reader_;
  dds::Reader<msg::OperatorInput> resets_;
};

// Engages or releases this process's own e-stop.
class EStopSwitch {
 public:
  explicit EStopSwitch(const dds::Participant& p);
  void engage(std::string_view reason);
  void release();
  [[nodiscard]] bool engaged() const { return engaged_; }

 private:
  dds::Writer<msg::EStop> writer_;
  bool engaged_ = false;
};

}  // namespace chassis::service
