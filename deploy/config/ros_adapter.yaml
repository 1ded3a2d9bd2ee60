# ros_adapter: the stack as a ROS 2 vehicle base over plain DDS
# (services/ros_adapter/README.md). Every key is optional; these are the
# defaults, ROS's own conventions.

namespace: ""                 # ROS namespace of the relative topic names below, e.g. /robot1
# ros_domain: 0               # ROS's DDS domain; unset: ROS_DOMAIN_ID, else the stack's domain
hardware_id: chassis          # diagnostic_msgs/DiagnosticStatus.hardware_id
vehicle: ../vehicles/table1.yaml  # its ranges bound what an OperatorInput may ask at the door (unset: none)

cmd_vel:                      # the operator: Nav2's controller, teleop_twist_joy, teleop_twist_keyboard
  enabled: true
  topic: cmd_vel
  stamped: false              # true: geometry_msgs/TwistStamped (Jazzy and Nav2's enable_stamped_cmd_vel)
  max_age_ms: 0               # TwistStamped: refuse commands older than this by their stamp; 0: not judged
  qos: default                # reliable, volatile, keep-last 10

reset:                        # std_msgs/Bool: each true is one operator reset press
  enabled: true
  topic: reset
  qos: default

joy:                          # or a game controller through joy_node (then cmd_vel.enabled: false)
  enabled: false
  topic: joy
  qos: sensor_data            # best-effort, keep-last 5: matches joy_node whatever it offers
  axes:                       # joy_node's SDL game-controller layout (Xbox-style pads)
    x: {index: 1}             # left stick up: forward
    y: {index: 0}             # left stick left: left
    yaw: {index: 2}           # right stick left: counter-clockwise
  controls:
    deadman: 9                # left shoulder button, held to move
    turbo: 10                 # right shoulder button
    estop: 1                  # B: the planner latches an e-stop
    reset: 6                  # start: releases the planner's e-stop
  rearm_after_ms: 250         # a Joy stream silent this long must show the deadman released again

odom:
  topic: odom
  frame_id: odom
  child_frame_id: base_link
  rate_hz: 50
  pose_variance: [0.01, 0.01, 0.01]    # x (m²), y (m²), yaw (rad²)
  twist_variance: [0.01, 0.01, 0.01]   # vx, vy ((m/s)²), wz ((rad/s)²)
  qos: default

tf:                           # odom -> base_link from the same odometry
  enabled: true
  topic: /tf
  qos: {reliability: reliable, durability: volatile, depth: 100}

joint_states:
  enabled: true
  topic: joint_states
  names: [wheel_1_joint, wheel_2_joint, wheel_3_joint, wheel_4_joint]   # the paper's wheels 1..4
  rate_hz: 50
  qos: default

diagnostics:
  topic: /diagnostics
  period_ms: 1000             # every service's health and the e-stop, this often
  qos: default

estop:                        # std_msgs/Bool, true while any e-stop is engaged
  topic: estop
  qos: {reliability: reliable, durability: transient_local, depth: 1}
