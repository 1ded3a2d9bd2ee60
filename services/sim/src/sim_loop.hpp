// The simulator's paced loop: on every publish deadline (CLOCK_MONOTONIC,
// absolute sleeps, so the period does not drift) it integrates the plant in
// fine steps up to that instant, applying each MotorCommands at the step in
// which it arrived, and publishes WheelState and the ground truth.
//
// Catching up in a batch is exact, not an approximation: the commands that
// arrived during the period are all known at its end, so step j sees exactly
// the commands that arrived before its start time, as a drive sampling its
// inputs every step would. The published state is the state at the deadline.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>

#include "chassis/dds/dds.hpp"
#include "chassis/msg/types.hpp"
#include "chassis/plant/plant.hpp"
#include "chassis/rt/spsc_ring.hpp"
#include "chassis/service/estop.hpp"

namespace chassis::sim {

// A MotorCommands and when it arrived.
struct TimedCommand {
  std::int64_t arrival_ns = 0;  // CLOCK_MONOTONIC
  msg::MotorCommands command{};
};

// MotorCommands from the DDS listener thread to the loop, with their arrival
// time, through a wait-free single-producer single-consumer ring: the
// listener is the one producer (the DDS wrapper hands a reader's samples to
// its callback one at a time), the loop the one consumer, and neither ever
// waits for the other. 64 entries are 0.64 s of commands at 100 Hz, so the
// ring fills only if the loop stalls; the commands that find it full are
// dropped and counted (the oldest cannot be: they belong to the consumer).
class CommandInbox {
 public:
  // Listener thread.
  void push(std::int64_t arrival_ns, const msg::MotorCommands& c) {
    if (!ring_.try_push({arrival_ns, c})) dropped_.fetch_add(1, std::memory_order_relaxed);
  }
  // Loop thread: takes the oldest command that arrived at or before t_ns.
  bool pop_arrived_by(std::int64_t t_ns, msg::MotorCommands& out);
  // Any thread.
  [[nodiscard]] std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

 private:
  rt::SpscRing<TimedCommand, 64> ring_;
  // The loop's look-ahead: taken from the ring, not yet due. Loop thread only.
  TimedCommand next_{};
  bool has_next_ = false;
  std::atomic<std::uint64_t> dropped_{0};
};

// What the loop reports to the supervising thread (relaxed atomics: figures
// for logs, not synchronisation).
struct LoopCounters {
  std::atomic<std::uint64_t> periods{0};
  std::atomic<std::uint64_t> late_periods{0};    // woke more than one period after the deadline
  std::atomic<std::int64_t> max_lag_ns{0};       // worst wake-up lag since the last report
  std::atomic<std::uint64_t> resyncs{0};         // gave up catching up and skipped simulated time
  std::atomic<std::int64_t> max_compute_ns{0};   // worst integrate + publish time since the last report
  std::atomic<std::uint64_t> commands_applied{0};
  // Per wheel: the fault code last published.
  std::array<std::atomic<std::uint16_t>, 4> fault_code{};
  std::atomic<bool> quick_stop{false};
};

// Raises `a` to `v` if `v` is larger (a maximum kept by one writer, read by another).
inline void store_max(std::atomic<std::int64_t>& a, std::int64_t v) {
  std::int64_t cur = a.load(std::memory_order_relaxed);
  while (v > cur && !a.compare_exchange_weak(cur, v, std::memory_order_relaxed)) {
  }
}

struct LoopTiming {
  std::int64_t step_ns = 1'000'000;
  int steps_per_publish = 10;
  // ImuState every this many steps (0: no IMU). Within a period the samples
  // go out as they fall due while the loop catches up, so at an IMU rate
  // above the publish rate they leave in bursts of rate / publish rate.
  int steps_per_imu = 0;
  // Beyond this lag the loop stops catching up and restarts its time base.
  std::int64_t max_catch_up_ns = 1'000'000'000;
};

class SimLoop {
 public:
  SimLoop(plant::Plant& plant, CommandInbox& inbox, const service::EStopMonitor& estop,
          dds::Writer<msg::WheelState>& wheel_state, dds::Writer<msg::Odometry>& true_pose, LoopTiming timing,
          LoopCounters& counters, dds::Writer<msg::ImuState>* imu = nullptr);
  // Runs until `stop` becomes true (checked every period).
  void run(const std::atomic<bool>& stop);

 private:
  void integrate_until(std::uint64_t last_step);

  plant::Plant& plant_;
  CommandInbox& inbox_;
  const service::EStopMonitor& estop_;
  dds::Writer<msg::WheelState>& wheel_state_;
  dds::Writer<msg::Odometry>& true_pose_;
  dds::Writer<msg::ImuState>* imu_;
  LoopTiming timing_;
  LoopCounters& counters_;
  std::int64_t t0_ns_ = 0;  // monotonic time of plant step 0
};

}  // namespace chassis::sim
