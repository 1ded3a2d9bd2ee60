// The planner: OperatorInput (sticks, or body velocities from a scenario) and
// odometry -> BodySetpoint, in the paper's behaviour modes (§2.3) plus free
// omnidirectional motion and path following, with every output shaped by the
// per-axis speed, acceleration and jerk limits. No DDS here: main.cpp wires it.
//
// Safety (docs/architecture.md §5): a silent operator (no valid OperatorInput within the
// timeout), a released deadman, or a path without odometry brings the
// vehicle to a controlled stop at the deceleration limit — never "keep the
// last command". An e-stop zeroes the output at once (the drives quick-stop)
// and motion resumes only after the operator has let go of everything once.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "chassis/config/config.hpp"
#include "chassis/kinematics/types.hpp"
#include "chassis/msg/types.hpp"
#include "chassis/service/validate.hpp"
#include "follower.hpp"
#include "path.hpp"
#include "shaper.hpp"

namespace chassis::planner {

// Full stick deflection in body velocity.
struct StickScale {
  double vx_mps = 0;
  double vy_mps = 0;
  double wz_radps = 0;
};

struct PlannerConfig {
  double rate_hz = 50;
  std::int64_t input_timeout_ns = 250'000'000;
  std::int64_t odometry_timeout_ns = 200'000'000;
  bool require_deadman = true;
  // After an operator timeout, motion resumes only once the operator has
  // been seen at neutral — and, with this, has pressed reset.
  bool reset_after_timeout = false;
  // The vehicle's ranges for the door rule on OperatorInput (validate.hpp),
  // from the vehicle file when the configuration names one; the planner's
  // own speed limits tighten them.
  service::InputLimits vehicle_limits;
  bool stop_jerk_limited = false;  // stops ramp in at the jerk limit, or brake at once
  AxisLimits vx, vy, wz;
  StickScale normal, turbo;
  double heading_gain_per_s = 1.5;      // STRAIGHT/OBLIQUE heading hold
  double heading_max_rate_radps = 0.3;
  double line_gain_per_s = 0.5;         // STRAIGHT/OBLIQUE: back onto the line of travel
  double line_max_correction_mps = 0.2;
  FollowerConfig path;
};

// Reads the planner's configuration (services/planner/README.md); the path
// library is read separately (load_paths).
PlannerConfig read_config(const config::Node& cfg);

// Why the planner is not doing what the operator asks.
enum class StopReason {
  None,
  NoInput,        // OperatorInput silent for longer than the timeout (or never seen)
  Deadman,        // deadman released
  EStop,          // e-stop engaged (this or any process)
  Rearm,          // after an e-stop: waiting for the operator to let go once
  Returned,       // after an operator timeout: waiting for neutral (and a reset, if configured)
  Idle,           // MODE_IDLE requested
  NoOdometry,     // a mode that needs odometry has none
  PathError,      // MODE_PATH with a missing or unknown path name
  PathComplete,   // MODE_PATH: the path's end is reached
};
const char* to_string(StopReason r);

struct Notice {
  msg::DiagnosticLevel level;
  std::string key;
  std::string message;
};

enum class EStopRequest { None, Engage, Release };

class Planner {
 public:
  Planner(PlannerConfig config, std::map<std::string, PathSpec> paths);

  // An OperatorInput received at now_ns (CLOCK_MONOTONIC). `from_operator`:
  // its writer is one of the deployment's operator consoles
  // (service::Operators; `why_not` says why not). An e-stop press is
  // honoured from anyone, even in an input that is otherwise refused; the
  // reset and motion only from an operator. Returns false when the input was
  // refused (the last valid one stays in force until the timeout).
  bool on_input(const msg::OperatorInput& in, std::int64_t now_ns, bool from_operator = true,
                const std::string& why_not = {});
  // False when refused (non-finite).
  bool on_odometry(const msg::Odometry& odom, std::int64_t now_ns);

  // One cycle of dt_s ending at now_ns. `estop_engaged`: the latched e-stop
  // of the whole system (EStopMonitor).
  msg::BodySetpoint step(std::int64_t now_ns, double dt_s, bool estop_engaged);

  std::vector<Notice> take_notices();
  EStopRequest take_estop_request();
  [[nodiscard]] const std::string& estop_reason() const { return estop_reason_; }

  [[nodiscard]] StopReason stop_reason() const { return stop_; }
  [[nodiscard]] msg::DriveMode active_mode() const { return mode_; }
  [[nodiscard]] const PathFollower* follower() const { return follower_.get(); }
  [[nodiscard]] const std::optional<FollowerOutput>& last_follow() const { return last_follow_; }
  [[nodiscard]] const PlannerConfig& config() const { return config_; }

 private:
  struct Target {
    kinematics::BodyTwist twist;
    kinematics::BodyTwist accel;  // the twist's rate, when known (feed-forward)
  };
  struct Hold {
    double yaw_rad, x_m, y_m;
  };

  void notice(msg::DiagnosticLevel level, std::string key, std::string message);
  void set_stop(StopReason r);
  void enter_mode(msg::DriveMode m);
  // The operator's command at now_ns; a scenario's direct velocities are
  // extrapolated from the last two inputs, and `rate` is their slope.
  [[nodiscard]] kinematics::BodyTwist commanded_velocity(std::int64_t now_ns, kinematics::BodyTwist* rate) const;
  [[nodiscard]] bool neutral() const;
  [[nodiscard]] std::optional<kinematics::Pose2d> pose(std::int64_t now_ns) const;
  Target directional(const kinematics::BodyTwist& cmd, const kinematics::BodyTwist& rate, double angle_rad,
                    std::int64_t now_ns, double dt_s);
  std::optional<Target> follow_path(std::int64_t now_ns, double dt_s, StopReason& why);

  PlannerConfig config_;
  std::map<std::string, PathSpec> paths_;
  TwistShaper guard_;

  msg::OperatorInput input_{};
  bool have_input_ = false;
  std::int64_t input_rx_ns_ = 0;
  // Slope of a scenario's direct velocities between its last two inputs,
  // and the interval it holds for (their spacing).
  kinematics::BodyTwist input_rate_{};
  std::int64_t input_rate_span_ns_ = 0;
  msg::Odometry odom_{};
  bool have_odom_ = false;
  std::int64_t odom_rx_ns_ = 0;

  struct Buttons {
    bool estop = false;
    bool reset = false;
  };
  std::map<std::string, Buttons> buttons_;  // previous input's buttons per writer, for edges
  service::InputLimits input_limits_;        // the door rule's ranges
  bool own_estop_ = false;     // this process engaged it
  bool rearm_ = false;         // an e-stop happened: wait for neutral
  bool returned_ = false;      // rearm_ is for an operator timeout
  bool need_reset_ = false;    // ... and needs a reset first (reset_after_timeout)
  EStopRequest estop_request_ = EStopRequest::None;
  std::string estop_reason_;

  msg::DriveMode mode_ = msg::DriveMode::Idle;
  StopReason stop_ = StopReason::NoInput;
  bool was_commanding_ = false;  // last cycle followed the operator (not stopped)

  // STRAIGHT / OBLIQUE
  AxisShaper along_;
  double along_angle_rad_ = 0;
  std::optional<Hold> hold_;
  // PATH
  std::unique_ptr<PathFollower> follower_;
  std::optional<FollowerOutput> last_follow_;
  bool path_complete_noticed_ = false;

  std::vector<Notice> notices_;
};

}  // namespace chassis::planner
