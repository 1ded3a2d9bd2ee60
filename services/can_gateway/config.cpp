#include "config.hpp"

#include <algorithm>
#include <cstdio>
#include <map>
#include <memory>

#include "chassis/core/format.hpp"
#include "chassis/core/units.hpp"

namespace chassis::can_gateway {

using units::ms_to_ns;

GatewayConfig load_config(const config::Node& root,
                          const std::function<std::filesystem::path(const std::string&)>& resolve) {
  GatewayConfig c;
  c.bus = root.get<std::string>("bus");
  c.bitrate_bps = root.get_or<double>("bitrate_bps", 500'000, config::in_range(10'000.0, 1'000'000.0));
  c.max_bus_load = root.get_or<double>("max_bus_load_pct", 70, config::in_range(1.0, 100.0)) / 100.0;
  const config::Node rate = root.at("rate_hz");
  c.rate_hz = root.get<double>("rate_hz", config::in_range(1.0, 1000.0));
  c.sync_period_ns = ms_to_ns(root.get_or<double>("sync_period_ms", 1000.0 / c.rate_hz, config::in_range(0.0, 1000.0)));
  c.command_timeout_ns = ms_to_ns(root.get_or<double>("command_timeout_ms", 100, config::in_range(1.0, 2000.0)));
  c.rearm_speed_radps = root.get_or<double>("rearm_speed_radps", 0.05, config::in_range(0.0, 5.0));
  c.latch_at_start = root.get_or<bool>("latch_at_start", true);
  if (auto v = root.find<std::string>("vehicle")) c.vehicle_file = resolve(*v).string();
  c.priority = root.get_or<int>("priority", 0, config::in_range(0, 99));
  if (auto m = root.child("master_heartbeat")) {
    c.master_node = m->get<canopen::NodeId>("node_id", config::in_range<canopen::NodeId>(1, canopen::kMaxNodeId));
    c.master_heartbeat_ns = ms_to_ns(m->get<double>("period_ms", config::in_range(1.0, 65'535.0)));
  }
  c.timeout_scale = root.get_or<double>("timeout_scale", 1.0, config::in_range(1.0, 20.0));
  const config::Node drives = root.at("drives");
  c.drives = canopen::load_drives_file(resolve(drives.as<std::string>()));
  if (c.timeout_scale != 1.0) {
    // One scaled copy per profile, shared by the drives that use it.
    std::map<const canopen::DriveProfile*, std::shared_ptr<const canopen::DriveProfile>> scaled;
    auto scale = [&](std::int64_t& ns) { ns = static_cast<std::int64_t>(static_cast<double>(ns) * c.timeout_scale); };
    for (auto& d : c.drives) {
      auto& s = scaled[d.profile.get()];
      if (!s) {
        auto p = std::make_shared<canopen::DriveProfile>(*d.profile);
        scale(p->heartbeat_timeout_ns);
        scale(p->sdo_timeout_ns);
        scale(p->boot_timeout_ns);
        scale(p->enable_timeout_ns);
        scale(p->drive_watchdog_ns);
        for (auto& t : p->tpdos) {
          if (t.timeout_ns == 0) {
            // DriveLink's default, three periods, made explicit so it scales too.
            const std::int64_t control = ms_to_ns(1000.0 / c.rate_hz);
            const std::int64_t period = t.transmission == canopen::Transmission::Sync ? c.sync_period_ns * t.sync_every : t.period_ns;
            t.timeout_ns = 3 * std::max(period, control);
          }
          scale(t.timeout_ns);
        }
        s = p;
      }
      d.profile = s;
    }
  }

  const std::int64_t period_ns = ms_to_ns(1000.0 / c.rate_hz);
  if (c.command_timeout_ns < 2 * period_ns) {
    root.at("command_timeout_ms").fail("must be at least two control periods (" + format("%.1f", 2000.0 / c.rate_hz) +
                                       " ms at rate_hz " + format("%g", c.rate_hz) + "), or every jitter is a stale command");
  }
  for (const auto& d : c.drives) {
    const auto& p = *d.profile;
    for (const auto& t : p.tpdos) {
      if (t.transmission == canopen::Transmission::Sync && c.sync_period_ns == 0) {
        (root.has("sync_period_ms") ? root.at("sync_period_ms") : root)
            .fail("profile '" + p.name + "' (" + p.source + ") sends TPDO '" + t.name +
                  "' on SYNC: it needs a sync_period_ms > 0");
      }
    }
    if (p.drive_watchdog_ns > 0 && p.drive_watchdog_ns < 3 * period_ns) {
      rate.fail("the drives' own watchdog (drive_watchdog_ms " + format("%.0f", 1e-6 * static_cast<double>(p.drive_watchdog_ns)) +
                " in profile '" + p.name + "') trips after less than three control periods at this rate; raise rate_hz or the watchdog");
    }
  }
  if (c.master_node != 0) {
    for (const auto& d : c.drives) {
      if (d.node == c.master_node) root.at("master_heartbeat").at("node_id").fail("node id " + std::to_string(c.master_node) + " is drive '" + d.name + "'");
    }
  }
  const auto load = bus_load(c);
  if (load.load > c.max_bus_load) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "this configuration would load the bus to %.1f %%, %.1f points over the %.0f %% limit; ",
                  100 * load.load, 100 * (load.load - c.max_bus_load), 100 * c.max_bus_load);
    rate.fail(std::string(buf) + load.describe(3) +
              ". Lower rate_hz, raise bitrate_bps (if the bus runs faster), send TPDOs less often in the profile, "
              "or raise max_bus_load_pct");
  }
  return c;
}

}  // namespace chassis::can_gateway
