// The bridge's clock, which its clients show as "now" and against which
// every message is stamped: the stack's clock (CLOCK_REALTIME, what every
// header.stamp_ns is on) live, the recording's clock while a replay runs.
//
// A replayer (services/logger) latches a ReplayStatus about twice a second
// carrying where its schedule stands on the recording's clock at the
// status's own stamp; between two, the bridge carries it on at the replay's
// rate. The replay counts as running while its status says PLAYING or
// PAUSED and the last one is under `silence_ns` old; then the live clock
// is back.
//
// Thread-safe: DDS threads stamp samples while the status reader updates it.
#pragma once

#include <cstdint>
#include <mutex>
#include <string>

#include "chassis/msg/types.hpp"

namespace chassis::bridge {

class TimeBase {
 public:
  explicit TimeBase(std::int64_t silence_ns = 2'000'000'000) : silence_ns_(silence_ns) {}

  // A ReplayStatus taken at `mono_ns` (CLOCK_MONOTONIC).
  void on_replay_status(const msg::ReplayStatus& s, std::int64_t mono_ns);

  // The bridge's time for something that happens at wall clock `wall_ns`
  // and monotonic `mono_ns`.
  [[nodiscard]] std::int64_t at(std::int64_t wall_ns, std::int64_t mono_ns) const;
  // Whether a replay's clock is in force at `mono_ns`.
  [[nodiscard]] bool replaying(std::int64_t mono_ns) const;
  // The file being replayed ("" live).
  [[nodiscard]] std::string replay_file(std::int64_t mono_ns) const;

 private:
  [[nodiscard]] bool replaying_locked(std::int64_t mono_ns) const;

  mutable std::mutex m_;
  std::int64_t silence_ns_;
  bool active_ = false;       // the last status said PLAYING or PAUSED with a known time
  bool playing_ = false;
  double rate_ = 1.0;
  std::int64_t anchor_wall_ns_ = 0;       // the status's header.stamp_ns
  std::int64_t anchor_recording_ns_ = 0;  // the recording's clock then
  std::int64_t heard_mono_ns_ = 0;
  std::string file_;
};

}  // namespace chassis::bridge
