# Benchmark tools: programs run by hand (or by the scripts next to them), not
# CTest tests — their figures depend on the machine and go into docs/benchmarks.md.

# PeriodicLoop against cyclictest; see rt_vs_cyclictest.sh.
chassis_executable(rt_loop_bench SOURCES rt_loop_bench.cpp LIBS chassis::rt chassis::cli)

# The recorder's sustained rate beside a plain counting subscriber; see docs/benchmarks.md.
chassis_executable(logger_bench SOURCES logger_bench.cpp LIBS chassis::dds chassis::mcap chassis::cli chassis::core chassis::test_support)
add_dependencies(logger_bench logger)
find_package(benchmark REQUIRED)

# Fuzzy inference, direct and table, and a fuzzy-PID step; see fuzzy_vs_fuzzylite.sh.
chassis_executable(fuzzy_bench SOURCES fuzzy_bench.cpp LIBS chassis::fuzzy chassis::control chassis::cli benchmark::benchmark)
target_compile_definitions(fuzzy_bench PRIVATE CHASSIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Benchmark tools: dedicated executables, run by hand or by the scripts here,
# never as timed unit tests (their figures go to docs/benchmarks.md).
add_executable(dds_latency dds_latency.cpp)
target_link_libraries(dds_latency PRIVATE chassis::options chassis::cli chassis::dds chassis::core)
set_target_properties(dds_latency PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/tests")

# A short run of the whole comparison, label `bench`: it fails when a pairing
# cannot complete its round trips (no discovery across vendors, a lost
# sample, a crash), never on the figures, which a shared machine cannot promise.
add_test(NAME dds_latency_smoke
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/dds_latency.sh --build ${PROJECT_BINARY_DIR} --rounds 1
                 --samples 500 --warmup 100 --ddsperf-seconds 3
                 --only ddsperf,cyc-cyc,fast-fast,fast-cyc,cyc-fast,fast-shm,fast-stock)
set_tests_properties(dds_latency_smoke PROPERTIES LABELS bench TIMEOUT 300 SKIP_RETURN_CODE 77)

# can_gateway: the core's CPU cost per frame (Google Benchmark), and the
# latency from a MotorCommands sample to its frames on the bus; see
# docs/benchmarks.md and can_bench_vm.sh.
chassis_executable(can_gateway_bench SOURCES can_gateway_bench.cpp LIBS chassis_can_gateway chassis::canopen_sim benchmark::benchmark)
target_compile_definitions(can_gateway_bench PRIVATE CHASSIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
chassis_executable(can_latency SOURCES can_latency.cpp LIBS chassis_can_gateway chassis::canopen_sim chassis::dds chassis::service chassis::core)
target_compile_definitions(can_latency PRIVATE CHASSIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Launch until the simulated vehicle drives, unsecured and under DDS
# Security, in one run; see docs/benchmarks.md.
chassis_executable(launch_to_drive SOURCES launch_to_drive.cpp LIBS chassis::cli chassis::dds chassis::service chassis::core chassis::test_support)
add_dependencies(launch_to_drive chassis-launch chassis-security sim distributor fuzzy_pid planner teleop logger)

# The MCAP reader (open, read, scan, chunk check, recover) through its public API; see docs/benchmarks.md.
chassis_executable(mcap_bench SOURCES mcap_bench.cpp LIBS chassis::mcap benchmark::benchmark)
# The Foxglove bridge's forwarding rate and added latency beside a counting
# subscriber and the recorder; see docs/benchmarks.md. Its WebSocket client is
# websocketpp, compiled as C++17 (services/bridge/ws_server.hpp says why).
find_package(nlohmann_json 3 REQUIRED)
add_library(chassis_bench_ws_client STATIC ws_client.cpp)
set_target_properties(chassis_bench_ws_client PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
target_compile_options(chassis_bench_ws_client PRIVATE -Wall -Wextra -Wpedantic $<$<BOOL:${CHASSIS_WERROR}>:-Werror>)
target_link_libraries(chassis_bench_ws_client PRIVATE Threads::Threads)
chassis_executable(bridge_bench SOURCES bridge_bench.cpp
                   LIBS chassis_bench_ws_client chassis::cli chassis::dds chassis::mcap chassis::core chassis::test_support
                        nlohmann_json::nlohmann_json)
add_dependencies(bridge_bench bridge logger)
