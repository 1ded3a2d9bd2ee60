# chassis::canopen_sim — simulated CANopen drives that speak a drive profile
# on a bus the way the real drive would, in front of a motor model (libs/plant
# or the sim service's chassis): what tests, benchmarks and sim's CAN mode put
# on the other end of the gateway's bus. Beside the master pieces of
# libs/canopen, never linked into the gateway.
add_library(chassis_canopen_sim STATIC
  src/dictionary.cpp
  src/drive_plant.cpp
  src/virtual_drive_objects.cpp
  src/virtual_drive.cpp
  src/network.cpp)
add_library(chassis::canopen_sim ALIAS chassis_canopen_sim)
target_include_directories(chassis_canopen_sim PUBLIC include)
target_link_libraries(chassis_canopen_sim
  PUBLIC chassis::options chassis::can chassis::canopen chassis::plant
  PRIVATE chassis::core Threads::Threads)
set_target_properties(chassis_canopen_sim PROPERTIES POSITION_INDEPENDENT_CODE ON)
