// The latched e-stop every service obeys (docs/architecture.md §5). Any process may engage
// it; it holds while the latest sample of any writer says engaged, and a
// late-joining process learns the current state (transient-local).
#pragma once

#include <atomic>
#include <functional>
#include <map>
#include <mutex>
#include <string>

#include "chassis/dds/dds.hpp"
#include "chassis/msg/types.hpp"

namespace chassis::service {

class EStopMonitor {
 public:
  // `on_change` runs on the DDS listener thread when the combined state flips.
  // Samples from `ignore_source` (a header.source, usually this process's own
  // name) do not count: a process that latches its own e-stop until a reset
  // watches only the others'.
  explicit EStopMonitor(const dds::Participant& p, std::function<void(bool engaged, const std::string& why)> on_change = {},
                        std::string ignore_source = {});

  // Lock-free; safe to call from a real-time loop.
  [[nodiscard]] bool engaged() const noexcept { return engaged_.load(std::memory_order_acquire); }
  // Who engaged it and why, "" when released.
  [[nodiscard]] std::string reason() const;

 private:
  void on_sample(const msg::EStop& e);

  std::function<void(bool, const std::string&)> on_change_;
  std::string ignore_source_;
  mutable std::mutex mutex_;
  std::map<std::string, msg::EStop> latest_;  // by header.source
  std::atomic<bool> engaged_{false};
  dds::Reader<msg::EStop> reader_;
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
