# Paper §3.5: snake (slalom), first period y = 2 sin(pi x / 6), second
# y = 2 sin(pi x / 10), at 1 m/s: path snake_3_5 (heading on the tangent;
# snake_3_5_crab holds it instead), about 38 m, with odometry feedback.
name: "3.5 snake"
steps:
  - {at_s: 0, mode: idle, deadman: false, reset: true}   # reset: the controller starts latched
  - {at_s: 0.5, mode: idle, deadman: false}           
  - {at_s: 1, mode: path, path: snake_3_5}   # about 42 s
  - {at_s: 55, mode: idle}
end_s: 57
