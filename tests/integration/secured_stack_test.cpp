// The simulated stack of deploy/sim.yaml under DDS Security, each process
// with its own identity (chassis-launch --keystore): a participant without
// an identity neither moves the vehicle nor reads its commands; an identity
// may do only what its permissions say; §3.1 drives as before, recorded
// under security; a recording replays under security; the ROS 2 adapter
// keeps its ROS side unsecured.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <thread>

#include "chassis/dds/dds.hpp"
#include "chassis/service/topics.hpp"
#include "chassis/testing/keystore.hpp"

namespace chassis {
namespace {

using testing::Keystore;
using testing::Process;
using namespace std::chrono_literals;

// A participant of the test's own, secured as `id` from the keystore.
dds::ParticipantOptions secured_as(const testing::DdsIsolation& iso, const Keystore& ks, const std::string& id) {
  dds::ParticipantOptions o;
  o.domain_id = iso.domain;
  o.partition = iso.partition;
  o.name = id;
  o.security = dds::SecurityFiles::in_directory(ks.identity(id));
  return o;
}

// The count the outsider printed for `topic` ("read <topic> <n>"), -1 if none.
int read_count(const std::string& out, const std::string& topic) {
  const std::string key = "read " + topic + " ";
  const auto at = out.find(key);
  return at == std::string::npos ? -1 : std::atoi(out.c_str() + at + key.size());
}

class SecuredStack : public ::testing::TestWithParam<const char*> {
 protected:
  static void SetUpTestSuite() {
    ks_ = new Keystore(testing::source_path("deploy/sim.yaml"));
    // The test's eyes: the simulator's ground truth and the motor commands.
    ks_->add("observer@local", {}, {"sim/true_pose", "chassis/motor_commands"});
  }
  static void TearDownTestSuite() { delete ks_; }
  void TearDown() override {
    if (launch_) launch_->stop(10s);
    testing::clean_fastdds_shm();
  }

  std::map<std::string, std::string> env() const {
    auto e = iso_.env();
    e["CHASSIS_DDS"] = GetParam();
    return e;
  }

  // The stack without teleop (and without the bridge, a view that would take
  // its port): the vehicle at rest, waiting for an operator.
  void start() {
    launch_ = std::make_unique<Process>(
        std::vector<std::string>{testing::bin("chassis-launch"), testing::source_path("deploy/sim.yaml"), "--keystore",
                                 ks_->path(), "--skip", "teleop", "--skip", "bridge", "--quiet", "--no-color", "--log-dir",
                                 dir_.path() + "/logs", "--arg-for", "recorder=-o", "--arg-for",
                                 "recorder=" + dir_.path() + "/run.mcap"},
        env());
    ASSERT_TRUE(launch_->wait_for_output("all 5 services up", 60s)) << launch_->output();
    ASSERT_NE(launch_->output().find("DDS Security on"), std::string::npos) << launch_->output();
    dds::ParticipantOptions o;
    o.vendor = *dds::parse_vendor(GetParam());
    o.domain_id = iso_.domain;
    o.partition = iso_.partition;
    o.name = "observer@local";
    o.security = dds::SecurityFiles::in_directory(ks_->identity("observer@local"));
    observer_ = std::make_unique<dds::Participant>(o);
    truth_ = topics::reader(*observer_, topics::true_pose, [this](const msg::Odometry& t, const dds::SampleInfo&) {
      std::lock_guard l(m_);
      speed_ = std::hypot(t.vx_mps, t.vy_mps);
      max_speed_ = std::max(max_speed_, speed_);
      ++poses_;
    });
    commands_ = topics::reader(*observer_, topics::motor_commands,
                               [this](const msg::MotorCommands&, const dds::SampleInfo& info) {
                                 if (info.writer_identity == "fuzzy_pid@local") ++commands_seen_;
                               });
    for (int i = 0; i < 100 && (poses() < 50 || commands_seen_ < 10); ++i) std::this_thread::sleep_for(100ms);
    ASSERT_GE(poses(), 50) << "no ground truth reaches a secured observer";
    ASSERT_GE(commands_seen_.load(), 10) << "fuzzy_pid's commands do not reach a permitted reader";
  }

  // Runs the outsider; its output. `readers`: --wait-for-readers.
  std::string outsider(const std::map<std::string, std::string>& extra, const std::string& name, int for_ms,
                       int readers = 0) {
    auto e = env();
    for (const auto& [k, v] : extra) e[k] = v;
    Process p({testing::test_bin("outsider"), "--vendor", GetParam(), "--for-ms", std::to_string(for_ms), "--name", name,
               "--wait-for-readers", std::to_string(readers)},
              e);
    EXPECT_EQ(p.wait(std::chrono::milliseconds(for_ms) + 60s), 0) << p.output();
    return p.output();
  }

