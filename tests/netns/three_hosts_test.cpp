// The stack on three simulated onboard computers: network namespaces on a
// bridge (vehicle_network.hpp), each running chassis-launch with its share of
// one deployment file from deploy/, over the DDS configuration the launcher
// generates for its host.
//
// - A scenario end to end: teleop on the planning computer, the vehicle on
//   the controller, the recorder on the logging computer; the simulated
//   vehicle follows the setpoint and the recording holds every topic, from
//   the hosts that produce them. The same with half the processes on Fast DDS.
// - Faults: the controller's link cut while driving stops the vehicle within
//   its deadline and chassis-status shows it on both sides; with the link
//   back the vehicle stays stopped until the operator's reset; a killed
//   service is restarted and chassis-status shows the restart.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>

#include <cmath>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <thread>

#include "chassis/core/clock.hpp"
#include "chassis/dds/dds.hpp"
#include "chassis/mcap/mcap.hpp"
#include "chassis/service/topics.hpp"
#include "chassis/testing/keystore.hpp"
#include "chassis/testing/process.hpp"
#include "deployment.hpp"
#include "vehicle_network.hpp"

namespace chassis {
namespace {

using namespace std::chrono_literals;
using testing::Process;

// deploy/config/fuzzy_pid.yaml (timeouts.wheel_targets_ms, stale_decel_radps2)
// and the vehicle's wheel radius (deploy/vehicles/table1.yaml).
constexpr double kTargetsTimeoutS = 0.2;
constexpr double kStaleDecelRadps2 = 4.0;
constexpr double kWheelRadiusM = 0.225;
// The drives' own lag behind their command (the sim's speed loop and ramp).
constexpr double kDriveLagS = 0.5;

template <class T>
struct Sample {
  std::int64_t stamp_ns;
  std::string source;
  T msg;
};

struct Recording {
  std::set<std::string> topics;
  std::map<std::string, std::set<std::string>> sources;  // topic -> header.source values
  std::vector<Sample<msg::Odometry>> truth;
  std::vector<Sample<msg::BodySetpoint>> setpoints;
  std::vector<Sample<msg::EStop>> estops;
  std::vector<Sample<msg::ServiceStatus>> statuses;
};

template <class T>
void decode(const mcap::MessageView& m, std::vector<Sample<T>>& out) {
  auto s = dds::deserialize<T>(m.message.data);
  ASSERT_TRUE(s) << m.channel.topic << ": a sample does not decode";
  out.push_back({s->header.stamp_ns, s->header.source.str(), *s});
}

Recording read_recording(const std::string& path) {
  Recording r;
  mcap::Reader reader(path);
  reader.read_messages([&](const mcap::MessageView& m) {
    const auto& topic = m.channel.topic;
    r.topics.insert(topic);
    // Every topic type starts with the header: its source is the first string.
    if (topic == topics::true_pose.name) decode(m, r.truth);
    if (topic == topics::body_setpoint.name) decode(m, r.setpoints);
    if (topic == topics::estop.name) decode(m, r.estops);
    if (topic == topics::service_status.name) decode(m, r.statuses);
    for (const auto& t : msg::kTopicTypes) {
      if (m.schema != nullptr && m.schema->name == t.name) {
        std::vector<std::uint8_t> buf(m.message.data.begin(), m.message.data.end());
        // The header's source: after stamp_ns (8) and seq (8), a CDR string.
        if (buf.size() >= 4 + 16 + 4) {
          std::uint32_t len = 0;
          std::memcpy(&len, buf.data() + 4 + 16, 4);
          if (len > 0 && 4 + 16 + 4 + len <= buf.size()) {
            r.sources[topic].insert(std::string(reinterpret_cast<const char*>(buf.data() + 24), len - 1));
          }
        }
      }
    }
    return true;
  });
  return r;
}

double speed(const msg::Odometry& o) { return std::hypot(o.vx_mps, o.vy_mps); }

class ThreeHosts : public ::testing::Test {
 protected:
  void SetUp() override {
    if (const auto why = testing::VehicleNetwork::unavailable(); !why.empty()) GTEST_SKIP() << why;
  }

