// The master's side of one drive: its start-up (NMT reset and boot-up, SDO
// configuration, NMT start, CiA 402 enable), its commands (RPDOs encoded
// from the profile), its telemetry (TPDOs decoded, EMCY, heartbeat), and the
// faults that end its run. Event-driven like the protocol pieces under it:
// frames in, time in, frames out. No threads, no DDS.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "chassis/can/bus.hpp"
#include "chassis/canopen/cia402.hpp"
#include "chassis/canopen/pdo.hpp"
#include "chassis/canopen/profile.hpp"
#include "chassis/canopen/protocol.hpp"
#include "chassis/canopen/sdo.hpp"

namespace chassis::canopen {

// What the master asks of one drive this cycle.
struct DriveCommand {
  enum class Mode : std::uint8_t {
    Run,        // follow the speed command
    Hold,       // enabled, zero speed
    QuickStop,  // CiA 402 quick stop; a VCL drive gets zero throttle
    Disable,    // zero speed, then torque off (CiA 402: switched on)
  };
  Mode mode = Mode::Hold;
  double motor_speed_radps = 0;      // Run: motor side
  std::optional<double> throttle;    // Run: -1..1 when the upstream commanded a throttle
};

struct DriveTelemetry {
  double speed_radps = 0;          // motor side, SI
  double position_rad = 0;         // motor side, accumulated
  double current_a = 0;
  double temperature_c = 0;        // controller
  double motor_temperature_c = 0;
  std::uint16_t statusword = 0;
  cia402::State state402 = cia402::State::NotReadyToSwitchOn;
  std::optional<NmtState> nmt;
  std::uint16_t fault_code = 0;    // 0 = none
  bool enabled = false;            // follows commands
  bool fault = false;
  bool warning = false;
  bool quick_stop = false;
  bool stale = true;               // some TPDO is older than its timeout
  std::int64_t updated_ns = 0;     // newest TPDO (CLOCK_MONOTONIC, the frame's receive time)
};

enum class LinkPhase : std::uint8_t { Idle, Booting, Configuring, Starting, Enabling, Running, Failed };
std::string_view to_string(LinkPhase p);

enum class FailureKind : std::uint8_t {
  None,
  Startup,         // start-up did not complete
  DriveFault,      // the drive reports a fault (statusword, EMCY, fault code)
  HeartbeatLost,   // silent longer than the heartbeat timeout
  UnexpectedBoot,  // a boot-up message: it reset by itself
  LeftOperational, // its heartbeat says it left NMT operational
};
std::string_view to_string(FailureKind k);

// A problem with one drive that does not end its run, as a fixed-size
// record: what happened and the frame or values it is about. Made on the
// real-time thread without a string; the text for a person is made from it
// elsewhere (DriveLink::describe).
enum class ReportKind : std::uint8_t {
  TpdoStale,           // a TPDO older than its timeout
  FrameExtended,       // an extended frame on this node's filter
  HeartbeatMalformed,
  EmcyMalformed,
  Emcy,                // an EMCY that is not (yet) a fault
  SdoUnexpected,       // an SDO response outside a transfer
  FrameUnexpected,     // a COB-ID of this node the profile does not describe
  TpdoRemote,
  TpdoDlc,
  TpdoEarly,           // before NMT start
  TpdoRange,           // a field outside its range
  CommandClamped,      // a command beyond an RPDO field's range
};
inline constexpr std::size_t kReportKinds = 12;
// "tpdo.stale", "frame.extended", ...: the last part of the diagnostic key.
std::string_view to_string(ReportKind k);

struct LinkReport {
  ReportKind kind = ReportKind::TpdoStale;
  std::uint64_t count = 0;     // how often, since the link was made
  can::Frame frame{};          // the frame it is about, where there is one
  std::int16_t pdo = -1;       // TpdoStale, TpdoRemote/Dlc/Early/Range: the profile's TPDO; CommandClamped: its RPDO
  std::int16_t field = -1;     // TpdoRange: the field of that PDO
  std::int64_t age_ns = 0;     // TpdoStale
  double value = 0;            // TpdoRange: the value; CommandClamped: the command, motor rpm
  std::int64_t raw = 0;        // TpdoRange
};

struct LinkCounters {
  std::uint64_t frames = 0;
  std::uint64_t tpdos = 0;
  std::uint64_t bad_frames = 0;      // malformed: wrong DLC, remote, unparsable
  std::uint64_t out_of_range = 0;    // TPDO values outside their field's range
  std::uint64_t unexpected = 0;      // COB-IDs of this node the profile does not know
  std::uint64_t emcy = 0;
  std::uint64_t commands_clamped = 0;
};

class DriveLink {
 public:
  // sync_period_ns: the master's SYNC period (0: no SYNC); control_period_ns:
  // how often command() is called. Both set the TPDO staleness timeouts.
  DriveLink(DriveConfig config, std::int64_t sync_period_ns, std::int64_t control_period_ns);

  [[nodiscard]] const DriveConfig& config() const { return config_; }
  [[nodiscard]] const std::string& name() const { return config_.name; }
  // "drive 'wheel2' (node 0x22)"
  [[nodiscard]] const std::string& label() const { return label_; }

