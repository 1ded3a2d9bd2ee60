#include "chassis/canopen_sim/network.hpp"

#include <algorithm>
#include <array>

#include "chassis/core/clock.hpp"

namespace chassis::canopen_sim {

using canopen::DriveConfig;

VirtualDriveNetwork::VirtualDriveNetwork(std::unique_ptr<can::Bus> bus, std::int64_t cycle_ns)
    : bus_(std::move(bus)), cycle_ns_(cycle_ns) {}

VirtualDriveNetwork::~VirtualDriveNetwork() { stop(); }

VirtualDrive& VirtualDriveNetwork::add(DriveConfig config, DrivePlant& plant) {
  std::lock_guard lock(mutex_);
  drives_.push_back(std::make_unique<VirtualDrive>(std::move(config), plant));
  return *drives_.back();
}

void VirtualDriveNetwork::send(std::vector<can::Frame>& out) {
  for (const auto& f : out) bus_->send(f);
  out.clear();
}

void VirtualDriveNetwork::start() {
  {
    std::lock_guard lock(mutex_);
    std::vector<can::Frame> out;
    for (auto& d : drives_) d->power_on(clock::monotonic_ns(), out);
    send(out);
  }
  stop_ = false;
  thread_ = std::thread([this] { run(); });
}

void VirtualDriveNetwork::stop() {
  stop_ = true;
  if (thread_.joinable()) {
    bus_->wake();
    thread_.join();
  }
}

void VirtualDriveNetwork::with(
    const std::function<void(std::vector<std::unique_ptr<VirtualDrive>>&, std::int64_t, std::vector<can::Frame>&)>& fn) {
  std::lock_guard lock(mutex_);
  std::vector<can::Frame> out;
  fn(drives_, clock::monotonic_ns(), out);
  send(out);
}

can::BusStats VirtualDriveNetwork::bus_stats() const {
  std::lock_guard lock(mutex_);
  return bus_->stats();
}

void VirtualDriveNetwork::run() {
  std::array<can::Frame, 64> in{};
  std::vector<can::Frame> out;
  std::int64_t next = clock::monotonic_ns();
  while (!stop_) {
    const std::int64_t now = clock::monotonic_ns();
    const std::size_t n = bus_->receive(in, std::max<std::int64_t>(0, next - now));
    std::lock_guard lock(mutex_);
    const std::int64_t t = clock::monotonic_ns();
    for (std::size_t i = 0; i < n; ++i) {
      for (auto& d : drives_) d->on_frame(in[i], t, out);
    }
    if (t >= next) {
      for (auto& d : drives_) d->poll(t, out);
      next += cycle_ns_ * (1 + (t - next) / cycle_ns_);
    }
    send(out);
  }
}

}  // namespace chassis::canopen_sim
