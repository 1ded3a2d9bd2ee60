// can_gateway's I/O thread: owns the bus and the Gateway core, takes the
// newest MotorCommands, reset requests and the others' e-stop from whatever
// threads deliver them (DDS listeners), wakes on each, and otherwise sleeps
// on the bus until the core's next deadline. main.cpp wires DDS to it; the
// benchmark wires its own sources.
//
// The hand-over is wait-free on this thread's side (triple buffers and
// atomics); the DDS side serialises its writers with a mutex of its own,
// which this thread never takes.
#pragma once

#include <array>
#include <atomic>
#include <mutex>
#include <string_view>

#include "chassis/can/bus.hpp"
#include "chassis/msg/types.hpp"
#include "chassis/rt/triple_buffer.hpp"
#include "gateway.hpp"

namespace chassis::can_gateway {

class IoLoop {
 public:
  IoLoop(Gateway& gateway, can::Bus& bus) : gateway_(gateway), bus_(bus) {}

  // ---- any thread; each wakes the loop ----
  // A sample and its arrival time (CLOCK_MONOTONIC): newest wins.
  void post_command(const msg::MotorCommands& c, std::int64_t received_ns);
  void post_reset();
  void post_external_stop(bool engaged, std::string_view reason);

  // Runs until `stop` is true (checked at least every 2 ms), then quick-stops
  // every drive. Call gateway.start() first (on this thread, or before).
  void run(const std::atomic<bool>& stop);
  // One pass of run(): what was posted, what is due, what the bus has (waiting
  // for it at most until the next deadline, and at most 2 ms).
  void cycle();

 private:
  struct Received {
    msg::MotorCommands command{};
    std::int64_t received_ns = 0;
  };
  struct Stop {
    bool engaged = false;
    FixedText<200> reason;
  };

  Gateway& gateway_;
  can::Bus& bus_;
  rt::TripleBuffer<Received> commands_;
  rt::TripleBuffer<Stop> stops_;
  std::mutex writers_;  // each TripleBuffer has one writer; DDS may call from several threads
  std::atomic<bool> reset_{false};
  std::array<can::Frame, 64> frames_{};
  std::int64_t next_ns_ = 0;
};

}  // namespace chassis::can_gateway
