#include "chassis/can/virtual_bus.hpp"

#include <algorithm>
#include <condition_variable>
#include <ctime>
#include <deque>
#include <mutex>
#include <vector>

#include "chassis/can/backlog.hpp"
#include "chassis/core/clock.hpp"

namespace chassis::can {
namespace {

using clock::monotonic_ns;

// A reader that stops reading must not make the bus grow without bound; a
// real controller's receive FIFO overflows too.
constexpr std::size_t kInboundLimit = 4096;
constexpr std::size_t kTraceLimit = 1 << 20;

}  // namespace

class VirtualNodeImpl;

struct VirtualBus::Medium {
  std::string name;
  std::mutex mutex;
  std::vector<VirtualNodeImpl*> nodes;
  std::deque<Frame> trace;

  void deliver_locked(const VirtualNodeImpl* from, Frame f);
};

class VirtualNodeImpl final : public Bus {
 public:
  VirtualNodeImpl(std::shared_ptr<VirtualBus::Medium> m, std::string node) : m_(std::move(m)), node_(std::move(node)) {
    std::lock_guard lock(m_->mutex);
    m_->nodes.push_back(this);
  }
  ~VirtualNodeImpl() override {
    std::lock_guard lock(m_->mutex);
    std::erase(m_->nodes, this);
  }

  SendResult send(const Frame& f) override {
    std::lock_guard lock(m_->mutex);
    if (auto why = invalid_reason(f)) {
      last_error_ = "send " + to_string(f) + ": " + *why;
      ++stats_.tx_failed;
      return SendResult::Failed;
    }
    if (!backlog_.empty()) flush_locked();
    if (backlog_.empty() && write_locked(f) == TxBacklog::Write::Ok) return SendResult::Sent;
    ++stats_.tx_deferred;
    if (backlog_.put(f)) ++stats_.tx_superseded;
    return SendResult::Deferred;
  }

  std::size_t receive(std::span<Frame> out, std::int64_t timeout_ns) override {
    std::unique_lock lock(m_->mutex);
    const auto ready = [&] { return !inbound_.empty() || woken_; };
    if (!ready() && timeout_ns != 0) {
      if (timeout_ns < 0) {
        cv_.wait(lock, ready);
      } else {
        cv_.wait_for(lock, std::chrono::nanoseconds(timeout_ns), ready);
      }
    }
    woken_ = false;
    std::size_t n = 0;
    while (n < out.size() && !inbound_.empty()) {
      out[n++] = inbound_.front();
      inbound_.pop_front();
    }
    return n;
  }

  void wake() override {
    {
      std::lock_guard lock(m_->mutex);
      woken_ = true;
    }
    cv_.notify_all();
  }

  void set_filters(std::span<const Filter> filters) override {
    std::lock_guard lock(m_->mutex);
    filters_.assign(filters.begin(), filters.end());
  }
  void set_error_reporting(bool on) override {
    std::lock_guard lock(m_->mutex);
    errors_ = on;
  }
  [[nodiscard]] std::size_t backlog() const override {
    std::lock_guard lock(m_->mutex);
    return backlog_.size();
  }
  [[nodiscard]] BusStats stats() const override {
    std::lock_guard lock(m_->mutex);
    BusStats s = stats_;
    s.tx_dropped = backlog_.dropped();
    s.tx_failed += backlog_.failed();
    return s;
  }
  [[nodiscard]] std::string name() const override { return "virtual:" + m_->name + "/" + node_; }
  [[nodiscard]] std::string last_error() const override {
    std::lock_guard lock(m_->mutex);
    return last_error_;
  }

  // ---- medium side, under m_->mutex ----
  void offer_locked(const Frame& f) {
    if (f.error ? !errors_ : !accepts(f)) return;
    if (inbound_.size() >= kInboundLimit) {
      ++stats_.rx_dropped;
      return;
    }
    if (f.error) {
      ++stats_.rx_error_frames;
    } else {
      ++stats_.rx_frames;
    }
    inbound_.push_back(f);
    cv_.notify_all();
  }

  void hold(std::size_t capacity) {
    std::lock_guard lock(m_->mutex);
    hold_capacity_ = capacity;
    if (capacity == 0) {
      release_locked(held_.size());
      flush_locked();
    }
  }

  void transmit(std::size_t n) {
    std::lock_guard lock(m_->mutex);
    release_locked(n);
    flush_locked();
  }

 private:
  bool accepts(const Frame& f) const {
    if (filters_.empty()) return true;
    return std::any_of(filters_.begin(), filters_.end(), [&](const Filter& flt) { return flt.matches(f); });
  }

  TxBacklog::Write write_locked(const Frame& f) {
    if (hold_capacity_ > 0) {
      if (held_.size() >= hold_capacity_) return TxBacklog::Write::Full;
      held_.push_back(f);
    } else {
      m_->deliver_locked(this, f);
    }
    ++stats_.tx_frames;
    return TxBacklog::Write::Ok;
  }

  void flush_locked() {
    backlog_.flush([this](const Frame& f) { return write_locked(f); });
  }

  void release_locked(std::size_t n) {
    while (n-- > 0 && !held_.empty()) {
      m_->deliver_locked(this, held_.front());
      held_.pop_front();
    }
  }

  std::shared_ptr<VirtualBus::Medium> m_;
  std::string node_;
  std::condition_variable cv_;
  std::deque<Frame> inbound_;
  std::vector<Filter> filters_;
  bool errors_ = true;
  bool woken_ = false;
  std::size_t hold_capacity_ = 0;
  std::deque<Frame> held_;
  TxBacklog backlog_;
  BusStats stats_;
  std::string last_error_;
};

void VirtualBus::Medium::deliver_locked(const VirtualNodeImpl* from, Frame f) {
  f.stamp_ns = monotonic_ns();
  if (trace.size() >= kTraceLimit) trace.pop_front();
  trace.push_back(f);
  for (auto* n : nodes) {
    if (n != from) n->offer_locked(f);
  }
}

VirtualBus::VirtualBus(std::string name) : medium_(std::make_shared<Medium>()) { medium_->name = std::move(name); }
VirtualBus::~VirtualBus() = default;

std::unique_ptr<Bus> VirtualBus::open(std::string node_name) {
  return std::make_unique<VirtualNodeImpl>(medium_, std::move(node_name));
}

void VirtualBus::inject(const Frame& f) {
  std::lock_guard lock(medium_->mutex);
  medium_->deliver_locked(nullptr, f);
}

std::vector<Frame> VirtualBus::trace() const {
  std::lock_guard lock(medium_->mutex);
  return {medium_->trace.begin(), medium_->trace.end()};
}

void VirtualBus::clear_trace() {
  std::lock_guard lock(medium_->mutex);
  medium_->trace.clear();
}

namespace {
VirtualNodeImpl& as_virtual(Bus& b) {
  auto* v = dynamic_cast<VirtualNodeImpl*>(&b);
  if (v == nullptr) throw BusError("VirtualNode: " + b.name() + " is not a node of a VirtualBus");
  return *v;
}
}  // namespace

void VirtualNode::hold_transmit_queue(Bus& node, std::size_t capacity) { as_virtual(node).hold(capacity); }
void VirtualNode::transmit(Bus& node, std::size_t n) { as_virtual(node).transmit(n); }

}  // namespace chassis::can
