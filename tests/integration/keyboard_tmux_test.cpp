// The keyboard teleop used as a person would: teleop runs in a real terminal
// (a tmux pane), the test types into it with tmux send-keys — a held key as
// the terminal's autorepeat delivers it — and reads what comes out on DDS:
// teleop's OperatorInput and the planner's BodySetpoint and e-stop.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdlib>

#include "chassis/service/service.hpp"
#include "chassis/testing/process.hpp"
#include "operator_bus.hpp"

namespace chassis {
namespace {

using namespace std::chrono_literals;
using testing::Clock;
using testing::OperatorBus;
using testing::Process;

bool have_tmux() { return std::system("command -v tmux >/dev/null 2>&1") == 0; }

// One tmux server of our own (its own socket), one session, one pane.
class Tmux {
 public:
  Tmux() : socket_("chassis-test-" + std::to_string(getpid()) + "-" + std::to_string(counter_++)) {}
  ~Tmux() { run({"kill-server"}); }
  Tmux(const Tmux&) = delete;
  Tmux& operator=(const Tmux&) = delete;

  int run(std::vector<std::string> args, std::string* out = nullptr) {
    std::vector<std::string> argv{tmux_path(), "-L", socket_, "-f", "/dev/null"};
    argv.insert(argv.end(), args.begin(), args.end());
    Process p(argv);
    const int rc = p.wait(10s);
    if (out != nullptr) *out = p.output();
    return rc;
  }
  // Runs `command` (a shell command line) in a new detached session.
  bool start(const std::string& command) {
    return run({"new-session", "-d", "-s", "op", "-x", "160", "-y", "40", command}) == 0;
  }
  void keys(const std::string& k) { run({"send-keys", "-t", "op", k}); }
  std::string screen() {
    std::string out;
    run({"capture-pane", "-p", "-t", "op"}, &out);
    return out;
  }
  // A held key: one press, the autorepeat delay, then repeats at 30 Hz.
  void hold(const std::string& k, std::chrono::milliseconds for_how_long) {
    const auto end = Clock::now() + for_how_long;
    keys(k);
    std::this_thread::sleep_for(400ms);
    while (Clock::now() < end) {
      keys(k);
      std::this_thread::sleep_for(33ms);
    }
  }

