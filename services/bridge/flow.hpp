// Flow control for one WebSocket client: a send queue per subscription,
// a byte budget over all of them, and the order in which they are emptied.
//
// What foxglove_bridge's users asked for and this gives:
//  - each channel is a keep-last queue of its own depth: when it is full the
//    oldest sample goes (newest wins); high-rate state and setpoints also
//    have a maximum age, past which a waiting sample is dropped rather than
//    sent: a slow client sees fewer WheelState samples, never old ones, and a
//    link that recovers gets the last fraction of a second per channel, not a
//    flood of stale messages — while a burst (DDS delivers in bursts when the
//    machine is busy) to a client that keeps up loses nothing;
//  - one byte budget per client over every queue: when a sample does not fit,
//    samples of the least important class go first (the oldest of them), and
//    a sample is never dropped to make room for a less important one;
//  - the queues are emptied most important class first, and within a class
//    in arrival order, so e-stop, diagnostics and setpoints never wait behind
//    bulk data.
// Every drop is counted per subscription (and so per channel).
//
// Not thread-safe: the bridge guards each client's ClientQueues with the
// client's mutex. No DDS and no sockets here, so it is tested on its own.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string_view>
#include <vector>

namespace chassis::bridge {

// The classes, most important first.
enum class Priority : std::uint8_t {
  Safety,    // the e-stop
  Events,    // diagnostics, health, logger status: rare, each one matters
  Commands,  // the command chain: operator input, setpoints, wheel targets, motor commands
  State,     // high-rate state: wheel state, odometry, controller state, loop statistics
  Bulk,      // everything else
};
inline constexpr int kPriorityCount = 5;
std::string_view to_string(Priority p);  // "safety", "events", "commands", "state", "bulk"
std::optional<Priority> parse_priority(std::string_view s);

// One DDS sample as the bridge forwards it: shared by every client it goes
// to, so a fan-out to several clients copies nothing.
struct Sample {
  std::vector<std::uint8_t> cdr;  // serialized, with its encapsulation header, as received
  std::int64_t timestamp_ns = 0;  // the frame's timestamp (the bridge's time base at reception)
  std::int64_t receive_ns = 0;    // wall clock when the bridge took it (latency figures)
  std::int64_t mono_ns = 0;       // CLOCK_MONOTONIC then: its age in the queues
  std::uint64_t serial = 0;       // arrival order over all channels
};
using SamplePtr = std::shared_ptr<const Sample>;

// The bytes a sample takes in a client's budget: its frame, header included.
inline constexpr std::size_t kFrameHeaderBytes = 13;  // opcode, subscription id, timestamp
inline std::size_t frame_bytes(const Sample& s) { return s.cdr.size() + kFrameHeaderBytes; }

struct QueuePolicy {
  Priority priority = Priority::Bulk;
  std::uint32_t depth = 1;      // keep-last depth of this subscription's queue, >= 1
  std::int64_t max_age_ns = 0;  // a sample waiting longer is dropped; 0: no limit
};

struct QueueCounts {
  std::uint64_t queued = 0;   // accepted into the queue
  std::uint64_t sent = 0;     // taken out to be sent
  std::uint64_t dropped = 0;  // overwritten by a newer sample, too old, evicted for a more important one, or refused
};

class ClientQueues {
 public:
  explicit ClientQueues(std::size_t budget_bytes) : budget_(budget_bytes) {}

  // A queue for a new subscription to `channel`; replaces one of the same id.
  void add(std::uint32_t subscription, std::uint32_t channel, QueuePolicy policy);
  // Drops the subscription's queue (what it still held is not counted as dropped).
  void remove(std::uint32_t subscription);
  [[nodiscard]] bool has(std::uint32_t subscription) const;

  // Queues `s` for `subscription` (ignored when there is no such queue).
  // Returns how many samples this cost, the refused one included. Ages are
  // judged against `s->mono_ns`.
  std::size_t push(std::uint32_t subscription, SamplePtr s);

  struct Next {
    std::uint32_t subscription = 0;
    std::uint32_t channel = 0;
    SamplePtr sample;
  };
  // The next sample to send: most important class first, then oldest;
  // samples older than their queue's maximum age at `now_mono_ns` are
  // dropped on the way.
  std::optional<Next> pop(std::int64_t now_mono_ns);

  [[nodiscard]] bool empty() const { return bytes_ == 0; }
  [[nodiscard]] std::size_t bytes() const { return bytes_; }
  [[nodiscard]] std::size_t budget() const { return budget_; }
  [[nodiscard]] std::uint64_t dropped() const { return dropped_; }
  [[nodiscard]] std::uint64_t sent() const { return sent_; }
  // Counts of one subscription; zero when there is none.
  [[nodiscard]] QueueCounts counts(std::uint32_t subscription) const;

  // Every subscription with its channel and counts, for status reports.
  struct Entry {
    std::uint32_t subscription;
    std::uint32_t channel;
    QueueCounts counts;
    std::size_t waiting;  // samples queued now
  };
  [[nodiscard]] std::vector<Entry> entries() const;

 private:
  struct Queue {
    std::uint32_t subscription = 0;
    std::uint32_t channel = 0;
    QueuePolicy policy;
    std::deque<SamplePtr> items;
    QueueCounts counts;
  };
  Queue* find(std::uint32_t subscription);
  [[nodiscard]] const Queue* find(std::uint32_t subscription) const;
  void drop_front(Queue& q);
  void drop_stale(Queue& q, std::int64_t now_mono_ns);
  // The queue whose front would be evicted first: least important class,
  // then oldest front. Null when everything is empty.
  Queue* victim();

  std::size_t budget_;
  std::size_t bytes_ = 0;
  std::uint64_t dropped_ = 0, sent_ = 0;
  std::vector<Queue> queues_;  // a client has tens of subscriptions: linear search is fastest
};

// How many bytes a client may have unacknowledged at once (sent, still in
// the WebSocket library's or the kernel's queue): what it took in the last
// `target_ns` at the rate it has been taking data, within [min, max]. A fast
// local client gets room for a tenth of a second of its stream; a slow link
// gets little, so what waits for it waits in its queues, where staleness is
// judged, not in socket buffers.
class SendWindow {
 public:
  SendWindow(std::size_t min_bytes, std::size_t max_bytes, std::int64_t target_ns)
      : min_(min_bytes), max_(std::max(max_bytes, min_bytes)), target_ns_(target_ns) {}
  // At the start of a pump, with what is unacknowledged now; returns the window.
  std::size_t update(std::int64_t now_ns, std::size_t unacknowledged);
  // What was unacknowledged when the pump stopped.
  void stopped_at(std::size_t unacknowledged) { last_ = unacknowledged; }
  // The last update saw bytes acknowledged.
  [[nodiscard]] bool progressed() const { return progressed_; }
  [[nodiscard]] double rate_bytes_per_s() const { return rate_; }
  [[nodiscard]] std::size_t window() const { return window_; }

 private:
  std::size_t min_, max_;
  std::int64_t target_ns_;
  std::size_t window_ = min_;
  std::size_t last_ = 0;
  std::int64_t last_ns_ = 0;
  double rate_ = 0;
  bool progressed_ = false;
};

}  // namespace chassis::bridge
