#include "event_window.hpp"

namespace chassis::logger {

void PreEventWindow::add(std::uint32_t topic, std::int64_t log_ns, std::int64_t publish_ns,
                         std::span<const std::uint8_t> data) {
  samples_.push_back({topic, log_ns, publish_ns, {data.begin(), data.end()}});
}

void PreEventWindow::trim() {
  if (samples_.empty()) return;
  const auto from = samples_.back().log_ns - span_ns_;
  while (!samples_.empty() && samples_.front().log_ns < from) samples_.pop_front();
}

std::size_t PreEventWindow::drain(std::int64_t now_ns, const std::function<void(const Sample&)>& write) {
  const auto from = now_ns - span_ns_;
  std::size_t n = 0;
  for (const auto& s : samples_) {
    if (s.log_ns < from) continue;
    write(s);
    ++n;
  }
  samples_.clear();
  return n;
}

}  // namespace chassis::logger
