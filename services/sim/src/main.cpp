// sim: the simulated vehicle. Stands in for can_gateway and the chassis:
// MotorCommands in, WheelState out, with the four Curtis 1236 drives, the
// chassis dynamics and the wheel encoders of chassis::plant in between.
// See README.md for the topics, the parameters and the behaviour on silence.
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <optional>
#include <mutex>
#include <string>
#include <thread>

#include "chassis/config/config.hpp"
#include "chassis/core/clock.hpp"
#include "chassis/core/log.hpp"
#include "chassis/core/units.hpp"
#include "chassis/plant/plant.hpp"
#include "chassis/service/estop.hpp"
#include "chassis/service/service.hpp"
#include "chassis/service/topics.hpp"
#include "chassis/service/vehicle.hpp"
#include "can_frontend.hpp"
#include "chassis/can/bus.hpp"
#include "chassis/rt/thread_priority.hpp"
#include "frontend.hpp"
#include "sim_config.hpp"
#include "sim_loop.hpp"

namespace chassis::sim {
namespace {

using namespace std::chrono_literals;

// The CAN mode: the four drives as CANopen nodes on a bus, for the real
// can_gateway to drive. MotorCommands and WheelState are the gateway's.
int run_can(service::Service& s, const Settings& settings, const CanSettings& can_settings) {
  plant::Plant plant(settings.plant);
  std::unique_ptr<can::Bus> bus;
  try {
    bus = can::open_bus(can_settings.bus);
  } catch (const can::BusError& e) {
    log::error("%s", e.what());
    return exit_code::kUnavailable;
  }
  service::EStopMonitor estop(s.participant(), [](bool engaged, const std::string& why) {
    if (engaged) {
      log::warn("e-stop engaged (%s): drives quick-stop", why.c_str());
    } else {
      log::info("e-stop released");
    }
  });
  auto truth = topics::writer(s.participant(), topics::true_pose);
  LoopCounters counters;
  CanFrontEnd front(plant, *bus, can_settings.drives, estop, truth, settings.timing, counters);
  std::atomic<bool> stop{false};
  std::thread thread([&] {
    if (std::string why; !rt::set_thread_fifo(can_settings.priority, &why)) log::warn("simulated drives: %s", why.c_str());
    front.run(stop);
  });
  std::string nodes;
  for (const auto& d : can_settings.drives) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "%s%s node 0x%02X", nodes.empty() ? "" : ", ", d.name.c_str(), d.node);
    nodes += buf;
  }
  log::info("vehicle '%s' as %zu CANopen drives (profile '%s') on %s: %s", settings.vehicle_name.c_str(),
            can_settings.drives.size(), can_settings.drives.front().profile->name.c_str(), bus->name().c_str(), nodes.c_str());
  s.ready();

  std::array<std::uint16_t, 4> faults{};
  std::uint64_t bad_seen = 0, late_seen = 0;
  while (!s.wait_for_stop(1000ms)) {
    for (std::size_t i = 0; i < faults.size(); ++i) {
      const auto f = counters.fault_code[i].load(std::memory_order_relaxed);
      if (f == faults[i]) continue;
      if (f != 0) {
        s.diagnose(msg::DiagnosticLevel::Warn, "sim.drive" + std::to_string(i + 1) + ".fault", f,
                   "simulated drive %zu: fault 0x%04X (%u), EMCY sent", i + 1, f, f);
      } else {
        s.diagnose(msg::DiagnosticLevel::Info, "sim.drive" + std::to_string(i + 1) + ".fault_cleared", faults[i],
                   "simulated drive %zu: fault %u cleared", i + 1, static_cast<unsigned>(faults[i]));
      }
      faults[i] = f;
    }
    if (const auto bad = front.bad_rpdos(); bad != bad_seen) {
      s.diagnose(msg::DiagnosticLevel::Warn, "sim.can.bad_rpdo", 0,
                 "%llu RPDOs refused by the simulated drives (wrong length, key word or range)",
                 static_cast<unsigned long long>(bad - bad_seen));
      bad_seen = bad;
    }
    if (const auto late = counters.late_periods.load(std::memory_order_relaxed); late != late_seen) {
      s.diagnose(msg::DiagnosticLevel::Warn, "sim.behind", 0, "fell behind the wall clock: %llu late periods, worst lag %.1f ms",
                 static_cast<unsigned long long>(late - late_seen),
                 units::ns_to_ms(counters.max_lag_ns.exchange(0, std::memory_order_relaxed)));
      late_seen = late;
    }
  }
  stop = true;
  thread.join();
  return exit_code::kOk;
}

