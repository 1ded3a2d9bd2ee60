// The master's per-drive link against simulated drives on the in-process bus,
// on simulated time: start-up of both shipped profiles, every way start-up
// fails (and that the message names the drive and the reason), faults at run
// time, recovery, and bad frames of every kind counted, never fatal.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "chassis/can/virtual_bus.hpp"
#include "chassis/canopen/drive_link.hpp"
#include "chassis/canopen_sim/virtual_drive.hpp"
#include "chassis/testing/process.hpp"

namespace chassis::canopen {
namespace {

using canopen_sim::FirstOrderPlant;
using canopen_sim::VirtualDrive;

constexpr std::int64_t kMs = 1'000'000;

std::vector<can::Frame> drain(can::Bus& b) {
  std::vector<can::Frame> out;
  std::array<can::Frame, 64> buf{};
  while (const auto n = b.receive(buf, 0)) out.insert(out.end(), buf.begin(), buf.begin() + static_cast<long>(n));
  return out;
}

// Four links, four simulated drives, one in-process bus, a 1 ms step.
struct Harness {
  explicit Harness(const std::string& list, std::int64_t sync_ns = 10 * kMs, std::int64_t control_ns = 10 * kMs)
      : configs(load_drives_file(list.front() == '/' ? list : testing::source_path(list))),
        sync_ns(sync_ns),
        control_ns(control_ns) {
    for (const auto& c : configs) {
      plants.push_back(std::make_unique<FirstOrderPlant>(0.05));
      drives.push_back(std::make_unique<VirtualDrive>(c, *plants.back()));
      links.push_back(std::make_unique<DriveLink>(c, sync_ns, control_ns));
    }
    std::vector<can::Frame> out;
    for (auto& d : drives) d->power_on(now, out);
    for (const auto& f : out) drive_bus->send(f);
  }

  void start() {
    for (auto& l : links) l->start(now);
  }

  void step() {
    now += kMs;
    std::vector<can::Frame> out;
    for (auto f : drain(*master_bus)) {
      ++master_rx;
      f.stamp_ns = now;  // the in-process bus stamps real time; this test runs on its own clock
      for (auto& l : links) {
        if ((f.id & 0x7F) == l->config().node) l->on_frame(f, now);
      }
    }
    for (auto& l : links) l->poll(now, out);
    if (now >= next_control) {
      next_control += control_ns;
      for (std::size_t i = 0; i < links.size(); ++i) {
        if (commands_on) links[i]->command(commands[i], now, out);
      }
      if (sync_ns > 0) out.push_back(make_sync());
    }
    for (const auto& f : out) master_bus->send(f);
    out.clear();
    for (const auto& f : drain(*drive_bus)) {
      for (auto& d : drives) d->on_frame(f, now, out);
    }
    for (auto& d : drives) d->poll(now, out);
    for (const auto& f : out) drive_bus->send(f);
  }

  template <class Pred>
  bool run_until(Pred pred, std::int64_t max_ms) {
    for (std::int64_t i = 0; i < max_ms; ++i) {
      if (pred()) return true;
      step();
    }
    return pred();
  }
  void run_for(std::int64_t ms) {
    for (std::int64_t i = 0; i < ms; ++i) step();
  }
  bool all_running() const {
    return std::all_of(links.begin(), links.end(), [](const auto& l) { return l->running(); });
  }
  std::string failures() const {
    std::string s;
    for (const auto& l : links) {
      if (l->failed()) s += l->failure() + "\n";
    }
    return s;
  }
  std::map<std::string, std::pair<std::uint64_t, std::string>> reports() {
    std::map<std::string, std::pair<std::uint64_t, std::string>> r;
    for (auto& l : links) {
      l->drain_reports([&](const LinkReport& rep) { r[l->report_key(rep)] = {rep.count, l->describe(rep)}; });
    }
    return r;
  }

