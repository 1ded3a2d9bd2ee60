# Shared libraries, one folder each. Services link what they use.
add_subdirectory(core)        # chassis::core — clock, time units, exit codes, logging
add_subdirectory(cli)         # chassis::cli — the one command-line parser (CLI11)
add_subdirectory(config)      # chassis::config — typed YAML configuration with file:line errors
add_subdirectory(msg)         # chassis::msg — generated vendor-neutral message types
add_subdirectory(dds)         # chassis::dds — the one DDS API over Fast DDS and Cyclone DDS
add_subdirectory(kinematics)  # chassis::kinematics — Mecanum kinematics and chassis dynamics (Eigen)
add_subdirectory(plant)       # chassis::plant — the simulated vehicle: drives, chassis with slip, encoders
add_subdirectory(service)     # chassis::service — the common frame of every service process
add_subdirectory(rt)          # chassis::rt — periodic RT loop, timing statistics, lock-free hand-off
add_subdirectory(can)         # chassis::can — CAN bus interface: SocketCAN and an in-process bus
add_subdirectory(canopen)     # chassis::canopen — CiA 301 master and device pieces, CiA 402, drive profiles
add_subdirectory(canopen_sim) # chassis::canopen_sim — simulated CANopen drives for tests and sim
add_subdirectory(mcap)        # chassis::mcap — MCAP writer and reader (recordings)
add_subdirectory(fuzzy)       # chassis::fuzzy — Mamdani inference, query table, YAML/FLL/.fis
add_subdirectory(control)     # chassis::control — PID and the fuzzy self-tuning PID (paper Fig. 5)
