// can_gateway's configuration: what the file says (services/can_gateway/README.md
// lists the keys), checked when it is read, and the bus load it would cause.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "chassis/canopen/bus_load.hpp"
#include "chassis/canopen/profile.hpp"
#include "chassis/config/config.hpp"

namespace chassis::can_gateway {

struct GatewayConfig {
  std::string bus = "socketcan:can0";
  double bitrate_bps = 500'000;      // as set on the interface; for the load estimate
  double max_bus_load = 0.70;        // refuse configurations above this
  double rate_hz = 100;              // RPDO refresh and WheelState rate
  std::int64_t sync_period_ns = 10'000'000;  // 0: no SYNC
  std::int64_t command_timeout_ns = 100'000'000;
  double rearm_speed_radps = 0.05;   // after a stop, a command this small (or smaller) re-arms
  // Started (or restarted), the drives follow no command until an operator's
  // reset received after start-up (docs/safety.md); the e-stop holds till then.
  bool latch_at_start = false;  // the service reads latch_at_start, default true
  // The vehicle file whose ranges bound MotorCommands (the door rule); "" = none.
  std::string vehicle_file;
  // Our own heartbeat (CiA 301 NMT master heartbeat): node id and period; 0 = none.
  canopen::NodeId master_node = 0;
  std::int64_t master_heartbeat_ns = 0;
  std::vector<canopen::DriveConfig> drives;
  int priority = 0;                  // SCHED_FIFO priority of the I/O thread; 0 = normal scheduling
  // Every supervision timeout of the profiles (heartbeat, SDO, boot,
  // enable, TPDO staleness, the drives' own watchdog) times this: margin
  // for simulated drives on an emulated machine; 1 on a vehicle.
  double timeout_scale = 1.0;

  // The RPDOs' rate limit: a new command is sent at once while a token
  // bucket (one token per min_tx_interval, at most two saved) allows, so a
  // faster upstream cannot overload the bus and the average never exceeds
  // 1 / min_tx_interval; without new commands the last is repeated every
  // 1 / rate_hz.
  [[nodiscard]] std::int64_t min_tx_interval_ns() const {
    return static_cast<std::int64_t>(0.9e9 / rate_hz);
  }
};

// Reads the configuration (paths relative to the file through `resolve`),
// checks the bus load and throws config::Error at `rate_hz` when it exceeds
// max_bus_load_pct, saying by how much.
GatewayConfig load_config(const config::Node& root,
                          const std::function<std::filesystem::path(const std::string&)>& resolve);

// Every frame this configuration puts on the bus, and how often.
std::vector<canopen::FrameStream> frame_streams(const GatewayConfig& c);
canopen::BusLoad bus_load(const GatewayConfig& c);

}  // namespace chassis::can_gateway
