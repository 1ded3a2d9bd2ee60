# The stack on simulated onboard computers: network namespaces on a bridge.
# Needs root and `ip` (iproute2); skips and says so without them. Labelled
# integration (tools/test.sh runs it); alone: ctest -R ThreeHosts.
add_library(chassis_vehicle_network STATIC vehicle_network.cpp)
target_include_directories(chassis_vehicle_network PUBLIC .)
target_link_libraries(chassis_vehicle_network PUBLIC chassis::options)

add_executable(netns_operator netns_operator.cpp)
target_link_libraries(netns_operator PRIVATE chassis::options chassis::dds chassis::service)
set_target_properties(netns_operator PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/tests")

chassis_test(three_hosts_test SOURCES three_hosts_test.cpp
             LIBS chassis_vehicle_network chassis_launcher chassis::mcap chassis::dds chassis::service chassis::core
                  chassis::test_support
             LABELS integration TIMEOUT 400 RUN_SERIAL)
target_compile_definitions(three_hosts_test PRIVATE CHASSIS_BINARY_DIR="${PROJECT_BINARY_DIR}")
add_dependencies(three_hosts_test chassis-launch chassis-status chassis-security netns_operator sim distributor fuzzy_pid planner teleop
                 logger)
