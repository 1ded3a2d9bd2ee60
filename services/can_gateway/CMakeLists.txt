# The core (gateway, config, bus load, events) and the threads around it
# (io_loop: the I/O thread; handoff: to the publisher thread).
add_library(chassis_can_gateway STATIC config.cpp bus_load.cpp events.cpp gateway.cpp io_loop.cpp handoff.cpp)
target_include_directories(chassis_can_gateway PUBLIC .)
target_link_libraries(chassis_can_gateway PUBLIC chassis::options chassis::can chassis::canopen chassis::config chassis::msg chassis::rt PRIVATE chassis::core)

chassis_executable(can_gateway SOURCES main.cpp LIBS chassis_can_gateway chassis::service chassis::core chassis::rt)
