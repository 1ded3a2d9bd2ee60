# chassis-status: health of a running stack across its hosts, from DDS.
add_library(chassis_status STATIC status.cpp listener.cpp)
target_include_directories(chassis_status PUBLIC .)
target_link_libraries(chassis_status PUBLIC chassis::options chassis::msg chassis::dds chassis_launcher PRIVATE chassis::service chassis::core)

chassis_executable(chassis-status SOURCES main.cpp LIBS chassis_status chassis_launcher chassis::service chassis::cli chassis::core)
target_compile_definitions(chassis-status PRIVATE CHASSIS_BIN_DIR="${PROJECT_BINARY_DIR}/bin")
