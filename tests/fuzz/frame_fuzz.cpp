// Fuzz target: arbitrary CAN traffic into every decoder on both sides of the
// bus — the gateway (its dispatch, every DriveLink: heartbeat, EMCY, SDO,
// TPDO decoding, error frames) configured with a shipped profile, and a
// simulated drive (NMT, SYNC, SDO server, RPDO decoding) — plus the
// stand-alone parsers. Nothing may crash, hang, read out of bounds or trip
// a sanitizer, whatever the frames say.
//
// Input: byte 0 picks the configuration (CiA 402 or Curtis VCL), then
// records of 14 bytes: flags (bit 0 extended, 1 remote, 2 error frame, 3
// "to the drive side", 4..7 time advance in ms), 4 bytes identifier (LE),
// 1 byte dlc (any value, 9..255 included), 8 data bytes.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "chassis/can/error_frame.hpp"
#include "chassis/can/frame.hpp"
#include "chassis/can/virtual_bus.hpp"
#include "chassis/canopen/protocol.hpp"
#include "chassis/canopen/sdo.hpp"
#include "chassis/canopen_sim/virtual_drive.hpp"
#include "gateway.hpp"

#ifndef CHASSIS_SOURCE_DIR
#error "CHASSIS_SOURCE_DIR must be defined by the build"
#endif

namespace {

using namespace chassis;

struct NullOutputs final : can_gateway::Outputs {
  std::size_t n = 0;
  void wheel_state(msg::WheelState& s) override { n += s.status[0]; }
  void diagnostic(msg::DiagnosticLevel, const std::string& key, std::uint32_t, const std::string& m) override {
    n += key.size() + m.size();
  }
  void estop(bool, const std::string& reason) override { n += reason.size(); }
};

const can_gateway::GatewayConfig& gateway_config(int which) {
  static const auto load = [](const char* file) {
    const std::string path = std::string(CHASSIS_SOURCE_DIR) + "/deploy/config/" + file;
    const auto root = config::Node::load_file(path);
    return can_gateway::load_config(root, [&](const std::string& p) {
      return std::filesystem::path(path).parent_path() / p;
    });
  };
  static const can_gateway::GatewayConfig cia402 = load("can_gateway.yaml");
  static const can_gateway::GatewayConfig curtis = load("can_gateway_curtis.yaml");
  return which == 0 ? cia402 : curtis;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const auto& cfg = gateway_config(data[0] & 1);
  can::VirtualBus bus;
  auto gw_bus = bus.open("gateway");
  NullOutputs out;
  can_gateway::Gateway gateway(cfg, *gw_bus, out);
  std::int64_t now = 1'000'000'000;
  gateway.start(now);

  canopen_sim::FirstOrderPlant plant;
  canopen_sim::VirtualDrive drive(cfg.drives.front(), plant);
  std::vector<can::Frame> drive_out;
  drive.power_on(now, drive_out);

  // An SDO client in the middle of a segmented upload, to meet stray responses.
  canopen::SdoClient client(cfg.drives.front().node, 100'000'000);
  client.start_upload({0x1008, 0}, now);

  msg::MotorCommands cmd{};
  cmd.enable = true;
  cmd.speed_radps = {1, -1, 2, -2};

  std::vector<can::Frame> to_gateway;
  for (std::size_t at = 1; at + 14 <= size; at += 14) {
    const std::uint8_t flags = data[at];
    can::Frame f;
    f.extended = (flags & 1) != 0;
    f.remote = (flags & 2) != 0;
    f.error = (flags & 4) != 0;
    std::uint32_t id = 0;
    std::memcpy(&id, data + at + 1, 4);
    f.id = f.extended || f.error ? id & can::kMaxExtendedId : id & 0x7FF;
    f.dlc = data[at + 5];
    std::memcpy(f.data.data(), data + at + 6, 8);
    now += static_cast<std::int64_t>(flags >> 4) * 1'000'000;
    f.stamp_ns = now;

    // Stand-alone parsers.
    (void)canopen::parse_nmt(f);
    (void)canopen::parse_heartbeat(f);
    (void)canopen::parse_emcy(f);
    (void)can::decode_error_frame(f);
    (void)can::invalid_reason(f);
    (void)can::parse_frame(can::to_string(f));
    if (auto r = client.on_frame(f, now)) (void)r;

    if ((flags & 8) != 0) {
      drive.on_frame(f, now, drive_out);
      drive.poll(now, drive_out);
      drive_out.clear();
    } else {
      to_gateway.push_back(f);
      gateway.on_frames(to_gateway, now);
      to_gateway.clear();
    }
    if ((flags & 0xF0) == 0xF0) {
      cmd.speed_radps[0] = static_cast<double>(static_cast<std::int8_t>(data[at + 6]));
      gateway.command(cmd, now);
    }
    if ((flags & 0xF8) == 0xE8) gateway.reset(now);
    gateway.tick(now);
  }
  return static_cast<int>(out.n & 0);  // libFuzzer wants 0
}
