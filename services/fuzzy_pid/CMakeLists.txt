add_library(chassis_fuzzy_pid STATIC controller.cpp controller_config.cpp link_latch.cpp yaw_rate.cpp)
target_include_directories(chassis_fuzzy_pid PUBLIC .)
target_link_libraries(chassis_fuzzy_pid PUBLIC chassis::options chassis::control chassis::config chassis::kinematics chassis::msg PRIVATE chassis::core)

chassis_executable(fuzzy_pid SOURCES main.cpp
                   LIBS chassis_fuzzy_pid chassis::service chassis::rt chassis::core Threads::Threads)
