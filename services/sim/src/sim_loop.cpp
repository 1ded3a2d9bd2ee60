#include "sim_loop.hpp"

#include <time.h>

#include <cerrno>

#include "chassis/core/clock.hpp"
#include "frontend.hpp"

namespace chassis::sim {

bool CommandInbox::pop_arrived_by(std::int64_t t_ns, msg::MotorCommands& out) {
  if (!has_next_) has_next_ = ring_.try_pop(next_);
  if (!has_next_ || next_.arrival_ns > t_ns) return false;
  out = next_.command;
  has_next_ = false;
  return true;
}

SimLoop::SimLoop(plant::Plant& plant, CommandInbox& inbox, const service::EStopMonitor& estop,
                 dds::Writer<msg::WheelState>& wheel_state, dds::Writer<msg::Odometry>& true_pose, LoopTiming timing,
                 LoopCounters& counters, dds::Writer<msg::ImuState>* imu)
    : plant_(plant),
      inbox_(inbox),
      estop_(estop),
      wheel_state_(wheel_state),
      true_pose_(true_pose),
      imu_(imu),
      timing_(timing),
      counters_(counters) {}

void SimLoop::integrate_until(std::uint64_t last_step) {
  msg::MotorCommands c{};
  while (plant_.steps() < last_step) {
    const std::int64_t t_step = t0_ns_ + static_cast<std::int64_t>(plant_.steps()) * timing_.step_ns;
    while (inbox_.pop_arrived_by(t_step, c)) {
      const auto commands = drive_commands(c);
      for (int i = 0; i < 4; ++i) plant_.command(i, commands[static_cast<std::size_t>(i)]);
      counters_.commands_applied.fetch_add(1, std::memory_order_relaxed);
    }
    // The e-stop chain is wired to the drives, not sent through the bus.
    plant_.set_emergency_stop(estop_.engaged());
    plant_.step();
    plant::ImuReading reading;
    if (imu_ != nullptr && timing_.steps_per_imu > 0 &&
        plant_.steps() % static_cast<std::uint64_t>(timing_.steps_per_imu) == 0 && plant_.read_imu(reading)) {
      auto m = imu_state(reading);
      imu_->write(m);
    }
  }
}

void SimLoop::run(const std::atomic<bool>& stop) {
  const std::int64_t period_ns = timing_.step_ns * timing_.steps_per_publish;
  t0_ns_ = clock::monotonic_ns() - static_cast<std::int64_t>(plant_.steps()) * timing_.step_ns;
  std::uint64_t target = plant_.steps();
  while (!stop.load(std::memory_order_relaxed)) {
    target += static_cast<std::uint64_t>(timing_.steps_per_publish);
    const std::int64_t deadline = t0_ns_ + static_cast<std::int64_t>(target) * timing_.step_ns;
    const timespec ts = clock::to_timespec(deadline);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
    const std::int64_t woke = clock::monotonic_ns();
    const std::int64_t lag = woke - deadline;
    store_max(counters_.max_lag_ns, lag);
    if (lag > period_ns) counters_.late_periods.fetch_add(1, std::memory_order_relaxed);
    if (lag > timing_.max_catch_up_ns) {
      // Hopelessly behind (the machine was suspended, or is overloaded):
      // simulated time pauses here instead of racing to catch up.
      const std::int64_t skip = (lag / period_ns) * period_ns;
      t0_ns_ += skip;
      counters_.resyncs.fetch_add(1, std::memory_order_relaxed);
    }

    integrate_until(target);
    auto ws = wheel_state(plant_);
    wheel_state_.write(ws);
    auto truth = true_pose(plant_);
    true_pose_.write(truth);

    bool quick_stop = false;
    for (int i = 0; i < 4; ++i) {
      const auto& s = plant_.drive(i).status();
      counters_.fault_code[static_cast<std::size_t>(i)].store(s.fault_code, std::memory_order_relaxed);
      quick_stop = quick_stop || s.quick_stop;
    }
    counters_.quick_stop.store(quick_stop, std::memory_order_relaxed);
    counters_.periods.fetch_add(1, std::memory_order_relaxed);
    store_max(counters_.max_compute_ns, clock::monotonic_ns() - woke);
  }
}

}  // namespace chassis::sim