  int poses() {
    std::lock_guard l(m_);
    return poses_;
  }
  double max_speed() {
    std::lock_guard l(m_);
    return max_speed_;
  }

  static Keystore* ks_;
  testing::DdsIsolation iso_ = testing::isolate_dds();
  testing::TempDir dir_;
  std::unique_ptr<Process> launch_;
  std::unique_ptr<dds::Participant> observer_;
  dds::Reader<msg::Odometry> truth_;
  dds::Reader<msg::MotorCommands> commands_;
  std::mutex m_;
  double speed_ = 0, max_speed_ = 0;
  int poses_ = 0;
  std::atomic<int> commands_seen_{0};
};
Keystore* SecuredStack::ks_ = nullptr;

const char* const kCommandTopics[] = {"chassis/operator_input", "chassis/body_setpoint", "chassis/wheel_targets",
                                      "chassis/motor_commands", "chassis/estop"};

TEST_P(SecuredStack, AnOutsiderWithoutIdentityNeitherMovesTheVehicleNorReadsItsCommands) {
  start();
  const std::string out = outsider({}, "outsider", 4000);
  ASSERT_NE(out.find("done"), std::string::npos) << out;
  // Its writers and readers exist (an unsecured participant may create
  // them): nothing reaches it, and nothing it sends is taken.
  for (const char* t : kCommandTopics) EXPECT_EQ(read_count(out, t), 0) << t << "\n" << out;
  EXPECT_LT(max_speed(), 0.02) << "the vehicle moved for an outsider";
  // The stack was alive meanwhile: fuzzy_pid kept commanding (at rest).
  const int before = commands_seen_;
  std::this_thread::sleep_for(500ms);
  EXPECT_GT(commands_seen_.load(), before);
}

// teleop's identity may publish operator input, and nothing else of the
// vehicle's: the vendor refuses the rest when it is asked, and the operator
// input it may send drives the vehicle.
TEST_P(SecuredStack, AnIdentityDoesOnlyWhatItsPermissionsAllow) {
  start();
  // Its press of reset must reach every reader of operator input: the
  // planner's and fuzzy_pid's (input and reset button, e-stop monitor each),
  // sim's e-stop monitor and the recorder's. Under security Fast DDS matches
  // a newcomer with them over up to ~3 s, so a press sent at 2 s reached
  // none of fuzzy_pid's and the planner's in some runs and the vehicle
  // never moved (docs/security.md, "How long a newcomer takes to match").
  const std::string out = outsider(ks_->env("teleop@local"), "teleop@local", 6000, 6);
  EXPECT_EQ(out.find("only "), std::string::npos) << out;
  ASSERT_NE(out.find("done"), std::string::npos) << out;
  for (const char* t : {"chassis/body_setpoint", "chassis/wheel_targets", "chassis/motor_commands", "chassis/estop"}) {
    EXPECT_NE(out.find(std::string("refused ") + t + ":"), std::string::npos) << t << "\n" << out;
  }
  EXPECT_EQ(out.find("refused chassis/operator_input:"), std::string::npos) << out;
  for (const char* t : kCommandTopics) {
    EXPECT_NE(out.find(std::string("refused reading ") + t + ":"), std::string::npos) << t << "\n" << out;
  }
  EXPECT_GT(max_speed(), 0.3) << "teleop's permitted operator input did not drive the vehicle\n" << out;
}

INSTANTIATE_TEST_SUITE_P(Vendors, SecuredStack, ::testing::Values("cyclonedds", "fastdds"),
                         [](const auto& i) { return std::string(i.param); });

// §3.1 through the whole secured stack, as experiments_test runs it
// unsecured: chassis-experiment's targets, from the recording the secured
// recorder made.
TEST(SecuredExperiment, Section3_1MeetsItsTargets) {
  Keystore ks(testing::source_path("deploy/sim.yaml"));
  ks.add("experiment@local", {}, {"sim/true_pose", "chassis/body_setpoint", "chassis/operator_input"});
  testing::TempDir dir;
  Process run({testing::bin("chassis-experiment"), "--experiment", "3.1", "--tuning", "fuzzy", "--strict", "--out",
               dir.path(), "--scenario", testing::source_path("tests/data/experiments/3.1-short.yaml"), "--keystore",
               ks.path()},
              testing::isolate_dds().env());
  EXPECT_EQ(run.wait(300s), 0) << run.output();
  EXPECT_EQ(run.output().find("MISS"), std::string::npos) << run.output();
  EXPECT_TRUE(std::filesystem::exists(dir.path() + "/report.md")) << run.output();
}

// A secured deployment that would need a Fast DDS - Cyclone DDS handshake
// is refused before anything starts (security_test shows why).
TEST(SecuredDeployment, BothVendorsAreRefusedAtLaunch) {
  const std::string file = testing::source_path("deploy/three_hosts_mixed_dds.yaml");
  Process plain({testing::bin("chassis-launch"), file, "--check"});
  EXPECT_EQ(plain.wait(30s), 0) << plain.output();
  testing::TempDir dir;
  Process secured({testing::bin("chassis-launch"), file, "--check", "--keystore", dir.path()});
  EXPECT_EQ(secured.wait(30s), 78) << secured.output();
  EXPECT_NE(secured.output().find("DDS Security with both vendors"), std::string::npos) << secured.output();
  EXPECT_NE(secured.output().find("Failed to convert octet sequence to ASN1 integer"), std::string::npos)
      << secured.output();
}

// The logger under security: the recorder records what the identities it
// hears write; the replayer, as its own identity, publishes the recording
// in place of teleop, and a reader takes it as the replayer's.
TEST(SecuredLogger, RecordsAndReplaysUnderSecurity) {
  Keystore ks(testing::source_path("deploy/replay_operator.yaml"));
  // The operator the recording is made of (the deployment replays it instead).
  ks.add("teleop@local", {"chassis/operator_input"}, {});
  testing::TempDir dir;
  const std::string file = dir.path() + "/operator.mcap";
  const auto iso = testing::isolate_dds();
  auto env = [&](const std::string& id) { return ks.env(id, iso.env()); };
  {
    Process rec({testing::bin("logger"), "record", "--name", "recorder", "-o", file, "--topics", "chassis/operator_input",
                 "--quiet"},
                env("recorder@local"));
    ASSERT_TRUE(rec.wait_for_output("ready", 30s)) << rec.output();
    Process op({testing::test_bin("outsider"), "--for-ms", "2000", "--name", "teleop@local"}, env("teleop@local"));
    ASSERT_EQ(op.wait(40s), 0) << op.output();
    EXPECT_EQ(rec.stop(10s), 0) << rec.output();
  }
  Process info({testing::bin("logger"), "info", file});
  ASSERT_EQ(info.wait(30s), 0) << info.output();
  ASSERT_NE(info.output().find("chassis/operator_input"), std::string::npos) << info.output();

  const auto o = secured_as(iso, ks, "planner@local");
  dds::Participant p(o);
  std::mutex m;
  int from_replayer = 0, from_others = 0;
  auto r = topics::reader(p, topics::operator_input, [&](const msg::OperatorInput&, const dds::SampleInfo& i) {
    std::lock_guard l(m);
    (i.writer_identity == "operator@local" ? from_replayer : from_others) += 1;
  });
  Process replay({testing::bin("logger"), "replay", "--name", "operator", file, "--topics", "chassis/operator_input",
                  "--no-keyboard", "--quiet", "--wait-for-readers", "20"},
                 env("operator@local"));
  EXPECT_EQ(replay.wait(60s), 0) << replay.output();
  std::lock_guard l(m);
  EXPECT_GT(from_replayer, 50) << replay.output();
  EXPECT_EQ(from_others, 0);
}

// The ROS 2 adapter under security (services/ros_adapter/README.md): its
// stack side runs as ros_adapter@local, its ROS side without DDS Security,
// so a plain ROS participant with no identity at all reaches it, and what it
// sends crosses into the secured stack as the adapter's operator input.
TEST(SecuredRosAdapter, ItsRosSideIsUnsecuredAndItsStackSideItsIdentity) {
  Keystore ks(testing::source_path("deploy/ros.yaml"));
  ks.add("observer@local", {}, {"chassis/operator_input"});
  const auto iso = testing::isolate_dds();
  constexpr std::uint32_t kRosDomain = 223;  // RosAdapterWire uses 221 and 222, isolate_dds 1..200
  testing::TempDir dir;
  const std::string config = dir.write("ros_adapter.yaml", "ros_domain: " + std::to_string(kRosDomain) + "\n");
  auto env = ks.env("ros_adapter@local", iso.env());
  env["CHASSIS_DDS"] = "cyclonedds";
  env["CHASSIS_HOST"] = "local";  // its name, ros_adapter@local, as chassis-launch would give it
  Process adapter({testing::bin("ros_adapter"), "--config", config}, env);
  ASSERT_TRUE(adapter.wait_for_output(" ready", 30s)) << adapter.output();
  EXPECT_NE(adapter.output().find("without DDS Security"), std::string::npos) << adapter.output();

  const auto so = secured_as(iso, ks, "observer@local");
  dds::Participant observer(so);
  std::mutex m;
  int driving = 0, other = 0;
  auto inputs = topics::reader(observer, topics::operator_input, [&](const msg::OperatorInput& in, const dds::SampleInfo& i) {
    std::lock_guard l(m);
    const bool ours = i.writer_identity == "ros_adapter@local" && in.header.source.str() == "ros_adapter@local";
    (ours && in.deadman && in.vx_mps > 0.1 ? driving : other) += 1;
  });

  // A ROS node: no identity, no partition, ROS's name and default QoS.
  dds::ParticipantOptions ro;
  ro.domain_id = kRosDomain;
  ro.name = "ros_node";
  dds::Participant ros(ro);
  ASSERT_FALSE(ros.secure());
  dds::Writer<msg::geometry_msgs::msg::Twist> cmd_vel(
      ros, "rt/cmd_vel", {dds::Reliability::Reliable, dds::Durability::Volatile, 10, {}, {}});
  msg::geometry_msgs::msg::Twist t{};
  t.linear.x = 0.3;
  for (int i = 0; i < 400; ++i) {  // 20 s at most
    cmd_vel.write(t);
    std::this_thread::sleep_for(50ms);
    std::lock_guard l(m);
    if (driving >= 20) break;
  }
  std::lock_guard l(m);
  EXPECT_GE(driving, 20) << "the ROS node's cmd_vel did not reach the secured stack as ros_adapter@local (other "
                            "samples: " << other << ")\n" << adapter.output();
}

// The Foxglove bridge under security runs as its own identity, whose
// permissions let it publish operator input only where its configuration
// lets clients publish, and no other command topic in any case.
TEST(SecuredBridge, RunsAsItsOwnIdentityThatMayPublishOperatorInputOnly) {
  testing::TempDir dir;
  const std::string driving = dir.write("bridge.yaml", "address: 127.0.0.1\nport: 0\nclient_publish: true\n");
  const std::string view = dir.write("view.yaml", "address: 127.0.0.1\nport: 0\n");
  const std::string deployment = dir.write(
      "panel.yaml", "name: panel\nhosts:\n  local:\n    address: 127.0.0.1\nservices:\n  bridge:\n    host: local\n"
                    "    config: " + driving + "\n  view:\n    host: local\n    executable: bridge\n    config: " + view + "\n");
  Keystore ks(deployment);
  ks.add("observer@local", {}, {"chassis/health/bridge"});
  const auto iso = testing::isolate_dds();
  auto env = [&](const std::string& id) {
    auto e = ks.env(id, iso.env());
    e["CHASSIS_DDS"] = "cyclonedds";
    e["CHASSIS_HOST"] = "local";
    return e;
  };

  // The bridge process itself: secured as bridge@local, its status read as such.
  const auto so = secured_as(iso, ks, "observer@local");
  dds::Participant observer(so);
  std::atomic<int> from_bridge{0};
  auto status = topics::reader(observer, topics::bridge_status, [&](const msg::BridgeStatus& b, const dds::SampleInfo& i) {
    if (i.writer_identity == "bridge@local" && b.header.source.str() == "bridge@local") ++from_bridge;
  });
  Process bridge({testing::bin("bridge"), "--config", driving}, env("bridge@local"));
  ASSERT_TRUE(bridge.wait_for_output("bridge port ", 30s)) << bridge.output();
  EXPECT_NE(bridge.output().find("DDS Security as bridge@local"), std::string::npos) << bridge.output();
  for (int i = 0; i < 100 && from_bridge < 2; ++i) std::this_thread::sleep_for(100ms);
  EXPECT_GE(from_bridge.load(), 2) << "no BridgeStatus authenticated as bridge@local\n" << bridge.output();

  // What each identity may create, as the vendor enforces it.
  auto attempt = [&](const std::string& id) {
    Process p({testing::test_bin("outsider"), "--vendor", "cyclonedds", "--for-ms", "200", "--name", id}, env(id));
    EXPECT_EQ(p.wait(60s), 0) << p.output();
    return p.output();
  };
  const std::string publishing = attempt("bridge@local");
  EXPECT_EQ(publishing.find("refused chassis/operator_input:"), std::string::npos) << publishing;
  const std::string viewing = attempt("view@local");
  EXPECT_NE(viewing.find("refused chassis/operator_input:"), std::string::npos) << viewing;
  for (const auto* out : {&publishing, &viewing}) {
    for (const char* t : {"chassis/body_setpoint", "chassis/wheel_targets", "chassis/motor_commands", "chassis/estop"}) {
      EXPECT_NE(out->find(std::string("refused ") + t + ":"), std::string::npos) << t << "\n" << *out;
    }
    EXPECT_EQ(out->find("refused reading"), std::string::npos) << "the bridge reads every topic\n" << *out;
  }
}

}  // namespace
}  // namespace chassis
