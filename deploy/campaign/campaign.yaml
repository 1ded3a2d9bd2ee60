# The campaign of docs/campaign.md: does the fuzzy self-tuning PID beat a fixed
# PID tuned with the same effort, where, and by how much? Run by
#   nice -n 10 build/bin/chassis-campaign run --out out/campaign
# (tools/campaign/README.md). Paths are relative to this file.

deploy: ..                     # every run starts from this deploy folder's files
vehicles: vehicles.yaml        # the ranges a randomised vehicle is drawn from

seeds:
  tuning: [1, 40]              # what chassis-campaign tune trains on
  campaign: [1001, 1200]       # held out: the campaign's 200 vehicles, never tuned on

scenarios:
  - {name: "3.1", experiment: "3.1"}   # straight line, vy = 0.8 m/s
  - {name: "3.2", experiment: "3.2"}   # sinusoidal yaw rate while crabbing
  - {name: "3.4", experiment: "3.4"}   # the 3 m circle, speed ramped to 2 m/s: radius under slip
  - {name: "3.5", experiment: "3.5"}   # snake
  # the 1 m/s line with an icy patch under one wheel and a payload step
  - {name: disturbance, experiment: "3.3", scenario: ../scenarios/3.3-line-1p0.yaml, disturbances: disturbance-line.yaml}

# Each controller also runs as "<name>+imu": the outer loop's yaw-rate channel
# alone, measuring the gyro (services/fuzzy_pid/README.md, "Yaw rate from a gyro").
controllers:
  - {name: fixed, fuzzy_pid: ../config/fuzzy_pid_fixed.yaml}
  - {name: fuzzy, fuzzy_pid: ../config/fuzzy_pid.yaml}
  # The tuned pair: `chassis-campaign tune` with the budget below wrote them
  # (docs/campaign/tuning/tuning.md); a new tune replaces these two files.
  - {name: fixed-tuned, fuzzy_pid: ../config/fuzzy_pid_fixed_tuned.yaml}
  - {name: fuzzy-tuned, fuzzy_pid: ../config/fuzzy_pid_fuzzy_tuned.yaml}
imu_loop:
  channel: ../control/body_yaw_rate_pid.yaml
  timeout_ms: 25

# The paired comparisons of the report (a - b on the same vehicles).
comparisons:
  - [fuzzy, fixed]                 # as shipped: the same base gains, with and without the tuner
  - [fuzzy-tuned, fixed-tuned]       # the question: each tuned with the same effort
  - [fuzzy-tuned, fuzzy]             # what tuning did for each
  - [fixed-tuned, fixed]
  - [fixed+imu, fixed]             # what the gyro loop does, per controller
  - [fuzzy+imu, fuzzy]
  - [fixed-tuned+imu, fixed-tuned]
  - [fuzzy-tuned+imu, fuzzy-tuned]

# chassis-campaign tune: the same budget, optimiser and objective for both.
tuning:
  budget: 120
  objective:                       # each over the shipped fixed PID's median on the training vehicles
    - {scenario: "3.1", metric: speed_mean_mps}
    - {scenario: "3.1", metric: yaw_mean_degps}
    - {scenario: "3.2", metric: speed_mean_mps}
    - {scenario: "3.2", metric: yaw_mean_degps}
    - {scenario: "3.5", metric: path_rms_cm}
    - {scenario: disturbance, metric: path_rms_cm}
