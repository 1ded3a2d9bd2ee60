# Paper §3.3: straight-line trajectory, wz = 0, vy = 0, v = 0.5 m/s. The
# planner follows path line_0p5 (30 m, heading held) with odometry feedback;
# the odometry sees no slip, so the driven path against the desired one (the
# simulator's true pose) shows the lateral slip the paper's figure shows.
name: "3.3 straight-line trajectory at 0.5 m/s"
steps:
  - {at_s: 0, mode: idle, deadman: false, reset: true}   # reset: the controller starts latched
  - {at_s: 0.5, mode: idle, deadman: false}           
  - {at_s: 1, mode: path, path: line_0p5}    # stops by itself at the path's end (about 62 s)
  - {at_s: 68, mode: idle}
end_s: 70
