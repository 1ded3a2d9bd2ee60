# chassis::can — one small CAN bus interface (classic CAN 2.0A/B) with two
# implementations: SocketCAN (raw socket, epoll, kernel filters, error frames,
# kernel receive timestamps) and an in-process bus for tests.
add_library(chassis_can SHARED
  src/frame.cpp
  src/error_frame.cpp
  src/backlog.cpp
  src/socketcan.cpp
  src/virtual_bus.cpp)
add_library(chassis::can ALIAS chassis_can)
target_include_directories(chassis_can PUBLIC include)
target_link_libraries(chassis_can PUBLIC chassis::options PRIVATE chassis::core Threads::Threads)
