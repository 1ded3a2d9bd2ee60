// What a SocketCAN error frame says (linux/can/error.h): the controller's
// bus state (error active / warning / passive / bus-off), restarts, lost
// arbitration, protocol and transceiver errors, missing ACKs, error counters.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "chassis/can/frame.hpp"

namespace chassis::can {

// ISO 11898-1 fault confinement states of the local controller.
enum class BusState { ErrorActive, ErrorWarning, ErrorPassive, BusOff };
std::string_view to_string(BusState s);

struct ErrorFrameInfo {
  // The bus state the frame reports, if it reports one: bus-off, a new
  // warning or passive level, or a return to error active.
  std::optional<BusState> state;
  bool bus_off = false;
  bool restarted = false;          // the controller left bus-off (restart-ms or manual restart)
  bool tx_timeout = false;
  bool lost_arbitration = false;
  bool controller_overflow = false;  // rx or tx buffer overflow in the controller
  bool protocol_violation = false;
  bool transceiver = false;
  bool no_ack = false;               // nobody acknowledged our frame: alone on the bus?
  bool bus_error = false;
  std::optional<std::uint8_t> tx_error_count;
  std::optional<std::uint8_t> rx_error_count;
  // "bus-off", "controller: tx error passive (tx 128, rx 0)", ...
  std::string description;
};

// Decodes an error frame (frame.error must be set; other frames give an
// empty info with description "not an error frame").
// describe = false leaves `description` empty and allocates nothing (the
// real-time path: can_gateway's I/O thread needs only the state).
ErrorFrameInfo decode_error_frame(const Frame& f, bool describe = true);

// Error frames as a test or a fault injector makes them on vcan.
Frame make_bus_off_frame();
Frame make_restarted_frame();
Frame make_controller_state_frame(BusState state, std::uint8_t tx_errors, std::uint8_t rx_errors);

}  // namespace chassis::can
