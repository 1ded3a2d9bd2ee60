# Tuned by `chassis-campaign tune --out /tmp/control-campaign/tune --budget 12 --train 6 --validate 10` (12 evaluations; docs/campaign.md, "Tuning").
vehicle: ../../../deploy/vehicles/table1.yaml
tuning: fuzzy
loop:
  rate_hz: 100
  priority: 80
  cpus: []
wheel: wheel_speed_pid_fuzzy_tuned.yaml
outer_loop:
  enabled: false
  vx: ../../../deploy/control/body_velocity_pid.yaml
  vy: ../../../deploy/control/body_velocity_pid.yaml
  wz: ../../../deploy/control/body_yaw_rate_pid.yaml
feedforward: true
measurement_filter_ms: 80
accel_feedforward_ms: 35
target_extrapolation_ms: 150
measurement_delay_ms: 5
contact_lead_ms: 5
timeouts:
  wheel_targets_ms: 200
  wheel_state_ms: 100
stale_decel_radps2: 4.0
command:
  mode: speed
  throttle_full_scale_radps: 14.0
controller_state_every: 1
