// The control law of the fuzzy_pid process, one call per loop cycle, with no
// DDS, no clock and no allocation: main.cpp feeds it the newest samples and
// publishes what it returns. The paper's dual closed loop (Fig. 4): each
// Curtis drive closes its own speed loop (inner); here a fuzzy self-tuning
// PID per wheel (Fig. 5) corrects the commands so the measured wheel speeds
// follow their targets, and an optional body-velocity loop corrects the
// targets themselves.
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "chassis/control/fuzzy_pid.hpp"
#include "chassis/kinematics/kinematics.hpp"
#include "chassis/msg/types.hpp"
#include "yaw_rate.hpp"

namespace chassis::fuzzy_pid {

struct ControllerConfig {
  std::array<control::ChannelConfig, 4> wheel;
  bool outer_loop = false;
  std::array<control::ChannelConfig, 3> body;  // vx, vy, wz; used when outer_loop
  std::array<bool, 3> body_channels{true, true, true};  // which of them run
  YawRateConfig yaw_rate;  // what the wz channel measures (yaw_rate.hpp)
  std::optional<control::TuningMode> tuning;   // forces every channel's mode (fixed-gain baseline)
  bool feedforward = true;           // command = target + PID correction (else the PID output alone)
  // First-order low-pass on the measured wheel speeds before the PIDs, s; 0 = none.
  // Encoder speeds from count differences are quantised (one count over the
  // sample period); unfiltered, the PIDs turn that step into a limit cycle.
  double measurement_filter_s = 0;
  // Lead for the drives' lag: command += accel_feedforward_s * target
  // acceleration (WheelTargets.accel_radps2, from the planner's feed-forward).
  double accel_feedforward_s = 0;
  // First-order hold of the targets between WheelTargets: the reference is
  // speed + accel * (time since they arrived), for at most this long, s; 0 =
  // zero-order hold. The planner publishes at 50 Hz; held as a staircase, a
  // sine's targets step every 20 ms and every step kicks the PIDs.
  double target_extrapolation_s = 0;
  // With the first-order hold: how long before its arrival a WheelState's
  // speeds describe the wheels, s (half the encoders' sample period, for a
  // count difference over it). The PIDs compare the measurement with the
  // reference of that instant, not of now.
  double measurement_delay_s = 0;
  // With the first-order hold: how far the wheels run ahead of their targets,
  // s. The rollers transmit force only through slip, so when the body
  // accelerates it follows its wheels late by the contact's time constant;
  // leading the wheels by it puts the body, not the wheels, on time.
  double contact_lead_s = 0;
  // Anti-windup when the plant does not follow (docs/fuzzy_pid.md §7): a
  // wheel whose measured speed is further than half this from its command,
  // or whose drive reports a fault, a quick stop or stale data, holds its
  // integrator in the direction it cannot follow; one further than this for
  // follow_gap_s puts the controller in tracking: the integrators go back to
  // what they held before, and the reference follows the measured wheels
  // (nothing winds up, nothing is left to surge) until they respond again.
  double follow_gap_radps = 2.0;
  double follow_gap_s = 0.25;
  // Bumpless transfer: after a hold (start, e-stop, stale wheel state,
  // disabled targets) and after tracking, the reference starts at the
  // measured wheel speeds and returns to the targets at this rate; 0: at
  // stale_decel_radps2.
  double transfer_accel_radps2 = 0;
  double period_s = 0.01;            // the loop's period: dt of a first cycle
  double max_wheel_speed_radps = 0;  // commands are clamped here
  std::int64_t targets_timeout_ns = 0;  // WheelTargets older than this: ramp the wheels to zero
  std::int64_t state_timeout_ns = 0;    // WheelState older than this: zero command
  double stale_decel_radps2 = 0;        // the ramp's rate
  msg::CommandMode command_mode = msg::CommandMode::Speed;
  double throttle_full_scale_radps = 0;  // wheel speed at 100 % throttle
};

// A sample and when it was received (CLOCK_MONOTONIC ns; 0 = never).
template <class T>
struct Stamped {
  T msg{};
  std::int64_t received_ns = 0;
};

struct Inputs {
  Stamped<msg::WheelTargets> targets;
  Stamped<msg::WheelState> state;
  Stamped<msg::ImuState> imu;  // for the wz channel with yaw_rate: imu
  bool estop = false;
};

// Conditions a cycle ran under; main.cpp turns changes into diagnostics.
enum Condition : std::uint32_t {
  kTargetsStale = 1u << 0,  // ramping to zero
  kStateStale = 1u << 1,    // zero command: the wheel speeds are unknown
  kEStop = 1u << 2,         // zero command and quick stop, until released
  kDisabled = 1u << 3,      // the targets say enable = false
  kSaturated = 1u << 4,     // a wheel command was cut to the speed limit
  // The wz channel is to measure the gyro but measures the odometry because
  // the IMU is silent (no usable ImuState within its timeout) ...
  kImuSilent = 1u << 5,
  // ... or because the gyro's bias estimate is beyond its bound.
  kImuBias = 1u << 6,
  kNotFollowing = 1u << 7,  // the wheels do not follow their commands: tracking them
};

struct Outputs {
  msg::MotorCommands commands{};
  msg::ControllerState state{};
  std::uint32_t conditions = 0;
  bool updated = false;  // the control law ran on a new WheelState this cycle
};

class Controller {
 public:
  // Validates the channels (std::invalid_argument naming the field).
  Controller(const ControllerConfig& config, const kinematics::Kinematics& kinematics);

