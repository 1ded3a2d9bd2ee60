// A simulated drive on a CAN bus: a CANopen node that speaks a drive profile
// the way the real drive would — NMT with boot-up, heartbeat producer, an SDO
// server over its object dictionary, PDOs mapped through the CiA 301 mapping
// objects when the profile says the master configures them (or fixed, as a
// VCL program has them), CiA 402 device state machine, EMCY, its own RPDO
// watchdog — in front of a plant that turns a speed command into motion.
//
// The gateway (the master side, libs/canopen) cannot tell it from the real
// thing except by what its plant does; the sim service puts the chassis
// dynamics behind it, tests a first-order motor.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "chassis/can/bus.hpp"
#include "chassis/canopen/cia402.hpp"
#include "chassis/canopen/pdo.hpp"
#include "chassis/canopen/profile.hpp"
#include "chassis/canopen/protocol.hpp"
#include "chassis/canopen/sdo.hpp"
#include "chassis/canopen_sim/drive_plant.hpp"

namespace chassis::canopen_sim {

class Dictionary;

class VirtualDrive {
 public:
  VirtualDrive(canopen::DriveConfig config, DrivePlant& plant);
  ~VirtualDrive();
  VirtualDrive(const VirtualDrive&) = delete;
  VirtualDrive& operator=(const VirtualDrive&) = delete;

  [[nodiscard]] canopen::NodeId node() const { return config_.node; }
  [[nodiscard]] const canopen::DriveConfig& config() const { return config_; }

  // Power-on: the boot-up message, then pre-operational.
  void power_on(std::int64_t now_ns, std::vector<can::Frame>& out);
  void on_frame(const can::Frame& f, std::int64_t now_ns, std::vector<can::Frame>& out);
  // The drive's cycle: plant command, heartbeat, event TPDOs, watchdog.
  void poll(std::int64_t now_ns, std::vector<can::Frame>& out);

  // ---- fault injection ----
  // A fault (EMCY code for CiA 402, fault code for VCL) with its EMCY.
  // A latched fault clears on a fault reset (CiA 402) or clear_fault().
  void inject_fault(std::uint16_t code, std::int64_t now_ns, std::vector<can::Frame>& out);
  void clear_fault(std::int64_t now_ns, std::vector<can::Frame>& out);
  // Sends nothing at all, answers nothing (unplugged, dead).
  void set_silent(bool on) { silent_ = on; }
  // NMT reset node and reset communication are ignored (a node that never boots again).
  void set_ignore_reset(bool on) { ignore_reset_ = on; }
  // SDO writes to this object are refused with this abort code.
  void refuse_write(canopen::ObjectAddress a, std::uint32_t abort_code);

  // ---- observation ----
  [[nodiscard]] canopen::NmtState nmt_state() const { return nmt_; }
  [[nodiscard]] canopen::cia402::State state402() const { return device_.state(); }
  [[nodiscard]] std::uint16_t fault_code() const { return fault_code_; }
  [[nodiscard]] double target_motor_radps() const { return target_radps_; }
  [[nodiscard]] std::uint64_t rpdos_received() const { return rpdos_received_; }
  [[nodiscard]] std::uint64_t bad_rpdos() const { return bad_rpdos_; }
  [[nodiscard]] std::int8_t mode_of_operation() const;
  // Whether the drive's power stage follows the command now.
  [[nodiscard]] bool following() const;

 private:
  struct Mapped {
    canopen::ObjectAddress object;
    const canopen::PdoField* field;  // the profile field that gives the object its meaning
    std::size_t offset;
  };
  struct Pdo {
    const canopen::PdoLayout* layout = nullptr;  // the profile's description
    bool receive = false;
    bool configurable = false;  // through 0x14xx/0x16xx/0x18xx/0x1Axx
    bool valid = false;        // COB-ID bit 31 clear
    std::uint32_t cob_id = 0;
    std::uint8_t type = 255;   // transmission type
    std::uint16_t event_ms = 0;
    std::vector<Mapped> map;   // what the frame carries
    std::int64_t next_event_ns = 0;
    int sync_count = 0;
    std::optional<can::Frame> pending;  // synchronous RPDO, applied at the next SYNC
    std::int64_t last_rx_ns = 0;
  };

  // The object dictionary, built by the constructor (virtual_drive_objects.cpp).
  void add_communication_objects();
  void add_cia402_objects();
  void bind_profile_objects();
  void add_pdos();
  void add_pdo_objects(std::size_t pdo);
  // CiA 301 §7.5.2.35: a PDO's COB-ID written valid takes the mapping as it stands.
  std::uint32_t on_pdo_cob_id(std::size_t pdo, std::uint16_t map_index, std::uint64_t value);

  void boot(std::int64_t now_ns, std::vector<can::Frame>& out, bool communication_only);
  void set_nmt(canopen::NmtState s);
  void apply_rpdo(Pdo& p, const can::Frame& f, std::int64_t now_ns, std::vector<can::Frame>& out);
  can::Frame build_tpdo(const Pdo& p) const;
  [[nodiscard]] double signal_value(const canopen::PdoField& f) const;
  void raise_fault(std::uint16_t code, std::int64_t now_ns, std::vector<can::Frame>& out);
  void send_emcy(std::uint16_t code, std::vector<can::Frame>& out);
  [[nodiscard]] std::uint16_t watchdog_fault_code() const;

  canopen::DriveConfig config_;
  const canopen::DriveProfile& profile_;
  DrivePlant& plant_;
  std::unique_ptr<Dictionary> od_;
  std::unique_ptr<canopen::SdoServer> sdo_;
  std::vector<Pdo> pdos_;
  canopen::cia402::Device device_;
  canopen::NmtState nmt_ = canopen::NmtState::BootUp;
  canopen::PeriodicSchedule heartbeat_;
  bool powered_ = false;
  bool silent_ = false;
  bool ignore_reset_ = false;
  double target_radps_ = 0;          // CiA 402: from 0x60FF
  double throttle_ = 0;              // VCL: -1..1
  std::uint16_t fault_code_ = 0;     // active fault, 0 = none
  bool fault_latched_ = false;       // injected: stays until reset/clear
  bool watchdog_fault_ = false;
  std::uint64_t rpdos_received_ = 0;
  std::uint64_t bad_rpdos_ = 0;
  std::int64_t last_rpdo_ns_ = 0;
  std::int64_t now_ns_ = 0;
};

}  // namespace chassis::canopen_sim
