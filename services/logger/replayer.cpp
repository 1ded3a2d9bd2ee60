#include "replayer.hpp"

#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <stdexcept>

#include "chassis/core/clock.hpp"
#include "chassis/core/log.hpp"
#include "chassis/service/topics.hpp"

namespace chassis::logger {

namespace {

std::int64_t seconds_ns(double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); }

std::string_view state_name(msg::ReplayState s) {
  switch (s) {
    case msg::ReplayState::Playing: return "playing";
    case msg::ReplayState::Paused: return "paused";
    case msg::ReplayState::Finished: return "finished";
  }
  return "?";
}

// Raw terminal input for the keyboard controls, restored on destruction.
class RawTerminal {
 public:
  RawTerminal() {
    if (tcgetattr(STDIN_FILENO, &saved_) != 0) return;
    termios t = saved_;
    t.c_lflag &= ~static_cast<tcflag_t>(ICANON | ECHO);
    t.c_cc[VMIN] = 0;
    t.c_cc[VTIME] = 0;
    ok_ = tcsetattr(STDIN_FILENO, TCSANOW, &t) == 0;
  }
  ~RawTerminal() {
    if (ok_) tcsetattr(STDIN_FILENO, TCSANOW, &saved_);
  }
  RawTerminal(const RawTerminal&) = delete;
  RawTerminal& operator=(const RawTerminal&) = delete;
  [[nodiscard]] bool ok() const { return ok_; }

 private:
  termios saved_{};
  bool ok_ = false;
};

}  // namespace

Replayer::Replayer(dds::Participant& p, ReplayOptions o, std::function<bool()> stop_requested)
    : participant_(p),
      o_(std::move(o)),
      replaying_([&] {
        auto opt = p.options();
        opt.name += "/replay";
        return opt;
      }()),
      stop_requested_(std::move(stop_requested)) {
  if (o_.files.empty()) throw std::runtime_error("nothing to replay: no recording given");
  if (!(o_.rate > 0) || !std::isfinite(o_.rate)) throw std::runtime_error("rate must be a number > 0");
  // The logger's control topics stay out unless the allow list names them.
  for (const auto& pattern : kNeverReplayedByDefault) {
    const bool named = std::any_of(o_.filter.include.begin(), o_.filter.include.end(),
                                   [&](const std::string& inc) {
                                     const bool exact = inc.find_first_of("*?") == std::string::npos;
                                     return inc == pattern || (exact && glob_match(pattern, inc));
                                   });
    if (!named) o_.filter.exclude.push_back(pattern);
  }
  std::uint64_t first = UINT64_MAX, last = 0;
  for (const auto& f : o_.files) {
    Source s;
    s.reader = std::make_unique<mcap::Reader>(f);
    if (s.reader->damage()) {
      log::warn("%s has no summary (the recorder did not close it): replaying up to offset %llu (%s); "
                "`logger recover` rewrites it",
                f.c_str(), static_cast<unsigned long long>(s.reader->damage()->offset), s.reader->damage()->what.c_str());
    }
    for (const auto& w : s.reader->warnings()) log::warn("%s", w.c_str());
    const auto& st = s.reader->statistics();
    if (st.message_count > 0) {
      first = std::min(first, st.message_start_time);
      last = std::max(last, st.message_end_time);
    }
    for (const auto& [id, ch] : s.reader->channels()) {
      if (!o_.filter.accepts(ch.topic)) continue;
      std::string type;
      if (auto it = ch.metadata.find(std::string(kMetaTypeName)); it != ch.metadata.end()) {
        type = it->second;
      } else if (auto sc = s.reader->schemas().find(ch.schema_id); sc != s.reader->schemas().end()) {
        type = sc->second.name;
        for (const auto& t : msg::kTopicTypes) {
          if (sc->second.encoding == "ros2msg" && t.ros_name == type) type = t.name;  // pkg/msg/Name -> its DDS name
        }
      } else {
        log::warn("%s: channel %u ('%s') names no type (no %s metadata, no schema): not replayed", f.c_str(), id,
                  ch.topic.c_str(), std::string(kMetaTypeName).c_str());
        continue;
      }
      if (ch.message_encoding != "cdr") {
        log::warn("%s: channel '%s' is '%s', not cdr: not replayed", f.c_str(), ch.topic.c_str(),
                  ch.message_encoding.c_str());
        continue;
      }
      dds::Qos qos = dds::Qos::setpoint();
      try {
        if (auto q = qos_from_metadata(ch.metadata)) {
          qos = *q;
        } else {
          log::warn("%s: channel '%s' carries no QoS: replayed reliable, volatile, depth 8", f.c_str(), ch.topic.c_str());
        }
      } catch (const std::exception& e) {
        throw std::runtime_error(f + ": channel '" + ch.topic + "': " + e.what());
      }
      // A ROS topic was recorded under its ROS name ("/odom"): it goes back
      // on the wire under ROS's DDS name ("rt/odom").
      bool ros = false;
      for (const auto& t : msg::kTopicTypes) ros = ros || (t.name == type && !t.ros_name.empty());
      std::string out_topic = dds_topic_of_recorded(ch.topic, ros);
      if (auto r = o_.remap.find(ch.topic); r != o_.remap.end()) out_topic = r->second;
      const std::string key = out_topic + "\n" + type;
      auto& out = outputs_[key];
      if (!out) {
        out = std::make_unique<Output>();
        out->topic = out_topic;
        out->type_name = type;
        out->qos = qos;
        out->writer = std::make_unique<dds::RawWriter>(replaying_, out_topic, type, qos);
        log::info("replaying '%s'%s%s (%s, %s)", ch.topic.c_str(), out_topic != ch.topic ? " as " : "",
                  out_topic != ch.topic ? out_topic.c_str() : "", type.c_str(), dds::to_string(qos).c_str());
      }
      s.outputs[id] = out.get();
    }
    sources_.push_back(std::move(s));
  }
  if (outputs_.empty()) throw std::runtime_error("no topic of the recording passes the topic filter");
  std::sort(sources_.begin(), sources_.end(), [](const Source& a, const Source& b) {
    return a.reader->statistics().message_start_time < b.reader->statistics().message_start_time;
  });
  if (first == UINT64_MAX) first = last = 0;
  begin_ns_ = first + static_cast<std::uint64_t>(seconds_ns(std::max(0.0, o_.start_offset_s)));
  end_ns_ = o_.duration_s > 0 ? begin_ns_ + static_cast<std::uint64_t>(seconds_ns(o_.duration_s)) : last + 1;
  paused_ = o_.start_paused;

  status_ = topics::writer(participant_, topics::replay_status);
  commands_ = topics::reader(participant_, topics::replay_command,
                             [this](const msg::ReplayCommand& c, const dds::SampleInfo&) {
                               if (!c.target.empty() && c.target.view() != o_.name) return;
                               switch (c.action) {
                                 case msg::ReplayAction::Pause: pause(); break;
                                 case msg::ReplayAction::Resume: resume(); break;
                                 case msg::ReplayAction::Toggle: toggle(); break;
                                 case msg::ReplayAction::Stop: stop(); break;
                               }
                             });
  if (o_.keyboard && isatty(STDIN_FILENO) != 0) keyboard_ = std::thread([this] { keyboard_loop(); });
}

