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
