# Multi-process tests: real executables over real DDS.
add_executable(dds_probe dds_probe.cpp)
target_link_libraries(dds_probe PRIVATE chassis::options chassis::cli chassis::dds chassis::test_support)
set_target_properties(dds_probe PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/tests")

chassis_test(dds_interop_test SOURCES dds_interop_test.cpp LIBS chassis::test_support LABELS integration)
add_dependencies(dds_interop_test dds_probe)
chassis_test(dds_api_test SOURCES dds_api_test.cpp LIBS chassis::dds chassis::test_support LABELS integration)
chassis_test(distributor_service_test SOURCES distributor_service_test.cpp
             LIBS chassis::service chassis::test_support LABELS integration)
add_dependencies(distributor_service_test distributor)
chassis_test(launcher_test SOURCES launcher_test.cpp LIBS chassis::test_support LABELS integration)
add_dependencies(launcher_test chassis-launch distributor)

chassis_test(sim_test SOURCES sim_test.cpp LIBS chassis::service chassis::kinematics chassis::core chassis::test_support
             LABELS integration)
add_dependencies(sim_test sim)
target_compile_definitions(sim_test PRIVATE CHASSIS_DEPLOY_DIR="${CHASSIS_DEPLOY_DIR}")

# The logger: recording, crash safety, replay, inspection (logger_test), and
# the recording read by Foxglove's own libraries (logger_js_test, needs Node.js).
add_executable(logger_traffic logger_traffic.cpp)
target_link_libraries(logger_traffic PRIVATE chassis::options chassis::cli chassis::dds chassis::service chassis::core chassis::test_support)
set_target_properties(logger_traffic PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/tests")
chassis_test(logger_test SOURCES logger_test.cpp
             LIBS chassis::mcap chassis::dds chassis::service chassis::core chassis::test_support LABELS integration)
add_dependencies(logger_test logger logger_traffic distributor)
chassis_test(logger_js_test SOURCES logger_js_test.cpp LIBS chassis::test_support LABELS integration)
add_dependencies(logger_js_test logger logger_traffic)
chassis_test(can_gateway_service_test SOURCES can_gateway_service_test.cpp LIBS chassis::can chassis::test_support LABELS integration)
add_dependencies(can_gateway_service_test can_gateway sim)

# The fuzzy engine against the fuzzylite program (GPL: run, never linked).
chassis_test(fuzzy_fuzzylite_test SOURCES fuzzy_fuzzylite_test.cpp LIBS chassis::fuzzy chassis::test_support LABELS integration)
target_compile_definitions(fuzzy_fuzzylite_test PRIVATE CHASSIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

chassis_test(closed_loop_test SOURCES closed_loop_test.cpp LIBS chassis::service chassis::core chassis::test_support
             LABELS integration RUN_SERIAL)
add_dependencies(closed_loop_test sim distributor fuzzy_pid)
chassis_test(fuzzy_pid_imu_service_test SOURCES fuzzy_pid_imu_test.cpp LIBS chassis::service chassis::core chassis::test_support
             LABELS integration RUN_SERIAL)
add_dependencies(fuzzy_pid_imu_service_test sim fuzzy_pid)
chassis_test(campaign_tool_test SOURCES campaign_tool_test.cpp LIBS chassis::config chassis::test_support LABELS integration)
add_dependencies(campaign_tool_test chassis-campaign)
chassis_test(operator_chain_test SOURCES operator_chain_test.cpp
             LIBS chassis::service chassis::kinematics chassis::test_support LABELS integration)
add_dependencies(operator_chain_test teleop planner)
chassis_test(keyboard_tmux_test SOURCES keyboard_tmux_test.cpp
             LIBS chassis::service chassis::test_support LABELS integration)
add_dependencies(keyboard_tmux_test teleop planner)
# Needs /dev/uinput: here it skips and says so; the VM route below runs it.
chassis_test(joystick_uinput_test SOURCES joystick_uinput_test.cpp
             LIBS chassis::service chassis::test_support PkgConfig::LIBEVDEV LABELS integration)
add_dependencies(joystick_uinput_test teleop planner)
# The same binary inside a VM whose kernel has uinput and evdev (the VM
# runner of tests/vm; registered once the runner is in the tree).
set(CHASSIS_VM_RUNNER ${PROJECT_SOURCE_DIR}/tests/vm/run-in-vm.sh)
if(EXISTS ${CHASSIS_VM_RUNNER})
  add_test(NAME joystick_uinput_in_vm
           COMMAND ${CHASSIS_VM_RUNNER} --modules uinput,evdev --timeout 600 -- $<TARGET_FILE:joystick_uinput_test>)
  set_tests_properties(joystick_uinput_in_vm PROPERTIES LABELS vm TIMEOUT 900)
endif()

# The paper's §3 through the whole stack (shorter runs; tools/experiment).
chassis_test(experiments_test SOURCES experiments_test.cpp LIBS chassis::test_support LABELS integration TIMEOUT 600 RUN_SERIAL)
add_dependencies(experiments_test chassis-experiment)
chassis_test(stack_safety_test SOURCES stack_safety_test.cpp LIBS chassis::service chassis::core chassis::test_support
             LABELS integration RUN_SERIAL)
add_dependencies(stack_safety_test sim distributor fuzzy_pid planner teleop)
# Who may release an e-stop, over real participants of both vendors.
chassis_test(estop_authority_test SOURCES estop_authority_test.cpp LIBS chassis::service chassis::test_support
             LABELS integration)
# Issue 11's findings through the whole stack: the CI subset of tools/faults.
chassis_test(fault_injection_test SOURCES fault_injection_test.cpp LIBS chassis_faults chassis::test_support
             LABELS integration TIMEOUT 900 RUN_SERIAL)
add_dependencies(fault_injection_test chassis-launch sim distributor fuzzy_pid planner teleop)

# Deployment: every shipped file checks on every host; health reports,
# chassis-status and clock offsets on one machine (tests/netns: several).
chassis_test(deploy_files_test SOURCES deploy_files_test.cpp LIBS chassis::test_support LABELS integration)
add_dependencies(deploy_files_test chassis-launch sim distributor fuzzy_pid planner teleop logger can_gateway ros_adapter bridge)
chassis_test(health_test SOURCES health_test.cpp LIBS chassis::dds chassis::service chassis::core chassis::test_support
             LABELS integration)
add_dependencies(health_test chassis-launch chassis-status distributor)

# Every number of the shipped configuration has a range and its README states it (issue #11 item 7):
# every service of every shipped deployment is started with CHASSIS_CONFIG_RULES; the campaign files are
# read by chassis-campaign's readers (chassis_campaign) in process.
chassis_test(config_docs_test SOURCES config_docs_test.cpp LIBS chassis_launcher chassis_teleop chassis_campaign chassis::control
             chassis::test_support LABELS integration TIMEOUT 180)
add_dependencies(config_docs_test sim distributor fuzzy_pid planner teleop logger can_gateway ros_adapter bridge)
# The topic catalog (libs/service) against writers in this process.
chassis_test(topic_catalog_test SOURCES topic_catalog_test.cpp LIBS chassis::service chassis::dds chassis::test_support LABELS integration)

# DDS Security: the files (security_files_test), and secured traffic between
# processes of every vendor pairing (security_test). Keystores are made at
# run time by chassis-security.
chassis_test(security_files_test SOURCES security_files_test.cpp LIBS chassis::dds chassis::service chassis::test_support
             LABELS integration)
add_dependencies(security_files_test chassis-security bridge sim distributor fuzzy_pid planner teleop logger)
chassis_test(security_test SOURCES security_test.cpp LIBS chassis::dds chassis::test_support LABELS integration)
add_dependencies(security_test chassis-security dds_probe sim distributor fuzzy_pid planner teleop logger)
add_executable(outsider outsider.cpp)
target_link_libraries(outsider PRIVATE chassis::options chassis::cli chassis::core chassis::dds chassis::service)
set_target_properties(outsider PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/tests")
chassis_test(secured_stack_test SOURCES secured_stack_test.cpp LIBS chassis::dds chassis::service chassis::test_support
             LABELS integration TIMEOUT 600 RUN_SERIAL)
add_dependencies(secured_stack_test chassis-security chassis-launch chassis-experiment outsider bridge sim distributor
                 fuzzy_pid planner teleop logger ros_adapter)
chassis_test(endpoint_table_test SOURCES endpoint_table_test.cpp LIBS chassis::dds chassis::service chassis::test_support
             LABELS integration RUN_SERIAL)
add_dependencies(endpoint_table_test chassis-launch chassis-status bridge sim distributor fuzzy_pid planner teleop ros_adapter logger)

# The Foxglove bridge on a live sim stack with real clients (Node.js: Foxglove's
# protocol client and decoders; Chromium for the status page). Its tests share
# one stack and run in order in one process, so it is one ctest test rather
# than one per gtest case (gtest_discover_tests would start the stack six times).
find_package(nlohmann_json 3 REQUIRED)
add_executable(bridge_stack_test bridge_stack_test.cpp)
target_link_libraries(bridge_stack_test PRIVATE chassis::options GTest::gtest GTest::gtest_main chassis::service
                      chassis::core chassis::test_support nlohmann_json::nlohmann_json)
set_target_properties(bridge_stack_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/tests")
add_dependencies(bridge_stack_test bridge sim distributor fuzzy_pid planner logger_traffic chassis-status)
add_test(NAME bridge_stack_test COMMAND bridge_stack_test)
set_tests_properties(bridge_stack_test PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 420)

# ROS 2 on the wire (services/ros_adapter): a DDS participant that knows no
# stack type (ros_probe), driven by tests/js/ros_wire.mjs with the npm ROS 2
# serialiser; the ROS side recorded and read back as a rosbag2 file.
add_executable(ros_probe ros_probe.cpp)
target_link_libraries(ros_probe PRIVATE chassis::options chassis::dds chassis::cli chassis::core)
set_target_properties(ros_probe PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/tests")
chassis_test(ros_adapter_wire_test SOURCES ros_adapter_wire_test.cpp LIBS chassis::service chassis::test_support
             LABELS integration TIMEOUT 300)
add_dependencies(ros_adapter_wire_test ros_probe ros_adapter sim distributor fuzzy_pid planner logger)
