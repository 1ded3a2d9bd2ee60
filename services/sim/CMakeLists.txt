# sim: the simulated vehicle, a stand-in for can_gateway and the chassis.
# The DDS front end is a library of its own so a unit test can check the
# message mapping without DDS traffic.
add_library(sim_frontend STATIC src/frontend.cpp src/sim_loop.cpp src/can_frontend.cpp src/sim_config.cpp)
target_include_directories(sim_frontend PUBLIC src)
target_link_libraries(sim_frontend PUBLIC chassis::options chassis::plant chassis::service chassis::msg chassis::canopen chassis::canopen_sim chassis::rt PRIVATE chassis::core)

chassis_executable(sim SOURCES src/main.cpp LIBS sim_frontend chassis::core Threads::Threads)
