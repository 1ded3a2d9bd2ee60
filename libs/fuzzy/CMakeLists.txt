# chassis::fuzzy: the Mamdani inference engine of the fuzzy self-tuning PID
# (paper §2.2), its query table, and its readers/writers (YAML, FLL, .fis).
# Evaluation never allocates, so the real-time loop may call it.
add_library(chassis_fuzzy SHARED
  src/membership.cpp
  src/validate.cpp
  src/compile.cpp
  src/evaluate.cpp
  src/rule_table.cpp
  src/transform.cpp
  src/query_table.cpp
  src/rule_text.cpp
  src/yaml.cpp
  src/fll.cpp
  src/fis.cpp
  src/load.cpp)
add_library(chassis::fuzzy ALIAS chassis_fuzzy)
target_include_directories(chassis_fuzzy PUBLIC include)
target_link_libraries(chassis_fuzzy PUBLIC chassis::options chassis::config)

# fuzzy_tool: convert, evaluate and inspect engines from the command line.
chassis_executable(fuzzy_tool SOURCES tool/fuzzy_tool.cpp LIBS chassis::fuzzy chassis::cli chassis::core)
# GCC 12 vectorises at -O2 only loops that need no epilogue ("very cheap"
# cost model); the aggregation loops of evaluate() have data-dependent
# bounds. The dynamic model lets it use SSE2 there: 7.8k instead of 9.1k
# instructions per inference (callgrind), about 1.5x faster in fuzzy_bench.
# Only the hot path is built so (evaluate.cpp holds nothing else), and only
# by GCC: clang has no such option (the fuzz build, tests/fuzz, uses clang).
set_source_files_properties(src/evaluate.cpp PROPERTIES COMPILE_OPTIONS "$<$<CXX_COMPILER_ID:GNU>:-fvect-cost-model=dynamic>")
