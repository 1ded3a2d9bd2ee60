// The real processes on a real kernel CAN bus (vcan0): sim in CAN mode as the
// four CiA 402 drives, can_gateway, distributor and fuzzy_pid, with the
// shipped configurations; the test publishes the body setpoint.
//
//   BodySetpoint -> distributor -> WheelTargets -> fuzzy_pid -> MotorCommands
//     -> can_gateway -> RPDOs on vcan0 -> simulated drives -> plant -> TPDOs -> can_gateway
//     -> WheelState -> fuzzy_pid, distributor -> Odometry
//
// The bus-off test plays the controller itself (fixed wheel speeds), so
// that what stops the wheels can only be the gateway.
//
// Needs SocketCAN and vcan0 (tests/vm/can-tests.sh); skips otherwise, unless
// CHASSIS_REQUIRE_CAN=1 (as the VM run sets) makes that a failure.
#include <gtest/gtest.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <mutex>
#include <thread>

#include "chassis/can/socketcan.hpp"
#include "chassis/dds/dds.hpp"
#include "chassis/service/topics.hpp"
#include "chassis/testing/process.hpp"

namespace chassis {
namespace {

using namespace std::chrono_literals;
using testing::Process;
using Clock = std::chrono::steady_clock;

constexpr double kWheelRadius = 0.225;  // Table 1

void require_can() {
  std::string why;
  const bool must = std::getenv("CHASSIS_REQUIRE_CAN") != nullptr;
  if (!can::socketcan_available(&why)) {
    if (must) FAIL() << why;
    GTEST_SKIP() << why << "; tests/vm/can-tests.sh runs this in a VM";
  }
  if (if_nametoindex("vcan0") == 0) {
    if (must) FAIL() << "no vcan0";
    GTEST_SKIP() << "no CAN interface vcan0 (ip link add dev vcan0 type vcan && ip link set vcan0 up)";
  }
}

class CanClosedLoop : public ::testing::Test {
 protected:
  void SetUp() override {
    require_can();
    if (IsSkipped() || HasFailure()) return;
    iso_ = testing::isolate_dds();
    env_ = iso_.env();
    env_["CHASSIS_OPERATORS"] = "can_closed_loop_test";  // this test is the operator console
    sim_ = start("sim", "deploy/sim/sim_can.yaml", "sim ready");
    if (HasFailure()) return;
    // The gateway's start-up needs the drives on the bus: it reports ready
    // once every one is operational and enabled.
    gateway_ = start("can_gateway", "deploy/config/can_gateway_vcan.yaml", "can_gateway ready");
    if (HasFailure()) return;

    dds::ParticipantOptions o;
    o.domain_id = iso_.domain;
    o.partition = iso_.partition;
    o.name = "can_closed_loop_test";
    p_ = std::make_unique<dds::Participant>(o);
    commands_ = topics::writer(*p_, topics::motor_commands);
    setpoints_ = topics::writer(*p_, topics::body_setpoint);
    operator_ = topics::writer(*p_, topics::operator_input);
    states_ = topics::reader(*p_, topics::wheel_state, [this](const msg::WheelState& s, const dds::SampleInfo&) {
      std::lock_guard l(m_);
      state_ = s;
      ++state_count_;
    });
    targets_ = topics::reader(*p_, topics::wheel_targets, [this](const msg::WheelTargets& t, const dds::SampleInfo&) {
      std::lock_guard l(m_);
      target_ = t;
      have_target_ = true;
    });
    odometry_ = topics::reader(*p_, topics::odometry, [this](const msg::Odometry& od, const dds::SampleInfo&) {
      std::lock_guard l(m_);
      odometry_sample_ = od;
    });
    truth_ = topics::reader(*p_, topics::true_pose, [this](const msg::Odometry& od, const dds::SampleInfo&) {
      std::lock_guard l(m_);
      truth_sample_ = od;
    });
    diagnostics_ = topics::reader(*p_, topics::diagnostics, [this](const msg::Diagnostic& d, const dds::SampleInfo&) {
      std::lock_guard l(m_);
      diagnostics_seen_.push_back(d.key.str() + ": " + d.message.str());
    });
    estop_ = topics::reader(*p_, topics::estop, [this](const msg::EStop& e, const dds::SampleInfo&) {
      std::lock_guard l(m_);
      estop_sample_ = e;
      have_estop_ = true;
    });
    ASSERT_TRUE(until([&] {
      std::lock_guard l(m_);
      return state_count_ > 10;
    }, 30s)) << "no WheelState from the gateway\n" << gateway_->output();
  }