Replayer::~Replayer() {
  keyboard_stop_ = true;
  if (keyboard_.joinable()) keyboard_.join();
}

void Replayer::pause() {
  if (!paused_.exchange(true)) ++state_version_;
}
void Replayer::resume() {
  if (paused_.exchange(false)) ++state_version_;
}
void Replayer::toggle() {
  paused_ = !paused_.load();
  ++state_version_;
}

void Replayer::keyboard_loop() {
  RawTerminal term;
  if (!term.ok()) return;
  std::fprintf(stderr, "replay: space pauses and resumes, q stops\n");
  while (!keyboard_stop_.load()) {
    pollfd p{STDIN_FILENO, POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    char c = 0;
    if (::read(STDIN_FILENO, &c, 1) != 1) continue;
    if (c == ' ') toggle();
    if (c == 'q' || c == 'Q') stop();
  }
}

void Replayer::maybe_status(bool force) {
  const auto now = clock::monotonic_ns();
  const bool changed = state_version_.load() != published_version_;
  if (!force && !changed && now - last_status_mono_ < 500'000'000) return;
  const bool periodic = now - last_status_mono_ >= 1'000'000'000;
  last_status_mono_ = now;
  published_version_ = state_version_.load();
  msg::ReplayStatus s{};
  s.state = finished_ ? msg::ReplayState::Finished : paused_ ? msg::ReplayState::Paused : msg::ReplayState::Playing;
  s.file = o_.files.front();
  s.position_s = position_ns_ > begin_ns_ ? clock::ns_to_s(static_cast<std::int64_t>(position_ns_ - begin_ns_)) : 0.0;
  s.duration_s = clock::ns_to_s(static_cast<std::int64_t>(end_ns_ - begin_ns_));
  s.messages = messages_;
  s.loops = loops_;
  s.rate = o_.rate;
  // Where the schedule stands now (paused: at the last message published).
  if (base_mono_ != 0 && !finished_) {
    s.recording_time_ns = paused_.load() ? static_cast<std::int64_t>(position_ns_)
                                         : static_cast<std::int64_t>(first_log_) +
                                               static_cast<std::int64_t>(static_cast<double>(now - base_mono_) * o_.rate);
  }
  status_.write(s);
  if (o_.progress && (periodic || changed || force)) {
    const bool tty = isatty(STDOUT_FILENO) != 0;
    std::printf("%s%s %.1f / %.1f s, %llu messages, loop %u%s", tty ? "\r\033[K" : "",
                std::string(state_name(s.state)).c_str(), s.position_s, s.duration_s,
                static_cast<unsigned long long>(messages_), loops_, tty && !finished_ ? "" : "\n");
    std::fflush(stdout);
  }
}

bool Replayer::wait_until(std::int64_t target) {
  while (true) {
    if (stop_.load() || stop_requested_()) return false;
    if (paused_.load()) {
      // Time stands still while paused: the schedule moves by the pause.
      const auto since = clock::monotonic_ns();
      while (paused_.load() && !stop_.load() && !stop_requested_()) {
        maybe_status(false);
        timespec t = clock::to_timespec(20'000'000);
        nanosleep(&t, nullptr);
      }
      const auto paused_for = clock::monotonic_ns() - since;
      base_mono_ += paused_for;
      target += paused_for;
      maybe_status(true);
      continue;
    }
    const auto now = clock::monotonic_ns();
    if (now >= target) return true;
    // Absolute sleeps in slices, so pause and stop are noticed within 50 ms.
    const auto until = std::min(target, now + 50'000'000);
    timespec t = clock::to_timespec(until);
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, nullptr);
    maybe_status(false);
  }
}

