# The CAN frame decoders' fuzz target. In a clang build with CHASSIS_FUZZ=ON
# (tests/fuzz/run-fuzz.sh) it is a libFuzzer binary; in every build its seed
# corpus is replayed as a unit test.
if(CHASSIS_FUZZ)
  add_executable(can_frame_fuzz frame_fuzz.cpp)
  target_link_libraries(can_frame_fuzz PRIVATE chassis::options chassis_can_gateway chassis::canopen_sim)
  target_compile_definitions(can_frame_fuzz PRIVATE CHASSIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_options(can_frame_fuzz PRIVATE -fsanitize=fuzzer)
  set_target_properties(can_frame_fuzz PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/tests")
endif()
chassis_test(can_frame_fuzz_corpus_test SOURCES frame_fuzz.cpp replay_test.cpp LIBS chassis_can_gateway chassis::canopen_sim)
target_compile_definitions(can_frame_fuzz_corpus_test PRIVATE CHASSIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# What the Foxglove bridge parses from its clients (services/bridge).
if(CHASSIS_FUZZ)
  add_executable(bridge_client_fuzz bridge_client_fuzz.cpp)
  target_link_libraries(bridge_client_fuzz PRIVATE chassis::options chassis_bridge_core)
  target_link_options(bridge_client_fuzz PRIVATE -fsanitize=fuzzer)
  set_target_properties(bridge_client_fuzz PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/tests")
endif()
chassis_test(bridge_client_fuzz_corpus_test SOURCES bridge_client_fuzz.cpp replay_test.cpp LIBS chassis_bridge_core)
target_compile_definitions(bridge_client_fuzz_corpus_test PRIVATE CHASSIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  CHASSIS_FUZZ_CORPUS="tests/fuzz/bridge_corpus" CHASSIS_FUZZ_SUITE=BridgeClientFuzzCorpus CHASSIS_FUZZ_MIN_SEEDS=6)
