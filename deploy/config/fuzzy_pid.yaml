# fuzzy_pid: the real-time control process (services/fuzzy_pid/README.md).
vehicle: ../vehicles/table1.yaml

# fuzzy: every channel self-tunes its gains (paper Fig. 5);
# fixed: the same PIDs with their base gains — the baseline of every comparison;
# per_channel: as each channel file says.
tuning: fuzzy

loop:
  rate_hz: 100          # the paper's loop rate is not given; 100 Hz is what the drives' PDOs carry
  priority: 80          # SCHED_FIFO; a deployment's priority (CHASSIS_RT_PRIORITY) wins
  cpus: []              # the loop thread's CPUs; empty = any

wheel: ../control/wheel_speed_pid.yaml   # the channel of each of the four wheel speed loops

outer_loop:
  enabled: false        # body-velocity loop correcting the wheel targets (see README)
  vx: ../control/body_velocity_pid.yaml
  vy: ../control/body_velocity_pid.yaml
  wz: ../control/body_yaw_rate_pid.yaml

# Why the five after feedforward are what they are: services/fuzzy_pid/README.md and
# docs/fuzzy_pid.md §6 (the §3.2 sine, through the whole stack).
feedforward: true       # command = target + PID correction
measurement_filter_ms: 80   # low-pass on the measured speeds: one encoder count per 10 ms is 2 % of 0.8 m/s
accel_feedforward_ms: 35   # command += 0.035 s x target acceleration: what lies between a command and the wheel speed
target_extrapolation_ms: 150  # targets carried on at their rate between samples, for at most this long
measurement_delay_ms: 5    # an encoder speed (10 ms count window) describes the wheel 5 ms before the sample
contact_lead_ms: 5         # the body follows its wheels ~5 ms late through roller slip (assumed contact)

timeouts:
  wheel_targets_ms: 200 # older targets: ramp the wheels to zero at stale_decel_radps2
  wheel_state_ms: 100   # older wheel state: zero command (speeds unknown)
stale_decel_radps2: 4.0 # 0.9 m/s^2 at the rim

command:
  mode: speed           # speed: drives take speed_radps; throttle: throttle_pct
  throttle_full_scale_radps: 14.0   # wheel speed at 100 % throttle

# Stops only an operator's reset releases (README, "When an input goes silent").
latch_at_start: true        # a started or restarted controller holds zero until a reset
latch_on_targets_lost: true # targets lost while enabled
latch_on_state_lost: true   # wheel state lost while enabled (the vehicle interface gone)

follow:                     # anti-windup and bumpless transfer (docs/fuzzy_pid.md §7)
  gap_radps: 2.0            # |command - measured| beyond this: the wheel does not follow (0.45 m/s at the rim)
  gap_ms: 250               # ... this long: track the wheels instead of driving the targets
  transfer_accel_radps2: 4.0  # back to the targets from the measured speeds at this rate (0.9 m/s^2)

controller_state_every: 1  # publish ControllerState on every n-th control update
