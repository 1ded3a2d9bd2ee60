# One folder per process.
add_subdirectory(distributor)  # the paper's parameter distributor
add_subdirectory(can_gateway)  # MotorCommands -> drives on CAN -> WheelState
add_subdirectory(sim)         # the simulated vehicle: four Curtis 1236 drives and the chassis (chassis::plant)
add_subdirectory(logger)       # records every topic to MCAP, replays recordings
add_subdirectory(fuzzy_pid)    # the real-time fuzzy self-tuning PID controller
add_subdirectory(teleop)       # joystick (evdev), keyboard, scenario -> OperatorInput
add_subdirectory(planner)      # modes, limits, command timeout, path following
add_subdirectory(ros_adapter)  # ROS 2 on the wire: cmd_vel/Joy in, odom/tf/joint_states/diagnostics out
add_subdirectory(bridge)       # every topic to Foxglove over WebSocket, the status page
