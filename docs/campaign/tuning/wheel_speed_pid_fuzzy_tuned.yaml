# Tuned by `chassis-campaign tune --out /tmp/control-campaign/tune --budget 12 --train 6 --validate 10` (12 evaluations; docs/campaign.md, "Tuning").
mode: fuzzy
gains: {kp: 2, ki: 6, kd: 0.029999999999999999}
gain_limits:
  kp: [0.5, 4.0]
  ki: [0.0, 12.0]
  kd: [0.0, 0.1]
output_limits: [-12.0, 12.0]
output_rate_limit: 60.0
derivative_filter_s: 0.02
fuzzy:
  rule_base: ../../../deploy/control/fuzzy_pid_rules.yaml
  inputs: {abs_error: E, abs_error_rate: EC}
  outputs: {kp: dKp, ki: dKi, kd: dKd}
  scale:
    ke: 0.75
    kec: 0.14999999999999999
    kup: 0.29999999999999999
    kui: 1
    kud: 0.0050000000000000001
