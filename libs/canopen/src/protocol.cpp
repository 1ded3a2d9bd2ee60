#include "chassis/canopen/protocol.hpp"

#include <cstdio>

namespace chassis::canopen {

std::string_view to_string(NmtCommand c) {
  switch (c) {
    case NmtCommand::Start: return "start";
    case NmtCommand::Stop: return "stop";
    case NmtCommand::EnterPreOperational: return "enter pre-operational";
    case NmtCommand::ResetNode: return "reset node";
    case NmtCommand::ResetCommunication: return "reset communication";
  }
  return "?";
}

std::string_view to_string(NmtState s) {
  switch (s) {
    case NmtState::BootUp: return "boot-up";
    case NmtState::Stopped: return "stopped";
    case NmtState::Operational: return "operational";
    case NmtState::PreOperational: return "pre-operational";
  }
  return "?";
}

can::Frame make_nmt(NmtCommand command, NodeId node) {
  return can::Frame::standard(cob::kNmt, {static_cast<std::uint8_t>(command), node});
}

Result<NmtRequest> parse_nmt(const can::Frame& f) {
  if (f.id != cob::kNmt || f.extended || f.remote) return Result<NmtRequest>::fail("not an NMT frame");
  if (f.dlc != 2) return Result<NmtRequest>::fail("NMT frame with " + std::to_string(f.dlc) + " data bytes (expected 2)");
  const auto c = f.data[0];
  if (c != 0x01 && c != 0x02 && c != 0x80 && c != 0x81 && c != 0x82) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "unknown NMT command 0x%02X", c);
    return Result<NmtRequest>::fail(buf);
  }
  if (f.data[1] > kMaxNodeId) return Result<NmtRequest>::fail("NMT command for node " + std::to_string(f.data[1]) + " > 127");
  return Result<NmtRequest>::ok({static_cast<NmtCommand>(c), f.data[1]});
}

can::Frame make_heartbeat(NodeId node, NmtState state) {
  return can::Frame::standard(cob::kHeartbeat + node, {static_cast<std::uint8_t>(state)});
}

std::optional<Heartbeat> heartbeat_of(const can::Frame& f) {
  if (f.extended || f.id <= cob::kHeartbeat || f.id > cob::kHeartbeat + kMaxNodeId || f.remote || f.dlc != 1) {
    return std::nullopt;
  }
  // Bit 7 is the node-guarding toggle; a heartbeat sends it as 0, tolerate either.
  const auto s = static_cast<std::uint8_t>(f.data[0] & 0x7F);
  if (s != 0x00 && s != 0x04 && s != 0x05 && s != 0x7F) return std::nullopt;
  return Heartbeat{static_cast<NodeId>(f.id - cob::kHeartbeat), static_cast<NmtState>(s)};
}

std::optional<Emergency> emcy_of(const can::Frame& f) {
  if (f.extended || f.id <= cob::kEmcy || f.id > cob::kEmcy + kMaxNodeId || f.remote || f.dlc != 8) return std::nullopt;
  Emergency e;
  e.node = static_cast<NodeId>(f.id - cob::kEmcy);
  e.error_code = static_cast<std::uint16_t>(f.data[0] | f.data[1] << 8);
  e.error_register = f.data[2];
  for (std::size_t i = 0; i < 5; ++i) e.vendor[i] = f.data[3 + i];
  return e;
}

Result<Heartbeat> parse_heartbeat(const can::Frame& f) {
  if (auto h = heartbeat_of(f)) return Result<Heartbeat>::ok(*h);
  if (f.extended || f.id <= cob::kHeartbeat || f.id > cob::kHeartbeat + kMaxNodeId) {
    return Result<Heartbeat>::fail("not a heartbeat COB-ID");
  }
  if (f.remote) return Result<Heartbeat>::fail("remote frame on a heartbeat COB-ID (node guarding is not used)");
  if (f.dlc != 1) return Result<Heartbeat>::fail("heartbeat with " + std::to_string(f.dlc) + " data bytes (expected 1)");
  char buf[48];
  std::snprintf(buf, sizeof buf, "heartbeat with unknown NMT state 0x%02X", f.data[0]);
  return Result<Heartbeat>::fail(buf);
}

HeartbeatMonitor::Event HeartbeatMonitor::on_heartbeat(const Heartbeat& h, std::int64_t now_ns) {
  const auto before = state_;
  const bool heard_before = before.has_value();
  last_ns_ = now_ns;
  armed_ = true;
  state_ = h.state;
  if (h.state == NmtState::BootUp) return heard_before && *before != NmtState::BootUp ? Event::BootUp : Event::First;
  if (!heard_before) return Event::First;
  return *before != h.state ? Event::StateChanged : Event::None;
}

void HeartbeatMonitor::expect_from(std::int64_t now_ns) {
  last_ns_ = now_ns;
  armed_ = true;
}

bool HeartbeatMonitor::timed_out(std::int64_t now_ns) const {
  return armed_ && timeout_ns_ > 0 && now_ns - last_ns_ > timeout_ns_;
}

void HeartbeatMonitor::forget() {
  state_.reset();
  armed_ = false;
  last_ns_ = 0;
}

