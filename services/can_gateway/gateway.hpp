// can_gateway's core: MotorCommands to the drives' frames, their frames to
// WheelState, and the safety policy around it — start-up of every drive,
// stale commands, e-stop, drive faults, lost heartbeats, bus-off, recovery
// only on an explicit reset. No DDS and no threads here: the I/O thread
// (io_loop.hpp) feeds it inputs and time, and its outputs are fixed-size
// events (events.hpp) that a normal thread turns into text and DDS samples;
// tests drive it on simulated time over the in-process bus.
//
// Once running, nothing here allocates, locks or formats (a counting
// allocator proves the first, tests/unit/can_gateway_rt_test.cpp). What
// still makes text on this thread: a drive's failure, once, as the gateway
// latches Faulted (canopen::DriveLink::failure()).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "chassis/can/bus.hpp"
#include "chassis/can/error_frame.hpp"
#include "chassis/canopen/drive_link.hpp"
#include "chassis/msg/types.hpp"
#include "config.hpp"
#include "events.hpp"

namespace chassis::can_gateway {

class Gateway {
 public:
  // Events to `sink`, on the calling thread (the I/O thread).
  Gateway(GatewayConfig config, can::Bus& bus, EventSink& sink);
  // Events narrated at once into `out`, on the same thread: for tests and
  // tools that need no real-time thread.
  Gateway(GatewayConfig config, can::Bus& bus, Outputs& out);
  ~Gateway();
  Gateway(const Gateway&) = delete;
  Gateway& operator=(const Gateway&) = delete;

  // Installs the kernel filters and starts every drive.
  void start(std::int64_t now_ns);

  // ---- inputs, all on the one thread that calls tick() ----
  // A MotorCommands sample that arrived at received_ns. Invalid samples are
  // refused with a diagnostic (the last valid one stays until it is stale).
  void command(const msg::MotorCommands& c, std::int64_t received_ns);
  // Another process's e-stop (our own never counts here).
  void external_stop(bool engaged, std::string_view reason);
  // The operator's explicit reset: the only way out of Faulted.
  void reset(std::int64_t now_ns);
  void on_frames(std::span<const can::Frame> frames, std::int64_t now_ns);
  // Leaving: every drive gets a quick stop now rather than coasting on the
  // last command until its own watchdog trips.
  void shutdown(std::int64_t now_ns);

  // Does what is due at now_ns (commands, SYNC, heartbeat, WheelState,
  // supervision) and returns when it next has something to do.
  std::int64_t tick(std::int64_t now_ns);

  [[nodiscard]] State state() const { return state_; }
  [[nodiscard]] const std::string& fault_reason() const { return fault_reason_; }
  [[nodiscard]] const std::vector<std::unique_ptr<canopen::DriveLink>>& links() const { return links_; }
  [[nodiscard]] can::BusState bus_state() const { return bus_state_; }
  [[nodiscard]] std::uint64_t frames_unknown() const { return frames_unknown_; }
  [[nodiscard]] std::uint64_t commands_refused() const { return commands_refused_; }
  // Why the drives are not following commands now, "" when they are.
  [[nodiscard]] std::string holding_reason() const;

 private:
  class DirectSink;

  void make_links();
  void emit(const Event& e) { sink_->event(e); }
  // At most once a second per kind: frame-driven events a babbling node could
  // otherwise repeat at the bus's rate. The count says how many there were.
  bool due(EventKind k, std::int64_t now_ns);
  void fault(Event e, std::string reason);
  void send(const std::vector<can::Frame>& frames, std::int64_t now_ns);
  void send_commands(std::int64_t now_ns, bool refresh);
  void publish_wheel_state();
  void on_error_frame(const can::Frame& f, std::int64_t now_ns);

  // tick()'s jobs, in order.
  void advance_state();
  void supervise_commands(std::int64_t now_ns);
  void send_rpdos(std::int64_t now_ns);
  void send_bus_services(std::int64_t now_ns);
  void wheel_state_due(std::int64_t now_ns);
  void report(std::int64_t now_ns);
  [[nodiscard]] std::int64_t next_deadline(std::int64_t now_ns) const;
  [[nodiscard]] canopen::DriveCommand drive_command(const canopen::DriveLink& link) const;
  [[nodiscard]] bool command_stale(std::int64_t now_ns) const;

  GatewayConfig config_;
  can::Bus& bus_;
  std::unique_ptr<DirectSink> direct_;  // the Outputs& constructor's
  EventSink* sink_;
  std::vector<std::unique_ptr<canopen::DriveLink>> links_;
  std::array<int, 0x800> link_of_cob_{};  // standard COB-ID -> index into links_, -1 none

  State state_ = State::Starting;
  std::string fault_reason_;
  bool recovering_ = false;
  bool shutting_down_ = false;

  // Commands.
  msg::MotorCommands cmd_{};
  bool have_cmd_ = false;
  std::int64_t cmd_ns_ = 0;
  bool cmd_fresh_ = false;       // arrived since the last RPDOs went out
  bool start_latched_ = false;   // since start-up, until the operator's first reset
  bool armed_ = false;           // the restart interlock: a zero command was seen since the last stop
  bool stale_reported_ = false;
  bool external_stop_ = false;
  FixedText<200> external_reason_;
  std::int64_t last_tx_ns_ = 0;
  std::int64_t refresh_due_ns_ = 0;  // next repetition without a new command, on a grid
  double tx_tokens_ = 2.0;            // the rate limit's bucket
  std::int64_t tokens_ns_ = 0;        // when it was last refilled
  std::int64_t control_period_ns_;

  // Bus.
  canopen::PeriodicSchedule sync_;
  canopen::PeriodicSchedule heartbeat_;
  canopen::PeriodicSchedule wheel_state_;
  std::int64_t last_sync_ns_ = 0;
  bool wheel_state_due_ = false;
  can::BusState bus_state_ = can::BusState::ErrorActive;
  bool bus_off_ = false;
  std::uint64_t frames_unknown_ = 0;
  std::uint64_t commands_refused_ = 0;
  std::uint64_t tx_failed_ = 0;
  std::vector<can::Frame> out_frames_;
  std::int64_t next_report_ns_ = 0;
  std::array<std::int64_t, 32> next_event_ns_{};  // per EventKind: due()
  // Per drive and report kind: when its next report may go (at most one a second).
  std::vector<std::array<std::int64_t, canopen::kReportKinds>> next_link_report_ns_;
};

}  // namespace chassis::can_gateway
