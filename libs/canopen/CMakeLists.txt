# chassis::canopen — CiA 301 master and device pieces (NMT, heartbeat, SYNC,
# SDO client and server, PDO mapping, EMCY), the CiA 402 state machine, drive
# profiles in YAML, the master's per-drive link, bus load estimation, and the
# simulated drive that speaks a profile on a bus.
add_library(chassis_canopen SHARED
  src/protocol.cpp
  src/sdo.cpp
  src/pdo.cpp
  src/cia402.cpp
  src/profile.cpp
  src/drive_link.cpp
  src/bus_load.cpp
  src/virtual_drive.cpp)
add_library(chassis::canopen ALIAS chassis_canopen)
target_include_directories(chassis_canopen PUBLIC include)
target_link_libraries(chassis_canopen PUBLIC chassis::options chassis::can chassis::config PRIVATE chassis::core Threads::Threads)
