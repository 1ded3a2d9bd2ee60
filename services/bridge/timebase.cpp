#include "timebase.hpp"

namespace chassis::bridge {

void TimeBase::on_replay_status(const msg::ReplayStatus& s, std::int64_t mono_ns) {
  std::lock_guard lock(m_);
  heard_mono_ns_ = mono_ns;
  active_ = s.state != msg::ReplayState::Finished && s.recording_time_ns != 0;
  playing_ = s.state == msg::ReplayState::Playing;
  rate_ = s.rate > 0 ? s.rate : 1.0;
  anchor_wall_ns_ = s.header.stamp_ns;
  anchor_recording_ns_ = s.recording_time_ns;
  file_ = s.file.str();
}

bool TimeBase::replaying_locked(std::int64_t mono_ns) const {
  return active_ && mono_ns - heard_mono_ns_ <= silence_ns_;
}

bool TimeBase::replaying(std::int64_t mono_ns) const {
  std::lock_guard lock(m_);
  return replaying_locked(mono_ns);
}

std::string TimeBase::replay_file(std::int64_t mono_ns) const {
  std::lock_guard lock(m_);
  return replaying_locked(mono_ns) ? file_ : std::string();
}

std::int64_t TimeBase::at(std::int64_t wall_ns, std::int64_t mono_ns) const {
  std::lock_guard lock(m_);
  if (!replaying_locked(mono_ns)) return wall_ns;
  if (!playing_) return anchor_recording_ns_;
  return anchor_recording_ns_ + static_cast<std::int64_t>(static_cast<double>(wall_ns - anchor_wall_ns_) * rate_);
}

}  // namespace chassis::bridge
