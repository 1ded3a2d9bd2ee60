// One wheel drive: a Curtis 1236 AC induction motor controller in speed mode
// (the paper's §2.1: "the motor's output speed corresponds to the
// potentiometer position"), its motor and its gearbox.
//
// What the controller does each control period, as a Curtis in speed mode:
//
//   command --ramp (accel/decel rate)--> motor speed setpoint
//           --PI on motor speed--> torque request
//           --limits: T_max below base speed, P_max/w above it (the AC
//             motor's constant-torque / constant-power regions), the RMS
//             current limit (with thermal cutback)--> motor torque
//           --gearbox (ratio N, efficiency eta)--> torque at the wheel.
//
// Its watchdog faults with 72 PDO_TIMEOUT when commands stop arriving
// (docs/architecture.md §8) and ramps the motor to a stop; the fault clears when
// commands return. Quick stop (a command bit, or the e-stop input) ramps to
// zero at the quick-stop rate and then switches the bridge off.
//
// Nothing here knows where commands come from: the DDS simulator feeds it
// MotorCommands, a CANopen front end would feed it RPDOs.
#pragma once

#include <cstdint>

namespace chassis::plant {

// Curtis fault codes the model raises (docs/architecture.md §8).
inline constexpr std::uint16_t kFaultNone = 0;
inline constexpr std::uint16_t kFaultPdoTimeout = 72;

enum class CommandMode { Speed, Throttle };

// What a front end hands a drive. The values must be finite (front ends
// validate what they receive); Drive::command refuses anything else.
struct DriveCommand {
  bool enable = false;      // false: ramp to zero at the decel rate, then bridge off
  bool quick_stop = false;  // ramp to zero at the quick-stop rate, then bridge off
  CommandMode mode = CommandMode::Speed;
  double wheel_speed_radps = 0.0;  // speed mode: wheel side of the gearbox
  double throttle_pct = 0.0;       // throttle mode: -100..100, mapped by the throttle map
};

struct DriveParams {
  // Gearbox, motor -> wheel.
  double gear_ratio = 0.0;       // motor speed / wheel speed, > 0
  double gear_efficiency = 0.0;  // (0, 1]; the loss is taken from the power flow, either way

  // Motor and controller limits, motor shaft.
  double max_speed_motor_radps = 0.0;     // the speed setpoint is clamped to +-this (and full throttle maps to it)
  double max_torque_nm = 0.0;             // up to base speed
  double max_power_w = 0.0;               // above base speed, T <= P_max / |w|
  double torque_constant_nm_per_a = 0.0;  // torque per torque-producing (q-axis) RMS amp at full flux
  double magnetizing_current_a = 0.0;     // flux-producing (d-axis) RMS current at full flux
  double current_limit_a = 0.0;           // the controller's RMS current limit

  // Speed loop on motor speed.
  double kp_nm_per_radps = 0.0;
  double ki_nm_per_rad = 0.0;

  // Setpoint ramps, as Curtis gives them: seconds for a change of the full
  // speed range (0 -> max_speed), so rate = max_speed / time.
  double accel_time_s = 0.0;       // |setpoint| growing
  double decel_time_s = 0.0;       // |setpoint| shrinking, disable
  double quick_stop_time_s = 0.0;  // quick stop, e-stop, watchdog fault
  // Below this motor speed a ramped-down drive counts as stopped and may
  // switch its bridge off.
  double stop_speed_motor_radps = 0.0;

  double throttle_deadband_pct = 0.0;  // [0, 100): |throttle| below it commands zero

  // The spring-applied brake on the motor shaft, driven by the controller's
  // EM-brake output: set whenever the bridge is off (the drive disabled,
  // faulted or never enabled, once it has ramped down to stop_speed), released
  // when the drive runs. It holds the shaft up to this torque; 0: no brake
  // fitted (the shaft turns freely with the bridge off).
  double brake_holding_torque_nm = 0.0;

  // Watchdog: no command for this long -> fault 72. 0 disables it.
  double command_timeout_s = 0.0;

  // First-order heatsink model: C dT/dt = k I^2 - (T - T_amb) / R_th, with
  // current cutback from cutback_start_c (full current) to cutback_end_c (none).
  double ambient_c = 0.0;
  double thermal_capacity_j_per_k = 0.0;
  double thermal_resistance_k_per_w = 0.0;
  double loss_w_per_a2 = 0.0;
  double cutback_start_c = 0.0;
  double cutback_end_c = 0.0;

