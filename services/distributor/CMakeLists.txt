add_library(chassis_distributor STATIC distributor.cpp)
target_include_directories(chassis_distributor PUBLIC .)
target_link_libraries(chassis_distributor PUBLIC chassis::options chassis::config chassis::kinematics chassis::msg chassis::service
                      PRIVATE chassis::core)

chassis_executable(distributor SOURCES main.cpp LIBS chassis_distributor chassis::service chassis::core)
