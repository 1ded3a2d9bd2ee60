// Client publish: a Foxglove client (a joystick or teleop panel, a script)
// drives the vehicle by publishing OperatorInput through the bridge — the
// one topic a client may publish, and only when the bridge's configuration
// turns it on. What it sends then goes the way teleop's input goes: the
// planner applies the deadman, its timeout, the e-stop and the reset rules
// to it exactly as to teleop's (services/planner/README.md).
//
// The bridge adds what a network door needs: one client drives at a time
// (the first to advertise the topic; others are refused until it lets go),
// a rate limit, and a deadman release published when the driving client
// unadvertises or disconnects, so the vehicle stops at once rather than
// after the planner's timeout.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "chassis/msg/types.hpp"
#include "protocol.hpp"

namespace chassis::bridge {

// The encodings a client may publish in: "cdr" (XCDR1 little-endian with its
// encapsulation header, as on the DDS wire — what @foxglove/omgidl-serialization
// writes) and "json" (an object with OperatorInput's field names, enums by
// name or number — what Foxglove's publish panel sends).
inline constexpr std::string_view kPublishEncodings[] = {"cdr", "json"};

// Why a client channel cannot be advertised for publishing, or nullopt when it can.
std::optional<std::string> refuse_client_channel(const protocol::ClientChannel& c, bool publish_enabled);

// Decodes one client message on an accepted channel. The header is the
// bridge's to stamp: whatever the client put there is ignored. Throws
// protocol::Error saying what is wrong (truncated CDR, a JSON key that is
// not a field, a value of the wrong type or out of its type's range).
msg::OperatorInput decode_operator_input(std::string_view encoding, std::span<const std::uint8_t> payload);

// An OperatorInput that lets go: sticks centred, deadman released, nothing pressed.
msg::OperatorInput released_input();

// At most `rate_hz` messages per second on average, bursts of `burst`.
class RateLimit {
 public:
  RateLimit(double rate_hz, double burst) : rate_(rate_hz), burst_(burst), tokens_(burst) {}
  bool allow(std::int64_t mono_ns);

 private:
  double rate_, burst_, tokens_;
  std::int64_t last_ns_ = 0;
};

}  // namespace chassis::bridge