 private:
  static std::string tmux_path() {
    for (const char* p : {"/usr/bin/tmux", "/usr/local/bin/tmux", "/bin/tmux"}) {
      if (access(p, X_OK) == 0) return p;
    }
    return "tmux";
  }
  static inline std::atomic<int> counter_{0};
  std::string socket_;
};

template <class T, class Pred>
std::optional<testing::Received<T>> last_matching(const std::vector<testing::Received<T>>& v, Pred pred) {
  for (auto it = v.rbegin(); it != v.rend(); ++it) {
    if (pred(it->msg)) return *it;
  }
  return std::nullopt;
}

TEST(KeyboardTeleop, DrivenFromARealTerminal) {
  if (!have_tmux()) GTEST_SKIP() << "tmux is not installed (tools/setup-debian.sh installs it)";
  const auto iso = testing::isolate_dds();
  Process planner({testing::bin("planner"), "--config", testing::source_path("deploy/config/planner.yaml")}, iso.env());
  ASSERT_TRUE(planner.wait_for_output("planner ready", 20s)) << planner.output();
  OperatorBus bus(iso);

  Tmux tmux;
  const std::string cmd = "env CHASSIS_DDS_DOMAIN=" + std::to_string(iso.domain) + " CHASSIS_DDS_PARTITION=" +
                          iso.partition + " " + testing::bin("teleop") + " --config " +
                          testing::source_path("deploy/config/teleop-keyboard.yaml") +
                          "; echo \"teleop exited $?\"; sleep 60";
  ASSERT_TRUE(tmux.start(cmd));
  ASSERT_TRUE(OperatorBus::until([&] { return tmux.screen().find("keys:") != std::string::npos; }, 20s))
      << tmux.screen();
  ASSERT_TRUE(OperatorBus::until([&] { return !bus.inputs().empty(); }, 20s)) << tmux.screen();
  {
    const auto in = bus.inputs().back().msg;
    EXPECT_EQ(in.input, msg::InputSource::Keyboard);
    EXPECT_FALSE(in.deadman) << "nothing pressed: no deadman";
    EXPECT_EQ(in.stick_x, 0.0);
    EXPECT_EQ(in.mode, msg::DriveMode::Omni);
  }

  // Hold w: forward at 0.6 of the stick, the planner's normal scale 0.5 m/s.
  tmux.hold("w", 2500ms);
  const auto released = Clock::now();
  {
    const auto in = bus.inputs().back().msg;
    EXPECT_DOUBLE_EQ(in.stick_x, 0.6) << tmux.screen();
    EXPECT_TRUE(in.deadman);
    const auto sp = bus.setpoints().back().msg;
    EXPECT_NEAR(sp.vx_mps, 0.3, 1e-9) << "the planner's vx after 2.5 s of w";
    EXPECT_TRUE(sp.enable);
  }
  EXPECT_NE(tmux.screen().find("deadman on"), std::string::npos) << tmux.screen();
  // Let go: the key stops repeating; within repeat_hold_ms (150 ms) the deadman goes.
  ASSERT_TRUE(OperatorBus::until([&] { return !bus.inputs().back().msg.deadman; }, 2s));
  const auto gone = last_matching(bus.inputs(), [](const msg::OperatorInput& m) { return m.deadman; });
  ASSERT_TRUE(gone.has_value());
  EXPECT_LT(testing::seconds(gone->at - released), 0.15 + 0.1) << "the last deadman sample after letting go";
  ASSERT_TRUE(OperatorBus::until([&] { return bus.setpoints().back().msg.vx_mps == 0.0; }, 3s));
  EXPECT_TRUE(OperatorBus::until([&] { return tmux.screen().find("deadman off") != std::string::npos; }, 2s))
      << tmux.screen();

  // 4 then hold q: rotate in place, counter-clockwise.
  tmux.keys("4");
  tmux.hold("q", 2000ms);
  {
    const auto in = bus.inputs().back().msg;
    EXPECT_EQ(in.mode, msg::DriveMode::Rotate);
    EXPECT_DOUBLE_EQ(in.stick_yaw, 0.6);
    const auto sp = bus.setpoints().back().msg;
    EXPECT_EQ(sp.mode, msg::DriveMode::Rotate);
    EXPECT_NEAR(sp.wz_radps, 0.6 * 0.3, 1e-9);
    EXPECT_EQ(sp.vx_mps, 0.0);
  }
  EXPECT_NE(tmux.screen().find("MODE_ROTATE"), std::string::npos) << tmux.screen();
  std::this_thread::sleep_for(1500ms);  // stopped again

  // x: e-stop, latched by the planner; r: reset.
  tmux.keys("x");
  const std::string me = "planner@" + service::host_name();
  auto estop_state = [&]() -> std::optional<bool> {
    const auto e = last_matching(bus.estops(), [&](const msg::EStop& m) { return m.header.source == me; });
    if (!e) return std::nullopt;
    return e->msg.engaged;
  };
  ASSERT_TRUE(OperatorBus::until([&] { return estop_state() == true; }, 3s)) << bus.diagnostic_keys();
  EXPECT_FALSE(bus.setpoints().back().msg.enable);
  std::this_thread::sleep_for(300ms);
  tmux.keys("r");
  ASSERT_TRUE(OperatorBus::until([&] { return estop_state() == false; }, 3s)) << bus.diagnostic_keys();
  // After the release the planner moves only once it has seen the controls at
  // rest (services/planner/README.md); a person's next key comes well after
  // that, but keys sent within the planner's next step raced it under load
  // (a CI run: "moving again after the reset" failed with vx 0).
  std::this_thread::sleep_for(300ms);

  // 1 then the Up arrow: omni again, forward.
  tmux.keys("1");
  tmux.hold("Up", 1500ms);
  {
    const auto in = bus.inputs().back().msg;
    EXPECT_EQ(in.mode, msg::DriveMode::Omni);
    EXPECT_DOUBLE_EQ(in.stick_x, 0.6) << "the arrow's escape sequence was decoded";
    EXPECT_GT(bus.setpoints().back().msg.vx_mps, 0.1) << "moving again after the reset";
  }
  // Shift+w (turbo), then space: everything let go at once, not after the hold.
  tmux.hold("W", 1000ms);
  EXPECT_TRUE(bus.inputs().back().msg.turbo);
  tmux.keys("Space");
  const auto space = Clock::now();
  ASSERT_TRUE(OperatorBus::until([&] { return !bus.inputs().back().msg.deadman; }, 2s));
  const auto last_deadman = last_matching(bus.inputs(), [](const msg::OperatorInput& m) { return m.deadman; });
  EXPECT_LT(testing::seconds(last_deadman->at - space), 0.1);

  // Ctrl-C: teleop stops cleanly; the planner's timeout then stops the vehicle.
  tmux.keys("C-c");
  ASSERT_TRUE(OperatorBus::until([&] { return tmux.screen().find("teleop exited 0") != std::string::npos; }, 5s))
      << tmux.screen();
  EXPECT_TRUE(OperatorBus::until([&] { return bus.has_diagnostic("operator_input.timeout"); }, 3s));
  EXPECT_EQ(planner.stop(), 0) << planner.output();
}

}  // namespace
}  // namespace chassis
