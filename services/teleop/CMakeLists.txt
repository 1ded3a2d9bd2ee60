find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBEVDEV REQUIRED IMPORTED_TARGET GLOBAL libevdev)  # GLOBAL: the uinput test links it too

add_library(chassis_teleop STATIC expression.cpp scenario.cpp gamepad.cpp keyboard.cpp evdev_device.cpp
                                  replay_device.cpp source.cpp)
target_include_directories(chassis_teleop PUBLIC .)
target_link_libraries(chassis_teleop PUBLIC chassis::options chassis::config chassis::msg PRIVATE chassis::core PkgConfig::LIBEVDEV)

chassis_executable(teleop SOURCES main.cpp LIBS chassis_teleop chassis::service chassis::core)
