# The DDS-free core (conversions, cmd_vel and Joy rules, configuration) is a
# library the unit tests drive on injected time.
add_library(chassis_ros_adapter STATIC convert.cpp adapter.cpp)
target_include_directories(chassis_ros_adapter PUBLIC .)
target_link_libraries(chassis_ros_adapter PUBLIC chassis::options chassis::config chassis::msg chassis::dds PRIVATE chassis::core)

chassis_executable(ros_adapter SOURCES main.cpp LIBS chassis_ros_adapter chassis::service chassis::dds chassis::core)
