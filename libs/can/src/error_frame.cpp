#include "chassis/can/error_frame.hpp"

#include <linux/can/error.h>

#include <cstdio>

namespace chassis::can {

std::string_view to_string(BusState s) {
  switch (s) {
    case BusState::ErrorActive: return "error active";
    case BusState::ErrorWarning: return "error warning";
    case BusState::ErrorPassive: return "error passive";
    case BusState::BusOff: return "bus-off";
  }
  return "?";
}

ErrorFrameInfo decode_error_frame(const Frame& f, bool describe) {
  ErrorFrameInfo e;
  if (!f.error) {
    if (describe) e.description = "not an error frame";
    return e;
  }
  const std::uint32_t cls = f.id;
  // Error frames always carry CAN_ERR_DLC (8) bytes; a shorter one (from a
  // faulty driver or a fuzzer) reads as zeros beyond its end.
  std::array<std::uint8_t, 8> d{};
  for (std::size_t i = 0; i < f.payload().size(); ++i) d[i] = f.payload()[i];

  auto add = [&](std::string_view what) {
    if (!describe) return;
    if (!e.description.empty()) e.description += "; ";
    e.description += what;
  };

  e.tx_timeout = (cls & CAN_ERR_TX_TIMEOUT) != 0;
  e.lost_arbitration = (cls & CAN_ERR_LOSTARB) != 0;
  e.protocol_violation = (cls & CAN_ERR_PROT) != 0;
  e.transceiver = (cls & CAN_ERR_TRX) != 0;
  e.no_ack = (cls & CAN_ERR_ACK) != 0;
  e.bus_off = (cls & CAN_ERR_BUSOFF) != 0;
  e.bus_error = (cls & CAN_ERR_BUSERROR) != 0;
  e.restarted = (cls & CAN_ERR_RESTARTED) != 0;

  if (e.bus_off) {
    e.state = BusState::BusOff;
    add("bus-off");
  }
  if (e.restarted) {
    add("controller restarted");
    if (!e.state) e.state = BusState::ErrorActive;
  }
  if ((cls & CAN_ERR_CRTL) != 0) {
    const std::uint8_t c = d[1];
    std::string what;
    auto part = [&](const char* s) {
      if (describe) what += s;
    };
    if ((c & (CAN_ERR_CRTL_RX_OVERFLOW | CAN_ERR_CRTL_TX_OVERFLOW)) != 0) {
      e.controller_overflow = true;
      if ((c & CAN_ERR_CRTL_RX_OVERFLOW) != 0) part(" rx buffer overflow");
      if ((c & CAN_ERR_CRTL_TX_OVERFLOW) != 0) part(" tx buffer overflow");
    }
    // Passive outranks warning; bus-off (above) outranks both.
    if ((c & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0) {
      if (!e.state) e.state = BusState::ErrorPassive;
      part((c & CAN_ERR_CRTL_TX_PASSIVE) != 0 ? " tx error passive" : " rx error passive");
    } else if ((c & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) != 0) {
      if (!e.state) e.state = BusState::ErrorWarning;
      part((c & CAN_ERR_CRTL_TX_WARNING) != 0 ? " tx error warning" : " rx error warning");
    }
    if ((c & CAN_ERR_CRTL_ACTIVE) != 0) {
      if (!e.state) e.state = BusState::ErrorActive;
      part(" back to error active");
    }
    if (describe) add("controller:" + (what.empty() ? std::string(" unspecified problem") : what));
  }
  if (e.protocol_violation && describe) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "protocol violation (type 0x%02X at 0x%02X)", d[2], d[3]);
    add(buf);
  }
  if (e.transceiver && describe) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "transceiver fault 0x%02X", d[4]);
    add(buf);
  }
  if (e.no_ack) add("no acknowledgement (no other node on the bus?)");
  if (e.lost_arbitration) add("lost arbitration");
  if (e.tx_timeout) add("transmit timeout");
  if (e.bus_error) add("bus error");
  if ((cls & CAN_ERR_CNT) != 0 || (cls & CAN_ERR_CRTL) != 0) {
    e.tx_error_count = d[6];
    e.rx_error_count = d[7];
    if (describe) {
      char buf[40];
      std::snprintf(buf, sizeof buf, " (tx %u, rx %u)", d[6], d[7]);
      e.description += buf;
    }
  }
  if (describe && e.description.empty()) e.description = "error frame without a known class";
  return e;
}

Frame make_bus_off_frame() {
  Frame f;
  f.error = true;
  f.id = CAN_ERR_BUSOFF;
  f.dlc = CAN_ERR_DLC;
  return f;
}

Frame make_restarted_frame() {
  Frame f;
  f.error = true;
  f.id = CAN_ERR_RESTARTED;
  f.dlc = CAN_ERR_DLC;
  return f;
}

Frame make_controller_state_frame(BusState state, std::uint8_t tx_errors, std::uint8_t rx_errors) {
  Frame f;
  f.error = true;
  f.dlc = CAN_ERR_DLC;
  if (state == BusState::BusOff) return make_bus_off_frame();
  f.id = CAN_ERR_CRTL | CAN_ERR_CNT;
  switch (state) {
    case BusState::ErrorActive: f.data[1] = CAN_ERR_CRTL_ACTIVE; break;
    case BusState::ErrorWarning: f.data[1] = CAN_ERR_CRTL_TX_WARNING | CAN_ERR_CRTL_RX_WARNING; break;
    case BusState::ErrorPassive: f.data[1] = CAN_ERR_CRTL_TX_PASSIVE; break;
    case BusState::BusOff: break;
  }
  f.data[6] = tx_errors;
  f.data[7] = rx_errors;
  return f;
}

}  // namespace chassis::can
