// The logger's configuration files: the `record` and `replay` sections'
// keys (README.md, "Configuration"), each number within its range. The
// command line's overrides are applied by main.cpp on top.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

#include "chassis/config/config.hpp"
#include "recorder.hpp"
#include "replayer.hpp"

namespace chassis::logger {

using Resolve = std::function<std::filesystem::path(const std::string&)>;

// `resolve` turns a path in the file into one relative to the working directory.
RecordOptions read_record_options(const config::Node& cfg, const Resolve& resolve);
ReplayOptions read_replay_options(const config::Node& cfg, const Resolve& resolve);

}  // namespace chassis::logger
