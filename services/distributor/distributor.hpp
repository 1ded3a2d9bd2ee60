// The paper's parameter distributor (Fig. 4): body setpoint -> four wheel
// targets through eq. (1), desaturated so the direction of motion is kept;
// and back, wheel state -> odometry. No DDS here: main.cpp wires it.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "chassis/config/config.hpp"
#include "chassis/kinematics/kinematics.hpp"
#include "chassis/kinematics/pose.hpp"
#include "chassis/msg/types.hpp"
#include "chassis/service/validate.hpp"

namespace chassis::distributor {

struct Limits {
  double max_speed_mps = 0;        // |(vx, vy)| accepted from the planner
  double max_yaw_rate_radps = 0;   // |wz| accepted
  double max_accel_mps2 = 0;       // |(ax, ay)| accepted (feed-forward)
  double max_yaw_accel_radps2 = 0; // |awz| accepted
  double max_wheel_speed_radps = 0;  // the drives' limit: desaturation bound
  double max_wheel_speed_measured_radps = 0;  // plausibility bound on WheelState
  double max_odometry_gap_s = 0;   // longer gaps between WheelStates restart integration
};

// The configuration file's `limits` and `max_odometry_gap_ms` (README.md),
// with the vehicle's wheel speed limit as the desaturation bound.
Limits read_limits(const config::Node& cfg, double max_wheel_speed_radps);

// Why an input was refused; empty message = accepted.
struct Rejection {
  std::string key;      // diagnostic key
  std::string message;  // what was wrong, with the value
};

class Distributor {
 public:
  // `vehicle`: the vehicle file's ranges (validate.hpp); `limits` tighten them.
  Distributor(const kinematics::Kinematics& kinematics, const Limits& limits, const service::InputLimits& vehicle = {});

  // BodySetpoint -> WheelTargets. A setpoint the door rule refuses
  // (validate.hpp: non-finite, out of range) gives no targets and `why` says why.
  std::optional<msg::WheelTargets> distribute(const msg::BodySetpoint& sp, Rejection* why) const;

  // WheelState -> Odometry: body velocity by A+, pose by exact-arc
  // integration over the time between samples (their header stamps).
  // Refused (nullopt, `why` says why) for a non-finite or implausible speed;
  // an odometry with `why->key` set carries a warning (a gap in the stream).
  std::optional<msg::Odometry> odometry(const msg::WheelState& ws, Rejection* why);

  [[nodiscard]] const kinematics::Pose2d& pose() const { return pose_; }

 private:
  kinematics::Kinematics kinematics_;
  Limits limits_;
  service::InputLimits input_limits_;  // the door rules' ranges
  kinematics::Pose2d pose_{};
  kinematics::BodyTwist last_twist_{};
  std::int64_t last_stamp_ns_ = 0;
};

}  // namespace chassis::distributor