bool PeriodicSchedule::due(std::int64_t now_ns) {
  if (period_ns_ <= 0 || now_ns < next_ns_) return false;
  const std::int64_t missed = (now_ns - next_ns_) / period_ns_;
  next_ns_ += (missed + 1) * period_ns_;
  return true;
}

can::Frame make_sync(std::optional<std::uint8_t> counter) {
  can::Frame f;
  f.id = cob::kSync;
  if (counter) {
    f.dlc = 1;
    f.data[0] = *counter;
  }
  return f;
}

can::Frame make_emcy(const Emergency& e) {
  can::Frame f;
  f.id = cob::kEmcy + e.node;
  f.dlc = 8;
  f.data[0] = static_cast<std::uint8_t>(e.error_code & 0xFF);
  f.data[1] = static_cast<std::uint8_t>(e.error_code >> 8);
  f.data[2] = e.error_register;
  for (std::size_t i = 0; i < 5; ++i) f.data[3 + i] = e.vendor[i];
  return f;
}

Result<Emergency> parse_emcy(const can::Frame& f) {
  if (auto e = emcy_of(f)) return Result<Emergency>::ok(*e);
  if (f.extended || f.id <= cob::kEmcy || f.id > cob::kEmcy + kMaxNodeId) return Result<Emergency>::fail("not an EMCY COB-ID");
  if (f.remote) return Result<Emergency>::fail("remote frame on an EMCY COB-ID");
  return Result<Emergency>::fail("EMCY with " + std::to_string(f.dlc) + " data bytes (expected 8)");
}

std::string describe_emcy_code(std::uint16_t code) {
  // Exact codes first (CiA 301 Table 21 and CiA 402's common ones), then the class by the high byte(s).
  struct Known {
    std::uint16_t code;
    const char* text;
  };
  static constexpr Known exact[] = {
      {0x0000, "error reset or no error"},
      {0x1000, "generic error"},
      {0x2310, "continuous over-current, device output side"},
      {0x2320, "short circuit / earth leakage, device output side"},
      {0x3110, "mains over-voltage"},
      {0x3210, "DC link over-voltage"},
      {0x3220, "DC link under-voltage"},
      {0x4210, "excess temperature, device"},
      {0x4310, "excess temperature, drive"},
      {0x5530, "data storage (non-volatile memory) error"},
      {0x6100, "internal software error"},
      {0x7121, "motor blocked"},
      {0x7305, "incremental sensor 1 fault"},
      {0x8110, "CAN overrun (objects lost)"},
      {0x8120, "CAN in error passive mode"},
      {0x8130, "life guard or heartbeat error"},
      {0x8140, "recovered from bus-off"},
      {0x8150, "CAN-ID collision"},
      {0x8210, "PDO not processed due to length error"},
      {0x8220, "PDO length exceeded"},
      {0x8250, "RPDO timeout"},
      {0x8611, "following error"},
      {0xFF00, "device specific"},
  };
  char buf[96];
  for (const auto& k : exact) {
    if (k.code == code) {
      std::snprintf(buf, sizeof buf, "0x%04X %s", code, k.text);
      return buf;
    }
  }
  struct Class {
    std::uint16_t prefix;
    std::uint16_t mask;
    const char* text;
  };
  static constexpr Class classes[] = {
      {0x2100, 0xFF00, "current, device input side"}, {0x2200, 0xFF00, "current inside the device"},
      {0x2300, 0xFF00, "current, device output side"}, {0x2000, 0xF000, "current"},
      {0x3100, 0xFF00, "mains voltage"},              {0x3200, 0xFF00, "voltage inside the device"},
      {0x3300, 0xFF00, "output voltage"},             {0x3000, 0xF000, "voltage"},
      {0x4100, 0xFF00, "ambient temperature"},        {0x4200, 0xFF00, "device temperature"},
      {0x4000, 0xF000, "temperature"},                {0x5000, 0xF000, "device hardware"},
      {0x6100, 0xFF00, "internal software"},          {0x6200, 0xFF00, "user software"},
      {0x6300, 0xFF00, "data set"},                   {0x6000, 0xF000, "device software"},
      {0x7000, 0xF000, "additional modules"},         {0x8100, 0xFF00, "communication"},
      {0x8200, 0xFF00, "protocol error"},             {0x8000, 0xF000, "monitoring"},
      {0x9000, 0xFF00, "external error"},             {0xF000, 0xFF00, "additional functions"},
      {0xFF00, 0xFF00, "device specific"},
  };
  for (const auto& c : classes) {
    if ((code & c.mask) == c.prefix) {
      std::snprintf(buf, sizeof buf, "0x%04X %s", code, c.text);
      return buf;
    }
  }
  std::snprintf(buf, sizeof buf, "0x%04X (unknown class)", code);
  return buf;
}

std::string describe_error_register(std::uint8_t reg) {
  static constexpr const char* bits[8] = {"generic",       "current", "voltage", "temperature",
                                          "communication", "device profile", "reserved", "manufacturer"};
  std::string s;
  for (int b = 0; b < 8; ++b) {
    if ((reg >> b & 1) != 0) s += (s.empty() ? "" : ", ") + std::string(bits[b]);
  }
  return s.empty() ? "none" : s;
}

}  // namespace chassis::canopen
