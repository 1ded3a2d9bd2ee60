# chassis::mcap — MCAP writer and reader (zstd, lz4), written from the MCAP
# specification: no MCAP C++ library is packaged for Debian 12.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)

add_library(chassis_mcap STATIC src/crc32.cpp src/compression.cpp src/writer.cpp src/records.cpp src/reader.cpp
                                src/recover.cpp)
add_library(chassis::mcap ALIAS chassis_mcap)
target_include_directories(chassis_mcap PUBLIC include PRIVATE src)
target_link_libraries(chassis_mcap PUBLIC chassis::options PRIVATE chassis::core PkgConfig::ZSTD PkgConfig::LZ4)
