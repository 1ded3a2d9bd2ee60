# One wheel drive of the Table 1 chassis: a Curtis 1236 AC induction motor
# controller in speed mode (paper §2.1), an AC induction traction motor of the
# 4-5 kW class on a 24-36 V battery, and a reduction gearbox to the 0.225 m
# wheel. Read by chassis::plant::read_drive (libs/plant/include/chassis/plant/config.hpp);
# every key is required, unknown keys are errors.
#
# Where each figure comes from. "Brief" = the team's task statement for the
# simulator (24-36 V, 250-350 A 2-minute class controller, 4-5 kW motor, about
# 3 m/s top speed on R = 0.225 m). "Assumed" = an engineering choice that is
# plausible for this class of drive but not taken from a datasheet: replace it
# with the real drive's figures when they are known. No figure below is
# claimed to be a Curtis datasheet value.

gearbox:
  # Assumed. Chosen for the brief's top speed: 4100 rpm / 30 = 14.3 rad/s at
  # the wheel = 3.2 m/s straight ahead, just above the vehicle file's
  # max_wheel_speed_radps (14.0), so that limit (the distributor's) binds first.
  ratio: 30
  # Assumed: a two-stage reduction at ~97-98 % per stage.
  efficiency: 0.95

motor:
  # Assumed: a 4-pole traction motor run to ~137 Hz electrical.
  max_speed_rpm: 4100
  # Assumed peak shaft torque at the controller's 2-minute current, constant
  # up to base speed (an induction motor's constant-torque region, paper §2.1).
  max_torque_nm: 30
  # Assumed: the 2-minute peak, ~1.3 x a 4.5 kW rating (brief: 4-5 kW). Above
  # base speed = 6000 / 30 = 200 rad/s (1910 rpm) the torque falls as P/w (the
  # constant-power region). Plausible for the controller: 300 A RMS at the
  # ~25 V RMS line voltage a 36 V battery allows (SVPWM) is ~13 kVA.
  max_power_w: 6000
  # Assumed, so that the current limit allows slightly more than max_torque_nm
  # at full flux: 0.11 * sqrt(300^2 - 80^2) = 31.8 N m. Above base speed the
  # torque per amp falls with the flux (field weakening).
  torque_constant_nm_per_a: 0.11
  # Assumed: ~25 % of the current limit; small induction motors draw 25-40 %
  # of rated current at no load. It flows whenever the bridge is on.
  magnetizing_current_a: 80

controller:
  # Brief: 250-350 A 2-minute class; the middle of it, assumed. Check the
  # label of the actual 1236 model.
  current_limit_a: 300
  # Speed loop on motor speed. Assumed tuning: in straight driving each motor
  # sees (m R^2/4 + Iw) / N^2 = 26.93 / 900 = 0.030 kg m^2, so Kp = 0.8 puts
  # the loop's crossover near Kp/J = 27 rad/s (rotation in place: 8.93 kg m^2
  # at the wheel, 80 rad/s), with the PI zero at Ki/Kp = 2.5 rad/s well below
  # it. A free-spinning wheel (Iw / N^2 = 0.0018 kg m^2) stays stable at the
  # 1 kHz step: Kp dt / J = 0.44 < 2. With these the body overshoots a
  # full-rate ramp by ~3 % (the integrator charges while the ramp runs).
  # Curtis's programmer gives the gains as percentages, not SI.
  speed_kp_nm_per_radps: 0.8
  speed_ki_nm_per_rad: 2.0
  # Ramps as Curtis gives them: seconds for the full speed range, 0 -> max
  # speed (the convention of Curtis manuals, e.g. the 1204M/1205M's "Accel
  # Rate: the time to accelerate from 0 % to 100 % output"). Assumed values:
  # 3 s -> 4.8 rad/s^2 at the wheel = 1.07 m/s^2 for the body.
  accel_time_s: 3.0
  # 2 s -> 1.6 m/s^2.
  decel_time_s: 2.0
  # Quick stop, e-stop and watchdog fault: 1 s -> 3.2 m/s^2, inside the
  # Mecanum traction limit mu g sin(45 deg) = 5.5 m/s^2 at mu = 0.8 (a roller
  # transmits force only along its axis, so only sin(alpha) of it drives).
  quick_stop_time_s: 1.0
  # Below this a ramped-down drive counts as stopped and switches its bridge off.
  stop_speed_rpm: 10
  # The spring-applied brake on the motor, set by the controller's EM-brake
  # output whenever its bridge is off (disabled, faulted, never enabled) and
  # released when it drives. Assumed: the size fitted to 4-5 kW traction
  # motors; 16 N m x 30 holds the 3000 kg vehicle (full payload) on a 29 %
  # grade, far past the floors of deploy/campaign/vehicles.yaml (<= 2 %).
  brake_holding_torque_nm: 16
  # Throttle mode: |throttle| at or below this commands zero speed. Assumed.
  throttle_deadband_pct: 2
  # Watchdog: no command for this long -> fault 72 PDO_TIMEOUT, ramp to a
  # stop; cleared when commands return (docs/architecture.md §8). Brief: ~100 ms.
  command_timeout_ms: 100

thermal:
  # First-order heatsink model, all assumed: 300 A dissipates 0.0033 * 300^2
  # = 300 W, which takes a 600 J/K heatsink from 25 C to ~80 C in 2 minutes
  # (the "2-minute rating"); 1 K/W to ambient lets ~135 A flow continuously
  # at 85 C. Above cutback_start_c the current limit falls linearly to zero at
  # cutback_end_c, and the drive reports a warning.
  ambient_c: 25
  capacity_j_per_k: 600
  resistance_k_per_w: 1.0
  loss_w_per_a2: 0.0033
  cutback_start_c: 85
  cutback_end_c: 95