  void TearDown() override {
    stop_controller();
    for (auto* proc : {controller_process_.get(), distributor_.get(), gateway_.get(), sim_.get()}) {
      if (proc == nullptr) continue;
      proc->stop();
      // What each process said, when it helps to know why.
      if (HasFailure()) std::printf("---- %s\n%s\n", proc->command().c_str(), proc->output().c_str());
    }
    if (HasFailure()) std::printf("---- diagnostics seen by the test\n%s", diagnostics().c_str());
  }

  std::unique_ptr<Process> start(const std::string& name, const std::string& config, const std::string& ready) {
    return start_with(name, testing::source_path(config), ready);
  }
  std::unique_ptr<Process> start_with(const std::string& name, const std::string& config_path, const std::string& ready) {
    auto proc = std::make_unique<Process>(std::vector<std::string>{testing::bin(name), "--config", config_path}, env_);
    EXPECT_TRUE(proc->wait_for_output(ready, 60s)) << name << " not ready\n" << proc->output();
    return proc;
  }

  template <class P>
  bool until(P pred, std::chrono::milliseconds timeout) {
    const auto end = Clock::now() + timeout;
    while (!pred() && Clock::now() < end) std::this_thread::sleep_for(10ms);
    return pred();
  }

  // The controller: 100 Hz, wheel targets as feed-forward plus a
  // proportional correction on the measured speed (or fixed speeds).
  void start_controller() {
    controller_ = std::thread([this] {
      auto next = Clock::now();
      while (!stop_.load()) {
        next += 10ms;
        msg::MotorCommands c{};
        c.mode = msg::CommandMode::Speed;
        {
          std::lock_guard l(m_);
          c.enable = true;
          for (std::size_t i = 0; i < 4; ++i) {
            const double target = fixed_ ? fixed_speed_ : (have_target_ ? target_.speed_radps[i] : 0.0);
            const double error = target - state_.speed_radps[i];
            c.speed_radps[i] = target == 0.0 ? 0.0 : target + 0.5 * error;
          }
        }
        commands_.write(c);
        std::this_thread::sleep_until(next);
      }
    });
  }
  void stop_controller() {
    stop_ = true;
    if (controller_.joinable()) controller_.join();
  }

  void body(double vx, double vy, double wz) {
    msg::BodySetpoint sp{};
    sp.enable = true;
    sp.mode = msg::DriveMode::Omni;
    sp.vx_mps = vx;
    sp.vy_mps = vy;
    sp.wz_radps = wz;
    setpoints_.write(sp);
  }

  // Holds a body setpoint for `d`, re-publishing it at 20 Hz.
  void hold(double vx, double vy, double wz, std::chrono::milliseconds d) {
    const auto end = Clock::now() + d;
    while (Clock::now() < end) {
      body(vx, vy, wz);
      std::this_thread::sleep_for(50ms);
    }
  }

  msg::WheelState state() {
    std::lock_guard l(m_);
    return state_;
  }
  msg::WheelTargets target() {
    std::lock_guard l(m_);
    return target_;
  }
  bool diagnosed(const std::string& key) {
    std::lock_guard l(m_);
    return std::any_of(diagnostics_seen_.begin(), diagnostics_seen_.end(), [&](const std::string& d) { return d.rfind(key + ":", 0) == 0; });
  }
  std::string diagnostics() {
    std::lock_guard l(m_);
    std::string s;
    for (const auto& d : diagnostics_seen_) s += "  " + d + "\n";
    return s;
  }

