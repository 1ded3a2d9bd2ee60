# Paper §3.3 at v = 1 m/s: path line_1p0 (30 m, heading held); see 3.3-line-0p5.yaml.
name: "3.3 straight-line trajectory at 1 m/s"
steps:
  - {at_s: 0, mode: idle, deadman: false, reset: true}   # reset: the controller starts latched
  - {at_s: 0.5, mode: idle, deadman: false}           
  - {at_s: 1, mode: path, path: line_1p0}    # about 32 s
  - {at_s: 40, mode: idle}
end_s: 42
