// Fuzz target: drive profiles and drive lists (deploy/drives, README.md
// there). The input is parsed as YAML and read both as a profile (PDO maps,
// start-up writes, fault codes) and as a drive list whose profiles resolve
// against deploy/drives. A refusal is a config::Error; anything else —
// another exception, a crash, a sanitizer report — is a finding.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string_view>

#include "chassis/canopen/profile.hpp"
#include "chassis/config/config.hpp"

namespace {
const std::filesystem::path kDrives = std::filesystem::path(CHASSIS_SOURCE_DIR) / "deploy" / "drives";
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace chassis;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::optional<config::Node> root;
  try {
    root = config::Node::parse(text, (kDrives / "fuzz.yaml").string());
  } catch (const config::Error&) {
    return 0;
  }
  try {
    (void)canopen::load_profile(*root);
  } catch (const config::Error&) {
  }
  try {
    (void)canopen::load_drives(*root, kDrives, 4);
  } catch (const config::Error&) {
  }
  return 0;
}
