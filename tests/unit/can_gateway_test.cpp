// can_gateway's core against four simulated drives on the in-process bus, on
// simulated time: start-up, commands to wheel speeds, WheelState, and the
// safety policy — restart interlock, stale commands, e-stop, drive faults,
// lost heartbeats, bus-off, recovery only on reset — and refused input.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "chassis/can/error_frame.hpp"
#include "chassis/can/virtual_bus.hpp"
#include "chassis/canopen_sim/virtual_drive.hpp"
#include "chassis/testing/process.hpp"
#include "can_gateway_outputs.hpp"
#include "gateway.hpp"

namespace chassis::can_gateway {
namespace {

constexpr std::int64_t kMs = 1'000'000;

using testing_support::config_for;
using testing_support::Recorder;

struct Stand {
  // The start latch (latch_at_start, shipped on) off unless a test is about
  // it: the others are about what follows the operator's first reset.
  explicit Stand(const std::string& config_file = "deploy/config/can_gateway.yaml", bool start_latched = false)
      : config(config_for(config_file)) {
    config.latch_at_start = start_latched;
    gateway = std::make_unique<Gateway>(config, *gw_bus, rec);
    for (const auto& d : config.drives) {
      plants.push_back(std::make_unique<canopen_sim::FirstOrderPlant>(0.05));
      drives.push_back(std::make_unique<canopen_sim::VirtualDrive>(d, *plants.back()));
    }
    std::vector<can::Frame> out;
    for (auto& d : drives) d->power_on(now, out);
    for (const auto& f : out) drive_bus->send(f);
  }
  void start() { gateway->start(now); }

  void step() {
    now += kMs;
    rec.now = now;
    std::vector<can::Frame> in;
    std::array<can::Frame, 64> buf{};
    while (const auto n = gw_bus->receive(buf, 0)) {
      for (std::size_t i = 0; i < n; ++i) {
        buf[i].stamp_ns = now;  // this test runs on its own clock
        in.push_back(buf[i]);
      }
    }
    gateway->on_frames(in, now);
    gateway->tick(now);
    std::vector<can::Frame> out;
    while (const auto n = drive_bus->receive(buf, 0)) {
      for (std::size_t i = 0; i < n; ++i) {
        for (auto& d : drives) d->on_frame(buf[i], now, out);
      }
    }
    for (auto& d : drives) d->poll(now, out);
    for (const auto& f : out) drive_bus->send(f);
    if (commanding && now >= next_command) {
      next_command = now + 10 * kMs;
      gateway->command(cmd, now);
    }
  }
  template <class P>
  bool run_until(P pred, std::int64_t max_ms) {
    for (std::int64_t i = 0; i < max_ms; ++i) {
      if (pred()) return true;
      step();
    }
    return pred();
  }
  void run_for(std::int64_t ms) {
    for (std::int64_t i = 0; i < ms; ++i) step();
  }
  bool started() {
    return run_until([&] { return gateway->state() == State::Running; }, 6000);
  }
  void speeds(double w0, double w1, double w2, double w3) {
    cmd = {};
    cmd.enable = true;
    cmd.mode = msg::CommandMode::Speed;
    cmd.speed_radps = {w0, w1, w2, w3};
  }
  const msg::WheelState& last() const { return rec.states.back(); }

