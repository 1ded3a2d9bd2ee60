# Experiment 3.1 shortened for the test suite: the same step, 10 s of it.
name: "3.1 short"
steps:
  - {at_s: 0, mode: idle, deadman: false, reset: true}   # reset: the controller starts latched
  - {at_s: 0.5, mode: idle, deadman: false}           
  - {at_s: 1, mode: omni, vx_mps: 0, vy_mps: 0.8, wz_radps: 0}
  - {at_s: 11, mode: idle}
end_s: 13
