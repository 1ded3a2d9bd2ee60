# chassis::lockstep: the stack in one process, in simulated time (lockstep.hpp),
# for chassis-lockstep (one run, a tuning aid) and chassis-campaign (thousands).
add_library(chassis_lockstep STATIC lockstep.cpp)
target_include_directories(chassis_lockstep PUBLIC .)
target_link_libraries(chassis_lockstep PUBLIC chassis_experiment chassis_planner chassis_distributor chassis_fuzzy_pid
                                              chassis_teleop sim_frontend chassis::plant chassis::service chassis::config)

chassis_executable(chassis-lockstep SOURCES main.cpp LIBS chassis_lockstep chassis::cli)
target_compile_definitions(chassis-lockstep PRIVATE CHASSIS_DEPLOY_DIR="${CHASSIS_DEPLOY_DIR}")
