add_library(chassis_planner STATIC shaper.cpp path.cpp follower.cpp planner.cpp)
target_include_directories(chassis_planner PUBLIC .)
target_link_libraries(chassis_planner PUBLIC chassis::options chassis::config chassis::kinematics chassis::msg chassis::service
                      PRIVATE chassis::core)

chassis_executable(planner SOURCES main.cpp LIBS chassis_planner chassis::service chassis::core)
