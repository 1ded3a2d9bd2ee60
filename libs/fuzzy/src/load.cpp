#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "chassis/fuzzy/io.hpp"

namespace chassis::fuzzy {

EngineSpec load_file(const std::filesystem::path& path, const LoadOptions& options, LoadReport* report) {
  const std::string ext = path.extension().string();
  const std::string name = path.string();
  if (ext == ".yaml" || ext == ".yml") return read_yaml(config::Node::load_file(path));
  if (ext != ".fll" && ext != ".fis") {
    throw config::Error(name, 0, 0, "", "unknown engine format '" + ext + "' (expected .yaml, .yml, .fll or .fis)");
  }
  std::error_code ec;
  if (const auto st = std::filesystem::status(path, ec); !ec && !std::filesystem::is_regular_file(st)) {
    throw config::Error(name, 0, 0, "", "is not a regular file, so not an engine file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw config::Error(name, 0, 0, "", std::string("cannot open the engine file: ") + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  return ext == ".fll" ? parse_fll(text.str(), name, options, report) : parse_fis(text.str(), name);
}

}  // namespace chassis::fuzzy
