# Experiment 3.2 shortened for the test suite: two periods of the sine.
name: "3.2 short"
parameters:
  T_s: 0.02
steps:
  - {at_s: 0, mode: idle, deadman: false, reset: true}   # reset: the controller starts latched
  - {at_s: 0.5, mode: idle, deadman: false}           
  - at_s: 1
    mode: omni
    vx_mps: 0.5
    vy_mps: 0.5
    wz_degps: "25 * sin(2 * pi * t / (500 * T_s))"
  - {at_s: 21, mode: idle}
end_s: 23