  // The network of the deployment file's hosts, with their addresses.
  void build(const std::string& deployment) {
    file_ = testing::source_path(deployment);
    const auto d = launcher::load_deployment(file_, std::string(CHASSIS_BINARY_DIR) + "/bin");
    std::vector<testing::SimulatedHost> hosts;
    for (const auto& h : d.hosts) hosts.push_back({h.name, h.address});
    ASSERT_EQ(hosts.size(), 3u);
    net_ = std::make_unique<testing::VehicleNetwork>(hosts);
  }

  std::string log_dir(const std::string& host) const { return dir_.path() + "/" + host; }

  // The environment of a process on `host` that is not one of the launcher's:
  // the host's generated DDS configuration, as the launcher's services get it.
  std::map<std::string, std::string> env_on(const std::string& host) const {
    auto env = iso_.env();
    env["CHASSIS_DDS_CONFIG_DIR"] = log_dir(host) + "/dds";
    env["CHASSIS_HOST"] = host;
    return env;
  }

  Process& launch(const std::string& host, std::vector<std::string> extra = {}) {
    std::vector<std::string> argv{testing::bin("chassis-launch"), file_, "--host", host, "--log-dir", log_dir(host),
                                  "--no-color"};
    if (ks_) argv.insert(argv.end(), {"--keystore", ks_->path()});
    argv.insert(argv.end(), extra.begin(), extra.end());
    launchers_[host] = std::make_unique<Process>(net_->in(host, argv), iso_.env());
    return *launchers_[host];
  }

  void wait_all_ready() {
    for (auto& [host, p] : launchers_) {
      ASSERT_TRUE(p->wait_for_output("launch ready", 60s)) << host << ":\n" << p->output();
    }
  }

  struct StatusRun {
    int rc;
    std::string out;
  };
  StatusRun status(const std::string& from, std::vector<std::string> extra = {}) {
    std::vector<std::string> argv{testing::bin("chassis-status"), "--deployment", file_, "--host", from,
                                  "--for",  "3",   "--no-color"};
    if (ks_) argv.insert(argv.end(), {"--keystore", ks_->path()});
    argv.insert(argv.end(), extra.begin(), extra.end());
    Process p(net_->in(from, argv), iso_.env());
    const int rc = p.wait(30s);
    return {rc, p.output()};
  }

  std::string outputs() const {
    std::string s;
    for (const auto& [host, p] : launchers_) s += "---- " + host + " ----\n" + p->output();
    for (const auto& [name, p] : helpers_) s += "---- " + name + " ----\n" + p->output();
    return s;
  }

  void stop_all() {
    for (auto& [name, p] : helpers_) p->stop(5000ms);
    for (auto& [host, p] : launchers_) EXPECT_EQ(p->stop(15000ms), 0) << host << ":\n" << p->output();
  }

  void TearDown() override {
    // Processes before the network they run in.
    for (auto& [name, p] : helpers_) p->stop(3000ms);
    for (auto& [host, p] : launchers_) p->stop(10000ms);
    helpers_.clear();
    launchers_.clear();
    net_.reset();
    if (HasFailure()) std::fprintf(stderr, "%s", outputs().c_str());
  }

