# chassis-launch: one host's services from a deployment file (deploy/*.yaml),
# its DDS configuration, its systemd units. The library is shared with
# chassis-status (tools/status), which reads the same files.
add_library(chassis_launcher STATIC deployment.cpp supervisor.cpp dds_config.cpp systemd.cpp clock_offset.cpp keystore.cpp)
target_include_directories(chassis_launcher PUBLIC .)
target_link_libraries(chassis_launcher
  PUBLIC chassis::options chassis::config chassis::dds chassis::msg
  PRIVATE chassis::service chassis::core tinyxml2::tinyxml2)

chassis_executable(chassis-launch SOURCES main.cpp LIBS chassis_launcher chassis::cli)
target_compile_definitions(chassis-launch PRIVATE CHASSIS_BIN_DIR="${PROJECT_BINARY_DIR}/bin")
