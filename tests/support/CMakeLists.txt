# Support code shared by the tests: child processes, DDS isolation, patterns.
add_library(chassis_test_support STATIC process.cpp keystore.cpp)
add_library(chassis::test_support ALIAS chassis_test_support)
target_include_directories(chassis_test_support PUBLIC .)
target_link_libraries(chassis_test_support PUBLIC chassis::options chassis::core chassis::msg GTest::gtest Threads::Threads)
target_compile_definitions(chassis_test_support PRIVATE CHASSIS_BINARY_DIR="${PROJECT_BINARY_DIR}"
                                                        CHASSIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Replaces operator new/delete of the binary that links it: see allocations.hpp.
add_library(chassis_counting_allocator OBJECT counting_allocator.cpp)
add_library(chassis::counting_allocator ALIAS chassis_counting_allocator)
target_include_directories(chassis_counting_allocator PUBLIC .)
target_link_libraries(chassis_counting_allocator PUBLIC chassis::options)
