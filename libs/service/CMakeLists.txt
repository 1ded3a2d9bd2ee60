# chassis::service — what every process does the same way: command line,
# configuration, participant, signals, diagnostics, e-stop, the topic list.
add_library(chassis_service STATIC src/service.cpp src/estop.cpp src/vehicle.cpp src/topic_catalog.cpp src/endpoints.cpp src/validate.cpp
            src/authority.cpp)
add_library(chassis::service ALIAS chassis_service)
target_include_directories(chassis_service PUBLIC include)
target_link_libraries(chassis_service
  PUBLIC chassis::options chassis::cli chassis::config chassis::dds chassis::msg chassis::kinematics
  PRIVATE chassis::core Threads::Threads)
