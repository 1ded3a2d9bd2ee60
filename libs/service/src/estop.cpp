#include "chassis/service/estop.hpp"

#include "chassis/service/topics.hpp"

namespace chassis::service {

EStopMonitor::EStopMonitor(const dds::Participant& p, std::function<void(bool, const std::string&)> on_change,
                           std::string ignore_source)
    : on_change_(std::move(on_change)),
      ignore_source_(std::move(ignore_source)),
      reader_(topics::reader(p, topics::estop, [this](const msg::EStop& e, const dds::SampleInfo&) { on_sample(e); })) {}

void EStopMonitor::on_sample(const msg::EStop& e) {
  if (!ignore_source_.empty() && e.header.source == ignore_source_) return;
  bool now = false;
  std::string why;
  {
    std::lock_guard lock(mutex_);
    latest_[e.header.source.str()] = e;
    for (const auto& [source, s] : latest_) {
      if (s.engaged) {
        now = true;
        if (!why.empty()) why += "; ";
        why += source + ": " + s.reason.str();
      }
    }
  }
  const bool before = engaged_.exchange(now, std::memory_order_acq_rel);
  if (before != now && on_change_) on_change_(now, why);
}

std::string EStopMonitor::reason() const {
  std::lock_guard lock(mutex_);
  std::string why;
  for (const auto& [source, s] : latest_) {
    if (s.engaged) why += (why.empty() ? "" : "; ") + source + ": " + s.reason.str();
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