  GatewayConfig config;
  can::VirtualBus bus;
  std::unique_ptr<can::Bus> gw_bus = bus.open("gateway");
  std::unique_ptr<can::Bus> drive_bus = bus.open("drives");
  std::unique_ptr<can::Bus> other = bus.open("other");
  Recorder rec;
  std::unique_ptr<Gateway> gateway;
  std::vector<std::unique_ptr<canopen_sim::FirstOrderPlant>> plants;
  std::vector<std::unique_ptr<canopen_sim::VirtualDrive>> drives;
  std::int64_t now = 1000 * kMs;
  msg::MotorCommands cmd{};
  bool commanding = true;
  std::int64_t next_command = 0;
};

TEST(CanGateway, StartsEveryDriveAndWheelsFollowCommands) {
  Stand s;
  s.start();
  ASSERT_TRUE(s.started()) << s.gateway->fault_reason();
  EXPECT_TRUE(s.rec.started_called);
  EXPECT_TRUE(s.rec.has("startup.done"));
  s.speeds(0, 0, 0, 0);  // the restart interlock wants a zero first
  s.run_for(30);
  s.speeds(2.0, -1.0, 3.0, 0.5);
  s.run_for(800);
  ASSERT_FALSE(s.rec.states.empty());
  const auto& w = s.last();
  const std::array<double, 4> want{2.0, -1.0, 3.0, 0.5};
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(w.speed_radps[i], want[i], 0.02) << "wheel " << i;
    EXPECT_EQ(w.status[i] & (msg::WHEEL_STATUS_ENABLED | msg::WHEEL_STATUS_FAULT | msg::WHEEL_STATUS_STALE),
              msg::WHEEL_STATUS_ENABLED)
        << "wheel " << i << " status 0x" << std::hex << w.status[i];
    EXPECT_EQ(w.fault_code[i], 0);
  }
  // Direction and gearbox: wheel 3 (index 2) is a mirrored motor at 30:1.
  EXPECT_NEAR(s.drives[2]->target_motor_radps(), -3.0 * 30, 0.1);
  EXPECT_GT(w.position_rad[0], 1.0);
  EXPECT_LT(w.position_rad[1], -0.5);
  // WheelState comes at the SYNC rate, promptly after each SYNC's TPDOs.
  const auto n = s.rec.state_ns.size();
  ASSERT_GT(n, 50u);
  EXPECT_NEAR(static_cast<double>(s.rec.state_ns[n - 1] - s.rec.state_ns[n - 51]) / 50.0, 10.0 * kMs, 0.2 * kMs);
  EXPECT_FALSE(s.rec.estop_engaged);
}

TEST(CanGateway, RestartInterlockHoldsUntilAZeroCommand) {
  Stand s;
  s.speeds(2, 2, 2, 2);  // the controller is commanding motion from before the start
  s.start();
  ASSERT_TRUE(s.started());
  s.run_for(500);
  EXPECT_NEAR(s.last().speed_radps[0], 0.0, 0.01) << "held at zero";
  EXPECT_EQ(s.gateway->holding_reason(), "waiting for a zero command (restart interlock)");
  s.speeds(0, 0, 0, 0);
  s.run_for(30);
  s.speeds(2, 2, 2, 2);
  s.run_for(600);
  EXPECT_NEAR(s.last().speed_radps[0], 2.0, 0.02);
}

// Issue 11 item 1: a started (or restarted) gateway lets no drive move until
// an operator's reset received after start-up, whatever commands wait.
TEST(CanGateway, AStartedGatewayHoldsEveryDriveUntilAnOperatorsReset) {
  Stand s("deploy/config/can_gateway.yaml", /*start_latched=*/true);
  EXPECT_TRUE(s.config.latch_at_start);
  s.speeds(0, 0, 0, 0);
  s.start();
  s.gateway->reset(s.now);  // pressed while it is still starting: not a release
  ASSERT_TRUE(s.started());
  EXPECT_TRUE(s.rec.estop_engaged) << "the start latch engages the e-stop";
  EXPECT_TRUE(s.rec.has("latch.start"));
  s.run_for(100);
  s.speeds(2, 2, 2, 2);
  s.run_for(600);
  EXPECT_NEAR(s.last().speed_radps[0], 0.0, 0.01) << "moved without a reset";
  EXPECT_EQ(s.gateway->holding_reason(), "started: waiting for an operator reset");
  s.gateway->reset(s.now);
  EXPECT_TRUE(s.rec.has("latch.released"));
  EXPECT_FALSE(s.rec.estop_engaged);
  s.run_for(300);
  EXPECT_NEAR(s.last().speed_radps[0], 0.0, 0.01) << "the restart interlock still wants a zero command";
  s.speeds(0, 0, 0, 0);
  s.run_for(30);
  s.speeds(2, 2, 2, 2);
  s.run_for(600);
  EXPECT_NEAR(s.last().speed_radps[0], 2.0, 0.02);
}

TEST(CanGateway, StaleCommandsQuickStopAndResume) {
  Stand s;
  s.start();
  ASSERT_TRUE(s.started());
  s.speeds(0, 0, 0, 0);
  s.run_for(30);
  s.speeds(3, 3, 3, 3);
  s.run_for(600);
  s.commanding = false;  // the controller goes silent
  ASSERT_TRUE(s.run_until([&] { return s.rec.has("motor_commands.stale"); }, 200));
  s.run_for(20);
  for (const auto& d : s.drives) EXPECT_EQ(d->state402(), canopen::cia402::State::QuickStopActive);
  EXPECT_NE(s.last().status[0] & msg::WHEEL_STATUS_QUICK_STOP, 0u);
  s.run_for(600);
  EXPECT_NEAR(s.last().speed_radps[0], 0.0, 0.05) << "zero, never the last command";
  EXPECT_FALSE(s.rec.estop_engaged) << "silence is a stop, not a fault";
  s.commanding = true;  // back, and still asking for 3 rad/s: the interlock holds
  s.run_for(300);
  EXPECT_NEAR(s.last().speed_radps[0], 0.0, 0.05);
  s.speeds(0, 0, 0, 0);
  s.run_for(30);
  s.speeds(1, 1, 1, 1);
  s.run_for(600);
  EXPECT_NEAR(s.last().speed_radps[0], 1.0, 0.02);
  EXPECT_TRUE(s.rec.has("motor_commands.resumed"));
}

TEST(CanGateway, ExternalEStopQuickStopsEveryDrive) {
  Stand s;
  s.start();
  ASSERT_TRUE(s.started());
  s.speeds(0, 0, 0, 0);
  s.run_for(30);
  s.speeds(2, 2, 2, 2);
  s.run_for(500);
  s.gateway->external_stop(true, "teleop@host: button");
  s.run_for(30);
  for (const auto& d : s.drives) EXPECT_EQ(d->state402(), canopen::cia402::State::QuickStopActive);
  s.run_for(600);
  EXPECT_NEAR(s.last().speed_radps[0], 0.0, 0.05);
  s.gateway->external_stop(false, "");
  s.run_for(300);
  EXPECT_NEAR(s.last().speed_radps[0], 0.0, 0.05) << "still commanding 2: the interlock holds after release";
  s.speeds(0, 0, 0, 0);
  s.run_for(30);
  s.speeds(2, 2, 2, 2);
  s.run_for(600);
  EXPECT_NEAR(s.last().speed_radps[0], 2.0, 0.05);
}

TEST(CanGateway, DriveFaultStopsEverythingUntilAnExplicitReset) {
  Stand s;
  s.start();
  ASSERT_TRUE(s.started());
  s.speeds(0, 0, 0, 0);
  s.run_for(30);
  s.speeds(2, 2, 2, 2);
  s.run_for(500);
  std::vector<can::Frame> out;
  s.drives[1]->inject_fault(0x2310, s.now, out);
  for (const auto& f : out) s.drive_bus->send(f);
  ASSERT_TRUE(s.run_until([&] { return s.gateway->state() == State::Faulted; }, 100));
  ASSERT_FALSE(s.rec.estops.empty());
  EXPECT_TRUE(s.rec.estops.back().first);
  EXPECT_NE(s.rec.estops.back().second.find("can_gateway: drive 'wheel2' (node 0x22): reports a fault"), std::string::npos)
      << s.rec.estops.back().second;
  EXPECT_TRUE(s.rec.has("wheel2.drive fault"));
  s.run_for(50);
  for (std::size_t i : {0u, 2u, 3u}) EXPECT_EQ(s.drives[i]->state402(), canopen::cia402::State::QuickStopActive) << i;
  EXPECT_NE(s.last().status[1] & msg::WHEEL_STATUS_FAULT, 0u);
  EXPECT_EQ(s.last().fault_code[1], 0x2310);
  s.run_for(2000);
  EXPECT_EQ(s.gateway->state(), State::Faulted) << "no recovery by itself";
  // Reset while the fault persists: recovery fails, and says so.
  s.gateway->reset(s.now);
  ASSERT_TRUE(s.run_until([&] { return s.rec.has("reset.failed"); }, 3000));
  EXPECT_EQ(s.gateway->state(), State::Faulted);
  out.clear();
  s.drives[1]->clear_fault(s.now, out);
  s.gateway->reset(s.now);
  ASSERT_TRUE(s.run_until([&] { return s.gateway->state() == State::Running; }, 3000)) << s.gateway->fault_reason();
  EXPECT_FALSE(s.rec.estop_engaged) << "released on the successful reset";
  s.speeds(0, 0, 0, 0);
  s.run_for(30);
  s.speeds(1, 1, 1, 1);
  s.run_for(600);
  EXPECT_NEAR(s.last().speed_radps[1], 1.0, 0.05);
}

TEST(CanGateway, LostHeartbeatIsAFaultAndAResetRestartsTheDrive) {
  Stand s;
  s.start();
  ASSERT_TRUE(s.started());
  s.drives[3]->set_silent(true);
  ASSERT_TRUE(s.run_until([&] { return s.gateway->state() == State::Faulted; }, 400));
  EXPECT_NE(s.gateway->fault_reason().find("drive 'wheel4' (node 0x24): no heartbeat for"), std::string::npos);
  EXPECT_TRUE(s.rec.estop_engaged);
  s.drives[3]->set_silent(false);
  s.gateway->reset(s.now);
  ASSERT_TRUE(s.run_until([&] { return s.gateway->state() == State::Running; }, 6000)) << s.gateway->fault_reason();
  EXPECT_EQ(s.drives[3]->state402(), canopen::cia402::State::OperationEnabled);
}

TEST(CanGateway, BusOffStopsEverything) {
  Stand s;
  s.start();
  ASSERT_TRUE(s.started());
  s.speeds(0, 0, 0, 0);
  s.run_for(30);
  s.speeds(2, 2, 2, 2);
  s.run_for(400);
  s.bus.inject(can::make_bus_off_frame());
  s.run_for(20);
  EXPECT_EQ(s.gateway->state(), State::Faulted);
  EXPECT_NE(s.gateway->fault_reason().find("CAN bus-off on virtual:"), std::string::npos) << s.gateway->fault_reason();
  EXPECT_TRUE(s.rec.estop_engaged);
  s.run_for(30);
  for (const auto& d : s.drives) EXPECT_EQ(d->state402(), canopen::cia402::State::QuickStopActive);
  s.gateway->reset(s.now);  // frames arrive again (this bus recovered): the reset holds
  ASSERT_TRUE(s.run_until([&] { return s.gateway->state() == State::Running; }, 1000));
  EXPECT_FALSE(s.rec.estop_engaged);
}

TEST(CanGateway, ResetIsRefusedWhileTheControllerIsBusOff) {
  Stand s;
  s.start();
  ASSERT_TRUE(s.started());
  s.bus.inject(can::make_bus_off_frame());
  // Reset at once, before any frame shows the controller back.
  std::array<can::Frame, 8> buf{};
  const auto n = s.gw_bus->receive(buf, 0);
  s.gateway->on_frames(std::span<const can::Frame>(buf.data(), n), s.now);
  s.gateway->tick(s.now);
  s.gateway->reset(s.now);
  EXPECT_TRUE(s.rec.has("reset.refused"));
  EXPECT_EQ(s.gateway->state(), State::Faulted);
}

TEST(CanGateway, ErrorPassiveIsAWarningNotAStop) {
  Stand s;
  s.start();
  ASSERT_TRUE(s.started());
  s.bus.inject(can::make_controller_state_frame(can::BusState::ErrorPassive, 128, 3));
  s.run_for(20);
  EXPECT_EQ(s.gateway->state(), State::Running);
  EXPECT_NE(s.rec.message("can.error_state").find("error passive"), std::string::npos);
  EXPECT_NE(s.last().status[0] & msg::WHEEL_STATUS_WARNING, 0u);
}

TEST(CanGateway, InvalidCommandsAreRefusedAndTheLastValidOneHolds) {
  Stand s;
  s.start();
  ASSERT_TRUE(s.started());
  s.speeds(0, 0, 0, 0);
  s.run_for(30);
  s.speeds(1, 1, 1, 1);
  s.run_for(400);
  msg::MotorCommands bad = s.cmd;
  bad.speed_radps[2] = std::numeric_limits<double>::quiet_NaN();
  s.gateway->command(bad, s.now);
  EXPECT_NE(s.rec.message("motor_commands.not_finite").find("speed_radps[2] is nan"), std::string::npos);
  bad = s.cmd;
  bad.mode = msg::CommandMode::Throttle;
  bad.throttle_pct = {0, 0, 150, 0};
  s.gateway->command(bad, s.now);
  EXPECT_NE(s.rec.message("motor_commands.range").find("throttle_pct[2] = 150"), std::string::npos);
  bad = s.cmd;
  bad.mode = static_cast<msg::CommandMode>(7);
  s.gateway->command(bad, s.now);
  EXPECT_TRUE(s.rec.has("motor_commands.mode"));
  EXPECT_EQ(s.gateway->commands_refused(), 3u);
  s.run_for(50);
  EXPECT_NEAR(s.last().speed_radps[2], 1.0, 0.05) << "the last valid command still applies";
}

TEST(CanGateway, ThrottleCommandsOnACia402Profile) {
  Stand s;
  s.start();
  ASSERT_TRUE(s.started());
  s.speeds(0, 0, 0, 0);
  s.run_for(30);
  s.cmd.mode = msg::CommandMode::Throttle;
  s.cmd.throttle_pct = {10, 10, 10, 10};  // 10 % of full_scale_rpm 4100 = 410 rpm at the motor
  s.run_for(600);
  EXPECT_NEAR(s.last().speed_radps[0], 410 * 2 * std::numbers::pi / 60 / 30, 0.02);
  EXPECT_NEAR(s.last().speed_radps[2], 410 * 2 * std::numbers::pi / 60 / 30, 0.02) << "direction applies to throttles too";
}

TEST(CanGateway, StartupFailureIsReportedWithTheDriveAndEngagesTheEStop) {
  Stand s;
  s.drives[2]->refuse_write({0x605A, 0}, canopen::abort_code::kValueTooHigh);
  s.start();
  ASSERT_TRUE(s.run_until([&] { return s.gateway->state() == State::Faulted; }, 6000));
  EXPECT_FALSE(s.rec.started_called);
  const auto m = s.rec.message("startup.failed");
  EXPECT_NE(m.find("start-up failed: drive 'wheel3' (node 0x23): SDO write of 0x605A:00"), std::string::npos) << m;
  EXPECT_NE(m.find("abort 0x06090031 value of parameter written too high"), std::string::npos) << m;
  EXPECT_TRUE(s.rec.estop_engaged);
  s.run_for(20);
  for (std::size_t i : {0u, 1u, 3u}) {
    EXPECT_EQ(s.drives[i]->state402(), canopen::cia402::State::QuickStopActive) << "the others stopped too: " << i;
  }
}

TEST(CanGateway, ForeignNmtMasterIsReported) {
  Stand s;
  s.start();
  ASSERT_TRUE(s.started());
  s.other->send(canopen::make_nmt(canopen::NmtCommand::Stop, 0));
  s.run_for(100);
  EXPECT_TRUE(s.rec.has("can.foreign_nmt"));
  // The drives obeyed it: the gateway sees them leave operational and stops everything.
  EXPECT_EQ(s.gateway->state(), State::Faulted);
  EXPECT_NE(s.gateway->fault_reason().find("left NMT operational"), std::string::npos) << s.gateway->fault_reason();
}

TEST(CanGateway, CurtisDrivesWithoutSync) {
  Stand s("deploy/config/can_gateway_curtis.yaml");
  s.start();
  ASSERT_TRUE(s.started()) << s.gateway->fault_reason();
  s.speeds(0, 0, 0, 0);
  s.run_for(30);
  s.speeds(5, 5, -5, -5);
  s.run_for(800);
  // 5 rad/s at the wheel = 1432 rpm at the motor = 34.9 % -> 35 % (1 % steps) = 1435 rpm.
  EXPECT_NEAR(s.last().speed_radps[0], 1435 * 2 * std::numbers::pi / 60 / 30, 0.03);
  EXPECT_NEAR(s.last().speed_radps[3], -1435 * 2 * std::numbers::pi / 60 / 30, 0.03);
  const auto n = s.rec.state_ns.size();
  EXPECT_NEAR(static_cast<double>(s.rec.state_ns[n - 1] - s.rec.state_ns[n - 51]) / 50.0, 10.0 * kMs, 0.2 * kMs);
  EXPECT_GT(s.last().temperature_c[0], 30.0f);
}

TEST(CanGateway, ProducesSyncAndItsOwnHeartbeatOnTheirPeriods) {
  testing::TempDir dir;
  const auto path = dir.write("gw.yaml", "bus: virtual\ndrives: " + testing::source_path("deploy/drives/chassis_cia402.yaml") +
                                              "\nrate_hz: 100\nsync_period_ms: 10\nmaster_heartbeat: {node_id: 0x7F, period_ms: 200}\n");
  Stand s;
  s.config = load_config(config::Node::load_file(path), [](const std::string& p) { return std::filesystem::path(p); });
  s.gateway = std::make_unique<Gateway>(s.config, *s.gw_bus, s.rec);
  s.start();
  ASSERT_TRUE(s.started()) << s.gateway->fault_reason();
  s.bus.clear_trace();
  s.run_for(2000);
  std::vector<std::int64_t> syncs, heartbeats;
  for (const auto& f : s.bus.trace()) {
    if (f.id == 0x080) syncs.push_back(f.stamp_ns);
    if (f.id == 0x77F) {
      heartbeats.push_back(f.stamp_ns);
      EXPECT_EQ(f.dlc, 1);
      EXPECT_EQ(f.data[0], 0x05) << "operational";
    }
  }
  // The in-process bus stamps real time; what counts here is how many, on simulated time.
  EXPECT_NEAR(static_cast<double>(syncs.size()), 200.0, 1.0);
  EXPECT_NEAR(static_cast<double>(heartbeats.size()), 10.0, 1.0);
}

TEST(CanGatewayConfig, BusLoadOverTheLimitIsRefusedSayingByHowMuch) {
  testing::TempDir dir;
  const auto path = dir.write("gw.yaml",
                              "bus: socketcan:can0\n"
                              "bitrate_bps: 500000\n"
                              "drives: " + testing::source_path("deploy/drives/chassis_cia402.yaml") + "\n"
                              "rate_hz: 500\n"
                              "sync_period_ms: 2\n");
  try {
    load_config(config::Node::load_file(path), [](const std::string& p) { return std::filesystem::path(p); });
    FAIL() << "accepted";
  } catch (const config::Error& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind(path + ":4: rate_hz: this configuration would load the bus to ", 0), 0u) << m;
    EXPECT_NE(m.find("points over the 70 % limit"), std::string::npos) << m;
    EXPECT_NE(m.find("largest: wheel"), std::string::npos) << m;
  }
  // The shipped configuration's estimate, worked out by hand from the
  // profile: per drive RPDO1 (6 bytes) at 100/0.9 Hz, TPDO1 (6) and TPDO2 (8)
  // at 100 Hz, heartbeat (1) at 20 Hz; SYNC (0) at 100 Hz.
  const auto c = config_for("deploy/config/can_gateway.yaml");
  const double bits = 4 * (115 * 100 / 0.9 + 115 * 100 + 135 * 100 + 65 * 20) + 55 * 100;
  EXPECT_NEAR(bus_load(c).load, bits / 500'000, 1e-9);
  EXPECT_LT(bus_load(c).load, 0.70);
}

TEST(CanGatewayConfig, MistakesAreNamed) {
  testing::TempDir dir;
  const std::string drives = testing::source_path("deploy/drives/chassis_cia402.yaml");
  auto error = [&](const std::string& text) -> std::string {
    const auto path = dir.write("gw.yaml", text);
    try {
      load_config(config::Node::load_file(path), [](const std::string& p) { return std::filesystem::path(p); });
    } catch (const config::Error& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(error("bus: can0\ndrives: " + drives + "\nrate_hz: 100\nsync_period_ms: 0\n")
                .find("sync_period_ms: profile 'cia402-profile-velocity'"),
            std::string::npos);
  EXPECT_NE(error("bus: can0\ndrives: " + drives + "\nrate_hz: 100\ncommand_timeout_ms: 15\n")
                .find("command_timeout_ms: must be at least two control periods"),
            std::string::npos);
  EXPECT_NE(error("bus: can0\ndrives: " + drives + "\nrate_hz: 20\n").find("rate_hz: the drives' own watchdog"),
            std::string::npos);
  EXPECT_NE(error("bus: can0\ndrives: /nonexistent.yaml\nrate_hz: 100\n").find("/nonexistent.yaml: cannot open"),
            std::string::npos);
}

}  // namespace
}  // namespace chassis::can_gateway