  testing::DdsIsolation iso_ = testing::isolate_dds();
  testing::TempDir dir_;
  std::string file_;
  std::unique_ptr<testing::Keystore> ks_;  // DDS Security on when set
  std::unique_ptr<testing::VehicleNetwork> net_;
  std::map<std::string, std::unique_ptr<Process>> launchers_;
  std::map<std::string, std::unique_ptr<Process>> helpers_;
};

class ThreeHostsScenario : public ThreeHosts, public ::testing::WithParamInterface<const char*> {};

// The parameter: a deployment file, "+security" for the same with DDS
// Security on (a keystore provisioned here, each host its share).
TEST_P(ThreeHostsScenario, VehicleFollowsTheSetpointAndTheLoggerRecordsEveryTopic) {
  const std::string param = GetParam();
  const bool secured = param.ends_with("+security");
  ASSERT_NO_FATAL_FAILURE(build(param.substr(0, param.find('+'))));
  if (secured) ks_ = std::make_unique<testing::Keystore>(file_);
  const auto d = launcher::load_deployment(file_, std::string(CHASSIS_BINARY_DIR) + "/bin");
  // Experiment 3.1's step, shortened. The reset (fuzzy_pid starts latched)
  // is held for 2 s: teleop starts once its first reader (the planner, on its
  // own host) has matched, and a reader on another computer and vendor may
  // match it later — each reader takes the press it first sees as the edge.
  // A second press at 3 s: under DDS Security the wheel targets may reach
  // fuzzy_pid only after the first, which it then refuses (not fresh yet).
  const std::string scenario = dir_.write(
      "scenario.yaml",
      "name: \"3.1 across three hosts\"\nsteps:\n"
      "  - {at_s: 0, mode: idle, deadman: false, reset: true}\n"
      "  - {at_s: 2, mode: idle, deadman: false}\n"
      "  - {at_s: 3, mode: idle, deadman: false, reset: true}\n"
      "  - {at_s: 4, mode: idle, deadman: false}\n"
      "  - {at_s: 4.5, mode: omni, vx_mps: 0, vy_mps: 0.8, wz_radps: 0}\n"
      "  - {at_s: 14.5, mode: idle}\n"
      "end_s: 16.5\n");
  const std::string teleop = dir_.write(
      "teleop.yaml", "source: scenario\nrate_hz: 50\nscenario:\n  file: " + scenario +
                         "\n  wait_for_reader: true\n  wait_timeout_ms: 30000\n  at_end: exit\n");
  const std::string recording = dir_.path() + "/run.mcap";
  launch("controller");
  launch("logging", {"--arg-for", "recorder=-o", "--arg-for", "recorder=" + recording});
  // The operator's side last: the scenario's first step is the reset that
  // releases fuzzy_pid's start latch, which must be up to hear it.
  ASSERT_NO_FATAL_FAILURE(wait_all_ready());
  launch("planning", {"--config-for", "teleop=" + teleop});
  ASSERT_NO_FATAL_FAILURE(wait_all_ready());
  ASSERT_TRUE(launchers_["planning"]->wait_for_output("teleop exited with status 0", 90s)) << outputs();

  // Every service up (teleop finished), seen from the logging computer.
  const auto st = status("logging");
  EXPECT_EQ(st.rc, 0) << st.out;
  for (const auto& s : d.services) {
    const std::regex row(s.name + R"(\s+)" + (s.name == "teleop" ? "finished" : "up"));
    EXPECT_TRUE(std::regex_search(st.out, row)) << s.name << "\n" << st.out;
  }
  for (const char* host : {"controller", "planning", "logging"}) {
    const std::regex line(std::string("host ") + host + ".*DDS Security " + (secured ? "on" : "off"));
    EXPECT_TRUE(std::regex_search(st.out, line)) << host << "\n" << st.out;
  }
  EXPECT_EQ(st.out.find("not of the deployment"), std::string::npos) << st.out;
  stop_all();

  const auto r = read_recording(recording);
  for (const char* t : {"chassis/operator_input", "chassis/body_setpoint", "chassis/wheel_targets",
                        "chassis/motor_commands", "chassis/wheel_state", "chassis/odometry", "chassis/controller_state",
                        "chassis/loop_stats", "sim/true_pose", "chassis/diagnostics", "chassis/health/service",
                        "chassis/health/launcher", "chassis/recorder/status"}) {
    EXPECT_TRUE(r.topics.contains(t)) << "the recording lacks " << t;
  }
  // Each from the host that runs its writer.
  const std::map<std::string, std::string> from = {
      {"chassis/operator_input", "teleop@planning"},       {"chassis/body_setpoint", "planner@planning"},
      {"chassis/wheel_targets", "distributor@controller"}, {"chassis/motor_commands", "fuzzy_pid@controller"},
      {"sim/true_pose", "sim@controller"},                 {"chassis/recorder/status", "recorder@logging"}};
  for (const auto& [topic, source] : from) {
    EXPECT_EQ(r.sources.count(topic) ? r.sources.at(topic) : std::set<std::string>{}, std::set<std::string>{source})
        << topic;
  }
  // Each process on the vendor the deployment gives it.
  for (const auto& s : d.services) {
    const std::string want = d.dds_for(s).vendor.value_or("cyclonedds");
    bool seen = false;
    for (const auto& st_sample : r.statuses) {
      if (st_sample.source == s.name + "@" + s.host) {
        seen = true;
        EXPECT_EQ(st_sample.msg.vendor.str(), want) << s.name;
        EXPECT_EQ(st_sample.msg.identity_not_after_ns != 0, secured) << s.name;
      }
    }
    EXPECT_TRUE(seen) << "no ServiceStatus of " << s.name << " recorded";
  }

  // The setpoint: 0.8 m/s lateral from the scenario's step; the vehicle
  // follows it once the planner's ramp and the drives' lag are over.
  ASSERT_FALSE(r.setpoints.empty());
  ASSERT_FALSE(r.truth.empty());
  std::int64_t first = 0, last = 0;
  for (const auto& s : r.setpoints) {
    if (s.msg.vy_mps >= 0.799) {
      if (first == 0) first = s.stamp_ns;
      last = s.stamp_ns;
    }
  }
  ASSERT_NE(first, 0) << "the setpoint never reached 0.8 m/s";
  const std::int64_t from_ns = first + 2'000'000'000;
  ASSERT_GT(last, from_ns + 3'000'000'000LL) << "the steady part is too short";
  int n = 0, close = 0;
  double sum_err = 0;
  for (const auto& t : r.truth) {
    if (t.stamp_ns < from_ns || t.stamp_ns > last) continue;
    ++n;
    const double err = std::abs(t.msg.vy_mps - 0.8);
    sum_err += err;
    if (err < 0.04) ++close;
  }
  ASSERT_GT(n, 200) << "too few true-pose samples in the steady part";
  RecordProperty("steady_mean_abs_error_mps", std::to_string(sum_err / n));
  EXPECT_GE(close, n * 95 / 100) << close << " of " << n << " samples within 0.04 m/s of the setpoint";
  EXPECT_LT(sum_err / n, 0.02);
}

INSTANTIATE_TEST_SUITE_P(Deployments, ThreeHostsScenario,
                         ::testing::Values("deploy/three_hosts.yaml", "deploy/three_hosts_mixed_dds.yaml",
                                           "deploy/three_hosts.yaml+security"),
                         [](const auto& info) {
                           const std::string p = info.param;
                           return p.find("mixed") != std::string::npos ? "HalfFastDdsHalfCyclone"
                                  : p.ends_with("+security")           ? "CycloneDdsSecured"
                                                                       : "CycloneDds";
                         });

// A remote-controlled operator on the planning computer (netns_operator).
class Operator {
 public:
  Operator(const testing::VehicleNetwork& net, const std::string& fifo, std::map<std::string, std::string> env)
      : fifo_(fifo) {
    if (mkfifo(fifo.c_str(), 0600) != 0) throw std::runtime_error("mkfifo " + fifo);
    process_ = std::make_unique<Process>(net.in("planning", {testing::test_bin("netns_operator"), fifo}), env);
  }
  void command(const std::string& line) {
    std::ofstream(fifo_) << line << "\n";
    EXPECT_TRUE(process_->wait_for_output("applied " + line, 5s)) << process_->output();
  }
  Process& process() { return *process_; }
  std::unique_ptr<Process> process_;

 private:
  std::string fifo_;
};

TEST_F(ThreeHosts, LinkCutStopsTheVehicleAndOnlyAResetResumesAKilledServiceRestarts) {
  ASSERT_NO_FATAL_FAILURE(build("deploy/three_hosts.yaml"));
  launch("controller");
  launch("logging", {"--arg-for", "recorder=-o", "--arg-for", "recorder=" + dir_.path() + "/run.mcap"});
  launch("planning", {"--skip", "teleop"});  // the operator below drives instead
  ASSERT_NO_FATAL_FAILURE(wait_all_ready());

  // What the vehicle does, recorded beside it on the controller: the other
  // hosts cannot see it while the link is cut.
  const std::string probe_file = dir_.path() + "/controller.mcap";
  helpers_["probe"] = std::make_unique<Process>(
      net_->in("controller", {testing::bin("logger"), "record", "--name", "probe", "--quiet", "-o", probe_file,
                              "--topics", "sim/true_pose,chassis/estop,chassis/diagnostics"}),
      env_on("controller"));
  ASSERT_TRUE(helpers_["probe"]->wait_for_output("probe ready", 20s)) << helpers_["probe"]->output();
  Operator op(*net_, dir_.path() + "/operator.fifo", env_on("planning"));
  ASSERT_TRUE(op.process().wait_for_output("operator ready", 20s)) << op.process().output();

  // The operator's reset first: the controller came up latched.
  op.command("release");
  op.command("reset");
  std::this_thread::sleep_for(1s);
  // Driving at 0.8 m/s.
  op.command("drive 0.8 0 0");
  std::this_thread::sleep_for(6s);

  // The controller's cable is pulled.
  const std::int64_t cut_ns = clock::wall_ns();
  net_->link_down("controller");
  std::this_thread::sleep_for(1500ms);
  // Both sides at once: each sees the other gone; the controller its latched stop.
  StatusRun far, near;
  std::thread t([&] { far = status("planning", {"--skip", "teleop"}); });
  near = status("controller", {"--skip", "teleop"});
  t.join();
  EXPECT_EQ(far.rc, 1) << far.out;
  EXPECT_TRUE(std::regex_search(far.out, std::regex(R"(controller/fuzzy_pid: not heard)"))) << far.out;
  EXPECT_TRUE(std::regex_search(far.out, std::regex(R"(planner\s+up)"))) << far.out;
  EXPECT_EQ(near.rc, 1) << near.out;
  EXPECT_TRUE(std::regex_search(near.out, std::regex(R"(e-stop: ENGAGED by fuzzy_pid@controller: wheel targets lost)")))
      << near.out;
  EXPECT_TRUE(std::regex_search(near.out, std::regex(R"(planning/planner: not heard)"))) << near.out;
  EXPECT_TRUE(std::regex_search(near.out, std::regex(R"(fuzzy_pid\s+up)"))) << near.out;

  // The link back, the operator still pushing: the vehicle must stay.
  const std::int64_t restored_ns = clock::wall_ns();
  net_->link_up("controller");
  std::this_thread::sleep_for(4s);
  const auto back = status("planning", {"--skip", "teleop"});
  EXPECT_TRUE(std::regex_search(back.out, std::regex(R"(e-stop: ENGAGED by fuzzy_pid@controller)"))) << back.out;
  EXPECT_TRUE(std::regex_search(back.out, std::regex(R"(fuzzy_pid\s+up)"))) << back.out;

  // The explicit reset: controls let go, reset pressed, then drive again.
  op.command("release");
  std::this_thread::sleep_for(500ms);
  const std::int64_t reset_ns = clock::wall_ns();
  op.command("reset");
  std::this_thread::sleep_for(1s);
  op.command("drive 0.5 0 0");
  std::this_thread::sleep_for(5s);
  op.command("release");
  std::this_thread::sleep_for(3s);

  // A killed service is restarted per its policy (on-failure) and shows so.
  auto& controller = *launchers_["controller"];
  const std::smatch pid = [&] {
    std::smatch m;
    static std::string out;
    out = controller.output();
    std::regex_search(out, m, std::regex(R"(started distributor \(pid (\d+)\))"));
    return m;
  }();
  ASSERT_EQ(pid.size(), 2u) << controller.output();
  kill(std::stoi(pid[1].str()), SIGKILL);
  ASSERT_TRUE(controller.wait_for_output("restarting distributor in 500 ms (restart 1 of 3)", 10s)) << controller.output();
  const auto restart_deadline = std::chrono::steady_clock::now() + 20s;
  const std::regex started(R"(started distributor)");
  while (std::chrono::steady_clock::now() < restart_deadline) {
    const auto out = controller.output();
    if (std::distance(std::sregex_iterator(out.begin(), out.end(), started), std::sregex_iterator()) >= 2) break;
    std::this_thread::sleep_for(100ms);
  }
  std::this_thread::sleep_for(2s);
  const auto after = status("logging", {"--skip", "teleop"});
  EXPECT_EQ(after.rc, 0) << after.out;
  EXPECT_TRUE(std::regex_search(after.out, std::regex(R"(distributor\s+up\s+up\s+\d+\s+\S+\s+1\s)"))) << after.out;
  EXPECT_TRUE(std::regex_search(after.out, std::regex(R"(e-stop: released)"))) << after.out;
  stop_all();

  // Judged on the simulator's true pose, recorded on the controller.
  const auto r = read_recording(probe_file);
  ASSERT_GT(r.truth.size(), 1000u);
  auto speed_at = [&](std::int64_t t) {
    for (const auto& s : r.truth) {
      if (s.stamp_ns >= t) return speed(s.msg);
    }
    return -1.0;
  };
  const double v_cut = speed_at(cut_ns);
  ASSERT_GT(v_cut, 0.7) << "not driving when the link was cut";
  std::int64_t rest_ns = 0;
  for (const auto& s : r.truth) {
    if (s.stamp_ns > cut_ns && speed(s.msg) < 0.01) {
      rest_ns = s.stamp_ns;
      break;
    }
  }
  ASSERT_NE(rest_ns, 0) << "the vehicle never stopped after the cut";
  const double stop_s = static_cast<double>(rest_ns - cut_ns) * 1e-9;
  const double bound_s = kTargetsTimeoutS + v_cut / (kStaleDecelRadps2 * kWheelRadiusM) + kDriveLagS;
  RecordProperty("stop_after_cut_s", std::to_string(stop_s));
  RecordProperty("stop_bound_s", std::to_string(bound_s));
  EXPECT_LE(stop_s, bound_s) << "stopped " << stop_s << " s after the cut, at " << v_cut << " m/s";
  // At rest from then until the reset, through the link's return.
  double moved = 0;
  for (const auto& s : r.truth) {
    if (s.stamp_ns > rest_ns && s.stamp_ns < reset_ns) moved = std::max(moved, speed(s.msg));
  }
  EXPECT_LT(moved, 0.02) << "moved between the stop and the reset (link back at +"
                         << static_cast<double>(restored_ns - cut_ns) * 1e-9 << " s)";
  // Moving again after the reset, as the operator asks.
  EXPECT_GT(speed_at(reset_ns + 5'000'000'000LL), 0.4) << "did not resume after the reset";
  // The controller's latched e-stop: engaged after the cut, released by the reset.
  bool engaged = false, released = false;
  for (const auto& e : r.estops) {
    if (e.source != "fuzzy_pid@controller") continue;
    if (e.msg.engaged && e.stamp_ns > cut_ns && e.stamp_ns < restored_ns) engaged = true;
    if (!e.msg.engaged && e.stamp_ns > reset_ns) released = true;
  }
  EXPECT_TRUE(engaged) << "fuzzy_pid's e-stop was not engaged during the outage";
  EXPECT_TRUE(released) << "fuzzy_pid's e-stop was not released by the reset";
}

}  // namespace
}  // namespace chassis
