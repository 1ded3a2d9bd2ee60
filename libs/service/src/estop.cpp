#include "chassis/service/estop.hpp"

#include "chassis/core/clock.hpp"
#include "chassis/service/topics.hpp"

namespace chassis::service {
namespace {

// Who may reset: under DDS Security, only writers with an authenticated
// identity, whoever chose the operators.
Operators operators_for(const dds::Participant& p, std::optional<Operators> given) {
  Operators o = given ? std::move(*given) : Operators::from_environment(p.secure());
  if (p.secure() && !o.secured()) o = Operators(o.entries(), true);
  return o;
}

}  // namespace

EStopMonitor::EStopMonitor(const dds::Participant& p, std::function<void(bool, const std::string&)> on_change,
                           std::string ignore_source, std::function<void(const std::string&)> on_refused,
                           std::optional<Operators> operators)
    : on_change_(std::move(on_change)),
      ignore_source_(std::move(ignore_source)),
      on_refused_(std::move(on_refused)),
      secured_(p.secure()),
      reset_(operators_for(p, std::move(operators))),
      reader_(topics::reader(p, topics::estop,
                             [this](const msg::EStop& e, const dds::SampleInfo& i) { on_sample(e, i); })),
      resets_(topics::reader(p, topics::operator_input,
                             [this](const msg::OperatorInput& in, const dds::SampleInfo& i) { on_input(in, i); })) {}

void EStopMonitor::on_sample(const msg::EStop& e, const dds::SampleInfo& info) {
  const std::string source = e.header.source.str();
  if (!ignore_source_.empty() && source == ignore_source_) return;
  const std::int64_t now = clock::monotonic_ns();
  std::vector<std::string> refused;
  std::lock_guard order(callback_mutex_);
  {
    std::unique_lock lock(mutex_);
    Latch& l = latest_[source];
    if (e.engaged) {
      l.latest = e;
      l.writer = info.writer_key;
      l.engaged_ns = now;
      l.pending_ns = 0;
    } else if (!l.latest.engaged) {
      l.latest = e;
    } else {
      const std::string identity = writer_identity(info);
      const bool same_writer = info.writer_key != 0 && info.writer_key == l.writer;
      if (!identity.empty() && identity != source) {
        refused.push_back("e-stop release under the name '" + source + "' from a writer authenticated as '" +
                          identity + "': refused, the e-stop holds");
      } else if (identity.empty() && secured_) {
        refused.push_back("e-stop release under the name '" + source +
                          "' from a writer with no authenticated identity (no peer of the deployment's keystore) "
                          "under DDS Security: refused, the e-stop holds");
      } else if (same_writer || last_reset_ns_ > l.engaged_ns) {
        l.latest = e;
        l.pending_ns = 0;
      } else {
        l.pending_ns = now;
        refused.push_back("e-stop release under the name '" + source +
                          "' from another writer than the one that engaged it, with no operator reset since: "
                          "not applied (an operator's reset within 2 s would allow it), the e-stop holds");
      }
    }
    update(lock, refused);
  }
}

void EStopMonitor::on_input(const msg::OperatorInput& in, const dds::SampleInfo& info) {
  if (reset_.on_input(in, info) != ResetButton::Edge::Reset) return;
  const std::int64_t now = clock::monotonic_ns();
  std::vector<std::string> refused;
  std::lock_guard order(callback_mutex_);
  std::unique_lock lock(mutex_);
  last_reset_ns_ = now;
  for (auto& [source, l] : latest_) {
    if (l.pending_ns != 0 && now - l.pending_ns <= kConfirmWindowNs) l.latest.engaged = false;
    l.pending_ns = 0;
  }
  update(lock, refused);
}

void EStopMonitor::update(std::unique_lock<std::mutex>& lock, const std::vector<std::string>& refused) {
  bool now = false;
  std::string why;
  for (const auto& [source, l] : latest_) {
    if (l.latest.engaged) {
      now = true;
      if (!why.empty()) why += "; ";
      why += source + ": " + l.latest.reason.str();
    }
  }
  const bool before = engaged_.exchange(now, std::memory_order_acq_rel);
  // The callbacks run outside mutex_ (they may ask for reason()), under
  // callback_mutex_ (held by the caller) so that they see the flips in order.
  lock.unlock();
  if (before != now && on_change_) on_change_(now, why);
  if (on_refused_) {
    for (const auto& r : refused) on_refused_(r);
  }
}

std::string EStopMonitor::reason() const {
  std::lock_guard lock(mutex_);
  std::string why;
  for (const auto& [source, l] : latest_) {
    if (l.latest.engaged) why += (why.empty() ? "" : "; ") + source + ": " + l.latest.reason.str();
  }
  return why;
}

// Nothing is published at start-up: a restarted process must not clear the
// "engaged" its previous instance left in every monitor — only an explicit
// release does (docs/architecture.md §5: recovery only on an explicit reset).
EStopSwitch::EStopSwitch(const dds::Participant& p) : writer_(topics::writer(p, topics::estop)) {}

void EStopSwitch::engage(std::string_view reason) {
  msg::EStop e{};
  e.engaged = true;
  e.reason = reason;
  engaged_ = true;
  writer_.write(e);
}

void EStopSwitch::release() {
  msg::EStop e{};
  e.engaged = false;
  engaged_ = false;
  writer_.write(e);
}

}  // namespace chassis::service
