// The logger's file commands: info, export (CSV), recover.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "common.hpp"

namespace chassis::logger {

// Like `mcap info`: topics, types, counts, rates, duration, compression; and
// every chunk decompressed and checked against its CRC, each damaged one named.
// Returns whether every chunk is intact (a file not closed can be: it ends
// after its last complete chunk).
bool print_info(const std::string& file, std::FILE* out);

// One CSV per chosen topic in `out_dir` (topic "chassis/wheel_state" ->
// chassis_wheel_state.csv): log and publish time, then one column per leaf
// field of the type. Needs types this build knows, with the schema the file
// carries; returns the files written.
std::vector<std::string> export_csv(const std::string& file, const TopicFilter& topics, const std::string& out_dir);

}  // namespace chassis::logger
