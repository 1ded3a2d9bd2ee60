// chassis-campaign as a person runs it, small enough for CI: a campaign of 3
// vehicles on two scenarios and two controllers (one with the gyro loop),
// its report, the replay's files and command, and a tuning of 3
// evaluations. The long campaign and tuning are docs/campaign.md's.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "chassis/config/config.hpp"
#include "chassis/testing/process.hpp"

namespace chassis {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using testing::Process;

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

int count_lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

TEST(CampaignTool, RunReportReplayAndTuneEndToEnd) {
  const testing::TempDir dir;
  const fs::path out = fs::path(dir.path()) / "campaign";
  Process run({testing::bin("chassis-campaign"), "run", "--out", out.string(), "--vehicles", "3", "--scenarios",
               "3.1,disturbance", "--controllers", "fuzzy,fuzzy+imu", "--jobs", "2"});
  ASSERT_EQ(run.wait(300s), 0) << run.output();
  EXPECT_NE(run.output().find("12/12 runs"), std::string::npos) << run.output();  // the progress bar reached the end
  const std::string results = read(out / "results.csv");
  // 3 vehicles x (3.1: 5 metrics + disturbance: 3) x 2 controllers, and the header.
  EXPECT_EQ(count_lines(results), 1 + 3 * (5 + 3) * 2) << results;
  EXPECT_EQ(results.find("nan"), std::string::npos) << results;
  const std::string report = read(out / "report.md");
  for (const char* s : {"## Distributions over the vehicles", "## Paired differences", "fuzzy+imu − fuzzy",
                        "chassis-campaign replay"}) {
    EXPECT_NE(report.find(s), std::string::npos) << s;
  }
  EXPECT_TRUE(fs::exists(out / "vehicles" / "seed-1001.yaml"));

  Process again({testing::bin("chassis-campaign"), "report", out.string()});
  ASSERT_EQ(again.wait(60s), 0) << again.output();
  EXPECT_EQ(read(out / "report.md"), report);

  Process replay({testing::bin("chassis-campaign"), "replay", out.string(), "--seed", "1002", "--scenario",
                  "disturbance", "--controller", "fuzzy+imu", "--dry-run"});
  ASSERT_EQ(replay.wait(60s), 0) << replay.output();
  EXPECT_NE(replay.output().find("chassis-experiment --experiment 3.3 --scenario"), std::string::npos) << replay.output();
  EXPECT_NE(replay.output().find("path_rms_cm = "), std::string::npos) << replay.output();
  const fs::path rdir = out / "replay" / "1002-disturbance-fuzzy+imu";
  const auto sim = config::Node::load_file(rdir / "sim.yaml");
  EXPECT_EQ(sim.at("plant").get<int>("seed"), 1002);
  EXPECT_TRUE(sim.at("disturbances").is_sequence());
  sim.mark_used();
  const auto pid = config::Node::load_file(rdir / "fuzzy_pid.yaml");
  EXPECT_EQ(pid.at("outer_loop").get<std::string>("yaw_rate"), "imu");
  pid.mark_used();

  Process usage({testing::bin("chassis-campaign"), "replay", out.string(), "--seed", "1", "--scenario", "9.9",
                 "--controller", "fixed", "--dry-run"});
  EXPECT_EQ(usage.wait(60s), 64) << usage.output();
  EXPECT_NE(usage.output().find("no scenario '9.9'"), std::string::npos) << usage.output();

  const fs::path tuned = fs::path(dir.path()) / "tuned";
  Process tune({testing::bin("chassis-campaign"), "tune", "--out", tuned.string(), "--budget", "3", "--train", "2",
                "--validate", "2", "--controllers", "fixed", "--jobs", "2"});
  ASSERT_EQ(tune.wait(600s), 0) << tune.output();
  const std::string md = read(tuned / "tuning.md");
  EXPECT_NE(md.find("| fixed | kp "), std::string::npos) << md;
  EXPECT_EQ(count_lines(read(tuned / "fixed-history.csv")), 1 + 3);
  EXPECT_TRUE(fs::exists(tuned / "fuzzy_pid_fixed_tuned.yaml"));
  EXPECT_TRUE(fs::exists(tuned / "wheel_speed_pid_fixed_tuned.yaml"));
}

}  // namespace
}  // namespace chassis
