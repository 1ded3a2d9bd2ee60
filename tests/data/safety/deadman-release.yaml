# Forward at 1 m/s, then the deadman is let go while the stick stays deflected.
name: "deadman release at 1 m/s"
steps:
  - {at_s: 0, mode: idle, deadman: false, reset: true}   # reset: the controller starts latched
  - {at_s: 0.5, mode: idle, deadman: false}           
  - {at_s: 1, mode: omni, vx_mps: 1.0}
  - {at_s: 8, mode: omni, vx_mps: 1.0, deadman: false}
end_s: 14
