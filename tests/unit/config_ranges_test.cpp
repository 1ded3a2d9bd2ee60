// Finding 7 of issue #11: configuration values that no vehicle should run
// with were accepted (planner `input.timeout_ms: 1e308`, `accel_mps2: 1e20`,
// a drive's `gear_ratio: 1e308` or `1e-300`, `throttle_full_scale_radps:
// 1e-6`). Each shipped file, with the one value changed, goes through the
// reader the service uses; the error must name the file, the line and the key.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include "chassis/canopen/profile.hpp"
#include "chassis/config/config.hpp"
#include "controller_config.hpp"
#include "planner.hpp"

namespace chassis {
namespace {

const std::filesystem::path kSource = CHASSIS_SOURCE_DIR;

std::string read(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A shipped file with the first `from` replaced by `to`, and the line it is on.
struct Mutated {
  std::string text;
  int line = 0;
};
Mutated mutate(const std::string& rel, const std::string& from, const std::string& to) {
  Mutated m{read(kSource / rel), 0};
  const auto at = m.text.find(from);
  if (at == std::string::npos) {
    ADD_FAILURE() << rel << " no longer holds '" << from << "'";
    return m;
  }
  m.text.replace(at, from.size(), to);
  m.line = 1 + static_cast<int>(std::count(m.text.begin(), m.text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
  return m;
}

// Runs `read` on the mutated text, expects an error at its line and key.
void expect_refused(const std::string& rel, const std::string& from, const std::string& to, const std::string& key,
                    const std::string& expected,
                    const std::function<void(const config::Node&)>& reader) {
  const Mutated m = mutate(rel, from, to);
  const config::Node root = config::Node::parse(m.text, rel);
  try {
    reader(root);
    ADD_FAILURE() << rel << ": " << key << " = " << to << " was accepted";
  } catch (const config::Error& e) {
    EXPECT_EQ(e.file(), rel);
    EXPECT_EQ(e.line(), m.line) << e.what();
    EXPECT_EQ(e.key_path(), key) << e.what();
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
  }
}

void planner(const config::Node& root) { (void)planner::read_config(root); }

void drive_list(const config::Node& root) {
  (void)canopen::load_drives(root, kSource / "deploy/drives", 4);
}

void fuzzy_pid(const config::Node& root) {
  const auto dir = kSource / "deploy/config";
  (void)fuzzy_pid::read_controller_config(root, [&](const std::string& p) { return dir / p; }, 14.0);
}

TEST(ConfigRanges, PlannerRefusesAnEndlessOperatorTimeout) {
  expect_refused("deploy/config/planner.yaml", "timeout_ms: 250", "timeout_ms: 1e308", "input.timeout_ms",
                 "expected a number in [10, 2000], got '1e308'", planner);
}

TEST(ConfigRanges, PlannerRefusesAnImpossibleAcceleration) {
  expect_refused("deploy/config/planner.yaml", "accel_mps2: 0.5", "accel_mps2: 1e20", "limits.vx.accel_mps2",
                 "expected a number in [0.01, 10], got '1e20'", planner);
}

TEST(ConfigRanges, DriveListRefusesGearRatiosNoDriveTrainHas) {
  for (const char* bad : {"1e308", "1e-300"}) {
    expect_refused("deploy/drives/chassis_cia402.yaml", "gear_ratio: 30.0", std::string("gear_ratio: ") + bad,
                   "drives[0].gear_ratio", std::string("expected a number in [0.1, 500], got '") + bad + "'",
                   drive_list);
  }
}

TEST(ConfigRanges, FuzzyPidRefusesAThrottleFullScaleOfAlmostNothing) {
  expect_refused("deploy/config/fuzzy_pid.yaml", "throttle_full_scale_radps: 14.0", "throttle_full_scale_radps: 1e-6",
                 "command.throttle_full_scale_radps", "expected a number in [0.1, 200], got '1e-6'", fuzzy_pid);
}

TEST(ConfigRanges, TheUnchangedShippedFilesLoad) {
  EXPECT_NO_THROW(planner(config::Node::load_file(kSource / "deploy/config/planner.yaml")));
  EXPECT_NO_THROW(drive_list(config::Node::load_file(kSource / "deploy/drives/chassis_cia402.yaml")));
  EXPECT_NO_THROW(fuzzy_pid(config::Node::load_file(kSource / "deploy/config/fuzzy_pid.yaml")));
}

}  // namespace
}  // namespace chassis
