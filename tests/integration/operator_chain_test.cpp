// teleop and the planner as processes over DDS: a silent or failed operator
// stops the vehicle at the deceleration limit (docs/architecture.md §5), a scenario drives
// a path with odometry feedback, and a recorded game controller goes through
// the whole operator path (e-stop included).
//
// The vehicle is not here yet: the tests assert on the planner's
// BodySetpoint, and for paths the test integrates that setpoint itself
// (an ideal vehicle) and publishes it as odometry.
#include <gtest/gtest.h>
#include <signal.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <numbers>
#include <sstream>

#include "chassis/core/exit_code.hpp"
#include "chassis/kinematics/pose.hpp"
#include "chassis/service/service.hpp"
#include "chassis/testing/process.hpp"
#include "operator_bus.hpp"

namespace chassis {
namespace {

using namespace std::chrono_literals;
using testing::Clock;
using testing::OperatorBus;
using testing::Process;
using testing::seconds;

// The shipped planner configuration's numbers the assertions use.
constexpr double kTimeoutS = 0.250;     // input.timeout_ms
constexpr double kDecelX = 1.0;         // limits.vx.decel_mps2
constexpr double kPeriodS = 0.020;      // rate_hz 50
// Scheduling and DDS latency on a loaded 2-core machine, on top of one period.
constexpr double kSlackS = 0.15;

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The shipped planner.yaml, to be changed and written elsewhere: its
// relative paths (the vehicle file, the scenario paths) made absolute.
std::string planner_text_elsewhere() {
  auto text = read_file(testing::source_path("deploy/config/planner.yaml"));
  const std::string vehicle = "vehicle: ../vehicles/table1.yaml";
  text.replace(text.find(vehicle), vehicle.size(), "vehicle: " + testing::source_path("deploy/vehicles/table1.yaml"));
  const std::string paths = "file: ../scenarios/paths.yaml";
  text.replace(text.find(paths), paths.size(), "file: " + testing::source_path("deploy/scenarios/paths.yaml"));
  return text;
}

std::unique_ptr<Process> start_planner(const testing::DdsIsolation& iso, const std::string& config = "") {
  auto p = std::make_unique<Process>(
      std::vector<std::string>{testing::bin("planner"), "--config",
                               config.empty() ? testing::source_path("deploy/config/planner.yaml") : config},
      iso.env());
  EXPECT_TRUE(p->wait_for_output("planner ready", 20s)) << p->output();
  return p;
}

std::string teleop_scenario_config(const testing::TempDir& dir, std::string_view scenario) {
  const auto file = dir.write("scenario.yaml", scenario);
  return dir.write("teleop.yaml", "source: scenario\nrate_hz: 50\nscenario:\n  file: " + file +
                                      "\n  at_end: hold\n  wait_for_reader: true\n");
}

// Where a controlled stop starts and ends, from the setpoints after `from`.
struct Stop {
  double hold_s = -1;      // from `from` to the first setpoint below the cruise speed
  double stop_s = -1;      // from `from` to the first zero setpoint
  double decel_mps2 = 0;   // mean slope of the ramp, by the planner's own stamps
  bool monotone = true;    // never rising, never holding, between the two
  bool enabled_while_moving = true;
  std::string trace;
};

Stop analyse_stop(const std::vector<testing::Received<msg::BodySetpoint>>& sps, Clock::time_point from, double cruise) {
  Stop r;
  const testing::Received<msg::BodySetpoint>* first = nullptr;
  const testing::Received<msg::BodySetpoint>* last_moving = nullptr;
  double prev = cruise;
  for (const auto& s : sps) {
    if (s.at < from) continue;
    const double v = s.msg.vx_mps;
    if (r.trace.size() < 4000) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "  +%.3f s vx %.4f enable %d\n", seconds(s.at - from), v, s.msg.enable);
      r.trace += buf;
    }
    if (first == nullptr) {
      if (v < cruise - 1e-9) {
        first = &s;
        r.hold_s = seconds(s.at - from);
      } else {
        continue;
      }
    }
    if (v > 0) {
      if (!(v < prev)) r.monotone = false;
      if (!s.msg.enable) r.enabled_while_moving = false;
      last_moving = &s;
    } else {
      r.stop_s = seconds(s.at - from);
      break;
    }
    prev = v;
  }
  if (first != nullptr && last_moving != nullptr && last_moving != first) {
    const double dv = first->msg.vx_mps - last_moving->msg.vx_mps;
    const double dt = static_cast<double>(last_moving->msg.header.stamp_ns - first->msg.header.stamp_ns) * 1e-9;
    r.decel_mps2 = dv / dt;
  }
  return r;
}

