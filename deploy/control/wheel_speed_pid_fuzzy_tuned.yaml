# Tuned by `chassis-campaign tune --out /work/out/tune` (120 evaluations; docs/campaign.md, "Tuning").
# Copied from that run's folder; paths made relative to this file.
mode: fuzzy
gains: {kp: 0.75919613798498908, ki: 1.3530188963456615, kd: 0.01376769925743844}
gain_limits:
  kp: [0.5, 4.0]
  ki: [0.0, 12.0]
  kd: [0.0, 0.1]
output_limits: [-12.0, 12.0]
output_rate_limit: 60.0
derivative_filter_s: 0.02
fuzzy:
  rule_base: fuzzy_pid_rules.yaml
  inputs: {abs_error: E, abs_error_rate: EC}
  outputs: {kp: dKp, ki: dKi, kd: dKd}
  scale:
    ke: 1.4932464780976504
    kec: 0.59999987507543195
    kup: 0.11428776578483342
    kui: 0.40932095047660771
    kud: 0.0036632669866840141
