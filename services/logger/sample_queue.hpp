// Samples from the DDS threads to the recorder's writer thread: appended under
// a mutex (a short critical section, no allocation once warm), taken a whole
// batch at a time by swapping buffers.
#pragma once

#include <atomic>
#include <cstdint>
#include <mutex>
#include <span>
#include <vector>

namespace chassis::logger {

class SampleQueue {
 public:
  struct Sample {
    std::uint32_t topic;
    std::int64_t log_ns;
    std::int64_t publish_ns;
    std::size_t offset;
    std::uint32_t size;
  };
  struct Batch {
    std::vector<Sample> samples;
    std::vector<std::uint8_t> bytes;
    void clear() {
      samples.clear();
      bytes.clear();
    }
  };
  explicit SampleQueue(std::uint64_t max_bytes) : max_bytes_(max_bytes) {}
  // False (and counted as dropped) when the writer thread is that far behind.
  bool push(std::uint32_t topic, std::int64_t log_ns, std::int64_t publish_ns, std::span<const std::uint8_t> cdr);
  // Hands over everything queued; `out` must be empty (its capacity is reused).
  void take(Batch& out);
  [[nodiscard]] std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

 private:
  std::mutex mutex_;
  Batch in_;
  std::uint64_t max_bytes_;
  std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace chassis::logger