bool cruising(const OperatorBus& bus, double v, std::chrono::milliseconds for_at_least) {
  const auto sps = bus.setpoints();
  if (sps.empty()) return false;
  const auto since = sps.back().at - for_at_least;
  if (sps.front().at > since) return false;
  for (auto it = sps.rbegin(); it != sps.rend() && it->at >= since; ++it) {
    if (std::abs(it->msg.vx_mps - v) > 1e-9 || !it->msg.enable) return false;
  }
  return true;
}

// ---- configuration errors --------------------------------------------------

TEST(OperatorServices, ConfigurationErrorsNameFileLineAndKey) {
  testing::TempDir dir;
  auto planner_text = planner_text_elsewhere();
  planner_text.replace(planner_text.find("timeout_ms: 250"), 15, "timeout_msec: 250");
  const auto planner_cfg = dir.write("planner.yaml", planner_text);
  Process planner({testing::bin("planner"), "--config", planner_cfg}, testing::isolate_dds().env());
  EXPECT_EQ(planner.wait(20s), exit_code::kConfig) << planner.output();
  EXPECT_NE(planner.output().find(planner_cfg + ":7: input.timeout_msec: unknown key (did you mean 'timeout_ms'?)"),
            std::string::npos) << planner.output();

  const auto scenario = dir.write("s.yaml", "steps:\n  - {at_s: 0, mode: omni, vx_mps: \"1 +\"}\nend_s: 5\n");
  const auto teleop_cfg = dir.write("teleop.yaml", "source: scenario\nscenario: {file: " + scenario + "}\n");
  Process teleop({testing::bin("teleop"), "--config", teleop_cfg}, testing::isolate_dds().env());
  EXPECT_EQ(teleop.wait(20s), exit_code::kConfig) << teleop.output();
  EXPECT_NE(teleop.output().find(scenario + ":2: steps[0].vx_mps: expression '1 +': expression ends too early"),
            std::string::npos) << teleop.output();

  const auto wrong = dir.write("t2.yaml", "source: joystick\nkeyboard: {stick: 0.5}\n");
  Process t2({testing::bin("teleop"), "--config", wrong}, testing::isolate_dds().env());
  EXPECT_EQ(t2.wait(20s), exit_code::kConfig) << t2.output();
  EXPECT_NE(t2.output().find("source: joystick needs a `joystick:` section"), std::string::npos) << t2.output();
}

TEST(OperatorServices, KeyboardWithoutATerminalSaysSo) {
  testing::TempDir dir;
  Process t({testing::bin("teleop"), "--config", testing::source_path("deploy/config/teleop-keyboard.yaml")},
            testing::isolate_dds().env());
  EXPECT_EQ(t.wait(20s), exit_code::kUnavailable) << t.output();
  EXPECT_NE(t.output().find("needs a terminal on stdin"), std::string::npos) << t.output();
}

// ---- silence and failure ----------------------------------------------------

class KillTeleop : public ::testing::TestWithParam<const char*> {};

