# The whole stack in simulation on one machine — the README's main job.
#
#   build/bin/chassis-launch deploy/sim.yaml            # Ctrl-C stops everything
#
# teleop plays a scenario (config/teleop-scenario.yaml names it); the
# experiment runner (tools/experiment) starts this same file with another
# scenario or controller: `--config-for teleop=...`, `--config-for fuzzy_pid=...`.
# DDS vendor, domain and partition come from the environment (CHASSIS_DDS*),
# so two runs on one machine stay apart; services may pin their own below.
#
# Priorities: `priority` is the SCHED_FIFO priority of a service's own RT
# loop (fuzzy_pid's control loop); `process_priority` puts the whole process,
# every thread it makes included, under SCHED_FIFO before it starts. The
# chain from the operator to the drives runs so, as it would on the
# vehicle's computer: on a shared machine a normal-priority process can be
# held off the CPU for 50-100 ms by others' builds, and a simulated vehicle
# that stops for that long in wall-clock time while the controller runs on
# is no vehicle (the drives and the chassis never pause). They use a few
# per cent of a core between them.
name: sim

hosts:
  local:
    address: 127.0.0.1

defaults:
  ready_timeout_ms: 20000
  stop_timeout_ms: 3000

services:
  sim:                          # the vehicle: four Curtis 1236 drives and the chassis
    host: local
    config: sim/sim.yaml
    process_priority: 70        # the drives and the chassis: below the control loop, above the rest
  distributor:                  # the paper's parameter distributor
    host: local
    config: config/distributor.yaml
    process_priority: 60
  fuzzy_pid:                    # the real-time controller
    host: local
    config: config/fuzzy_pid.yaml
    priority: 80                # SCHED_FIFO for its control loop
  planner:
    host: local
    config: config/planner.yaml
    process_priority: 60
  recorder:                     # every topic to MCAP
    host: local
    executable: logger
    command: [record]
    config: config/recorder.yaml
    args: [--quiet]
  bridge:                       # live view: Foxglove on ws://localhost:8765, status page http://localhost:8765/
    host: local
    config: config/bridge.yaml
    required: false             # a view: the stack runs on without it (say, its port is taken)
    restart: never
  teleop:                       # the operator: a scenario; it exits at the scenario's end
    host: local
    config: config/teleop-scenario.yaml
    process_priority: 60        # a scenario is played on time
    restart: never
    depends_on: [planner]
