#include "sample_queue.hpp"

namespace chassis::logger {

bool SampleQueue::push(std::uint32_t topic, std::int64_t log_ns, std::int64_t publish_ns,
                       std::span<const std::uint8_t> cdr) {
  std::lock_guard lock(mutex_);
  if (in_.bytes.size() + cdr.size() > max_bytes_) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  in_.samples.push_back({topic, log_ns, publish_ns, in_.bytes.size(), static_cast<std::uint32_t>(cdr.size())});
  in_.bytes.insert(in_.bytes.end(), cdr.begin(), cdr.end());
  return true;
}

void SampleQueue::take(Batch& out) {
  std::lock_guard lock(mutex_);
  std::swap(in_, out);
}

}  // namespace chassis::logger
