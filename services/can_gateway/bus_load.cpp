// The frames a configuration puts on the bus, and the load they make: checked
// when the configuration is read, reported at start-up.
#include <cstdio>

#include "config.hpp"

namespace chassis::can_gateway {

std::vector<canopen::FrameStream> frame_streams(const GatewayConfig& c) {
  std::vector<canopen::FrameStream> s;
  const double sync_hz = c.sync_period_ns > 0 ? 1e9 / static_cast<double>(c.sync_period_ns) : 0.0;
  const double rpdo_hz = 1e9 / static_cast<double>(c.min_tx_interval_ns());
  char id[16];
  for (const auto& d : c.drives) {
    for (const auto& p : d.profile->rpdos) {
      std::snprintf(id, sizeof id, "0x%03X", p.cob_id.resolve(d.node));
      s.push_back({d.name + " " + p.name + " " + id, p.dlc, false, rpdo_hz});
    }
    for (const auto& p : d.profile->tpdos) {
      std::snprintf(id, sizeof id, "0x%03X", p.cob_id.resolve(d.node));
      s.push_back({d.name + " " + p.name + " " + id, p.dlc, false, p.rate_hz(sync_hz, c.rate_hz, false)});
    }
    s.push_back({d.name + " heartbeat", 1, false, 1e9 / static_cast<double>(d.profile->heartbeat_period_ns)});
  }
  if (sync_hz > 0) s.push_back({"SYNC 0x080", 0, false, sync_hz});
  if (c.master_heartbeat_ns > 0) s.push_back({"master heartbeat", 1, false, 1e9 / static_cast<double>(c.master_heartbeat_ns)});
  return s;
}

canopen::BusLoad bus_load(const GatewayConfig& c) { return canopen::estimate_bus_load(frame_streams(c), c.bitrate_bps); }

}  // namespace chassis::can_gateway
