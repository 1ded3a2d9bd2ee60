#include "listener.hpp"

#include "chassis/core/clock.hpp"
#include "chassis/service/topics.hpp"

namespace chassis::status {

namespace {
std::int64_t now() { return clock::monotonic_ns(); }
}  // namespace

Listener::Listener(dds::Participant& p, std::size_t max_diagnostics) : max_diagnostics_(max_diagnostics) {
  // Many writers' latched reports arrive at once when we join: a deep history.
  const auto health = dds::Qos::latched().with_depth(64);
  services_ = dds::Reader<msg::ServiceStatus>(p, topics::service_status.name, health,
                                              [this](const msg::ServiceStatus& s, const dds::SampleInfo& i) {
                                                std::lock_guard l(m_);
                                                heard_.services[s.header.source.str()] = {s, now()};
                                                heard_.stamp(s.header, i.receive_stamp_ns, now());
                                              });
  launchers_ = dds::Reader<msg::LauncherStatus>(p, topics::launcher_status.name, health,
                                                [this](const msg::LauncherStatus& s, const dds::SampleInfo& i) {
                                                  std::lock_guard l(m_);
                                                  heard_.launchers[s.host.str()] = {s, now()};
                                                  heard_.stamp(s.header, i.receive_stamp_ns, now());
                                                });
  loops_ = topics::reader(p, topics::loop_stats, [this](const msg::LoopStats& s, const dds::SampleInfo& i) {
    std::lock_guard l(m_);
    heard_.loops[s.header.source.str()] = {s, now()};
    heard_.stamp(s.header, i.receive_stamp_ns, now());
  });
  diagnostics_ = topics::reader(p, topics::diagnostics, [this](const msg::Diagnostic& d, const dds::SampleInfo& i) {
    std::lock_guard l(m_);
    heard_.diagnostics.push_back({d, now()});
    if (heard_.diagnostics.size() > max_diagnostics_) heard_.diagnostics.erase(heard_.diagnostics.begin());
    heard_.stamp(d.header, i.receive_stamp_ns, now());
  });
  estops_ = topics::reader(p, topics::estop, [this](const msg::EStop& e, const dds::SampleInfo&) {
    std::lock_guard l(m_);
    heard_.estops[e.header.source.str()] = e;
  });
  bridges_ = dds::Reader<msg::BridgeStatus>(p, topics::bridge_status.name, health,
                                            [this](const msg::BridgeStatus& b, const dds::SampleInfo& i) {
                                              std::lock_guard l(m_);
                                              heard_.bridges[b.header.source.str()] = {b, now()};
                                              heard_.stamp(b.header, i.receive_stamp_ns, now());
                                            });
  // Who else is on the domain (strangers: participants not of the
  // deployment; under security, by the identity they authenticated as).
  p.watch_participants([this](const dds::DiscoveredParticipant& d) {
    std::lock_guard l(m_);
    if (d.alive || d.refused) {
      heard_.participants[d.guid] = {d.name, d.identity, d.refused};
    } else {
      heard_.participants.erase(d.guid);
    }
  });
  std::lock_guard l(m_);
  heard_.self = p.name();
  heard_.listen_start_ns = now();
}

void Listener::read(const std::function<void(const Observed&)>& f) const {
  std::lock_guard l(m_);
  f(heard_);
}

Report Listener::report(const launcher::Deployment* deployment, const Settings& settings) const {
  std::lock_guard l(m_);
  return evaluate(heard_, deployment, settings, now(), clock::wall_ns());
}

}  // namespace chassis::status
