# Paper §3.1: straight line at constant speed, sideways: vx = 0, vy = 0.8 m/s,
# wz = 0. Paper: speed rise time 2.6 s; steady-state error within
# +-0.05 m/s (mean 0.008 m/s); yaw-rate error within +-3 deg/s (mean 0.27).
# The planner's vy limits (deploy/config/planner.yaml: accel 0.5 m/s^2, jerk
# 2 m/s^3) allow 0 -> 0.8 m/s in no less than 0.8/0.5 + 0.5/2 = 1.85 s: report
# that bound beside the measured rise time. Open loop: the planner adds no
# feedback in MODE_OMNI, so what is measured is the controller's tracking.
name: "3.1 straight line, vy = 0.8 m/s"
steps:
  - {at_s: 0, mode: idle, deadman: false, reset: true}   # reset: the controller starts latched
  - {at_s: 0.5, mode: idle, deadman: false}               # settle
  - {at_s: 1, mode: omni, vx_mps: 0, vy_mps: 0.8, wz_radps: 0}
  - {at_s: 31, mode: idle}                             # comfortable stop
end_s: 35