int run(service::Service& s) {
  const Settings settings = read_settings(s.config(), [&](const std::string& f) { return s.resolve_path(f); });
  std::optional<CanSettings> can_settings;
  if (auto can = s.config().child("can")) {
    can_settings = read_can_settings(*can, [&](const std::string& p) { return s.resolve_path(p); }, settings.plant);
  }
  s.finish_config();
  if (can_settings) {
    if (settings.plant.imu.enabled) {
      s.config().at("imu").fail("the simulated IMU publishes ImuState in DDS mode only; remove the can section or "
                                "set imu.enabled: false");
    }
    return run_can(s, settings, *can_settings);
  }

  plant::Plant plant(settings.plant);
  const double drive_max = settings.plant.drive.max_wheel_speed_radps();
  if (drive_max < settings.vehicle_max_wheel_speed_radps) {
    log::warn("the drives reach only %.2f rad/s at the wheel, below the vehicle's max_wheel_speed_radps %.2f: "
              "commands between the two are clamped by the drives",
              drive_max, settings.vehicle_max_wheel_speed_radps);
  }

  CommandInbox inbox;
  std::atomic<std::uint64_t> rejected{0};
  std::mutex reject_mutex;
  std::string reject_why;
  // The door rule: a refused command never reaches the drives (they hold
  // the last valid one, and their watchdog stops them if nothing valid follows).
  auto commands = topics::checked_reader(
      s.participant(), topics::motor_commands, settings.limits,
      [&](const msg::MotorCommands& c, const dds::SampleInfo&) { inbox.push(clock::monotonic_ns(), c); },
      [&](const service::Refusal& why) {
        {
          std::lock_guard lock(reject_mutex);
          reject_why = why.message;
        }
        rejected.fetch_add(1, std::memory_order_relaxed);
      });
  service::EStopMonitor estop(s.participant(), [](bool engaged, const std::string& why) {
    if (engaged) {
      log::warn("e-stop engaged (%s): drives quick-stop", why.c_str());
    } else {
      log::info("e-stop released");
    }
  });
  auto wheel_state = topics::writer(s.participant(), topics::wheel_state);
  auto truth = topics::writer(s.participant(), topics::true_pose);
  std::optional<dds::Writer<msg::ImuState>> imu;
  if (settings.plant.imu.enabled) imu.emplace(topics::writer(s.participant(), topics::imu));

  LoopCounters counters;
  SimLoop loop(plant, inbox, estop, wheel_state, truth, settings.timing, counters, imu ? &*imu : nullptr);
  std::atomic<bool> stop{false};
  std::thread thread([&] { loop.run(stop); });

  log::info("vehicle '%s', %s contact, step %.3f ms, publishing every %d steps, command delay %.1f ms",
            settings.vehicle_name.c_str(),
            settings.plant.chassis.contact == plant::ContactModel::Slip ? "slip" : "rigid",
            settings.plant.step_s * 1e3, settings.timing.steps_per_publish, settings.plant.command_delay_s * 1e3);
  if (imu) {
    log::info("IMU: ImuState at %.0f Hz on %s (gyro bias %.3f deg/s, noise density %.4f deg/s/sqrt(Hz))",
              settings.plant.imu.rate_hz, std::string(topics::imu.name).c_str(),
              settings.plant.imu.gyro_bias_radps * 180.0 / std::numbers::pi,
              settings.plant.imu.gyro_noise_density_radps_per_rthz * 180.0 / std::numbers::pi);
  }
  s.ready();

  // Supervision, off the loop thread: report what the loop counted.
  std::array<std::uint16_t, 4> faults{};
  std::uint64_t late_seen = 0, rejected_seen = 0, resyncs_seen = 0, dropped_seen = 0;
  while (!s.wait_for_stop(1000ms)) {
    for (std::size_t i = 0; i < faults.size(); ++i) {
      const auto f = counters.fault_code[i].load(std::memory_order_relaxed);
      if (f == faults[i]) continue;
      if (f == plant::kFaultPdoTimeout) {
        s.diagnose(msg::DiagnosticLevel::Warn, "sim.drive" + std::to_string(i + 1) + ".pdo_timeout", f,
                   "drive %zu: no MotorCommands for %.0f ms, fault 72 PDO_TIMEOUT, ramping to a stop", i + 1,
                   settings.plant.drive.command_timeout_s * 1e3);
      } else if (f == plant::kFaultNone) {
        s.diagnose(msg::DiagnosticLevel::Info, "sim.drive" + std::to_string(i + 1) + ".fault_cleared", faults[i],
                   "drive %zu: fault %u cleared, commands are back", i + 1, static_cast<unsigned>(faults[i]));
      }
      faults[i] = f;
    }
    const auto late = counters.late_periods.load(std::memory_order_relaxed);
    const auto resyncs = counters.resyncs.load(std::memory_order_relaxed);
    const auto max_lag = counters.max_lag_ns.exchange(0, std::memory_order_relaxed);
    const auto max_compute = counters.max_compute_ns.exchange(0, std::memory_order_relaxed);
    if (late != late_seen || resyncs != resyncs_seen) {
      s.diagnose(msg::DiagnosticLevel::Warn, "sim.behind", 0,
                 "fell behind the wall clock: %llu late periods (%llu in all), worst lag %.1f ms, work %.2f ms per "
                 "period, %llu time-base restarts",
                 static_cast<unsigned long long>(late - late_seen), static_cast<unsigned long long>(late),
                 units::ns_to_ms(max_lag), units::ns_to_ms(max_compute),
                 static_cast<unsigned long long>(resyncs));
      late_seen = late;
      resyncs_seen = resyncs;
    }
    const auto bad = rejected.load(std::memory_order_relaxed);
    if (bad != rejected_seen) {
      std::string why;
      {
        std::lock_guard lock(reject_mutex);
        why = reject_why;
      }
      s.diagnose(msg::DiagnosticLevel::Error, "sim.motor_commands.rejected", 0,
                 "rejected %llu MotorCommands (last: %s); the drives hold the last valid command",
                 static_cast<unsigned long long>(bad - rejected_seen), why.c_str());
      rejected_seen = bad;
    }
    const auto dropped = inbox.dropped();
    if (dropped != dropped_seen) {
      s.diagnose(msg::DiagnosticLevel::Warn, "sim.motor_commands.dropped", 0,
                 "%llu MotorCommands dropped unprocessed: they arrived faster than the loop took them",
                 static_cast<unsigned long long>(dropped - dropped_seen));
      dropped_seen = dropped;
    }
  }
  stop = true;
  thread.join();
  return exit_code::kOk;
}

}  // namespace
}  // namespace chassis::sim

int main(int argc, char** argv) {
  return chassis::service::run(argc, argv, "sim", "simulated vehicle: four Curtis 1236 drives and the chassis",
                               chassis::sim::run);
}
