cmake_minimum_required(VERSION 3.25)
project(chassis VERSION 0.1.0
        DESCRIPTION "DDS vehicle stack for a four-Mecanum-wheel electric chassis"
        LANGUAGES C CXX)

# idlc's generated C does not compile as C++ (docs/architecture.md §7), hence C.
option(CHASSIS_WERROR "Treat compiler warnings as errors (CI turns this on)" OFF)
option(CHASSIS_BUILD_TESTS "Build the test suite" ON)
option(CHASSIS_BUILD_BENCHMARKS "Build the benchmark tools" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

include(cmake/chassis.cmake)

find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(CycloneDDS REQUIRED)
find_package(tinyxml2 REQUIRED)  # chassis-launch rewrites the vendor XML per host
find_package(Python3 REQUIRED COMPONENTS Interpreter)

enable_testing()

add_subdirectory(libs)
add_subdirectory(services)
add_subdirectory(tools/launcher)
add_subdirectory(tools/status)
add_subdirectory(tools/security)
add_subdirectory(tools/experiment)
add_subdirectory(tools/lockstep)
add_subdirectory(tools/faults)
add_subdirectory(tools/campaign)
if(CHASSIS_BUILD_TESTS)
  add_subdirectory(tests)
endif()