  // Receive filters: every COB-ID of this node id (function code 0..15),
  // plus absolute COB-IDs of the profile.
  [[nodiscard]] std::vector<can::Filter> filters() const;
  // Every standard COB-ID this link expects to receive.
  [[nodiscard]] std::vector<std::uint32_t> rx_cob_ids() const;

  // Full start-up: NMT, SDO configuration, start, enable.
  void start(std::int64_t now_ns);
  // After a fault, on an explicit reset: a CiA 402 fault reset (or a VCL
  // drive's fault clearing) when the drive is still operational on the bus,
  // a full start() otherwise.
  void recover(std::int64_t now_ns);

  // A frame on one of this drive's COB-IDs.
  void on_frame(const can::Frame& f, std::int64_t now_ns);
  // Time passes: SDO/boot/enable timeouts, heartbeat and staleness checks.
  // Frames to send (NMT, SDO) are appended to `out`.
  void poll(std::int64_t now_ns, std::vector<can::Frame>& out);
  // This cycle's RPDO frames (while PDOs are live: from NMT start on).
  void command(const DriveCommand& c, std::int64_t now_ns, std::vector<can::Frame>& out);

  [[nodiscard]] LinkPhase phase() const { return phase_; }
  [[nodiscard]] bool running() const { return phase_ == LinkPhase::Running; }
  [[nodiscard]] bool failed() const { return phase_ == LinkPhase::Failed; }
  [[nodiscard]] FailureKind failure_kind() const { return failure_kind_; }
  // Why it failed, ready for an operator: "drive 'wheel2' (node 0x22): no
  // boot-up message within 3000 ms after NMT reset node (...)".
  [[nodiscard]] const std::string& failure() const { return failure_; }
  [[nodiscard]] const DriveTelemetry& telemetry() const { return telemetry_; }
  [[nodiscard]] const LinkCounters& counters() const { return counters_; }
  // Every TPDO sent on SYNC has arrived with a receive time at or after t
  // (true when none is sent on SYNC): the set for one SYNC is complete.
  [[nodiscard]] bool synced_since(std::int64_t t) const;
  // Whether a throttle command can be turned into this drive's command.
  [[nodiscard]] bool accepts_throttle() const;

  // Problems since the last drain, the latest of each kind with how often it
  // happened: fn(const LinkReport&). Allocates nothing.
  template <class Fn>
  void drain_reports(Fn&& fn) {
    for (std::size_t k = 0; fresh_ != 0; ++k) {
      if ((fresh_ >> k & 1u) == 0) continue;
      fresh_ &= ~(1u << k);
      fn(reports_[k]);
    }
  }
  // The report's diagnostic key ("wheel2.tpdo.dlc") and its text for a person.
  // They read only what the constructor set, so any thread may call them
  // while the link runs on another.
  [[nodiscard]] std::string report_key(const LinkReport& r) const;
  [[nodiscard]] std::string describe(const LinkReport& r) const;

 private:
  struct SdoStep {
    bool read_device_type = false;
    SdoWrite write;
  };
  struct TpdoState {
    const PdoLayout* layout;
    std::uint32_t cob_id;
    std::int64_t timeout_ns;
    std::int64_t last_ns = 0;
  };

  void fail(FailureKind kind, std::string why);
  LinkReport& report(ReportKind kind);
  void begin_configuring(std::int64_t now_ns, std::vector<can::Frame>& out);
  void next_sdo(std::int64_t now_ns, std::vector<can::Frame>& out);
  void on_heartbeat(const Heartbeat& h, std::int64_t now_ns);
  void on_emcy(const Emergency& e, const can::Frame& f);
  void on_tpdo(std::size_t index, const can::Frame& f);
  [[nodiscard]] std::uint16_t vendor_fault_code(const Emergency& e) const;
  [[nodiscard]] std::string emcy_text(const Emergency& e) const;
  void update_flags();
  [[nodiscard]] std::string fault_text() const;

  DriveConfig config_;
  const DriveProfile& profile_;
  std::string label_;
  std::string key_prefix_;
  std::int64_t sync_period_ns_;
  std::int64_t control_period_ns_;

  LinkPhase phase_ = LinkPhase::Idle;
  FailureKind failure_kind_ = FailureKind::None;
  std::string failure_;
  std::int64_t phase_deadline_ns_ = 0;
  std::int64_t phase_started_ns_ = 0;
  bool boot_seen_ = false;
  bool nmt_sent_ = false;
  bool pdos_live_ = false;
  bool allow_fault_reset_ = false;
  bool fault_reset_done_ = false;

  HeartbeatMonitor heartbeat_;
  SdoClient sdo_;
  std::vector<SdoStep> sdo_steps_;
  std::size_t sdo_next_ = 0;
  cia402::Master master402_;
  std::vector<TpdoState> tpdos_;
  std::int64_t last_position_stamp_ns_ = 0;
  std::optional<Emergency> last_emcy_;
  std::int64_t now_ns_ = 0;
  std::vector<can::Frame> pending_;  // requests produced while handling a frame

  DriveTelemetry telemetry_;
  LinkCounters counters_;
  std::array<LinkReport, kReportKinds> reports_{};  // the latest of each kind
  std::uint32_t fresh_ = 0;                          // bit k: reports_[k] not drained yet
};

}  // namespace chassis::canopen