// Killing teleop (SIGKILL) mid-motion: the planner keeps the command for at
// most its timeout, then ramps to zero at the deceleration limit, within
// timeout + v / a_decel. With teleop on either DDS vendor (the planner is on
// the default one).
TEST_P(KillTeleop, MidMotionStopsWithinTheTimeoutPlusTheBrakingTime) {
  const auto iso = testing::isolate_dds();
  testing::TempDir dir;
  auto planner = start_planner(iso);
  OperatorBus bus(iso);
  const auto cfg = teleop_scenario_config(dir, "steps:\n  - {at_s: 0, mode: omni, vx_mps: 1.0}\nend_s: 600\n");
  auto env = iso.env();
  env["CHASSIS_DDS"] = GetParam();
  Process teleop({testing::bin("teleop"), "--config", cfg}, env);
  ASSERT_TRUE(teleop.wait_for_output("teleop ready", 20s)) << teleop.output();
  ASSERT_TRUE(OperatorBus::until([&] { return cruising(bus, 1.0, 500ms); }, 20s))
      << "never reached 1 m/s\n" << planner->output() << teleop.output();

  const auto kill_at = Clock::now();
  teleop.signal(SIGKILL);
  EXPECT_EQ(teleop.wait(5s), 128 + SIGKILL);
  ASSERT_TRUE(OperatorBus::until(
      [&] {
        const auto sps = bus.setpoints();
        return !sps.empty() && sps.back().at > kill_at && sps.back().msg.vx_mps == 0 && !sps.back().msg.enable;
      },
      10s))
      << "the vehicle was never stopped\n" << planner->output();
  const auto stop = analyse_stop(bus.setpoints(), kill_at, 1.0);
  std::printf("teleop (%s) killed at 1 m/s: command held %.3f s, zero after %.3f s (bound %.3f s), ramp %.3f m/s^2\n",
              GetParam(), stop.hold_s, stop.stop_s, kTimeoutS + 1.0 / kDecelX, stop.decel_mps2);
  // The last input arrived at most one teleop period before the kill.
  EXPECT_GE(stop.hold_s, kTimeoutS - 2 * kPeriodS) << stop.trace;
  EXPECT_LE(stop.hold_s, kTimeoutS + kPeriodS + kSlackS) << stop.trace;
  EXPECT_LE(stop.stop_s, kTimeoutS + 1.0 / kDecelX + kPeriodS + kSlackS) << stop.trace;
  EXPECT_NEAR(stop.decel_mps2, kDecelX, 0.1 * kDecelX) << stop.trace;
  EXPECT_TRUE(stop.monotone) << "held or rose during the stop\n" << stop.trace;
  EXPECT_TRUE(stop.enabled_while_moving) << stop.trace;
  EXPECT_TRUE(OperatorBus::until([&] { return bus.has_diagnostic("operator_input.timeout"); }, 5s))
      << bus.diagnostic_keys();
  // The planner keeps publishing: stopped, not silent.
  const auto n = bus.setpoints().size();
  std::this_thread::sleep_for(200ms);
  EXPECT_GE(bus.setpoints().size(), n + 5);
  EXPECT_EQ(planner->stop(), 0) << planner->output();
  if (std::string_view(GetParam()) == "fastdds") testing::clean_fastdds_shm();
}

INSTANTIATE_TEST_SUITE_P(Vendors, KillTeleop, ::testing::Values("cyclonedds", "fastdds"));

TEST(OperatorServices, ReleasingTheDeadmanStopsAtTheDecelerationLimit) {
  const auto iso = testing::isolate_dds();
  testing::TempDir dir;
  auto planner = start_planner(iso);
  OperatorBus bus(iso);
  const auto cfg = teleop_scenario_config(dir,
                                          "steps:\n"
                                          "  - {at_s: 0, mode: omni, vx_mps: 1.0}\n"
                                          "  - {at_s: 5, mode: omni, vx_mps: 1.0, deadman: false}\n"
                                          "end_s: 600\n");
  Process teleop({testing::bin("teleop"), "--config", cfg}, iso.env());
  ASSERT_TRUE(OperatorBus::until(
      [&] {
        for (const auto& in : bus.inputs()) {
          if (!in.msg.deadman) return true;
        }
        return false;
      },
      30s))
      << teleop.output();
  Clock::time_point released{};
  for (const auto& in : bus.inputs()) {
    if (!in.msg.deadman) {
      released = in.at;
      break;
    }
  }
  // The planner was cruising when the deadman went.
  bool cruise = false;
  for (const auto& s : bus.setpoints()) {
    if (s.at < released && s.at > released - 500ms) cruise = s.msg.vx_mps == 1.0;
  }
  ASSERT_TRUE(cruise) << planner->output();
  ASSERT_TRUE(OperatorBus::until(
      [&] {
        const auto sps = bus.setpoints();
        return !sps.empty() && sps.back().msg.vx_mps == 0 && !sps.back().msg.enable;
      },
      10s));
  const auto stop = analyse_stop(bus.setpoints(), released, 1.0);
  std::printf("deadman released at 1 m/s: first lower setpoint after %.3f s, zero after %.3f s (bound %.3f s), ramp %.3f m/s^2\n",
              stop.hold_s, stop.stop_s, 1.0 / kDecelX, stop.decel_mps2);
  EXPECT_LE(stop.hold_s, kPeriodS + kSlackS) << "the deadman acts at once, without the timeout\n" << stop.trace;
  EXPECT_LE(stop.stop_s, 1.0 / kDecelX + kPeriodS + kSlackS) << stop.trace;
  EXPECT_NEAR(stop.decel_mps2, kDecelX, 0.1 * kDecelX) << stop.trace;
  EXPECT_TRUE(stop.monotone) << stop.trace;
  EXPECT_TRUE(teleop.running()) << "teleop is alive and still publishing: this stop is the deadman's";
  EXPECT_TRUE(OperatorBus::until([&] { return bus.has_diagnostic("operator_input.deadman"); }, 5s))
      << bus.diagnostic_keys();
  EXPECT_FALSE(bus.has_diagnostic("operator_input.timeout"));
  EXPECT_EQ(teleop.stop(), 0) << teleop.output();
  EXPECT_EQ(planner->stop(), 0) << planner->output();
}

