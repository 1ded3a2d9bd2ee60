# Paper §3.4: steady circular turning on a 3 m radius: wz = 60 vx / pi deg/s
# (wz = vx / 3 rad/s), vy = 0, vx raised slowly and evenly from 0.1 to 2 m/s.
# Open loop, as in the paper: the point is the understeer (the driven radius
# against the commanded one as lateral acceleration grows), which a path
# follower would hide. Needs the simulator's slip model to show anything.
# At 2 m/s the outer wheels need 14.4 rad/s, just above the vehicle's
# 14 rad/s: the distributor scales the last 3 % of the ramp down.
name: "3.4 steady circular turning, radius 3 m"
parameters:
  v0_mps: 0.1
  v1_mps: 2.0
  ramp_s: 120          # 0.016 m/s^2: slow enough to be steady at every speed
  radius_m: 3.0
steps:
  - {at_s: 0, mode: idle, deadman: false, reset: true}   # reset: the controller starts latched
  - {at_s: 0.5, mode: idle, deadman: false}           
  - at_s: 1
    mode: omni
    vx_mps: "v0_mps + (v1_mps - v0_mps) * t / ramp_s"
    wz_radps: "(v0_mps + (v1_mps - v0_mps) * t / ramp_s) / radius_m"
  - {at_s: 121, mode: omni, vx_mps: "v1_mps", wz_radps: "v1_mps / radius_m"}   # hold the top speed
  - {at_s: 131, mode: idle}
end_s: 137