  // One cycle at `now_ns` (CLOCK_MONOTONIC). The PIDs step only when a new
  // WheelState has arrived, over the time since their last step, so a loop
  // faster than the encoders does not differentiate repeated samples.
  void cycle(const Inputs& in, std::int64_t now_ns, Outputs& out) noexcept;

  // The targets' reference in force (ramped when stale); what the wheels are
  // driven to may differ from it while the transfer brings them there.
  [[nodiscard]] const std::array<double, 4>& reference() const noexcept { return reference_; }
  // The reference the wheels are driven to this cycle (reference() through
  // the bumpless transfer and the tracking of wheels that do not follow).
  [[nodiscard]] const std::array<double, 4>& driven_reference() const noexcept { return transfer_ref_; }
  [[nodiscard]] bool tracking() const noexcept { return tracking_; }
  [[nodiscard]] bool transferring() const noexcept { return transferring_; }

 private:
  void hold_zero(Outputs& out, bool quick_stop, bool enable) noexcept;
  void fill_commands(const std::array<double, 4>& cmd, bool enable, Outputs& out) const noexcept;

  ControllerConfig config_;
  kinematics::Kinematics kinematics_;
  std::array<control::FuzzyPid, 4> wheel_;
  std::array<control::FuzzyPid, 3> body_;
  std::array<double, 4> reference_{};  // wheel targets in force (ramped when stale)
  std::array<double, 4> last_command_{};
  std::array<double, 4> filtered_{};  // measured wheel speeds after the low-pass
  std::array<double, 4> filtered_reference_{};  // the reference through the same filter
  std::array<double, 3> filtered_body_reference_{};  // the outer loop's, likewise
  YawRate yaw_rate_;
  YawRate::Result yaw_;             // this cycle's judgement of the gyro
  double filtered_yaw_rate_ = 0.0;  // the wz channel's measurement through the same filter
  bool yaw_from_imu_ = false;       // the source of the last cycle
  bool have_filtered_ = false;
  std::int64_t last_cycle_ns_ = 0;
  std::int64_t last_update_ns_ = 0;
  std::uint64_t last_state_seq_ = 0;
  std::int64_t last_state_stamp_ = 0;
  bool last_enable_ = false;
  // Bumpless transfer and tracking (see ControllerConfig).
  bool resume_ = true;         // the next update starts from the measured wheels
  bool transferring_ = false;  // the driven reference is on its way to the targets'
  bool tracking_ = false;      // the wheels do not follow: the reference follows them
  std::array<double, 4> transfer_ref_{};     // the driven reference (what compared ends as)
  std::array<double, 4> transfer_offset_{};  // driven - targets' reference, decaying to zero
  std::array<std::int64_t, 4> gap_since_ns_{};  // since when each wheel has not followed, 0: it does
  std::array<double, 4> integral_before_gap_{};  // each wheel PID's integral while it last followed
};

}  // namespace chassis::fuzzy_pid
