add_library(chassis_can_gateway STATIC gateway.cpp io_loop.cpp)
target_include_directories(chassis_can_gateway PUBLIC .)
target_link_libraries(chassis_can_gateway PUBLIC chassis::options chassis::can chassis::canopen chassis::config chassis::msg chassis::rt PRIVATE chassis::core)

chassis_executable(can_gateway SOURCES main.cpp LIBS chassis_can_gateway chassis::service chassis::core chassis::rt)
