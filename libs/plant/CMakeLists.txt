# chassis::plant: the simulated vehicle — Curtis 1236 speed-mode drives, the
# chassis on the ground with or without roller slip, wheel encoders and the
# command transport delay. Pure C++/Eigen (plus the YAML loader for its
# parameters), no DDS: any front end (DDS, CANopen) can drive it.
add_library(chassis_plant SHARED
  src/drive.cpp
  src/chassis.cpp
  src/encoder.cpp
  src/plant.cpp
  src/disturbance.cpp
  src/imu.cpp
  src/config.cpp
  src/disturbance_config.cpp
  src/first_order_motor.cpp)
add_library(chassis::plant ALIAS chassis_plant)
target_include_directories(chassis_plant PUBLIC include)
target_link_libraries(chassis_plant PUBLIC chassis::options chassis::kinematics chassis::config Eigen3::Eigen)
