// The pre-event window: while the recorder is paused, the last few seconds of
// samples are kept in memory, so that an EVENT writes what led up to it.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <span>
#include <vector>

namespace chassis::logger {

class PreEventWindow {
 public:
  struct Sample {
    std::uint32_t topic;
    std::int64_t log_ns, publish_ns;
    std::vector<std::uint8_t> data;
  };

  explicit PreEventWindow(double seconds) : span_ns_(static_cast<std::int64_t>(seconds * 1e9)) {}

  void add(std::uint32_t topic, std::int64_t log_ns, std::int64_t publish_ns, std::span<const std::uint8_t> data);
  // Drops what is older than the window, counted back from the newest sample.
  void trim();
  // Hands over the samples of the window before `now_ns` (log time), oldest
  // first, and starts afresh; returns how many there were.
  std::size_t drain(std::int64_t now_ns, const std::function<void(const Sample&)>& write);
  void clear() { samples_.clear(); }
  [[nodiscard]] bool empty() const { return samples_.empty(); }
  [[nodiscard]] std::size_t size() const { return samples_.size(); }

 private:
  std::int64_t span_ns_;
  std::deque<Sample> samples_;
};

}  // namespace chassis::logger