  // One drive's imperfections (disturbance.hpp, DriveVariation and
  // TorqueRipple); the defaults are none. The torque limit (the least of
  // T_max, P_max/w and the current's) is scaled; the torque reaches the motor
  // shaft through a first-order lag (the current loop); and it ripples at
  // torque_ripple_per_rev periods per motor revolution.
  double torque_limit_scale = 1.0;
  double torque_lag_s = 0.0;
  double torque_ripple = 0.0;  // fraction of the torque
  int torque_ripple_per_rev = 0;
  double torque_ripple_phase_rad = 0.0;

  // Where the torque and power limits meet: P_max / T_max. Above it the
  // motor runs field-weakened.
  [[nodiscard]] double base_speed_motor_radps() const { return max_power_w / max_torque_nm; }
  [[nodiscard]] double max_wheel_speed_radps() const { return max_speed_motor_radps / gear_ratio; }
  // Throws std::invalid_argument naming the first field out of range.
  void validate() const;
};

// Linear throttle map with a deadband, as a speed-mode Curtis maps its
// throttle: |t| <= deadband -> 0, then linear to +-max speed at +-100 %.
[[nodiscard]] double throttle_to_motor_speed(double throttle_pct, double deadband_pct, double max_speed_motor_radps);

struct DriveStatus {
  double setpoint_motor_radps = 0.0;  // after the ramp
  double motor_speed_radps = 0.0;
  double motor_torque_nm = 0.0;
  double wheel_torque_nm = 0.0;   // what the gearbox delivers to the wheel
  double torque_limit_nm = 0.0;   // motor torque available at this speed and temperature
  double current_a = 0.0;         // motor RMS phase current
  double temperature_c = 0.0;     // controller heatsink
  bool bridge_enabled = false;    // power stage on (Curtis "interlock" closed, drive enabled)
  bool brake_set = false;         // the EM brake holds the shaft (bridge off, a brake fitted)
  double brake_torque_nm = 0.0;   // what the brake puts on the motor shaft
  bool quick_stop = false;        // a quick stop is in force
  bool warning = false;           // thermal cutback active
  bool torque_limited = false;    // the PI asked for more than the limits allow
  std::uint16_t fault_code = kFaultNone;
};

class Drive {
 public:
  // Throws std::invalid_argument from params.validate().
  explicit Drive(const DriveParams& params);

  // A command arrives at the drive: it becomes the setpoint source and feeds
  // the watchdog; a PDO-timeout fault clears. Returns false (and changes
  // nothing) for non-finite values.
  bool command(const DriveCommand& command);
  // The e-stop input, wired to every drive: quick stop while true.
  void set_emergency_stop(bool engaged) { estop_ = engaged; }

  // One control period of dt_s: reads the wheel speed (through the gearbox:
  // the drive's own motor encoder), returns the torque at the wheel, N m.
  double step(double wheel_speed_radps, double dt_s);

  [[nodiscard]] const DriveStatus& status() const { return status_; }
  [[nodiscard]] const DriveParams& params() const { return params_; }
  // Motor torque available at this motor speed and the current temperature
  // (the min of the torque, power and current limits), N m.
  [[nodiscard]] double torque_limit_nm(double motor_speed_radps) const;

 private:
  [[nodiscard]] double command_motor_speed() const;
  [[nodiscard]] double flux_fraction(double motor_speed_radps) const;
  [[nodiscard]] double cutback_factor() const;

  DriveParams params_;
  DriveCommand command_{};
  bool commanded_ = false;  // the watchdog arms with the first command
  double since_command_s_ = 0.0;
  bool estop_ = false;
  bool bridge_ = false;
  double ramp_motor_radps_ = 0.0;
  double integral_nm_ = 0.0;
  double temperature_c_ = 0.0;
  double lagged_torque_nm_ = 0.0;  // behind the current loop's lag
  double brake_integral_nm_ = 0.0; // the brake's static hold (step())
  double motor_angle_rad_ = 0.0;   // for the torque ripple
  std::uint16_t fault_ = kFaultNone;
  DriveStatus status_{};
};

}  // namespace chassis::plant
