# chassis::cli — the one command-line parser of every program (CLI11, Debian's libcli11-dev).
find_package(CLI11 2.1 REQUIRED CONFIG)
add_library(chassis_cli STATIC src/cli.cpp)
add_library(chassis::cli ALIAS chassis_cli)
target_include_directories(chassis_cli PUBLIC include)
target_link_libraries(chassis_cli PUBLIC chassis::options chassis::core CLI11::CLI11)
