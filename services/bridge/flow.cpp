#include "flow.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace chassis::bridge {

namespace {
constexpr std::array<std::string_view, kPriorityCount> kNames{"safety", "events", "commands", "state", "bulk"};
}

std::string_view to_string(Priority p) { return kNames[static_cast<std::size_t>(p)]; }

std::optional<Priority> parse_priority(std::string_view s) {
  for (std::size_t i = 0; i < kNames.size(); ++i) {
    if (kNames[i] == s) return static_cast<Priority>(i);
  }
  return std::nullopt;
}

void ClientQueues::add(std::uint32_t subscription, std::uint32_t channel, QueuePolicy policy) {
  remove(subscription);
  Queue q;
  q.subscription = subscription;
  q.channel = channel;
  q.policy = policy;
  q.policy.depth = std::max<std::uint32_t>(policy.depth, 1);
  queues_.push_back(std::move(q));
}

void ClientQueues::remove(std::uint32_t subscription) {
  auto it = std::find_if(queues_.begin(), queues_.end(), [&](const Queue& q) { return q.subscription == subscription; });
  if (it == queues_.end()) return;
  for (const auto& s : it->items) bytes_ -= frame_bytes(*s);
  queues_.erase(it);
}

bool ClientQueues::has(std::uint32_t subscription) const { return find(subscription) != nullptr; }

ClientQueues::Queue* ClientQueues::find(std::uint32_t subscription) {
  for (auto& q : queues_) {
    if (q.subscription == subscription) return &q;
  }
  return nullptr;
}

const ClientQueues::Queue* ClientQueues::find(std::uint32_t subscription) const {
  for (const auto& q : queues_) {
    if (q.subscription == subscription) return &q;
  }
  return nullptr;
}

void ClientQueues::drop_front(Queue& q) {
  bytes_ -= frame_bytes(*q.items.front());
  q.items.pop_front();
  ++q.counts.dropped;
  ++dropped_;
}

void ClientQueues::drop_stale(Queue& q, std::int64_t now_mono_ns) {
  if (q.policy.max_age_ns <= 0) return;
  while (!q.items.empty() && now_mono_ns - q.items.front()->mono_ns > q.policy.max_age_ns) drop_front(q);
}

ClientQueues::Queue* ClientQueues::victim() {
  Queue* best = nullptr;
  for (auto& q : queues_) {
    if (q.items.empty()) continue;
    if (best == nullptr || q.policy.priority > best->policy.priority ||
        (q.policy.priority == best->policy.priority && q.items.front()->serial < best->items.front()->serial)) {
      best = &q;
    }
  }
  return best;
}

std::size_t ClientQueues::push(std::uint32_t subscription, SamplePtr s) {
  Queue* q = find(subscription);
  if (q == nullptr || !s) return 0;
  const std::size_t size = frame_bytes(*s);
  const auto refuse = [&] {
    ++q->counts.dropped;
    ++dropped_;
  };
  if (size > budget_) {
    refuse();
    return 1;
  }
  const auto before = q->counts.dropped;
  drop_stale(*q, s->mono_ns);
  std::size_t cost = q->counts.dropped - before;
  // Newest wins within the queue.
  while (q->items.size() >= q->policy.depth) {
    drop_front(*q);
    ++cost;
  }
  // Then the budget, least important first; never for a less important sample.
  while (bytes_ + size > budget_) {
    Queue* v = victim();
    if (v == nullptr || v->policy.priority < q->policy.priority) {
      refuse();
      return cost + 1;
    }
    drop_front(*v);
    ++cost;
  }
  bytes_ += size;
  ++q->counts.queued;
  q->items.push_back(std::move(s));
  return cost;
}

std::optional<ClientQueues::Next> ClientQueues::pop(std::int64_t now_mono_ns) {
  Queue* best = nullptr;
  for (auto& q : queues_) {
    drop_stale(q, now_mono_ns);
    if (q.items.empty()) continue;
    if (best == nullptr || q.policy.priority < best->policy.priority ||
        (q.policy.priority == best->policy.priority && q.items.front()->serial < best->items.front()->serial)) {
      best = &q;
    }
  }
  if (best == nullptr) return std::nullopt;
  Next n{best->subscription, best->channel, std::move(best->items.front())};
  best->items.pop_front();
  bytes_ -= frame_bytes(*n.sample);
  ++best->counts.sent;
  ++sent_;
  return n;
}

QueueCounts ClientQueues::counts(std::uint32_t subscription) const {
  const Queue* q = find(subscription);
  return q == nullptr ? QueueCounts{} : q->counts;
}

std::vector<ClientQueues::Entry> ClientQueues::entries() const {
  std::vector<Entry> out;
  out.reserve(queues_.size());
  for (const auto& q : queues_) out.push_back({q.subscription, q.channel, q.counts, q.items.size()});
  return out;
}

std::size_t SendWindow::update(std::int64_t now_ns, std::size_t unacknowledged) {
  const std::size_t taken = last_ > unacknowledged ? last_ - unacknowledged : 0;
  progressed_ = taken > 0;
  if (last_ns_ != 0 && now_ns > last_ns_) {
    // Exponentially weighted over about a quarter of a second.
    const double dt = static_cast<double>(now_ns - last_ns_) * 1e-9;
    const double alpha = 1.0 - std::exp(-dt / 0.25);
    rate_ += alpha * (static_cast<double>(taken) / dt - rate_);
  }
  last_ns_ = now_ns;
  last_ = unacknowledged;
  const double want = rate_ * static_cast<double>(target_ns_) * 1e-9;
  window_ = std::clamp(static_cast<std::size_t>(want), min_, max_);
  return window_;
}

}  // namespace chassis::bridge
