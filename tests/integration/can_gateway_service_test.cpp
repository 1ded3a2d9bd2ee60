// The can_gateway process: what a user sees when the configuration or the
// bus is wrong. (With a bus, on a kernel with CAN: tests/canbus, run by
// tests/vm/can-tests.sh.)
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "chassis/can/socketcan.hpp"
#include "chassis/core/exit_code.hpp"
#include "chassis/testing/process.hpp"

namespace chassis {
namespace {

using namespace std::chrono_literals;
using testing::Process;

std::string gateway_config(const std::string& drives, const std::string& extra = "") {
  return "bus: socketcan:nocan9\n"
         "bitrate_bps: 500000\n"
         "drives: " + drives + "\n"
         "rate_hz: 100\n" + extra;
}

TEST(CanGatewayService, OverloadedBusIsRefusedSayingByHowMuch) {
  testing::TempDir dir;
  const auto cfg = dir.write("gw.yaml", "bus: socketcan:nocan9\nbitrate_bps: 125000\ndrives: " +
                                            testing::source_path("deploy/drives/chassis_cia402.yaml") + "\nrate_hz: 100\n");
  Process p({testing::bin("can_gateway"), "--config", cfg}, testing::isolate_dds().env());
  EXPECT_EQ(p.wait(20s), exit_code::kConfig) << p.output();
  EXPECT_NE(p.output().find(cfg + ":4: rate_hz: this configuration would load the bus to 129.4 %, 59.4 points over the 70 % limit"),
            std::string::npos)
      << p.output();
}

TEST(CanGatewayService, MistakeInAProfileIsNamedInTheProfile) {
  testing::TempDir dir;
  const auto profile = dir.write("p.yaml", "name: broken\nkind: cia402\nheartbeat: {period_ms: 50}\n"
                                           "rpdo:\n  - name: r\n    cob_id: 0x200 + node\n    fields:\n"
                                           "      - {signal: controlword, type: uint16}\n"
                                           "      - {signal: target_velocity, type: int32, unit: furlongs}\n"
                                           "tpdo: []\n");
  const auto list = dir.write("drives.yaml", "profile: p.yaml\ndrives:\n"
                                             "  - {name: a, node_id: 1, wheel: 0, direction: 1, gear_ratio: 30}\n"
                                             "  - {name: b, node_id: 2, wheel: 1, direction: 1, gear_ratio: 30}\n"
                                             "  - {name: c, node_id: 3, wheel: 2, direction: 1, gear_ratio: 30}\n"
                                             "  - {name: d, node_id: 4, wheel: 3, direction: 1, gear_ratio: 30}\n");
  const auto cfg = dir.write("gw.yaml", gateway_config(list));
  Process p({testing::bin("can_gateway"), "--config", cfg}, testing::isolate_dds().env());
  EXPECT_EQ(p.wait(20s), exit_code::kConfig) << p.output();
  EXPECT_NE(p.output().find(profile + ":9: rpdo[0].fields[1].unit: expected a unit: 1, rpm, rad/s"), std::string::npos)
      << p.output();
}

TEST(CanGatewayService, UnknownKeyIsAnError) {
  testing::TempDir dir;
  const auto cfg = dir.write("gw.yaml", gateway_config(testing::source_path("deploy/drives/chassis_cia402.yaml"),
                                                       "command_timeout: 100\n"));
  Process p({testing::bin("can_gateway"), "--config", cfg}, testing::isolate_dds().env());
  EXPECT_EQ(p.wait(20s), exit_code::kConfig) << p.output();
  EXPECT_NE(p.output().find(":5: command_timeout: unknown key"), std::string::npos)
      << p.output();
}

TEST(CanGatewayService, MissingBusSaysWhatIsMissing) {
  testing::TempDir dir;
  const auto cfg = dir.write("gw.yaml", gateway_config(testing::source_path("deploy/drives/chassis_cia402.yaml")));
  Process p({testing::bin("can_gateway"), "--config", cfg}, testing::isolate_dds().env());
  EXPECT_EQ(p.wait(20s), exit_code::kUnavailable) << p.output();
  if (can::socketcan_available()) {
    EXPECT_NE(p.output().find("no network interface 'nocan9'"), std::string::npos) << p.output();
  } else {
    EXPECT_NE(p.output().find("this kernel cannot open a CAN socket"), std::string::npos) << p.output();
  }
  EXPECT_EQ(p.output().find("can_gateway ready"), std::string::npos);
}

TEST(CanGatewayService, ShippedConfigurationsLoad) {
  // Each shipped configuration gets as far as opening its bus (no CAN here,
  // or no such interface): everything before that is valid.
  for (const char* c : {"deploy/config/can_gateway.yaml", "deploy/config/can_gateway_curtis.yaml",
                        "deploy/config/can_gateway_vcan.yaml"}) {
    if (can::socketcan_available()) GTEST_SKIP() << "this kernel has CAN: the shipped interfaces may exist";
    Process p({testing::bin("can_gateway"), "--config", testing::source_path(c)}, testing::isolate_dds().env());
    EXPECT_EQ(p.wait(20s), exit_code::kUnavailable) << c << "\n" << p.output();
    EXPECT_NE(p.output().find("bus load"), std::string::npos) << c << "\n" << p.output();
  }
}

TEST(SimCanMode, DriveListWithAnotherGearboxIsRefused) {
  // The simulated drives' gearbox must be the gateway's, or the gateway's
  // wheel speeds would not be the wheels'.
  testing::TempDir dir;
  std::string list = "profile: " + testing::source_path("deploy/drives/cia402_velocity.yaml") + "\ndrives:\n";
  for (int i = 0; i < 4; ++i) {
    list += "  - {name: w" + std::to_string(i) + ", node_id: " + std::to_string(0x21 + i) + ", wheel: " + std::to_string(i) +
            ", direction: 1, gear_ratio: 24, encoder_counts_per_rev: 4096}\n";
  }
  dir.write("drives.yaml", list);
  std::ifstream in(testing::source_path("deploy/sim/sim_can.yaml"));
  std::stringstream text;
  text << in.rdbuf();
  std::string sim = text.str();
  sim.replace(sim.find("drives: ../drives/chassis_cia402.yaml"), 37, "drives: drives.yaml");
  sim.replace(sim.find("vehicle: ../vehicles/table1.yaml"), 32, "vehicle: " + testing::source_path("deploy/vehicles/table1.yaml"));
  sim.replace(sim.find("drive: drive_curtis1236.yaml"), 28, "drive: " + testing::source_path("deploy/sim/drive_curtis1236.yaml"));
  const auto cfg = dir.write("sim.yaml", sim);
  Process p({testing::bin("sim"), "--config", cfg}, testing::isolate_dds().env());
  EXPECT_EQ(p.wait(20s), exit_code::kConfig) << p.output();
  EXPECT_NE(p.output().find("can.drives: drive 'w0' has gear_ratio 24, the simulated drive's gearbox.ratio is 30"),
            std::string::npos)
      << p.output();
}

}  // namespace
}  // namespace chassis
