// What a door to the vehicle passes on of an OperatorInput it made from
// outside input (the bridge's client publish, the ROS adapter's cmd_vel and
// Joy): the input when it meets OperatorInput's rule (validate.hpp, the same
// check() the planner applies at its own door), else nothing — it is never
// clamped, and it counts as no sample, so the planner's timeout stops the
// vehicle if nothing valid follows.
//
// One exception, the planner's own: anyone may stop the vehicle, and the
// planner counts an e-stop press even in an input it refuses. A door that
// dropped a refused input whole would lose such a press (a joystick's e-stop
// button beside a broken axis), so it passes on the stop alone instead — an
// operator at neutral, deadman released, e-stop pressed, which meets the rule.
#pragma once

#include <cstdint>
#include <optional>

#include "chassis/msg/types.hpp"
#include "chassis/service/validate.hpp"

namespace chassis::service {

struct DoorVerdict {
  std::optional<msg::OperatorInput> pass;  // publish this: the input, or the stop it asked for
  std::optional<Refusal> refusal;          // why the input was refused (say so with a Diagnostic)
};

inline DoorVerdict at_the_door(const msg::OperatorInput& in, const InputLimits& limits) {
  DoorVerdict v;
  v.refusal = check(in, limits);
  if (!v.refusal) {
    v.pass = in;
  } else if (in.estop) {
    msg::OperatorInput stop{};
    stop.header = in.header;
    const auto source = static_cast<std::int32_t>(in.input);  // kept when it is an InputSource at all
    if (source >= 0 && source < msg::EnumTraits<msg::InputSource>::count) stop.input = in.input;
    stop.mode = msg::DriveMode::Idle;
    stop.estop = true;
    v.pass = stop;
  }
  return v;
}

}  // namespace chassis::service
