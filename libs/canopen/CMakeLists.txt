# chassis::canopen — CiA 301 master and device pieces (NMT, heartbeat, SYNC,
# SDO client and server, PDO mapping, EMCY), the CiA 402 state machine, drive
# profiles in YAML, the master's per-drive link and bus load estimation. The
# simulated drives are beside it, in libs/canopen_sim.
add_library(chassis_canopen SHARED
  src/protocol.cpp
  src/sdo.cpp
  src/pdo.cpp
  src/cia402.cpp
  src/profile.cpp
  src/drive_link.cpp
  src/bus_load.cpp)
add_library(chassis::canopen ALIAS chassis_canopen)
target_include_directories(chassis_canopen PUBLIC include)
target_link_libraries(chassis_canopen PUBLIC chassis::options chassis::can chassis::config PRIVATE chassis::core Threads::Threads)
