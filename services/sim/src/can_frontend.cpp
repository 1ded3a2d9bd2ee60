#include "can_frontend.hpp"

#include <cmath>
#include <cstdio>

#include "chassis/core/clock.hpp"
#include "frontend.hpp"

namespace chassis::sim {
namespace {
// How often the loop wakes without frames (it runs the plant steps due then).
constexpr std::int64_t kBatchNs = 4'000'000;
}  // namespace

PlantWheel::PlantWheel(plant::Plant& plant, const canopen::DriveConfig& drive)
    : plant_(plant),
      wheel_(drive.wheel),
      direction_(drive.direction),
      gear_(plant.params().drive.gear_ratio),
      cia402_(drive.profile->kind == canopen::DriveKind::Cia402) {}

void PlantWheel::command(double motor_speed_radps, canopen_sim::PowerStage stage, std::int64_t now_ns) {
  (void)now_ns;  // the plant runs on its own steps
  plant::DriveCommand c;
  c.mode = plant::CommandMode::Speed;
  c.enable = stage != canopen_sim::PowerStage::Off;
  c.quick_stop = stage == canopen_sim::PowerStage::QuickStop;
  c.wheel_speed_radps = motor_speed_radps / gear_ * direction_;
  plant_.command(wheel_, c);
}

double PlantWheel::speed_radps() const { return plant_.drive(wheel_).status().motor_speed_radps * direction_; }
double PlantWheel::position_rad() const {
  return plant_.truth().wheel_angle_rad[wheel_] * gear_ * direction_;
}
double PlantWheel::current_a() const { return plant_.drive(wheel_).status().current_a; }
double PlantWheel::temperature_c() const { return plant_.drive(wheel_).status().temperature_c; }
std::uint16_t PlantWheel::fault() const {
  const auto f = plant_.drive(wheel_).status().fault_code;
  if (f == plant::kFaultNone) return 0;
  // The plant models a Curtis; a CiA 402 drive reports its faults as EMCY codes.
  if (cia402_) return f == plant::kFaultPdoTimeout ? 0x8250 : 0x1000;
  return f;
}

CanSettings read_can_settings(const config::Node& can, const std::function<std::filesystem::path(const std::string&)>& resolve,
                              const plant::PlantParams& plant) {
  CanSettings s;
  s.bus = can.get<std::string>("bus");
  s.priority = can.get_or<int>("priority", 0, config::in_range(0, 99));
  const config::Node list = can.at("drives");
  s.drives = canopen::load_drives_file(resolve(list.as<std::string>()));
  for (const auto& d : s.drives) {
    if (std::abs(d.gear_ratio - plant.drive.gear_ratio) > 1e-9 * plant.drive.gear_ratio) {
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    "drive '%s' has gear_ratio %g, the simulated drive's gearbox.ratio is %g: they must agree, or the "
                    "gateway's wheel speeds are not the wheels'",
                    d.name.c_str(), d.gear_ratio, plant.drive.gear_ratio);
      list.fail(buf);
    }
  }
  return s;
}

CanFrontEnd::CanFrontEnd(plant::Plant& plant, can::Bus& bus, const std::vector<canopen::DriveConfig>& drives,
                         const service::EStopMonitor& estop, dds::Writer<msg::Odometry>& true_pose, LoopTiming timing,
                         LoopCounters& counters)
    : plant_(plant), bus_(bus), estop_(estop), true_pose_(true_pose), timing_(timing), counters_(counters) {
  for (const auto& d : drives) {
    wheels_.push_back(std::make_unique<PlantWheel>(plant, d));
    drives_.push_back(std::make_unique<canopen_sim::VirtualDrive>(d, *wheels_.back()));
  }
  // Only what the drives listen to: NMT, SYNC and each node's own COB-IDs.
  std::vector<can::Filter> filters{can::Filter::exact(canopen::cob::kNmt), can::Filter::exact(canopen::cob::kSync)};
  for (const auto& d : drives) {
    filters.push_back({d.node, 0x07F, false});
    for (const auto& p : d.profile->rpdos) filters.push_back(can::Filter::exact(p.cob_id.resolve(d.node)));
  }
  bus_.set_filters(filters);
  bus_.set_error_reporting(false);
}

void CanFrontEnd::run(const std::atomic<bool>& stop) {
  std::vector<can::Frame> out;
  std::array<can::Frame, 64> in{};
  const std::int64_t step_ns = timing_.step_ns;
  // Without frames the loop wakes every few steps and runs them in a batch,
  // as the DDS loop does; a frame wakes it at once, and the plant first
  // catches up to the frame's arrival, so the drive answers from the state
  // at that instant (a SYNC's TPDOs go out then).
  const std::int64_t batch_ns = std::max<std::int64_t>(step_ns, kBatchNs);
  std::int64_t t0 = clock::monotonic_ns();
  std::uint64_t step = 0;
  auto send = [&] {
    for (const auto& f : out) bus_.send(f);
    out.clear();
  };
  auto advance_to = [&](std::int64_t t) {
    while (t0 + static_cast<std::int64_t>(step + 1) * step_ns <= t) {
      ++step;
      const std::int64_t ts = t0 + static_cast<std::int64_t>(step) * step_ns;
      for (auto& d : drives_) d->poll(ts, out);
      // The e-stop chain is wired to the drives, not sent through the bus.
      plant_.set_emergency_stop(estop_.engaged());
      plant_.step();
      if (step % static_cast<std::uint64_t>(timing_.steps_per_publish) == 0) {
        auto truth = true_pose(plant_);
        true_pose_.write(truth);
        std::uint64_t bad = 0;
        for (std::size_t i = 0; i < drives_.size(); ++i) {
          bad += drives_[i]->bad_rpdos();
          counters_.fault_code[static_cast<std::size_t>(drives_[i]->config().wheel)].store(
              drives_[i]->fault_code(), std::memory_order_relaxed);
        }
        bad_rpdos_.store(bad, std::memory_order_relaxed);
        counters_.periods.fetch_add(1, std::memory_order_relaxed);
      }
    }
    send();
  };
  for (auto& d : drives_) d->power_on(t0, out);
  send();
  std::int64_t next_batch = t0 + batch_ns;
  while (!stop.load(std::memory_order_relaxed)) {
    const std::size_t n = bus_.receive(in, std::max<std::int64_t>(0, next_batch - clock::monotonic_ns()));
    const std::int64_t now = clock::monotonic_ns();
    const std::int64_t lag = now - (t0 + static_cast<std::int64_t>(step + 1) * step_ns);
    store_max(counters_.max_lag_ns, lag);
    if (lag > timing_.max_catch_up_ns) {
      t0 += (lag / step_ns) * step_ns;  // hopelessly behind: simulated time pauses instead of racing
      counters_.resyncs.fetch_add(1, std::memory_order_relaxed);
    } else if (lag > step_ns * timing_.steps_per_publish) {
      counters_.late_periods.fetch_add(1, std::memory_order_relaxed);
    }
    advance_to(now);
    for (std::size_t i = 0; i < n; ++i) {
      for (auto& d : drives_) d->on_frame(in[i], now, out);
    }
    send();
    if (now >= next_batch) next_batch = now + batch_ns;
    store_max(counters_.max_compute_ns, clock::monotonic_ns() - now);
  }
}

}  // namespace chassis::sim
