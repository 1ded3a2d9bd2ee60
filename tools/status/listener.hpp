// What chassis-status listens to, as a piece of its own: the health reports
// of every process and launcher, the RT loops' statistics, diagnostics, the
// latched e-stops, the bridges' status and the participants on the domain
// (its participant's one watch_participants), gathered into an Observed from
// the moment it is made. chassis-status reads it for a few seconds; the
// bridge's status page (services/bridge) keeps one for its whole life.
#pragma once

#include <cstdint>
#include <functional>
#include <mutex>

#include "chassis/dds/dds.hpp"
#include "status.hpp"

namespace chassis::status {

class Listener {
 public:
  // Readers on `p` for every health topic; `max_diagnostics` are kept, newest last.
  explicit Listener(dds::Participant& p, std::size_t max_diagnostics = 1000);
  Listener(const Listener&) = delete;
  Listener& operator=(const Listener&) = delete;

  // Calls `f` with what was heard so far, under the listener's lock.
  void read(const std::function<void(const Observed&)>& f) const;

  // What was heard, judged (see evaluate()), now.
  [[nodiscard]] Report report(const launcher::Deployment* deployment, const Settings& settings) const;

 private:
  mutable std::mutex m_;
  Observed heard_;
  std::size_t max_diagnostics_;
  dds::Reader<msg::ServiceStatus> services_;
  dds::Reader<msg::LauncherStatus> launchers_;
  dds::Reader<msg::LoopStats> loops_;
  dds::Reader<msg::Diagnostic> diagnostics_;
  dds::Reader<msg::EStop> estops_;
  dds::Reader<msg::BridgeStatus> bridges_;
};

}  // namespace chassis::status
