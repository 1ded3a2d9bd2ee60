// The ROS 2 adapter on the wire, for each vendor: the simulated stack (sim,
// distributor, fuzzy_pid, planner) with ros_adapter in front of it, and a ROS
// user's side made of tests/js/ros_wire.mjs (the npm ROS 2 serialiser with
// the standard ROS definitions) and ros_probe (raw DDS). Also records the
// ROS side with the logger and reads the file back with tests/js/ros_recording.mjs
// (@mcap/core, the ROS 2 deserialiser). Here, on the stack's side: no NaN
// and no speed beyond what the commanded 0.5 m/s needs ever reaches a wheel,
// and the ROS user's reset press arrives as the operator's reset edge.
// Needs Node.js and tests/js/node_modules; skips with a message otherwise.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <thread>

#include "chassis/dds/dds.hpp"
#include "chassis/service/topics.hpp"
#include "chassis/testing/process.hpp"

namespace chassis {
namespace {

using namespace std::chrono_literals;
using testing::Process;

std::string find_node() {
  for (const char* dir : {"/usr/bin", "/usr/local/bin"}) {
    const std::string p = std::string(dir) + "/node";
    if (std::filesystem::exists(p)) return p;
  }
  return {};
}

// deploy/vehicles/table1.yaml: wheel radius; the commanded speed of ros_wire.mjs.
constexpr double kWheelRadiusM = 0.225;
constexpr double kCommandMps = 0.5;

class RosAdapterWire : public ::testing::TestWithParam<const char*> {
 protected:
  void TearDown() override {
    for (auto it = procs_.rbegin(); it != procs_.rend(); ++it) (*it)->stop();
    testing::clean_fastdds_shm();
  }
  std::vector<std::unique_ptr<Process>> procs_;
};

TEST_P(RosAdapterWire, ARosUserDrivesAndSeesTheVehicle) {
  const std::string node = find_node();
  if (node.empty()) GTEST_SKIP() << "Node.js not found: the ROS 2 wire test needs `node`";
  const std::string js = testing::source_path("tests/js");
  if (!std::filesystem::exists(js + "/node_modules/@foxglove/rosmsg2-serialization")) {
    GTEST_SKIP() << "tests/js/node_modules missing: run `npm ci` in tests/js (tools/test.sh does)";
  }
  const std::string vendor = GetParam();
  const auto iso = testing::isolate_dds();
  // ROS's side has no partition: a domain of its own, one per vendor so the
  // two parameters may run at once (tests use 1..200 otherwise).
  const std::uint32_t ros_domain = vendor == "fastdds" ? 221 : 222;
  testing::TempDir dir;
  // The vehicle file: its ranges are the adapter's door (absurd velocities refused there, never published).
  const std::string adapter_config =
      dir.write("ros_adapter.yaml", "ros_domain: " + std::to_string(ros_domain) + "\nvehicle: " +
                                        testing::source_path("deploy/vehicles/table1.yaml") + "\n");
  const std::string recording = dir.path() + "/ros.mcap";

  auto stack_env = iso.env();
  stack_env["CHASSIS_OPERATORS"] = "ros_adapter";  // its resets count (the deployment's `operators:`)
  auto start = [&](std::vector<std::string> argv, std::map<std::string, std::string> env) {
    procs_.push_back(std::make_unique<Process>(std::move(argv), std::move(env)));
    return procs_.back().get();
  };
  for (auto [exe, cfg] : {std::pair{"sim", "deploy/sim/sim.yaml"}, {"distributor", "deploy/config/distributor.yaml"},
                          {"fuzzy_pid", "deploy/config/fuzzy_pid.yaml"}, {"planner", "deploy/config/planner.yaml"}}) {
    start({testing::bin(exe), "--config", testing::source_path(cfg)}, stack_env);
  }
  auto adapter_env = stack_env;
  adapter_env["CHASSIS_DDS"] = vendor;
  start({testing::bin("ros_adapter"), "--config", adapter_config}, adapter_env);
  for (auto& p : procs_) ASSERT_TRUE(p->wait_for_output(" ready", 30s)) << p->output();

  // The ROS side: what ros_probe and the recorder join.
  std::map<std::string, std::string> ros_env{{"CHASSIS_DDS", vendor},
                                             {"CHASSIS_DDS_DOMAIN", std::to_string(ros_domain)},
                                             {"CHASSIS_DDS_PARTITION", ""}};
  auto* recorder = start({testing::bin("logger"), "record", "-o", recording, "--topics", "rt/*", "--quiet"}, ros_env);
  ASSERT_TRUE(recorder->wait_for_output("logger ready", 20s)) << recorder->output();

  // The stack's side of the wheels.
  dds::ParticipantOptions o;
  o.domain_id = iso.domain;
  o.partition = iso.partition;
  o.name = "ros_adapter_wire_test";
  dds::Participant p(o);
  std::mutex m;
  double max_target = 0;
  int non_finite = 0, targets = 0;
  auto wheel_targets = topics::reader(p, topics::wheel_targets, [&](const msg::WheelTargets& t, const dds::SampleInfo&) {
    std::lock_guard l(m);
    ++targets;
    for (double v : t.speed_radps) {
      if (!std::isfinite(v)) ++non_finite;
      max_target = std::max(max_target, std::abs(v));
    }
  });
  auto motor_commands = topics::reader(p, topics::motor_commands, [&](const msg::MotorCommands& c, const dds::SampleInfo&) {
    std::lock_guard l(m);
    for (double v : c.speed_radps) non_finite += std::isfinite(v) ? 0 : 1;
  });

  // The ROS user's reset press reaches the stack as one rising edge.
  int reset_edges = 0;
  bool reset_held = false;
  auto operator_input = topics::reader(p, topics::operator_input, [&](const msg::OperatorInput& in, const dds::SampleInfo&) {
    std::lock_guard l(m);
    if (in.reset && !reset_held && in.header.source.str().rfind("ros_adapter@", 0) == 0) ++reset_edges;
    reset_held = in.reset;
  });

  // Two readers of /cmd_vel and /reset on the ROS side: the adapter's and the recorder's.
  Process wire({node, js + "/ros_wire.mjs", "--probe", testing::test_bin("ros_probe"), "--readers", "2"}, ros_env);
  const int rc = wire.wait(120s);
  std::printf("%s", wire.output().c_str());
  EXPECT_EQ(rc, 0) << wire.output() << "\nadapter:\n" << procs_[4]->output();
  if (rc != 0) {  // the stack's side of a failure: latches, stops, late periods
    for (int i = 0; i < 4; ++i) std::printf("---- %s\n%s", procs_[i]->command().c_str(), procs_[i]->output().c_str());
  }
  EXPECT_NE(wire.output().find("ros wire: every check passed"), std::string::npos);
  {
    std::lock_guard l(m);
    // One edge per press the adapter received: at least the acknowledged
    // one, at most every press sent.
    const auto at = wire.output().find("RESET_PRESSES ");
    const int presses = at == std::string::npos ? 0 : std::atoi(wire.output().c_str() + at + 14);
    EXPECT_GE(reset_edges, 1) << "the /reset press did not reach the stack";
    EXPECT_LE(reset_edges, presses) << "more reset edges than presses";
    EXPECT_GT(targets, 100);
    EXPECT_EQ(non_finite, 0) << "a NaN reached the wheels";
    // Every wheel speed the distributor asked for is what 0.5 m/s forward
    // needs, never what the absurd commands (50 m/s, 1e300 m/s) would.
    EXPECT_LE(max_target, 1.05 * kCommandMps / kWheelRadiusM) << "wheel target beyond the commanded speed";
    EXPECT_GT(max_target, 0.9 * kCommandMps / kWheelRadiusM) << "the vehicle never drove";
  }

  ASSERT_EQ(recorder->stop(), 0) << recorder->output();
  Process read({node, js + "/ros_recording.mjs", recording});
  const int rrc = read.wait(60s);
  std::printf("%s", read.output().c_str());
  EXPECT_EQ(rrc, 0) << read.output();
}

// The schemas the logger writes for ROS types are ROS's own definitions.
TEST(RosDefinitions, EveryRosTypeHasTheStandardDefinition) {
  const std::string node = find_node();
  if (node.empty()) GTEST_SKIP() << "Node.js not found";
  const std::string js = testing::source_path("tests/js");
  if (!std::filesystem::exists(js + "/node_modules/@foxglove/rosmsg-msgs-common")) {
    GTEST_SKIP() << "tests/js/node_modules missing: run `npm ci` in tests/js (tools/test.sh does)";
  }
  Process schemas({testing::test_bin("ros_probe"), "schemas"});
  ASSERT_EQ(schemas.wait(20s), 0) << schemas.output();
  testing::TempDir dir;
  const std::string file = dir.write("schemas.json", schemas.output());
  Process check({node, js + "/ros_definitions.mjs", file});
  const int rc = check.wait(60s);
  std::printf("%s", check.output().c_str());
  EXPECT_EQ(rc, 0) << check.output();
}

INSTANTIATE_TEST_SUITE_P(Vendors, RosAdapterWire, ::testing::Values("fastdds", "cyclonedds"),
                         [](const auto& i) { return std::string(i.param); });

}  // namespace
}  // namespace chassis
