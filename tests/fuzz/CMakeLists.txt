# libFuzzer targets for every parser a user or the network feeds (README.md).
#
# chassis_fuzz_target(NAME SOURCES src... LIBS lib... SEEDS path... [MAX_LEN bytes])
#
#   SEEDS: files or folders (searched recursively), relative to the source
#   tree: the shipped files the target starts from. Inputs the fuzzer once
#   found (fixed since) live in tests/fuzz/corpus/NAME/.
#
#   In a clang build with CHASSIS_FUZZ=ON (tests/fuzz/run-fuzz.sh): the
#   libFuzzer binary build/tests/NAME, listed in build/tests/fuzz_targets.txt
#   for run-fuzz.sh, which runs every listed target in turn.
#   In every build: NAME_corpus_test, a unit test that runs the target over its
#   seeds and its corpus folder, so that whatever it found stays fixed without clang.
#
# Adding a target is one call below; run-fuzz.sh needs no change.
set(CHASSIS_FUZZ_TARGETS "" CACHE INTERNAL "")

function(chassis_fuzz_target name)
  cmake_parse_arguments(ARG "" "MAX_LEN" "SOURCES;LIBS;SEEDS" ${ARGN})
  if(NOT ARG_MAX_LEN)
    set(ARG_MAX_LEN 4096)
  endif()
  set(seeds "")
  foreach(s ${ARG_SEEDS})
    if(NOT EXISTS "${PROJECT_SOURCE_DIR}/${s}")
      message(FATAL_ERROR "fuzz target ${name}: seed ${s} does not exist")
    endif()
    list(APPEND seeds "${PROJECT_SOURCE_DIR}/${s}")
  endforeach()
  list(APPEND seeds "${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}")
  if(CHASSIS_FUZZ)
    add_executable(${name} ${ARG_SOURCES} fuzz_init.cpp)
    target_link_libraries(${name} PRIVATE chassis::options ${ARG_LIBS})
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(${name} PRIVATE CHASSIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/tests")
    list(JOIN seeds "|" seed_list)
    set(CHASSIS_FUZZ_TARGETS "${CHASSIS_FUZZ_TARGETS}${name} ${ARG_MAX_LEN} ${seed_list}\n" CACHE INTERNAL "")
  endif()
  chassis_test(${name}_corpus_test SOURCES ${ARG_SOURCES} corpus_test.cpp LIBS ${ARG_LIBS})
  target_include_directories(${name}_corpus_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  list(JOIN seeds "|" seed_list)
  target_compile_definitions(${name}_corpus_test PRIVATE CHASSIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             CHASSIS_FUZZ_SEEDS="${seed_list}" CHASSIS_FUZZ_MAX_LEN=${ARG_MAX_LEN}
                             CHASSIS_FUZZ_SUITE=${name})
endfunction()

# CAN frames into every decoder of both sides of the bus (gateway, simulated drive).
chassis_fuzz_target(can_frame_fuzz SOURCES frame_fuzz.cpp LIBS chassis_can_gateway chassis::canopen_sim)

# The configuration every service and tool reads: YAML through chassis::config into each reader.
chassis_fuzz_target(config_fuzz SOURCES config_fuzz.cpp
                    LIBS chassis_planner chassis_teleop chassis_fuzzy_pid chassis_distributor chassis_can_gateway
                         sim_frontend chassis_logger chassis_ros_adapter chassis::service chassis::plant chassis::control chassis::fuzzy
                    SEEDS deploy/config deploy/control deploy/vehicles deploy/sim deploy/scenarios MAX_LEN 8192)

# Drive profiles and drive lists (deploy/drives).
chassis_fuzz_target(drive_profile_fuzz SOURCES drive_profile_fuzz.cpp LIBS chassis::canopen SEEDS deploy/drives)

# Deployment files (chassis-launch).
chassis_fuzz_target(deployment_fuzz SOURCES deployment_fuzz.cpp LIBS chassis_launcher
                    SEEDS deploy/sim.yaml deploy/sim_can.yaml deploy/two_hosts.yaml deploy/three_hosts.yaml
                          deploy/three_hosts_mixed_dds.yaml deploy/joystick_sim.yaml deploy/replay_operator.yaml)

# Fuzzy engines as FLL and .fis text (the YAML form goes through config_fuzz), compiled and evaluated.
chassis_fuzz_target(fuzzy_text_fuzz SOURCES fuzzy_text_fuzz.cpp LIBS chassis::fuzzy
                    SEEDS tests/data/fuzzy)

# MCAP files: the reader (summary, scan, messages, chunk checks, indexes) and recover().
chassis_fuzz_target(mcap_fuzz SOURCES mcap_fuzz.cpp LIBS chassis::mcap MAX_LEN 16384)

# The CDR deserialiser of every topic type (every msg::TypeId), with a round-trip check.
chassis_fuzz_target(cdr_fuzz SOURCES cdr_fuzz.cpp LIBS chassis::dds MAX_LEN 1024)

# What the Foxglove bridge parses from its clients (services/bridge).
chassis_fuzz_target(bridge_client_fuzz SOURCES bridge_client_fuzz.cpp LIBS chassis_bridge_core
                    SEEDS tests/fuzz/bridge_corpus MAX_LEN 4096)

if(CHASSIS_FUZZ)
  file(WRITE "${PROJECT_BINARY_DIR}/tests/fuzz_targets.txt" "${CHASSIS_FUZZ_TARGETS}")
endif()
