# The logger's parts as a library (unit-tested), and the logger executable.
add_library(chassis_logger STATIC common.cpp options.cpp sample_queue.cpp recording_file.cpp event_window.cpp recorder.cpp replayer.cpp inspect.cpp)
target_include_directories(chassis_logger PUBLIC .)
target_link_libraries(chassis_logger
  PUBLIC chassis::options chassis::mcap chassis::dds chassis::msg chassis::config chassis::service
  PRIVATE chassis::core Threads::Threads)

chassis_executable(logger SOURCES main.cpp LIBS chassis_logger chassis::service chassis::config chassis::core)
