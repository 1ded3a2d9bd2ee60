// Drive profiles and drive lists from YAML: the shipped ones load, and every
// kind of mistake is refused with the file, the line and the key.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "chassis/canopen/profile.hpp"
#include "chassis/testing/process.hpp"

namespace chassis::canopen {
namespace {

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "test set-up: '" << from << "' not in the profile";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// The error a profile text gives, "" if it loads.
std::string error_of(const std::string& text) {
  try {
    load_profile(config::Node::parse(text, "p.yaml"));
  } catch (const config::Error& e) {
    return e.what();
  }
  return "";
}

const std::string& cia402() {
  static const std::string t = read(testing::source_path("deploy/drives/cia402_velocity.yaml"));
  return t;
}
const std::string& curtis() {
  static const std::string t = read(testing::source_path("deploy/drives/curtis_vcl_speed.yaml"));
  return t;
}

TEST(DriveProfile, ShippedCia402ProfileLoads) {
  const auto p = load_profile_file(testing::source_path("deploy/drives/cia402_velocity.yaml"));
  EXPECT_EQ(p->kind, DriveKind::Cia402);
  EXPECT_EQ(p->device_profile, 402);
  ASSERT_EQ(p->startup.size(), 3u);
  EXPECT_EQ(p->startup[0].object, (ObjectAddress{0x6060, 0}));
  EXPECT_EQ(p->startup[0].value, 3);
  EXPECT_EQ(p->heartbeat_period_ns, 50'000'000);
  EXPECT_TRUE(p->configure_heartbeat);
  ASSERT_EQ(p->rpdos.size(), 1u);
  EXPECT_EQ(p->rpdos[0].cob_id.resolve(0x21), 0x221u);
  EXPECT_EQ(p->rpdos[0].dlc, 6);
  const auto* tv = p->rpdo_field(Signal::TargetVelocity);
  ASSERT_NE(tv, nullptr);
  EXPECT_EQ(tv->offset, 2u) << "fields pack in order";
  EXPECT_EQ(tv->object, (ObjectAddress{0x60FF, 0}));
  EXPECT_EQ(p->tpdos[1].dlc, 8);
  EXPECT_EQ(p->tpdos[0].transmission, Transmission::Sync);
  EXPECT_NEAR(p->tpdo_field(Signal::Current)->scale, 0.1, 1e-12);
}

TEST(DriveProfile, ShippedCurtisProfileLoads) {
  const auto p = load_profile_file(testing::source_path("deploy/drives/curtis_vcl_speed.yaml"));
  EXPECT_EQ(p->kind, DriveKind::Vcl);
  EXPECT_FALSE(p->reset_on_startup);
  ASSERT_EQ(p->rpdos.size(), 1u);
  EXPECT_EQ(p->rpdos[0].dlc, 4);
  EXPECT_EQ(p->rpdos[0].fields[1].constant, 0x4850);
  EXPECT_EQ(p->tpdos[0].cob_id.resolve(0x26), 0x1A6u);
  EXPECT_EQ(p->tpdos[1].cob_id.resolve(0x26), 0x2A6u);
  EXPECT_EQ(p->tpdos[1].period_ns, 10'000'000);
  EXPECT_EQ(p->full_scale_rpm, 4100);
  EXPECT_EQ(p->fault_code.kind, FaultCodeSource::Kind::EmcyVendor);
  EXPECT_EQ(p->fault_name(72), "PDO_TIMEOUT");
  EXPECT_EQ(p->drive_watchdog_ns, 200'000'000);
}

TEST(DriveProfile, ShippedDriveListsLoad) {
  for (const char* list : {"deploy/drives/chassis_cia402.yaml", "deploy/drives/chassis_curtis.yaml"}) {
    const auto d = load_drives_file(testing::source_path(list));
    ASSERT_EQ(d.size(), 4u) << list;
    for (std::size_t i = 0; i < d.size(); ++i) EXPECT_EQ(d[i].wheel, static_cast<int>(i));
    EXPECT_EQ(d[2].direction, -1);
    EXPECT_NEAR(d[0].motor_from_wheel(1.0), 30.0, 1e-12);
    EXPECT_NEAR(d[2].wheel_from_motor(30.0), -1.0, 1e-12);
  }
}

TEST(DriveProfile, MistakesNameFileLineAndKey) {
  struct Case {
    const std::string* base;
    std::string from, to, expected;
  };
  const std::vector<Case> cases = {
      {&cia402(), "  period_ms: 50 ", "  perod_ms: 50 ", "heartbeat.period_ms: missing required key (did you mean 'perod_ms' on line 22?)"},
      {&cia402(), "type: int32, unit: rpm, min: -4500", "type: int32, unit: A, min: -4500",
       "rpdo[0].fields[1].unit: signal 'target_velocity' needs unit 'rpm', 'rad/s', 'counts/s', got 'A'"},
      {&cia402(), "{signal: controlword, object: \"0x6040:00\", type: uint16}",
       "{signal: controlword, object: \"0x6040:00\", type: int16}",
       "rpdo[0].fields[0].type: signal 'controlword' is a 16-bit word: type uint16, no scale or bias"},
      {&cia402(), "object: \"0x60FF:00\"", "object: \"60FF\"",
       "rpdo[0].fields[1].object: expected an object address INDEX:SUB in hex, like 0x6060:00"},
      {&cia402(), "cob_id: 0x200 + node", "cob_id: 0x900 + node", "rpdo[0].cob_id: expected an 11-bit COB-ID"},
      {&cia402(), "cob_id: 0x280 + node", "cob_id: 0x180 + node",
       "tpdo[1].cob_id: COB-ID 0x180 + node is used by another PDO of this profile"},
      {&cia402(), "{signal: position, object: \"0x6064:00\", type: int32, unit: counts}",
       "{signal: actual_velocity, object: \"0x6064:00\", type: int32, unit: rpm}",
       "tpdo[1].fields[0].signal: signal 'actual_velocity' is carried by another field already"},
      {&cia402(), "{signal: statusword, object: \"0x6041:00\", type: uint16}",
       "{signal: controlword, object: \"0x6041:00\", type: uint16}",
       "tpdo[0].fields[0].signal: signal 'controlword' flows to the drive: it belongs in an rpdo"},
      {&cia402(), "type: int8, value: 3,", "type: int8, value: 300,",
       "startup.writes[0].value: value does not fit in int8"},
      {&cia402(), "timeout_ms: 175", "timeout_ms: 40",
       "heartbeat.timeout_ms: the heartbeat timeout must exceed the heartbeat period"},
      {&cia402(), "kind: cia402", "kind: ds402", "kind: expected one of 'cia402', 'vcl'"},
      {&curtis(), "full_scale_rpm: 4100\n", "",
       "a throttle command needs full_scale_rpm (the motor speed of 100 %) to turn wheel speeds into throttle"},
      {&curtis(), "{signal: throttle, type: int16, offset: 0,", "{signal: throttle, type: int16, offset: 3,",
       "rpdo[0]: field 'throttle' (int16 at byte 3) does not fit in the 4 bytes of the frame"},
      {&curtis(), "{signal: throttle, type: int16, offset: 0,", "{signal: throttle, type: int16, offset: 1,",
       "rpdo[0]: fields 'throttle' and 'reset_code' overlap at byte 2"},
      {&curtis(), "{name: battery_soc, type: uint8, offset: 6, unit: \"%\", min: 0, max: 100}",
       "{name: battery_soc, type: uint16, offset: 6, unit: \"%\", min: 0, max: 100}",
       "tpdo[0]: field 'battery_soc' (uint16 at byte 6) does not fit in the 7 bytes of the frame"},
      {&curtis(), "{name: reset_code, type: uint16, offset: 2, value: 0x4850}", "{name: reset_code, type: uint16, offset: 2}",
       "rpdo[0].fields[1]: field 'reset_code' in an rpdo needs a signal or a constant value"},
      {&curtis(), "unit: degC, scale: 0.1, min: -40, max: 150}", "unit: degC, scale: 0, min: -40, max: 150}",
       "tpdo[1].fields[2].scale: expected a number with magnitude in [0.000001, 1000000], got '0'"},
      {&curtis(), "    period_ms: 10\n", "", "tpdo[1].period_ms: missing required key"},
      {&curtis(), "{signal: actual_velocity, name: motor_rpm,", "{name: motor_rpm,",
       "tpdo: no tpdo field carries signal actual_velocity"},
  };
  for (const auto& c : cases) {
    const std::string err = error_of(replace(*c.base, c.from, c.to));
    EXPECT_NE(err.find(c.expected), std::string::npos) << "changed '" << c.from << "'\n  got: " << err;
    EXPECT_EQ(err.rfind("p.yaml:", 0), 0u) << "names the file and line: " << err;
  }
}

TEST(DriveProfile, ErrorLinesPointAtTheMistake) {
  const std::string text = replace(cia402(), "type: int32, unit: rpm, min: -4500", "type: int32, unit: A, min: -4500");
  const std::string err = error_of(text);
  // The line of the `unit` value in the shipped file.
  std::istringstream in(cia402());
  std::string line;
  int n = 0, expected = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.find("signal: target_velocity") != std::string::npos) expected = n;
  }
  EXPECT_EQ(err.rfind("p.yaml:" + std::to_string(expected) + ":", 0), 0u) << err;
}

