# The Foxglove WebSocket bridge (README.md).
find_package(OpenSSL REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# The WebSocket/HTTP server on websocketpp, compiled as C++17: Debian's
# websocketpp 0.8.2 does not compile as C++20 (ws_server.hpp).
add_library(chassis_bridge_ws STATIC ws_server.cpp)
set_target_properties(chassis_bridge_ws PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
target_compile_options(chassis_bridge_ws PRIVATE -Wall -Wextra -Wpedantic $<$<BOOL:${CHASSIS_WERROR}>:-Werror>)
target_include_directories(chassis_bridge_ws PUBLIC .)
target_link_libraries(chassis_bridge_ws PRIVATE OpenSSL::SSL OpenSSL::Crypto Threads::Threads)

# The status page and the shipped Foxglove layout, compiled in.
set(embedded)
foreach(pair "status_page.html:kStatusPageHtml" "${PROJECT_SOURCE_DIR}/deploy/foxglove/chassis_layout.json:kFoxgloveLayoutJson")
  string(REPLACE ":" ";" parts "${pair}")
  list(GET parts 0 in)
  list(GET parts 1 name)
  get_filename_component(in "${in}" ABSOLUTE)
  set(out "${CMAKE_CURRENT_BINARY_DIR}/embedded_${name}.cpp")
  add_custom_command(OUTPUT "${out}"
    COMMAND ${CMAKE_COMMAND} -DIN=${in} -DOUT=${out} -DNAME=${name} -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
    DEPENDS "${in}" embed.cmake
    COMMENT "Embedding ${in}"
    VERBATIM)
  list(APPEND embedded "${out}")
endforeach()

# The protocol, flow control, channels, client publish and time base:
# no sockets and no DDS readers, unit-tested and fuzzed on their own.
add_library(chassis_bridge_core STATIC flow.cpp protocol.cpp channels.cpp publish.cpp timebase.cpp)
target_include_directories(chassis_bridge_core PUBLIC .)
target_link_libraries(chassis_bridge_core PUBLIC chassis::options chassis::dds chassis::msg chassis::service nlohmann_json::nlohmann_json
  PRIVATE chassis_logger)

add_library(chassis_bridge STATIC bridge.cpp status_page.cpp ${embedded})
target_include_directories(chassis_bridge PUBLIC .)
target_link_libraries(chassis_bridge PUBLIC chassis_bridge_core chassis_bridge_ws chassis_status
  PRIVATE chassis::core Threads::Threads)

chassis_executable(bridge SOURCES main.cpp LIBS chassis_bridge chassis::service chassis::config chassis::core)
