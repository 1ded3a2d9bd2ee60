// Simulated drives on one bus, run by a thread of their own.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "chassis/can/bus.hpp"
#include "chassis/canopen_sim/virtual_drive.hpp"

namespace chassis::canopen_sim {

// Virtual drives on one bus, run by a thread of their own at a fixed cycle
// (1 ms by default): frames in, drive cycles, frames out.
class VirtualDriveNetwork {
 public:
  explicit VirtualDriveNetwork(std::unique_ptr<can::Bus> bus, std::int64_t cycle_ns = 1'000'000);
  ~VirtualDriveNetwork();
  VirtualDriveNetwork(const VirtualDriveNetwork&) = delete;
  VirtualDriveNetwork& operator=(const VirtualDriveNetwork&) = delete;

  // Before start().
  VirtualDrive& add(canopen::DriveConfig config, DrivePlant& plant);
  // Powers every drive on (boot-up messages) and starts the thread.
  void start();
  void stop();

  // Runs fn(drives, now_ns, out) on the network's state between cycles
  // (fault injection from a test); frames it appends go on the bus.
  void with(const std::function<void(std::vector<std::unique_ptr<VirtualDrive>>&, std::int64_t, std::vector<can::Frame>&)>& fn);
  [[nodiscard]] can::BusStats bus_stats() const;

 private:
  void run();
  void send(std::vector<can::Frame>& out);

  std::unique_ptr<can::Bus> bus_;
  std::int64_t cycle_ns_;
  std::vector<std::unique_ptr<VirtualDrive>> drives_;
  mutable std::mutex mutex_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
};

}  // namespace chassis::canopen_sim
