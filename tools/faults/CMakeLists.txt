# chassis-faults: the fault-injection matrix through the whole simulated stack.
add_library(chassis_faults STATIC cell.cpp)
target_include_directories(chassis_faults PUBLIC .)
target_link_libraries(chassis_faults
  PUBLIC chassis::options
  PRIVATE chassis::dds chassis::service chassis::config chassis::core Threads::Threads)

chassis_executable(chassis-faults SOURCES main.cpp LIBS chassis_faults chassis::cli chassis::core)
target_compile_definitions(chassis-faults PRIVATE CHASSIS_BIN_DIR="${PROJECT_BINARY_DIR}/bin"
                                                  CHASSIS_DEPLOY_DIR="${CHASSIS_DEPLOY_DIR}")
# It runs the whole stack: build it all with it.
add_dependencies(chassis-faults chassis-launch sim distributor fuzzy_pid planner teleop logger)
