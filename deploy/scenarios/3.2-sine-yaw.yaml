# Paper §3.2: sinusoidal yaw rate wz = 25 sin(2 k pi T / 500) deg/s with
# vx = vy = 0.5 m/s (|v| = 0.707 m/s); k is the sample index, T the sample
# period, which the paper does not give. With k = t / T the yaw rate is
# 25 sin(2 pi t / (500 T)): a period of 500 samples, 10 s at T = 20 ms (teleop
# at 50 Hz sends one OperatorInput per sample). Override T_s in teleop's
# configuration (scenario.parameters) to try another.
# Paper: speed rise time 3.4 s; steady-state speed error within +-0.05 m/s
# (mean 0.009); yaw-rate error within +-3.5 deg/s (mean 0.30).
name: "3.2 sinusoidal yaw rate"
parameters:
  T_s: 0.02            # sample period T
steps:
  - {at_s: 0, mode: idle, deadman: false, reset: true}   # reset: the controller starts latched
  - {at_s: 0.5, mode: idle, deadman: false}           
  - at_s: 1
    mode: omni
    vx_mps: 0.5
    vy_mps: 0.5
    wz_degps: "25 * sin(2 * pi * t / (500 * T_s))"
  - {at_s: 61, mode: idle}       # six periods at T_s = 0.02
end_s: 65
