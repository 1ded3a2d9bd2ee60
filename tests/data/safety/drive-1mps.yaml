# Forward at 1 m/s for a long time: the test kills teleop mid-motion.
name: "drive at 1 m/s"
steps:
  - {at_s: 0, mode: idle, deadman: false, reset: true}   # reset: the controller starts latched
  - {at_s: 0.5, mode: idle, deadman: false}           
  - {at_s: 1, mode: omni, vx_mps: 1.0}
end_s: 120