std::uint64_t Replayer::run() {
  if (o_.wait_for_readers_s > 0) {
    const auto until = clock::monotonic_ns() + seconds_ns(o_.wait_for_readers_s);
    auto unmatched = [&] {
      std::vector<std::string> out;
      for (const auto& [k, w] : outputs_) {
        if (w->writer->matched() < 1) out.push_back(w->topic);
      }
      return out;
    };
    while (!unmatched().empty() && clock::monotonic_ns() < until && !stop_requested_()) {
      timespec t = clock::to_timespec(20'000'000);
      nanosleep(&t, nullptr);
    }
    for (const auto& t : unmatched()) log::warn("no reader for '%s' yet; replaying it anyway", t.c_str());
  }
  if (o_.delay_s > 0 && !wait_until(clock::monotonic_ns() + seconds_ns(o_.delay_s))) return messages_;
  maybe_status(true);
  bool go_on = true;
  while (go_on) {
    bool first = true;
    for (auto& s : sources_) {
      mcap::ReadOptions ro;
      ro.start_time = begin_ns_;
      ro.end_time = end_ns_;
      ro.channel_filter = [&](const mcap::Channel& ch) { return s.outputs.contains(ch.id); };
      s.reader->read_messages(
          [&](const mcap::MessageView& v) {
            if (first) {
              first = false;
              first_log_ = v.message.log_time;
              base_mono_ = clock::monotonic_ns();
              maybe_status(true);  // the recording's clock from its first message on
            }
            // Recorded log times can step back by a few µs between topics
            // (several listener threads): such a message goes out at once.
            const std::int64_t offset =
                v.message.log_time > first_log_
                    ? static_cast<std::int64_t>(static_cast<double>(v.message.log_time - first_log_) / o_.rate)
                    : 0;
            if (!wait_until(base_mono_ + offset)) {
              go_on = false;
              return false;
            }
            s.outputs.at(v.channel.id)->writer->write(v.message.data);
            ++messages_;
            position_ns_ = v.message.log_time;
            maybe_status(false);
            return true;
          },
          ro);
      if (!go_on) break;
    }
    if (!go_on) break;
    ++loops_;
    if (!o_.loop || stop_.load() || stop_requested_()) break;
  }
  finished_ = true;
  ++state_version_;
  maybe_status(true);
  // Reliable samples still in flight get their chance before the writers go.
  if (o_.linger_s > 0) {
    timespec t = clock::to_timespec(seconds_ns(o_.linger_s));
    nanosleep(&t, nullptr);
  }
  return messages_;
}

}  // namespace chassis::logger
