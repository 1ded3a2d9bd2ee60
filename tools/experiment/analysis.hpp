// The metrics of the paper's §3, computed from a recording; how each is
// read is said at its function below, the targets are in main.cpp's catalogue.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "chassis/kinematics/types.hpp"
#include "recording.hpp"

namespace chassis::experiment {

// When the operator started and stopped asking for motion.
struct Phase {
  double start_s = 0;  // first OperatorInput that moves
  double end_s = 0;    // the first idle one after it (or the recording's end)
};
Phase motion_phase(const Recording& r);

// A step response read the usual way (10 -> 90 %, and 0 -> 90 % from the
// start), for a signal and, as the bound no controller can beat, for the
// planner's own shaped setpoint: with acceleration and jerk limits in force,
// the setpoint cannot rise faster, so neither can anything that follows it.
struct Rise {
  double final_value = 0;
  std::optional<double> rise_10_90_s;
  std::optional<double> rise_0_90_s;
  std::optional<double> bound_10_90_s;  // the setpoint's own
  std::optional<double> bound_0_90_s;
  std::optional<double> settling_2pct_s;  // from the start, into +-2 % for good
};

// Tracking error over the steady part (from `settle_s` after the setpoint
// reached its final value until the motion ends), against the setpoint in
// force at each instant (setpoint_at).
struct Tracking {
  double window_start_s = 0, window_end_s = 0;
  int samples = 0;
  double speed_band_mps = 0;       // max |v - v_sp|
  double speed_mean_mps = 0;       // mean |v - v_sp|
  double yaw_band_degps = 0;       // max |wz - wz_sp|
  double yaw_mean_degps = 0;       // mean |wz - wz_sp|
  // The same against the last sample held as a staircase (zero-order hold),
  // for comparison with earlier reports; no target is set on it.
  double yaw_band_held_degps = 0;
  double yaw_mean_held_degps = 0;
};

// The planner's setpoint in force at t: its last sample carried on at the
// rate it publishes with it (BodySetpoint's ax, ay, awz) until the next
// sample takes over — the continuous command the samples describe, and
// what fuzzy_pid follows (target_extrapolation_ms). After the last sample it
// is held.
msg::BodySetpoint setpoint_at(const std::vector<Timed<msg::BodySetpoint>>& setpoints, double t_s);

struct PathResult {
  std::string path_name;
  double length_m = 0;
  double max_lateral_m = 0;   // true pose against the desired path
  double rms_lateral_m = 0;
  double max_lateral_odometry_m = 0;  // what the planner saw: slip is invisible to it
  double end_error_m = 0;     // distance from the path's end where the vehicle stopped
  int samples = 0;
  std::vector<kinematics::Pose2d> desired;  // world frame
  kinematics::Pose2d origin;  // where the path frame lies in the world (the plot is drawn in the path frame)
};


struct CirclePoint {
  double lateral_accel_mps2;
  double radius_ratio;  // driven radius / commanded radius
  double side_slip_deg;  // angle between the body's velocity and its commanded direction
};
struct CircleResult {
  double commanded_radius_m = 0;
  std::vector<CirclePoint> points;  // binned by lateral acceleration
  double slope_per_mps2 = 0;        // least-squares d(ratio)/d(a_y)
  bool grows = false;               // understeer: ratio rises with a_y
};

// Speed = |(vx, vy)| of the true body velocity.
Rise step_rise(const Recording& r, const Phase& p);
Tracking steady_tracking(const Recording& r, const Phase& p, double settle_s);
// Path experiments: the path named in the OperatorInput, from the planner's
// path file, placed where the vehicle was when following began.
PathResult path_deviation(const Recording& r, const std::string& paths_file);
CircleResult circle_understeer(const Recording& r, const Phase& p, double min_speed_mps);

}  // namespace chassis::experiment
