# chassis::control: the PID and the fuzzy self-tuning PID channel of the
# paper's Fig. 5. step() is noexcept and allocation-free for the RT loop.
add_library(chassis_control SHARED
  src/pid.cpp
  src/fuzzy_pid.cpp
  src/config.cpp)
add_library(chassis::control ALIAS chassis_control)
target_include_directories(chassis_control PUBLIC include)
target_link_libraries(chassis_control
  PUBLIC chassis::options chassis::fuzzy chassis::config chassis::msg)
target_link_libraries(chassis_control PRIVATE chassis::core)