  testing::DdsIsolation iso_;
  std::map<std::string, std::string> env_;
  std::unique_ptr<Process> sim_, gateway_, distributor_, controller_process_;
  testing::TempDir dir_;
  std::unique_ptr<dds::Participant> p_;
  dds::Writer<msg::MotorCommands> commands_;
  dds::Writer<msg::BodySetpoint> setpoints_;
  dds::Writer<msg::OperatorInput> operator_;
  dds::Reader<msg::WheelState> states_;
  dds::Reader<msg::WheelTargets> targets_;
  dds::Reader<msg::Odometry> odometry_, truth_;
  dds::Reader<msg::Diagnostic> diagnostics_;
  dds::Reader<msg::EStop> estop_;
  std::mutex m_;
  msg::WheelState state_{};
  std::uint64_t state_count_ = 0;
  msg::WheelTargets target_{};
  bool have_target_ = false;
  msg::Odometry odometry_sample_{}, truth_sample_{};
  msg::EStop estop_sample_{};
  bool have_estop_ = false;
  std::vector<std::string> diagnostics_seen_;
  bool fixed_ = false;
  double fixed_speed_ = 0;
  std::atomic<bool> stop_{false};
  std::thread controller_;
};

// The shipped fuzzy_pid configuration with its input timeouts widened for
// an emulated machine (the VM), where a WheelState can be 100 ms late.
std::string fuzzy_pid_config(const testing::TempDir& dir) {
  std::ifstream in(testing::source_path("deploy/config/fuzzy_pid.yaml"));
  std::stringstream text;
  text << in.rdbuf();
  std::string c = text.str();
  auto replace = [&](const std::string& from, const std::string& to) {
    const auto at = c.find(from);
    if (at != std::string::npos) c.replace(at, from.size(), to);
  };
  const std::string config_dir = testing::source_path("deploy/config/");
  replace("vehicle: ../", "vehicle: " + config_dir + "../");
  replace("wheel: ../", "wheel: " + config_dir + "../");
  replace("  vx: ../", "  vx: " + config_dir + "../");
  replace("  vy: ../", "  vy: " + config_dir + "../");
  replace("  wz: ../", "  wz: " + config_dir + "../");
  replace("wheel_targets_ms: 200", "wheel_targets_ms: 800");
  replace("wheel_state_ms: 100", "wheel_state_ms: 400");
  return dir.write("fuzzy_pid.yaml", c);
}

TEST_F(CanClosedLoop, WheelStateFollowsTheSetpoint) {
  distributor_ = start("distributor", "deploy/config/distributor.yaml", "distributor ready");
  ASSERT_FALSE(HasFailure());
  controller_process_ = start_with("fuzzy_pid", fuzzy_pid_config(dir_), "fuzzy_pid ready");
  ASSERT_FALSE(HasFailure());
  hold(0, 0, 0, 1500ms);  // at rest first: the gateway's restart interlock opens on a zero command
  // fuzzy_pid comes up latched: the operator's reset, with the setpoints at stop.
  msg::OperatorInput press{};
  press.reset = true;
  operator_.write(press);
  hold(0, 0, 0, 200ms);
  press.reset = false;
  operator_.write(press);
  ASSERT_TRUE(controller_process_->wait_for_output("latched stop is released", 5s)) << controller_process_->output();
  hold(0, 0, 0, 500ms);

  // Straight ahead at 0.5 m/s: every wheel at 0.5 / R = 2.22 rad/s (eq. 2).
  hold(0.5, 0, 0, 5000ms);
  auto s = state();
  auto t = target();
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(t.speed_radps[i], 0.5 / kWheelRadius, 1e-6) << "distributor, wheel " << i;
    EXPECT_NEAR(s.speed_radps[i], 0.5 / kWheelRadius, 0.1) << "wheel " << i << "\n" << diagnostics();
    EXPECT_EQ(s.status[i] & (msg::WHEEL_STATUS_ENABLED | msg::WHEEL_STATUS_FAULT | msg::WHEEL_STATUS_STALE),
              msg::WHEEL_STATUS_ENABLED)
        << "wheel " << i << " status 0x" << std::hex << s.status[i];
  }
  {
    std::lock_guard l(m_);
    EXPECT_NEAR(odometry_sample_.vx_mps, 0.5, 0.03) << "odometry from the gateway's WheelState";
    EXPECT_NEAR(truth_sample_.vx_mps, 0.5, 0.05) << "the simulated vehicle really moves";
    EXPECT_NEAR(truth_sample_.vy_mps, 0.0, 0.05);
  }
  const double x0 = [&] {
    std::lock_guard l(m_);
    return truth_sample_.x_m;
  }();
  EXPECT_GT(x0, 1.0) << "travelled while commanded";

  // Crab to the left at 0.3 m/s: wheels 1 and 3 backwards, 2 and 4 forwards (eq. 2).
  hold(0, 0.3, 0, 5000ms);
  s = state();
  const double w = 0.3 / kWheelRadius;
  const std::array<double, 4> crab{-w, w, -w, w};
  for (std::size_t i = 0; i < 4; ++i) EXPECT_NEAR(s.speed_radps[i], crab[i], 0.1) << "crab, wheel " << i;
  {
    std::lock_guard l(m_);
    EXPECT_NEAR(truth_sample_.vy_mps, 0.3, 0.06) << "crabbing sideways";
  }