// ---- a path, closed through odometry ------------------------------------------

TEST(OperatorServices, AScenarioDrivesAPathWithOdometryFeedback) {
  const auto iso = testing::isolate_dds();
  testing::TempDir dir;
  const auto paths = dir.write("paths.yaml",
                               "paths:\n"
                               "  ell:\n"
                               "    speed_mps: 0.5\n"
                               "    heading: tangent\n"
                               "    segments:\n"
                               "      - waypoints: {points_m: [[2, 0], [2, 2]], corner_radius_m: 0.5}\n");
  auto planner_text = planner_text_elsewhere();
  const std::string shipped = "file: " + testing::source_path("deploy/scenarios/paths.yaml");
  planner_text.replace(planner_text.find(shipped), shipped.size(), "file: " + paths);
  auto planner = start_planner(iso, dir.write("planner.yaml", planner_text));
  OperatorBus bus(iso);

  // The vehicle: integrates the newest setpoint at 100 Hz and reports it as
  // odometry, with the heading offset so the path is placed where it starts.
  std::atomic<bool> done{false};
  kinematics::Pose2d pose{1.0, -3.0, 0.5};
  std::mutex pose_mutex;
  std::thread vehicle([&] {
    auto odom = topics::writer(bus.participant(), topics::odometry);
    auto next = Clock::now();
    while (!done) {
      next += 10ms;
      std::this_thread::sleep_until(next);
      const auto sps = bus.setpoints();
      msg::Odometry o{};
      {
        std::lock_guard l(pose_mutex);
        if (!sps.empty() && sps.back().msg.enable) {
          const auto& s = sps.back().msg;
          pose = kinematics::integrate_pose(pose, {s.vx_mps, s.vy_mps, s.wz_radps}, 0.01);
        }
        o.x_m = pose.x_m;
        o.y_m = pose.y_m;
        o.yaw_rad = pose.yaw_rad;
      }
      odom.write(o);
    }
  });
  const auto cfg = teleop_scenario_config(dir, "steps:\n  - {at_s: 0, mode: path, path: ell}\nend_s: 600\n");
  Process teleop({testing::bin("teleop"), "--config", cfg}, iso.env());
  // Path frame: origin (1, -3), x axis at 0.5 rad. Track the largest distance
  // from the path while following it.
  const double c = std::cos(0.5), s = std::sin(0.5);
  double worst = 0;
  const bool complete = OperatorBus::until(
      [&] {
        std::lock_guard l(pose_mutex);
        const double px = c * (pose.x_m - 1.0) + s * (pose.y_m + 3.0);
        const double py = -s * (pose.x_m - 1.0) + c * (pose.y_m + 3.0);
        if (px < 1.5) worst = std::max(worst, std::abs(py));         // first leg
        if (py > 0.5) worst = std::max(worst, std::abs(px - 2.0));   // second leg
        return bus.has_diagnostic("path.complete");
      },
      40s);
  std::this_thread::sleep_for(1500ms);  // the comfortable stop after the end
  done = true;
  vehicle.join();
  ASSERT_TRUE(complete) << bus.diagnostic_keys() << planner->output();
  EXPECT_TRUE(bus.has_diagnostic("path.started"));
  const double end_x = 1.0 + c * 2.0 - s * 2.0, end_y = -3.0 + s * 2.0 + c * 2.0;
  EXPECT_NEAR(pose.x_m, end_x, 0.1);
  EXPECT_NEAR(pose.y_m, end_y, 0.1);
  EXPECT_NEAR(pose.yaw_rad, 0.5 + std::numbers::pi / 2, 0.05) << "heading on the tangent of the second leg";
  std::printf("path 'ell' through odometry: largest distance from the path %.4f m, end (%.3f, %.3f) for (%.3f, %.3f)\n",
              worst, pose.x_m, pose.y_m, end_x, end_y);
  EXPECT_LT(worst, 0.05) << "largest distance from the path";
  const auto sps = bus.setpoints();
  ASSERT_FALSE(sps.empty());
  EXPECT_FALSE(sps.back().msg.enable) << "stopped at the end";
  EXPECT_EQ(sps.back().msg.mode, msg::DriveMode::Path);
  EXPECT_EQ(teleop.stop(), 0);
  EXPECT_EQ(planner->stop(), 0);
}

// ---- a recorded game controller through the operator path ----------------------

