# planner: modes, limits, command timeout, path following (services/planner/README.md).
rate_hz: 50

vehicle: ../vehicles/table1.yaml   # its ranges bound what OperatorInput may ask (with the limits below)

input:
  timeout_ms: 250            # no valid OperatorInput this long: controlled stop at the deceleration limits
  require_deadman: true      # scenarios that run without one say so in their own planner file
  reset_after_timeout: false # after a timeout: neutral is enough to move again (true: and a reset)

odometry_timeout_ms: 200     # heading hold and paths need odometry at least this fresh

limits:                      # per body axis; the planner never asks for more
  vx: {speed_mps: 2.0, accel_mps2: 0.5, decel_mps2: 1.0, jerk_mps3: 2.0}
  vy: {speed_mps: 1.5, accel_mps2: 0.5, decel_mps2: 1.0, jerk_mps3: 2.0}
  wz: {speed_radps: 0.8, accel_radps2: 0.6, decel_radps2: 1.0, jerk_radps3: 3.0}

stop:
  jerk_limited: false        # false: safety stops brake at the deceleration limit at once

sticks:                      # full stick deflection
  normal: {vx_mps: 0.5, vy_mps: 0.5, wz_radps: 0.3}
  turbo:  {vx_mps: 1.5, vy_mps: 1.0, wz_radps: 0.6}

heading_hold:                # MODE_STRAIGHT and MODE_OBLIQUE
  gain_per_s: 1.5
  max_rate_radps: 0.3
line_hold:                   # ... and back onto the line of travel
  gain_per_s: 0.5
  max_correction_mps: 0.2

path:
  file: ../scenarios/paths.yaml
  lateral_gain_per_s: 1.0
  heading_gain_per_s: 1.5
  max_correction_mps: 0.3
  max_lateral_accel_mps2: 1.0
  arrival_tolerance_m: 0.05