  hold(0, 0, 0, 3000ms);
  s = state();
  for (std::size_t i = 0; i < 4; ++i) EXPECT_NEAR(s.speed_radps[i], 0.0, 0.05) << "stopped, wheel " << i;
  EXPECT_FALSE(have_estop_ && estop_sample_.engaged) << estop_sample_.reason.str();
  EXPECT_FALSE(diagnosed("startup.failed"));
  EXPECT_NE(gateway_->output().find("startup.done: every drive operational and enabled"), std::string::npos);
  EXPECT_EQ(gateway_->output().find(" E "), std::string::npos) << "errors in the gateway's log\n" << gateway_->output();
}

TEST_F(CanClosedLoop, BusOffStopsEveryDriveAndRaisesTheEStop) {
  fixed_ = true;
  fixed_speed_ = 0.0;
  start_controller();
  std::this_thread::sleep_for(500ms);
  // The gateway comes up latched: the operator's reset, commands at zero.
  msg::OperatorInput press{};
  press.reset = true;
  operator_.write(press);
  std::this_thread::sleep_for(200ms);
  press.reset = false;
  operator_.write(press);
  ASSERT_TRUE(gateway_->wait_for_output("latch.released", 5s)) << gateway_->output();
  std::this_thread::sleep_for(300ms);
  {
    std::lock_guard l(m_);
    fixed_speed_ = 3.0;
  }
  ASSERT_TRUE(until([&] { return std::abs(state().speed_radps[0] - 3.0) < 0.2; }, 10s))
      << "wheels never reached 3 rad/s\n" << diagnostics() << gateway_->output();

  // A bus-off error frame, as the controller driver reports it.
  const int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, "vcan0", IFNAMSIZ - 1);
  ASSERT_EQ(ioctl(fd, SIOCGIFINDEX, &ifr), 0);
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  ASSERT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  can_frame k{};
  k.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
  k.len = CAN_ERR_DLC;
  const auto injected = Clock::now();
  ASSERT_EQ(write(fd, &k, sizeof k), static_cast<ssize_t>(sizeof k));
  close(fd);

  ASSERT_TRUE(until([&] {
    std::lock_guard l(m_);
    return have_estop_ && estop_sample_.engaged;
  }, 5s)) << "no EStop\n" << diagnostics() << gateway_->output();
  const auto estop_after = Clock::now() - injected;
  {
    std::lock_guard l(m_);
    EXPECT_NE(estop_sample_.reason.str().find("bus-off"), std::string::npos) << estop_sample_.reason.str();
  }
  EXPECT_TRUE(until([&] { return diagnosed("can.bus_off"); }, 5s)) << diagnostics();
  EXPECT_LT(estop_after, 2s);
  // Every drive stops, although the controller still asks for 3 rad/s.
  ASSERT_TRUE(until([&] {
    const auto s = state();
    return std::all_of(s.speed_radps.begin(), s.speed_radps.end(), [](double v) { return std::abs(v) < 0.05; });
  }, 10s)) << "wheels did not stop\n" << diagnostics();
  auto s = state();
  for (std::size_t i = 0; i < 4; ++i) EXPECT_NE(s.status[i] & msg::WHEEL_STATUS_QUICK_STOP, 0u) << "wheel " << i;
  {
    std::lock_guard l(m_);
    EXPECT_LT(std::abs(truth_sample_.vx_mps), 0.02) << "the vehicle stood still";
  }
  std::this_thread::sleep_for(1s);
  EXPECT_LT(std::abs(state().speed_radps[0]), 0.05) << "latched: no restart without a reset";

  // The operator's explicit reset; the bus works again (vcan), so it holds.
  msg::OperatorInput op{};
  op.reset = true;
  operator_.write(op);
  ASSERT_TRUE(until([&] {
    std::lock_guard l(m_);
    return !estop_sample_.engaged;
  }, 10s)) << "the reset did not release the EStop\n" << diagnostics();
  op.reset = false;
  operator_.write(op);
  std::this_thread::sleep_for(500ms);
  EXPECT_LT(std::abs(state().speed_radps[0]), 0.05) << "still held: the interlock wants a zero command first";
  {
    std::lock_guard l(m_);
    fixed_speed_ = 0.0;
  }
  std::this_thread::sleep_for(300ms);
  {
    std::lock_guard l(m_);
    fixed_speed_ = 2.0;
  }
  EXPECT_TRUE(until([&] { return std::abs(state().speed_radps[0] - 2.0) < 0.2; }, 10s)) << diagnostics();
}

}  // namespace
}  // namespace chassis
