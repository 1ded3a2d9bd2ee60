# chassis::core — the one clock, time units, exit codes, the one logging call.
add_library(chassis_core STATIC src/log.cpp src/format.cpp)
add_library(chassis::core ALIAS chassis_core)
target_include_directories(chassis_core PUBLIC include)
target_link_libraries(chassis_core PUBLIC chassis::options)
# Linked into the shared libraries too (rt, control, plant...).
set_target_properties(chassis_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
