# Tuned by `chassis-campaign tune --out /work/out/tune` (55 evaluations; docs/campaign.md, "Tuning").
# Copied from that run's folder; paths made relative to this file.
mode: fuzzy
gains: {kp: 0.8966692010818299, ki: 5.3583011802142577, kd: 0.026016588837845852}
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
    ke: 0.75
    kec: 0.15
    kup: 0.3
    kui: 1.0
    kud: 0.005