  std::vector<DriveConfig> configs;
  std::int64_t sync_ns, control_ns;
  can::VirtualBus bus;
  std::unique_ptr<can::Bus> master_bus = bus.open("master");
  std::unique_ptr<can::Bus> drive_bus = bus.open("drives");
  std::unique_ptr<can::Bus> intruder = bus.open("intruder");
  std::vector<std::unique_ptr<FirstOrderPlant>> plants;
  std::vector<std::unique_ptr<VirtualDrive>> drives;
  std::vector<std::unique_ptr<DriveLink>> links;
  std::array<DriveCommand, 4> commands{};
  bool commands_on = true;
  std::int64_t now = 1'000 * kMs;
  std::int64_t next_control = 0;
  std::uint64_t master_rx = 0;
};

TEST(DriveLink, Cia402StartupEnablesEveryDriveThroughItsOwnMapping) {
  Harness h("deploy/drives/chassis_cia402.yaml");
  h.start();
  ASSERT_TRUE(h.run_until([&] { return h.all_running(); }, 5000)) << h.failures();
  for (const auto& d : h.drives) {
    EXPECT_EQ(d->nmt_state(), NmtState::Operational);
    EXPECT_EQ(d->state402(), cia402::State::OperationEnabled);
    EXPECT_EQ(d->mode_of_operation(), 3) << "the start-up SDO write took";
  }
  // Speed commands reach the drives and their speeds come back through the TPDOs the gateway mapped.
  for (std::size_t i = 0; i < 4; ++i) {
    h.commands[i] = {DriveCommand::Mode::Run, 100.0 + 20.0 * static_cast<double>(i), std::nullopt};
  }
  h.run_for(600);
  for (std::size_t i = 0; i < 4; ++i) {
    const double want = 100.0 + 20.0 * static_cast<double>(i);
    EXPECT_NEAR(h.drives[i]->target_motor_radps(), want, 0.06) << "rpm resolution of 0x60FF";
    EXPECT_NEAR(h.links[i]->telemetry().speed_radps, want, 0.5) << "wheel " << i;
    EXPECT_GT(h.links[i]->telemetry().position_rad, 10.0);
    EXPECT_NEAR(h.links[i]->telemetry().position_rad, h.plants[i]->position_rad(), 0.5 + want * 0.02);
    EXPECT_TRUE(h.links[i]->telemetry().enabled);
    EXPECT_FALSE(h.links[i]->telemetry().stale);
    EXPECT_GT(h.links[i]->telemetry().current_a, 0.0);
    EXPECT_NEAR(h.links[i]->telemetry().temperature_c, 35.0, 0.1);
  }
  EXPECT_TRUE(h.reports().empty());
}

TEST(DriveLink, CurtisStartupAndThrottleSpeedMode) {
  Harness h("deploy/drives/chassis_curtis.yaml", 0);
  h.start();
  ASSERT_TRUE(h.run_until([&] { return h.all_running(); }, 6000)) << h.failures();
  h.commands[0] = {DriveCommand::Mode::Run, 200.0, std::nullopt};   // 1910 rpm: 46.6 % of 4100, sent as 47 %
  h.commands[1] = {DriveCommand::Mode::Run, 0.0, 0.25};             // a throttle command: 25 % = 1025 rpm
  h.run_for(800);
  EXPECT_NEAR(h.drives[0]->target_motor_radps(), 0.0, 1e-9) << "a VCL drive has no 0x60FF";
  EXPECT_NEAR(h.links[0]->telemetry().speed_radps, 0.47 * 4100 * 2 * std::numbers::pi / 60, 0.2);
  EXPECT_NEAR(h.links[1]->telemetry().speed_radps, 1025 * 2 * std::numbers::pi / 60, 0.2);
  EXPECT_GT(h.links[0]->telemetry().position_rad, 50.0) << "integrated from the speed";
  EXPECT_NEAR(h.links[0]->telemetry().position_rad, h.plants[0]->position_rad(), 0.05 * h.plants[0]->position_rad());
  EXPECT_EQ(h.drives[2]->bad_rpdos(), 0u) << "the reset code 0x4850 went out as the VCL program expects";
}

TEST(DriveLink, MissingDriveIsNamedWithTheReason) {
  Harness h("deploy/drives/chassis_cia402.yaml");
  h.drives[1]->set_silent(true);
  h.start();
  ASSERT_TRUE(h.run_until([&] { return h.links[1]->failed(); }, 5000));
  EXPECT_EQ(h.links[1]->failure(),
            "drive 'wheel2' (node 0x22): no boot-up message within 3000 ms after NMT reset node (is it powered, on "
            "this bus, and at this node id?)");
  EXPECT_EQ(h.links[1]->failure_kind(), FailureKind::Startup);
  h.run_for(1000);
  EXPECT_TRUE(h.links[0]->running() && h.links[2]->running() && h.links[3]->running()) << h.failures();
}

TEST(DriveLink, RefusedSdoWriteIsNamedWithTheAbortCode) {
  Harness h("deploy/drives/chassis_cia402.yaml");
  h.drives[2]->refuse_write({0x6060, 0}, abort_code::kInvalidValue);
  h.start();
  ASSERT_TRUE(h.run_until([&] { return h.links[2]->failed(); }, 5000));
  EXPECT_EQ(h.links[2]->failure(),
            "drive 'wheel3' (node 0x23): SDO write of 0x6060:00 (modes of operation: profile velocity = 3) refused: "
            "abort 0x06090030 invalid value for parameter (download only)");
}

TEST(DriveLink, WrongDeviceTypeIsNamed) {
  testing::TempDir dir;
  std::ifstream in(testing::source_path("deploy/drives/cia402_velocity.yaml"));
  std::stringstream text;
  text << in.rdbuf();
  std::string t = text.str();
  t.replace(t.find("device_profile: 402"), 19, "device_profile: 401");
  dir.write("p401.yaml", t);
  dir.write("list.yaml",
            "profile: p401.yaml\ndrives:\n"
            "  - {name: a, node_id: 1, wheel: 0, direction: 1, gear_ratio: 10, encoder_counts_per_rev: 4096}\n"
            "  - {name: b, node_id: 2, wheel: 1, direction: 1, gear_ratio: 10, encoder_counts_per_rev: 4096}\n"
            "  - {name: c, node_id: 3, wheel: 2, direction: 1, gear_ratio: 10, encoder_counts_per_rev: 4096}\n"
            "  - {name: d, node_id: 4, wheel: 3, direction: 1, gear_ratio: 10, encoder_counts_per_rev: 4096}\n");
  Harness h(dir.path() + "/list.yaml");
  h.start();
  ASSERT_TRUE(h.run_until([&] { return h.links[0]->failed(); }, 5000));
  EXPECT_EQ(h.links[0]->failure(),
            "drive 'a' (node 0x01): device type 0x1000 reads 0x00020192, not device profile 401 as profile "
            "'cia402-profile-velocity' expects (is this the right profile for this drive?)");
}

TEST(DriveLink, DriveThatWillNotEnableIsNamedWithItsState) {
  Harness h("deploy/drives/chassis_cia402.yaml");
  h.start();
  std::vector<can::Frame> out;
  // A fault that persists: start-up resets it once, the drive faults again.
  h.drives[3]->inject_fault(0x4310, h.now, out);
  for (const auto& f : out) h.drive_bus->send(f);
  ASSERT_TRUE(h.run_until([&] { return h.links[3]->failed(); }, 6000));
  EXPECT_NE(h.links[3]->failure().find("drive 'wheel4' (node 0x24): not enabled within 1500 ms: statusword 0x0628 (fault)"),
            std::string::npos)
      << h.links[3]->failure();
  EXPECT_NE(h.links[3]->failure().find("(fault); last EMCY 0x4310 excess temperature, drive"), std::string::npos)
      << h.links[3]->failure();
}

TEST(DriveLink, SilentDriveIsAHeartbeatFault) {
  Harness h("deploy/drives/chassis_cia402.yaml");
  h.start();
  ASSERT_TRUE(h.run_until([&] { return h.all_running(); }, 5000)) << h.failures();
  const std::int64_t t0 = h.now;
  h.drives[0]->set_silent(true);
  ASSERT_TRUE(h.run_until([&] { return h.links[0]->failed(); }, 1000));
  EXPECT_EQ(h.links[0]->failure_kind(), FailureKind::HeartbeatLost);
  EXPECT_LE(h.now - t0, (175 + 50 + 2) * kMs) << "within the timeout of the last heartbeat";
  EXPECT_NE(h.links[0]->failure().find("drive 'wheel1' (node 0x21): no heartbeat for"), std::string::npos);
  EXPECT_NE(h.links[0]->failure().find("(timeout 175 ms)"), std::string::npos) << h.links[0]->failure();
  EXPECT_TRUE(h.links[0]->telemetry().fault);
}

TEST(DriveLink, DriveFaultAndRecoveryOnReset) {
  Harness h("deploy/drives/chassis_cia402.yaml");
  h.start();
  ASSERT_TRUE(h.run_until([&] { return h.all_running(); }, 5000)) << h.failures();
  std::vector<can::Frame> out;
  h.drives[1]->inject_fault(0x2310, h.now, out);
  for (const auto& f : out) h.drive_bus->send(f);
  ASSERT_TRUE(h.run_until([&] { return h.links[1]->failed(); }, 100));
  EXPECT_EQ(h.links[1]->failure_kind(), FailureKind::DriveFault);
  EXPECT_NE(h.links[1]->failure().find("reports a fault: statusword"), std::string::npos) << h.links[1]->failure();
  EXPECT_NE(h.links[1]->failure().find("EMCY 0x2310 continuous over-current, device output side"), std::string::npos)
      << h.links[1]->failure();
  EXPECT_EQ(h.links[1]->telemetry().fault_code, 0x2310);
  const auto r = h.reports();
  ASSERT_TRUE(r.count("wheel2.emcy"));
  EXPECT_NE(r.at("wheel2.emcy").second.find("error register 0x01 (generic)"), std::string::npos);

  // The cause is still there: the reset does not hold.
  h.links[1]->recover(h.now);
  ASSERT_TRUE(h.run_until([&] { return h.links[1]->failed(); }, 3000));
  EXPECT_NE(h.links[1]->failure().find("not enabled within"), std::string::npos) << h.links[1]->failure();
  // The cause is gone: the reset brings it back without a restart of the node.
  out.clear();
  h.drives[1]->clear_fault(h.now, out);
  h.links[1]->recover(h.now);
  ASSERT_TRUE(h.run_until([&] { return h.links[1]->running(); }, 3000)) << h.links[1]->failure();
  EXPECT_EQ(h.drives[1]->state402(), cia402::State::OperationEnabled);
  EXPECT_EQ(h.links[1]->telemetry().fault_code, 0) << "EMCY 0x0000 cleared it";
}

TEST(DriveLink, LostDriveRecoversWithAFullRestart) {
  Harness h("deploy/drives/chassis_cia402.yaml");
  h.start();
  ASSERT_TRUE(h.run_until([&] { return h.all_running(); }, 5000)) << h.failures();
  h.drives[2]->set_silent(true);
  ASSERT_TRUE(h.run_until([&] { return h.links[2]->failed(); }, 1000));
  h.drives[2]->set_silent(false);
  h.links[2]->recover(h.now);
  EXPECT_EQ(h.links[2]->phase(), LinkPhase::Booting) << "not on the bus: NMT reset and the whole start-up";
  ASSERT_TRUE(h.run_until([&] { return h.links[2]->running(); }, 5000)) << h.links[2]->failure();
}

TEST(DriveLink, CurtisPdoTimeoutFaultAndItsRecovery) {
  Harness h("deploy/drives/chassis_curtis.yaml", 0);
  h.start();
  ASSERT_TRUE(h.run_until([&] { return h.all_running(); }, 6000)) << h.failures();
  h.commands_on = false;  // the gateway stops commanding: the controllers' own watchdog trips
  ASSERT_TRUE(h.run_until([&] { return h.links[0]->failed(); }, 1000));
  EXPECT_EQ(h.links[0]->failure_kind(), FailureKind::DriveFault);
  EXPECT_NE(h.links[0]->failure().find("fault code 72 PDO_TIMEOUT"), std::string::npos) << h.links[0]->failure();
  EXPECT_EQ(h.drives[0]->fault_code(), 72);
  h.commands_on = true;  // neutral commands again; the reset waits for the controller to clear
  for (auto& l : h.links) l->recover(h.now);
  ASSERT_TRUE(h.run_until([&] { return h.all_running(); }, 3000)) << h.failures();
  EXPECT_EQ(h.drives[0]->fault_code(), 0);
}

TEST(DriveLink, UnexpectedBootUpIsAFault) {
  Harness h("deploy/drives/chassis_cia402.yaml");
  h.start();
  ASSERT_TRUE(h.run_until([&] { return h.all_running(); }, 5000)) << h.failures();
  std::vector<can::Frame> out;
  h.drives[3]->power_on(h.now, out);  // it lost power for a moment
  for (const auto& f : out) h.drive_bus->send(f);
  ASSERT_TRUE(h.run_until([&] { return h.links[3]->failed(); }, 50));
  EXPECT_EQ(h.links[3]->failure_kind(), FailureKind::UnexpectedBoot);
  EXPECT_NE(h.links[3]->failure().find("sent a boot-up message: it reset by itself"), std::string::npos);
}

TEST(DriveLink, QuickStopDisableAndBack) {
  Harness h("deploy/drives/chassis_cia402.yaml");
  h.start();
  ASSERT_TRUE(h.run_until([&] { return h.all_running(); }, 5000)) << h.failures();
  h.commands[0] = {DriveCommand::Mode::Run, 150.0, std::nullopt};
  h.run_for(400);
  h.commands[0] = {DriveCommand::Mode::QuickStop, 150.0, std::nullopt};
  h.run_for(50);
  EXPECT_EQ(h.drives[0]->state402(), cia402::State::QuickStopActive);
  EXPECT_TRUE(h.links[0]->telemetry().quick_stop);
  h.run_for(400);
  EXPECT_LT(std::abs(h.plants[0]->speed_radps()), 1.0) << "stopped on the quick stop ramp";
  EXPECT_TRUE(h.links[0]->running()) << "a quick stop is not a fault";
  h.commands[0] = {DriveCommand::Mode::Run, 50.0, std::nullopt};
  h.run_for(400);
  EXPECT_EQ(h.drives[0]->state402(), cia402::State::OperationEnabled) << "transition 16";
  EXPECT_NEAR(h.plants[0]->speed_radps(), 50.0, 1.0);
  h.commands[0] = {DriveCommand::Mode::Disable, 0, std::nullopt};
  h.run_for(50);
  EXPECT_EQ(h.drives[0]->state402(), cia402::State::SwitchedOn);
}

TEST(DriveLink, BadFramesAreCountedReportedAndSurvived) {
  Harness h("deploy/drives/chassis_cia402.yaml");
  h.start();
  ASSERT_TRUE(h.run_until([&] { return h.all_running(); }, 5000)) << h.failures();
  h.commands[0] = {DriveCommand::Mode::Run, 100.0, std::nullopt};
  h.run_for(300);
  h.reports();
  const double speed_before = h.links[0]->telemetry().speed_radps;
  auto inject = [&](can::Frame f) {
    h.intruder->send(f);
    h.step();
  };
  inject(can::Frame::standard(0x1A1, {0x37, 0x02}));                          // TPDO1 of wheel1, 2 bytes instead of 6
  inject(can::Frame::standard(0x3A1, {1, 2, 3}));                             // TPDO3: not in the profile
  inject(can::Frame::standard(0x1A1, {0x37, 0x02, 0x40, 0x9C, 0x00, 0x00}));  // 40000 rpm: beyond [-6000, 6000]
  inject(can::Frame::standard(0x721, {0x05, 0x00}));                          // heartbeat with 2 bytes
  inject(can::Frame::standard(0x721, {0x42}));                                // heartbeat with an unknown state
  inject(can::Frame::standard(0x0A1, {0x10, 0x23, 0x01}));                    // EMCY with 3 bytes
  can::Frame remote = can::Frame::standard(0x2A1, {});
  remote.remote = true;
  remote.dlc = 8;
  inject(remote);
  can::Frame ext = can::Frame::standard(0x1A1, {1});
  ext.extended = true;
  h.links[0]->on_frame(ext, h.now);  // the dispatcher would not route it; the link refuses it too
  inject(can::Frame::standard(0x5A1, {0x60, 0x00, 0x10, 0x00, 0, 0, 0, 0}));  // SDO response nobody asked for
  h.run_for(50);
  const auto r = h.reports();
  for (const char* key : {"wheel1.tpdo.dlc", "wheel1.frame.unexpected", "wheel1.tpdo.range", "wheel1.heartbeat.malformed",
                          "wheel1.emcy.malformed", "wheel1.tpdo.remote", "wheel1.frame.extended", "wheel1.sdo.unexpected"}) {
    EXPECT_TRUE(r.count(key)) << key;
  }
  EXPECT_EQ(r.at("wheel1.heartbeat.malformed").first, 2u) << "counted";
  EXPECT_NE(r.at("wheel1.tpdo.range").second.find("field 'actual_velocity' = 40000 rpm (raw 40000) outside [-6000, 6000]: value ignored"),
            std::string::npos)
      << r.at("wheel1.tpdo.range").second;
  EXPECT_NE(r.at("wheel1.tpdo.dlc").second.find("with 2 data bytes, the profile says 6"), std::string::npos);
  EXPECT_NE(r.at("wheel1.frame.unexpected").second.find("COB-ID 0x3A1"), std::string::npos);
  EXPECT_TRUE(h.links[0]->running()) << "bad frames are not a drive fault: " << h.links[0]->failure();
  EXPECT_NEAR(h.links[0]->telemetry().speed_radps, speed_before, 1.0) << "the out-of-range speed was not taken";
  const auto& c = h.links[0]->counters();
  EXPECT_EQ(c.out_of_range, 1u);
  EXPECT_GE(c.bad_frames, 5u);
  EXPECT_GE(c.unexpected, 3u);
}

TEST(DriveLink, ClampedCommandsAreReported) {
  Harness h("deploy/drives/chassis_cia402.yaml");
  h.start();
  ASSERT_TRUE(h.run_until([&] { return h.all_running(); }, 5000)) << h.failures();
  h.commands[0] = {DriveCommand::Mode::Run, 1000.0, std::nullopt};  // 9549 rpm, the profile allows 4500
  h.run_for(50);
  EXPECT_NEAR(h.drives[0]->target_motor_radps(), 4500 * 2 * std::numbers::pi / 60, 0.1);
  const auto r = h.reports();
  ASSERT_TRUE(r.count("wheel1.command.clamped"));
  EXPECT_GE(h.links[0]->counters().commands_clamped, 1u);
  h.commands[0] = {DriveCommand::Mode::Run, std::numeric_limits<double>::quiet_NaN(), std::nullopt};
  h.run_for(20);
  EXPECT_EQ(h.drives[0]->target_motor_radps(), 0.0) << "NaN is sent as 0";
}

}  // namespace
}  // namespace chassis::canopen
