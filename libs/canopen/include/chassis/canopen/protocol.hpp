// CiA 301 (CANopen application layer) basics: the predefined connection set
// (COB-IDs), NMT commands and states, heartbeat, SYNC, EMCY.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "chassis/can/frame.hpp"

namespace chassis::canopen {

using NodeId = std::uint8_t;  // 1..127
inline constexpr NodeId kMaxNodeId = 127;

// CiA 301 §7.3.5, the predefined connection set.
namespace cob {
inline constexpr std::uint32_t kNmt = 0x000;
inline constexpr std::uint32_t kSync = 0x080;
inline constexpr std::uint32_t kEmcy = 0x080;       // + node
inline constexpr std::uint32_t kTpdo1 = 0x180;      // + node, TPDO2..4: 0x280, 0x380, 0x480
inline constexpr std::uint32_t kRpdo1 = 0x200;      // + node, RPDO2..4: 0x300, 0x400, 0x500
inline constexpr std::uint32_t kSdoTx = 0x580;      // + node: server -> client
inline constexpr std::uint32_t kSdoRx = 0x600;      // + node: client -> server
inline constexpr std::uint32_t kHeartbeat = 0x700;  // + node (also boot-up, node guarding)
inline constexpr std::uint32_t tpdo(int n, NodeId node) { return 0x180u + 0x100u * static_cast<std::uint32_t>(n - 1) + node; }
inline constexpr std::uint32_t rpdo(int n, NodeId node) { return 0x200u + 0x100u * static_cast<std::uint32_t>(n - 1) + node; }
}  // namespace cob

// A small result type: a value, or why the input was refused.
template <class T>
struct Result {
  std::optional<T> value;
  std::string error;  // set when value is empty
  explicit operator bool() const { return value.has_value(); }
  const T& operator*() const { return *value; }
  const T* operator->() const { return &*value; }
  static Result ok(T v) { return {std::move(v), {}}; }
  static Result fail(std::string why) { return {std::nullopt, std::move(why)}; }
};

// ---- NMT (CiA 301 §7.2.8.3.1) -------------------------------------------------

enum class NmtCommand : std::uint8_t {
  Start = 0x01,
  Stop = 0x02,
  EnterPreOperational = 0x80,
  ResetNode = 0x81,
  ResetCommunication = 0x82,
};

enum class NmtState : std::uint8_t {
  BootUp = 0x00,  // only ever in the boot-up message
  Stopped = 0x04,
  Operational = 0x05,
  PreOperational = 0x7F,
};

std::string_view to_string(NmtCommand c);
std::string_view to_string(NmtState s);

// node 0 addresses every node.
can::Frame make_nmt(NmtCommand command, NodeId node);
struct NmtRequest {
  NmtCommand command;
  NodeId node;
};
Result<NmtRequest> parse_nmt(const can::Frame& f);

// ---- heartbeat (CiA 301 §7.2.8.3.2.2) ---------------------------------------

struct Heartbeat {
  NodeId node = 0;
  NmtState state = NmtState::BootUp;
};
can::Frame make_heartbeat(NodeId node, NmtState state);
// For frames on 0x701..0x77F: one data byte with a known state.
Result<Heartbeat> parse_heartbeat(const can::Frame& f);
// The same without saying why not: allocates nothing (the real-time path).
std::optional<Heartbeat> heartbeat_of(const can::Frame& f);

// The consumer side for one node: a node that was heard and then stays
// silent longer than the timeout has failed; a boot-up message from a node
// that was running means it reset behind our back.
class HeartbeatMonitor {
 public:
  explicit HeartbeatMonitor(std::int64_t timeout_ns = 0) : timeout_ns_(timeout_ns) {}
  void set_timeout(std::int64_t timeout_ns) { timeout_ns_ = timeout_ns; }
  [[nodiscard]] std::int64_t timeout_ns() const { return timeout_ns_; }

  enum class Event { None, First, BootUp, StateChanged };
  Event on_heartbeat(const Heartbeat& h, std::int64_t now_ns);

  // Starts the clock for a node not heard yet (after NMT reset, say): it
  // counts as silent from `now_ns` on.
  void expect_from(std::int64_t now_ns);
  // Silent for longer than the timeout since it was last heard (or expected).
  [[nodiscard]] bool timed_out(std::int64_t now_ns) const;
  [[nodiscard]] std::optional<NmtState> state() const { return state_; }
  [[nodiscard]] std::int64_t last_seen_ns() const { return last_ns_; }
  void forget();

 private:
  std::int64_t timeout_ns_;
  std::int64_t last_ns_ = 0;
  bool armed_ = false;
  std::optional<NmtState> state_;
};

// ---- periodic producers: SYNC, our own heartbeat ----------------------------

// Due times on an absolute grid (start + k * period), so the period holds
// on average however late each poll is; a poll that misses whole periods
// skips them rather than sending a burst.
class PeriodicSchedule {
 public:
  PeriodicSchedule() = default;
  PeriodicSchedule(std::int64_t period_ns, std::int64_t start_ns) : period_ns_(period_ns), next_ns_(start_ns) {}
  [[nodiscard]] bool enabled() const { return period_ns_ > 0; }
  [[nodiscard]] std::int64_t period_ns() const { return period_ns_; }
  [[nodiscard]] std::int64_t next_ns() const { return next_ns_; }
  // True (once per period) when the next due time has come.
  bool due(std::int64_t now_ns);

 private:
  std::int64_t period_ns_ = 0;
  std::int64_t next_ns_ = 0;
};

// SYNC (CiA 301 §7.2.5): no data, or a counter 1..max when the
// synchronous counter overflow value (0x1019) is set.
can::Frame make_sync(std::optional<std::uint8_t> counter = std::nullopt);

// ---- EMCY (CiA 301 §7.2.7) ----------------------------------------------------

struct Emergency {
  NodeId node = 0;
  std::uint16_t error_code = 0;  // 0x0000: error reset / no error
  std::uint8_t error_register = 0;  // object 0x1001
  std::array<std::uint8_t, 5> vendor{};  // manufacturer-specific error field
};
can::Frame make_emcy(const Emergency& e);
// For frames on 0x081..0x0FF: exactly 8 data bytes.
Result<Emergency> parse_emcy(const can::Frame& f);
// The same without saying why not: allocates nothing (the real-time path).
std::optional<Emergency> emcy_of(const can::Frame& f);

// "0x2310 current, device output side" — the class of an emergency error
// code after CiA 301 Table 21 (and the CiA 402 codes a drive commonly sends).
std::string describe_emcy_code(std::uint16_t code);
// "generic, current, temperature" — the bits of the error register (0x1001).
std::string describe_error_register(std::uint8_t reg);

}  // namespace chassis::canopen
