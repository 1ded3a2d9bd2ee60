// The CAN face of the simulated vehicle: the four drives as CANopen nodes on
// a CAN bus (chassis::canopen_sim::VirtualDrive, speaking the drive profile the
// gateway is configured with — heartbeat, SDO, PDO mapping, CiA 402 or the
// VCL map, EMCY), each in front of one wheel of chassis::plant. The real
// can_gateway then runs against it: MotorCommands and WheelState are its
// business, not the sim's.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "chassis/can/bus.hpp"
#include "chassis/canopen/profile.hpp"
#include "chassis/canopen_sim/virtual_drive.hpp"
#include "chassis/config/config.hpp"
#include "chassis/dds/dds.hpp"
#include "chassis/plant/plant.hpp"
#include "chassis/service/estop.hpp"
#include "sim_loop.hpp"

namespace chassis::sim {

// One wheel of the plant behind a simulated drive's power stage: motor side
// in, motor side out, through the drive's mounting direction and the plant's
// gearbox.
class PlantWheel final : public canopen_sim::DrivePlant {
 public:
  PlantWheel(plant::Plant& plant, const canopen::DriveConfig& drive);
  void command(double motor_speed_radps, canopen_sim::PowerStage stage, std::int64_t now_ns) override;
  [[nodiscard]] double speed_radps() const override;
  [[nodiscard]] double position_rad() const override;
  [[nodiscard]] double current_a() const override;
  [[nodiscard]] double temperature_c() const override;
  [[nodiscard]] std::uint16_t fault() const override;

 private:
  plant::Plant& plant_;
  int wheel_;
  double direction_;
  double gear_;
  bool cia402_;
};

struct CanSettings {
  std::string bus;  // "socketcan:vcan0"
  std::vector<canopen::DriveConfig> drives;
  int priority = 0;  // SCHED_FIFO priority of the drives' thread; 0 = normal
};

// The `can:` section: bus and drive list. The drive list's gear ratios must
// be the plant's, or the gateway's wheel speeds would not be the wheels'.
CanSettings read_can_settings(const config::Node& can, const std::function<std::filesystem::path(const std::string&)>& resolve,
                              const plant::PlantParams& plant);

// Every plant step runs the drives' cycle (heartbeat, event TPDOs, watchdog)
// and the plant; steps run in small batches when no frame comes, and up to a
// frame's arrival before it is handled. The ground truth is published every
// timing.steps_per_publish steps.
class CanFrontEnd {
 public:
  CanFrontEnd(plant::Plant& plant, can::Bus& bus, const std::vector<canopen::DriveConfig>& drives,
              const service::EStopMonitor& estop, dds::Writer<msg::Odometry>& true_pose, LoopTiming timing,
              LoopCounters& counters);
  void run(const std::atomic<bool>& stop);
  [[nodiscard]] std::uint64_t bad_rpdos() const { return bad_rpdos_.load(std::memory_order_relaxed); }

 private:
  plant::Plant& plant_;
  can::Bus& bus_;
  const service::EStopMonitor& estop_;
  dds::Writer<msg::Odometry>& true_pose_;
  LoopTiming timing_;
  LoopCounters& counters_;
  std::vector<std::unique_ptr<PlantWheel>> wheels_;
  std::vector<std::unique_ptr<canopen_sim::VirtualDrive>> drives_;
  std::atomic<std::uint64_t> bad_rpdos_{0};
};

}  // namespace chassis::sim
