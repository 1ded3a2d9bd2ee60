# The simulated stack as a ROS 2 vehicle base: sim.yaml with ros_adapter in
# place of teleop (README.md, "Using the stack from ROS 2").
#
#   build/bin/chassis-launch deploy/ros.yaml            # Ctrl-C stops everything
#
# ROS nodes on this machine or on the same network (same ROS_DOMAIN_ID as
# the stack's domain, unless config/ros_adapter.yaml sets ros_domain) then
# see /odom, /tf, /joint_states, /diagnostics and /estop, and drive the
# vehicle on /cmd_vel. The recorder records the ROS topics too (their
# rt/... DDS names), as rosbag2 would.
name: ros

hosts:
  local:
    address: 127.0.0.1

defaults:
  ready_timeout_ms: 20000
  stop_timeout_ms: 3000

# The operator console is the adapter: its resets release the start latches
# and the e-stop, and only its OperatorInput drives (docs/safety.md).
operators: [ros_adapter]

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
  ros_adapter:                  # the operator is ROS 2: cmd_vel (Nav2, teleop_twist_joy) or joy_node
    host: local
    config: config/ros_adapter.yaml
    depends_on: [planner]
