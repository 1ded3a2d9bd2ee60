// What can_gateway's core reports, as fixed-size records. The core runs on the
// I/O thread (SCHED_FIFO in a vehicle): there it only fills an Event, and a
// normal-priority thread turns it into what a person reads and into DDS
// samples (Narrator, handoff.hpp). No string is made, no lock taken and no
// DDS call made for an event on the I/O thread.
#pragma once

#include <array>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "chassis/can/bus.hpp"
#include "chassis/canopen/drive_link.hpp"
#include "chassis/msg/types.hpp"
#include "config.hpp"

namespace chassis::can_gateway {

enum class State : std::uint8_t {
  Starting,  // bringing the drives up (start-up, or recovery after a reset)
  Running,
  Faulted,   // latched: every drive stopped, e-stop engaged, waiting for a reset
};
std::string_view to_string(State s);

// Text copied into an event, not formatted there: a fault's reason, the
// reason of another process's e-stop. Longer text is cut.
template <std::size_t N>
struct FixedText {
  std::array<char, N> chars{};
  void assign(std::string_view s) {
    const std::size_t n = s.size() < N - 1 ? s.size() : N - 1;
    std::memcpy(chars.data(), s.data(), n);
    chars[n] = '\0';
  }
  [[nodiscard]] std::string_view view() const { return chars.data(); }
};

enum class EventKind : std::uint8_t {
  Startup,              // start() began bringing the drives up
  StartupDone,          // every drive operational and enabled: the service is ready
  StartupFailed,        // text: every failed drive and why (a fault: e-stop engaged)
  DriveFailed,          // link, failure: its drive failed while running; text: why (a fault)
  BusOff,               // frame: the error frame (a fault)
  ResetNothing,         // a reset while nothing was latched; state
  StartLatched,         // started up: holding the drives until an operator's reset (the e-stop engaged)
  StartReleased,        // the operator's reset after start-up: the e-stop is released
  ResetRefusedBusOff,
  ResetRequested,       // count: bit i set for each drive i that recovers
  ResetFailed,          // text: the drives that failed again (a fault)
  ResetDone,            // text: the fault it cleared; the e-stop is released
  CommandModeUnknown,   // value: the mode
  CommandNotFinite,     // wheel, value, flag: speed (else throttle)
  CommandOutOfRange,    // wheel, value
  ThrottleUnsupported,  // link
  CommandsResumed,
  CommandsStale,        // value: the command's age, value2: the timeout, ms
  ExternalStop,         // flag: engaged; text: the reason
  CanRestarted,         // the controller left bus-off (flag: seen as frames arriving again)
  CanErrorState,        // frame: the error frame
  CanError,             // frame
  ForeignNmt,           // frame
  ForeignSync,          // frame
  UnknownFrame,         // frame: the latest; count: so far
  TxFailed,             // count: so far; text: the bus's own error
  LinkProblem,          // link; report
  Stats,                // stats, count: unknown frames; the rest below
};

struct Event {
  EventKind kind = EventKind::Startup;
  State state = State::Starting;
  bool flag = false;
  std::int8_t link = -1;         // index into Gateway::links()
  std::uint8_t wheel = 0;
  double value = 0, value2 = 0;
  std::uint64_t count = 0;
  can::Frame frame{};
  canopen::LinkReport report{};
  can::BusStats stats{};
  std::uint64_t bad_frames = 0, out_of_range = 0, commands_refused = 0;
  canopen::FailureKind failure = canopen::FailureKind::None;  // DriveFailed
  FixedText<320> text;
};

// Where the core's events and WheelState go. The I/O thread calls these.
class EventSink {
 public:
  virtual ~EventSink() = default;
  virtual void event(const Event& e) = 0;
  virtual void wheel_state(const msg::WheelState& s) = 0;
};

// What a person and the rest of the stack get from the events: text
// diagnostics, the gateway's own e-stop, readiness. On a normal thread.
class Outputs {
 public:
  virtual ~Outputs() = default;
  virtual void wheel_state(msg::WheelState& s) = 0;
  virtual void diagnostic(msg::DiagnosticLevel level, const std::string& key, std::uint32_t code,
                          const std::string& message) = 0;
  // Engage (with the reason) or release this gateway's own e-stop.
  virtual void estop(bool engage, const std::string& reason) = 0;
  // Start-up finished: every drive operational and enabled.
  virtual void started() {}
  // Holding the drives since start-up until an operator's reset, or no more.
  virtual void start_latch(bool /*latched*/) {}
};

// Turns events into Outputs calls: the texts, keys and levels of the
// diagnostics (services/can_gateway/README.md lists them). It reads only what
// does not change while the core runs (the configuration, the drives' names
// and profiles), so it may run on another thread than the core.
class Narrator {
 public:
  // `links`: the core's (Gateway::links()); `bus_name`: for the texts.
  Narrator(const GatewayConfig& config, const std::vector<std::unique_ptr<canopen::DriveLink>>& links,
           std::string bus_name);
  void narrate(const Event& e, Outputs& out) const;

 private:
  [[nodiscard]] std::string link_label(int link) const;

  const GatewayConfig& config_;
  const std::vector<std::unique_ptr<canopen::DriveLink>>& links_;
  std::string bus_name_;
};

}  // namespace chassis::can_gateway
