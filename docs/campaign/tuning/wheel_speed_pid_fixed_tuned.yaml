# Tuned by `chassis-campaign tune --out /tmp/control-campaign/tune --budget 12 --train 6 --validate 10` (12 evaluations; docs/campaign.md, "Tuning").
mode: fuzzy
gains: {kp: 1.686675989041613, ki: 6.3918867379739099, kd: 0.045462570536981911}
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
    kec: 0.15
    kup: 0.3
    kui: 1.0
    kud: 0.005