TEST(DriveList, MistakesAreRefused) {
  testing::TempDir dir;
  const std::string profile = testing::source_path("deploy/drives/cia402_velocity.yaml");
  auto list = [&](const std::string& drives) {
    return dir.write("drives.yaml", "profile: " + profile + "\ndrives:\n" + drives);
  };
  auto error_of_list = [&](const std::string& path) -> std::string {
    try {
      load_drives_file(path);
    } catch (const config::Error& e) {
      return e.what();
    }
    return "";
  };
  const std::string ok =
      "  - {name: a, node_id: 1, wheel: 0, direction: 1, gear_ratio: 10, encoder_counts_per_rev: 4096}\n"
      "  - {name: b, node_id: 2, wheel: 1, direction: 1, gear_ratio: 10, encoder_counts_per_rev: 4096}\n"
      "  - {name: c, node_id: 3, wheel: 2, direction: -1, gear_ratio: 10, encoder_counts_per_rev: 4096}\n";
  EXPECT_NE(error_of_list(list(ok)).find("drives: expected 4 drives (one per wheel), got 3"), std::string::npos);
  EXPECT_NE(error_of_list(list(ok + "  - {name: d, node_id: 3, wheel: 3, direction: -1, gear_ratio: 10, encoder_counts_per_rev: 4096}\n"))
                .find("drives[3].node_id: node id 3 is used by another drive"),
            std::string::npos);
  EXPECT_NE(error_of_list(list(ok + "  - {name: d, node_id: 4, wheel: 2, direction: -1, gear_ratio: 10, encoder_counts_per_rev: 4096}\n"))
                .find("drives[3].wheel: wheel 2 has another drive already"),
            std::string::npos);
  EXPECT_NE(error_of_list(list(ok + "  - {name: d, node_id: 4, wheel: 3, direction: 2, gear_ratio: 10, encoder_counts_per_rev: 4096}\n"))
                .find("drives[3].direction: expected one of -1, 1, got '2'"),
            std::string::npos);
  EXPECT_NE(error_of_list(list(ok + "  - {name: d, node_id: 4, wheel: 3, direction: -1, gear_ratio: 10}\n"))
                .find("gives field 'position' in encoder counts: this drive needs encoder_counts_per_rev > 0"),
            std::string::npos);
  EXPECT_NE(error_of_list(list(ok + "  - {name: d, node_id: 128, wheel: 3, direction: -1, gear_ratio: 10, encoder_counts_per_rev: 1}\n"))
                .find("node_id: expected an integer in [1, 127]"),
            std::string::npos);
  EXPECT_EQ(error_of_list(list(ok + "  - {name: d, node_id: 4, wheel: 3, direction: -1, gear_ratio: 10, encoder_counts_per_rev: 4096}\n")), "");
  // A profile with a mistake is reported where the mistake is, in the profile's own file.
  const std::string bad = dir.write("bad_profile.yaml", replace(cia402(), "kind: cia402", "kind: ds402"));
  const std::string path = dir.write("drives2.yaml", "profile: bad_profile.yaml\ndrives:\n" + ok);
  EXPECT_NE(error_of_list(path).find(bad + ":"), std::string::npos) << error_of_list(path);
}

}  // namespace
}  // namespace chassis::canopen