// teleop reads the recorded evdev streams of tests/data/evdev (an Xbox 360
// pad: a drive with an e-stop and a reset, then unplugged, then plugged back
// in with the deadman held and the stick forward) through the shipped
// mapping; the planner acts on it.
TEST(OperatorServices, ARecordedGameControllerDrivesStopsAndReconnects) {
  const auto iso = testing::isolate_dds();
  testing::TempDir dir;
  auto text = read_file(testing::source_path("deploy/config/teleop-joystick.yaml"));
  const auto at = text.find("  device_name:");
  text.replace(at, text.find('\n', at) - at,
               "  replay: {files: [" + testing::source_path("tests/data/evdev/pad-drive.evemu") + ", " +
                   testing::source_path("tests/data/evdev/pad-reconnect.evemu") + "], gap_ms: 1000}");
  auto planner = start_planner(iso);
  OperatorBus bus(iso);
  Process teleop({testing::bin("teleop"), "--config", dir.write("teleop.yaml", text)}, iso.env());
  ASSERT_TRUE(teleop.wait_for_output("teleop ready", 20s)) << teleop.output();
  // Both recordings and the gap: 5.5 + 1 + 2 s, then the planner's timeout.
  auto lost = [&] {
    int n = 0;
    for (const auto& d : bus.diagnostics()) n += d.msg.key == "joystick.lost";
    return n;
  };
  ASSERT_TRUE(OperatorBus::until([&] { return lost() == 2; }, 30s)) << bus.diagnostic_keys() << teleop.output();
  std::this_thread::sleep_for(600ms);  // the planner's timeout after the second loss
  EXPECT_TRUE(bus.has_diagnostic("operator_input.timeout")) << bus.diagnostic_keys();
  const auto inputs = bus.inputs();
  ASSERT_FALSE(inputs.empty());

  // Drive: deadman and full forward; the planner's normal stick scale, 0.5 m/s.
  bool drove = false;
  for (const auto& in : inputs) drove |= in.msg.deadman && in.msg.stick_x > 0.99 && in.msg.input == msg::InputSource::Replay;
  EXPECT_TRUE(drove);
  double top = 0;
  for (const auto& s : bus.setpoints()) top = std::max(top, s.msg.vx_mps);
  // Full forward reads 0.996..1.0 in the recording (stick noise), which the
  // output follows within the jerk limit: noise-sized deviations only.
  EXPECT_NEAR(top, 0.5, 2e-3);

  // B engaged the planner's latched e-stop; START released it.
  std::vector<bool> states;
  for (const auto& e : bus.estops()) {
    if (e.msg.header.source == "planner@" + service::host_name()) states.push_back(e.msg.engaged);
  }
  ASSERT_GE(states.size(), 2u) << bus.diagnostic_keys();
  EXPECT_TRUE(states[0]);
  EXPECT_FALSE(states.back());

  // Unplugged: nothing at all for the gap.
  double longest_gap = 0;
  std::size_t after_gap = 0;
  for (std::size_t i = 1; i < inputs.size(); ++i) {
    const double g = seconds(inputs[i].at - inputs[i - 1].at);
    if (g > longest_gap) {
      longest_gap = g;
      after_gap = i;
    }
  }
  EXPECT_GT(longest_gap, 0.9);
  EXPECT_LT(longest_gap, 1.5);
  // Plugged back in with the deadman held: not the deadman until released once.
  ASSERT_LT(after_gap, inputs.size());
  EXPECT_NEAR(inputs[after_gap].msg.stick_x, 1.0, 0.01);
  EXPECT_FALSE(inputs[after_gap].msg.deadman);
  bool rearmed = false;
  for (std::size_t i = after_gap; i < inputs.size(); ++i) rearmed |= inputs[i].msg.deadman;
  EXPECT_TRUE(rearmed);
  bool moved_again = false;
  for (const auto& s : bus.setpoints()) moved_again |= s.at > inputs[after_gap].at && s.msg.vx_mps > 0.1;
  // Back after the planner's timeout with the stick still forward: the
  // planner waits for neutral sticks first (docs/safety.md), and this
  // recording never lets go of the stick, so it never moves again.
  EXPECT_FALSE(moved_again) << "a pad plugged back in with its stick forward drove without being seen at neutral";
  EXPECT_TRUE(bus.has_diagnostic("operator_input.returned")) << bus.diagnostic_keys();
  EXPECT_EQ(teleop.stop(), 0) << teleop.output();
  EXPECT_EQ(planner->stop(), 0) << planner->output();
}

}  // namespace
}  // namespace chassis
