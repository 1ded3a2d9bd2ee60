# Tests, selected by CTest label: unit, integration, vm, bench.
find_package(GTest REQUIRED)
include(GoogleTest)

# chassis_test(NAME SOURCES ... LIBS ... [LABELS ...] [TIMEOUT s] [RUN_SERIAL]) — one
# GoogleTest binary. RUN_SERIAL: tests that run the simulated vehicle in real
# time, whose figures a concurrently running test's load would disturb.
function(chassis_test name)
  cmake_parse_arguments(ARG "RUN_SERIAL" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE chassis::options GTest::gtest GTest::gtest_main ${ARG_LIBS})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/tests")
  set(props LABELS "${ARG_LABELS}")
  if(ARG_TIMEOUT)
    list(APPEND props TIMEOUT ${ARG_TIMEOUT})
  endif()
  if(ARG_RUN_SERIAL)
    list(APPEND props RUN_SERIAL TRUE)
  endif()
  gtest_discover_tests(${name} PROPERTIES ${props} DISCOVERY_TIMEOUT 30)
endfunction()

# Every link, path, section citation and README header points into the tree
# (tools/check_references.py); the self-test shows it finds planted breaks.
add_test(NAME references COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tools/check_references.py
                                 --root ${PROJECT_SOURCE_DIR})
add_test(NAME references_self_test COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tools/check_references.py --self-test)
set_tests_properties(references references_self_test PROPERTIES LABELS unit TIMEOUT 60)

add_subdirectory(support)
add_subdirectory(unit)
add_subdirectory(integration)
add_subdirectory(canbus)
add_subdirectory(netns)
add_subdirectory(vm)
add_subdirectory(fuzz)
if(CHASSIS_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
