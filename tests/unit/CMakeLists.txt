chassis_test(msg_types_test SOURCES msg_types_test.cpp LIBS chassis::msg)
# The IDL generator's rules and what it emits for ROS constructs (Python unittest).
add_test(NAME idlgen_test COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/idlgen_test.py)
set_tests_properties(idlgen_test PROPERTIES LABELS unit)
chassis_test(config_test SOURCES config_test.cpp LIBS chassis::config)
chassis_test(kinematics_test SOURCES kinematics_test.cpp LIBS chassis::kinematics)
chassis_test(dynamics_test SOURCES dynamics_test.cpp LIBS chassis::kinematics)
chassis_test(distributor_test SOURCES distributor_test.cpp LIBS chassis_distributor)
chassis_test(rt_test SOURCES rt_test.cpp LIBS chassis::rt chassis::core)
chassis_test(can_bus_test SOURCES can_bus_test.cpp LIBS chassis::can)
chassis_test(canopen_test SOURCES canopen_test.cpp LIBS chassis::canopen)
chassis_test(cia402_test SOURCES cia402_test.cpp LIBS chassis::canopen)
chassis_test(drive_profile_test SOURCES drive_profile_test.cpp LIBS chassis::canopen chassis::test_support)
chassis_test(drive_link_test SOURCES drive_link_test.cpp LIBS chassis::canopen chassis::canopen_sim chassis::test_support)
chassis_test(can_gateway_test SOURCES can_gateway_test.cpp LIBS chassis_can_gateway chassis::canopen_sim chassis::test_support)
chassis_test(can_gateway_rt_test SOURCES can_gateway_rt_test.cpp
             LIBS chassis_can_gateway chassis::canopen_sim chassis::test_support chassis::counting_allocator RUN_SERIAL)
chassis_test(drive_test SOURCES drive_test.cpp LIBS chassis::plant)
chassis_test(mcap_test SOURCES mcap_test.cpp LIBS chassis::mcap chassis::core chassis::test_support)
chassis_test(logger_common_test SOURCES logger_common_test.cpp LIBS chassis_logger)
# Finding 7 of issue #11: `logger info` names a damaged chunk.
chassis_test(logger_info_test SOURCES logger_info_test.cpp LIBS chassis_logger chassis::test_support)
chassis_test(recorder_parts_test SOURCES recorder_parts_test.cpp LIBS chassis_logger chassis::mcap)

chassis_test(fuzzy_engine_test SOURCES fuzzy_engine_test.cpp LIBS chassis::fuzzy chassis::counting_allocator)
target_compile_definitions(fuzzy_engine_test PRIVATE CHASSIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
chassis_test(fuzzy_io_test SOURCES fuzzy_io_test.cpp LIBS chassis::fuzzy)
target_compile_definitions(fuzzy_io_test PRIVATE CHASSIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
chassis_test(fuzzy_table_test SOURCES fuzzy_table_test.cpp LIBS chassis::fuzzy chassis::counting_allocator)
target_compile_definitions(fuzzy_table_test PRIVATE CHASSIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
chassis_test(pid_test SOURCES pid_test.cpp LIBS chassis::control chassis::counting_allocator)
chassis_test(fuzzy_pid_test SOURCES fuzzy_pid_test.cpp LIBS chassis::control chassis::counting_allocator)
target_compile_definitions(fuzzy_pid_test PRIVATE CHASSIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
chassis_test(fuzzy_pid_controller_test SOURCES fuzzy_pid_controller_test.cpp LIBS chassis_fuzzy_pid chassis::config chassis::test_support
             chassis::counting_allocator)
chassis_test(campaign_test SOURCES campaign_test.cpp LIBS chassis_campaign sim_frontend chassis::test_support)
chassis_test(fuzzy_pid_imu_test SOURCES fuzzy_pid_imu_test.cpp LIBS chassis_fuzzy_pid chassis::config chassis::test_support
             chassis::counting_allocator)
chassis_test(fuzzy_pid_latch_test SOURCES fuzzy_pid_latch_test.cpp LIBS chassis_fuzzy_pid chassis::config chassis::test_support
             chassis::counting_allocator chassis::service)
chassis_test(fuzzy_pid_windup_test SOURCES fuzzy_pid_windup_test.cpp LIBS chassis_fuzzy_pid chassis::config chassis::test_support)
chassis_test(dds_vendor_config_test SOURCES dds_vendor_config_test.cpp LIBS chassis::dds)
target_compile_definitions(dds_vendor_config_test PRIVATE CHASSIS_TEST_DEPLOY_DIR="${CHASSIS_DEPLOY_DIR}")
chassis_test(dds_fastdds_profiles_test SOURCES dds_fastdds_profiles_test.cpp LIBS chassis::dds)
# The plant tests also check the shipped deploy/sim configuration (test
# support finds it in the source tree).
chassis_test(plant_test SOURCES plant_test.cpp LIBS chassis::plant chassis::test_support)
chassis_test(disturbance_test SOURCES disturbance_test.cpp LIBS chassis::plant chassis::test_support)
chassis_test(sim_frontend_test SOURCES sim_frontend_test.cpp LIBS sim_frontend chassis::test_support)
chassis_test(planner_test SOURCES planner_test.cpp LIBS chassis_planner chassis::test_support)
chassis_test(ros_adapter_test SOURCES ros_adapter_test.cpp LIBS chassis_ros_adapter chassis::service chassis::test_support)
chassis_test(teleop_test SOURCES teleop_test.cpp LIBS chassis_teleop chassis::test_support)
chassis_test(deploy_can_test SOURCES deploy_can_test.cpp LIBS chassis::config chassis::test_support)
# Finding 7 of issue #11: out-of-range configuration values refused by the services' readers.
chassis_test(config_ranges_test SOURCES config_ranges_test.cpp LIBS chassis_planner chassis_fuzzy_pid chassis::canopen)
target_compile_definitions(config_ranges_test PRIVATE CHASSIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
chassis_test(experiment_analysis_test SOURCES experiment_analysis_test.cpp LIBS chassis_experiment)
chassis_test(input_rules_test SOURCES input_rules_test.cpp LIBS chassis::service chassis::test_support)

# Deployment over several computers (tools/launcher, tools/status).
chassis_test(deployment_test SOURCES deployment_test.cpp LIBS chassis_launcher chassis::test_support)
chassis_test(dds_config_test SOURCES dds_config_test.cpp LIBS chassis_launcher chassis::dds tinyxml2::tinyxml2
             chassis::test_support)
chassis_test(systemd_units_test SOURCES systemd_units_test.cpp LIBS chassis_launcher chassis::test_support)
chassis_test(status_test SOURCES status_test.cpp LIBS chassis_status chassis::test_support)
chassis_test(bridge_test SOURCES bridge_test.cpp LIBS chassis_bridge_core chassis::service)
