#include "recorder.hpp"

#include <unistd.h>

#include <cstdio>

#include "chassis/core/clock.hpp"
#include "chassis/core/log.hpp"
#include "chassis/core/units.hpp"
#include "chassis/service/service.hpp"
#include "chassis/service/topics.hpp"

namespace chassis::logger {
namespace {

std::string_view state_name(msg::RecorderState s) {
  switch (s) {
    case msg::RecorderState::Stopped: return "stopped";
    case msg::RecorderState::Recording: return "recording";
    case msg::RecorderState::Paused: return "paused";
  }
  return "?";
}

dds::ParticipantOptions recording_options(const dds::Participant& p) {
  auto o = p.options();
  o.name += "/recording";
  return o;
}

RecordingFileOptions file_options(const dds::Participant& p, const RecordOptions& o) {
  const auto& po = p.options();
  return {o.output,
          o.writer,
          o.split_size_bytes,
          o.split_duration_ns,
          {"chassis.recorder",
           {{"recorder", o.name},
            {"host", service::host_name()},
            {"dds.vendor", std::string(dds::to_string(po.vendor))},
            {"dds.domain", std::to_string(po.domain_id)},
            {"dds.partition", po.partition}}}};
}

}  // namespace

Recorder::Recorder(dds::Participant& p, RecordOptions o)
    : participant_(p),
      o_(std::move(o)),
      recording_(recording_options(p)),
      catalog_(recording_, {[this](std::string_view t) { return o_.filter.accepts(t); }, o_.reader_depth}),
      queue_(o_.max_queue_bytes),
      file_(file_options(p, o_), [this](std::uint32_t i) { return catalog_.topic(i); }),
      window_(o_.window_s) {
  state_ = o_.start_paused ? msg::RecorderState::Paused : msg::RecorderState::Recording;
  status_ = topics::writer(participant_, topics::recorder_status);
  remote_ = topics::reader(participant_, topics::recorder_command,
                           [this](const msg::RecorderCommand& c, const dds::SampleInfo&) {
                             if (!c.target.empty() && c.target.view() != o_.name) return;
                             std::lock_guard lock(commands_mutex_);
                             commands_.push_back({c.action, c.note.str(), c.header.source.str()});
                           });
  if (state_ == msg::RecorderState::Recording) open_file();
  writer_ = std::thread([this] { writer_loop(); });
}

Recorder::~Recorder() { shutdown(); }

void Recorder::shutdown() {
  if (shut_down_) return;
  shut_down_ = true;
  catalog_.stop();
  readers_.clear();  // no callback runs after this
  stop_writer_ = true;
  if (writer_.joinable()) writer_.join();
  if (o_.progress) print_progress(true);
  publish_status();
}

// A reader for topic `index` with the QoS the catalog says matches its writers.
void Recorder::read_topic(std::uint32_t index) {
  const auto t = catalog_.topic(index);
  readers_.erase(index);
  try {
    readers_.emplace(index, dds::RawReader(recording_, t.topic, t.type_name, t.reader_qos,
                                           [this, index](std::span<const std::uint8_t> cdr, const dds::SampleInfo& si) {
                                             // The whole of the recorder's work on a DDS thread.
                                             queue_.push(index, clock::wall_ns(), si.source_stamp_ns, cdr);
                                           }));
  } catch (const dds::Error& err) {
    log::error("cannot record '%s' (%s): %s", t.topic.c_str(), t.type_name.c_str(), err.what());
  }
}

void Recorder::poll() {
  for (const auto& e : catalog_.poll()) {
    using Change = service::TopicCatalog::Change;
    if (e.change == Change::Added) {
      const auto t = catalog_.topic(e.index);
      log::info("recording '%s' (%s, %s)", t.topic.c_str(), t.type_name.c_str(), dds::to_string(t.writer_qos).c_str());
      read_topic(e.index);
    } else if (e.change == Change::ReaderQos) {
      // A writer offers less than the first: the reader must ask for less,
      // or this writer's samples would never reach it.
      const auto t = catalog_.topic(e.index);
      log::warn("'%s': a writer offers %s; recording reader now asks for %s", t.topic.c_str(),
                dds::to_string(e.offered).c_str(), dds::to_string(t.reader_qos).c_str());
      read_topic(e.index);
    }
  }
  const auto now = std::chrono::steady_clock::now();
  if (now - last_status_ >= o_.status_interval || status_version_.load() != published_version_) {
    if (now - last_status_ >= o_.status_interval) {
      const auto rx = received_.load();
      const double dt = last_status_ == std::chrono::steady_clock::time_point{}
                            ? 0.0
                            : std::chrono::duration<double>(now - last_status_).count();
      rate_msgps_ = dt > 0 ? static_cast<double>(rx - last_received_) / dt : 0.0;
      last_received_ = rx;
      last_status_ = now;
      if (o_.progress) print_progress(false);
    }
    publish_status();
  }
}

void Recorder::command(msg::RecorderAction a, const std::string& note) {
  std::lock_guard lock(commands_mutex_);
  commands_.push_back({a, note, "local"});
}

void Recorder::publish_status() {
  msg::RecorderStatus s{};
  s.state = state_.load();
  s.file = file_.current();
  s.topics = static_cast<std::uint32_t>(catalog_.size());
  s.messages = file_.messages();
  s.bytes = file_.bytes();
  s.rate_msgps = rate_msgps_;
  s.dropped = queue_.dropped();
  s.files = file_.file_count();
  s.events = events_.load();
  s.window_s = o_.window_s;
  published_version_ = status_version_.load();
  status_.write(s);
}

void Recorder::print_progress(bool final_line) {
  std::string file = file_.current();
  if (file.empty() && final_line) {
    const auto all = file_.files();
    if (!all.empty()) file = all.back();
  }
  const bool tty = isatty(STDOUT_FILENO) != 0;
  std::printf("%s%s %s: %zu topics, %llu messages, %s, %.0f msg/s, %llu dropped%s", tty ? "\r\033[K" : "",
              final_line ? "recorded" : std::string(state_name(state_.load())).c_str(),
              file.empty() ? "(no file)" : file.c_str(), catalog_.size(),
              static_cast<unsigned long long>(file_.messages()), human_bytes(static_cast<double>(file_.bytes())).c_str(),
              rate_msgps_, static_cast<unsigned long long>(queue_.dropped()), (tty && !final_line) ? "" : "\n");
  std::fflush(stdout);
}

// ---- writer thread ----------------------------------------------------------

void Recorder::open_file() {
  file_.open();
  ++status_version_;
}

void Recorder::close_file() {
  if (!file_.is_open()) return;
  file_.close();
  ++status_version_;
}

// The state machine: each command moves between recording, paused and stopped.
void Recorder::apply(const Command& c) {
  const auto s = state_.load();
  switch (c.action) {
    case msg::RecorderAction::Start:
      if (s == msg::RecorderState::Recording) return;
      window_.clear();
      if (!file_.is_open()) open_file();
      state_ = msg::RecorderState::Recording;
      break;
    case msg::RecorderAction::Pause:
      if (s == msg::RecorderState::Paused) return;
      file_.flush_chunk();
      state_ = msg::RecorderState::Paused;
      break;
    case msg::RecorderAction::Stop:
      if (s == msg::RecorderState::Stopped) return;
      window_.clear();
      close_file();
      state_ = msg::RecorderState::Stopped;
      break;
    case msg::RecorderAction::Event:
      if (s == msg::RecorderState::Stopped) {
        log::warn("EVENT from %s ignored: the recorder is stopped", c.source.c_str());
        return;
      }
      event(c, s);
      break;
  }
  ++status_version_;
}

// An EVENT: when paused, the window before it goes to the file, oldest first;
// then a metadata record marks it. The state stays as it was.
void Recorder::event(const Command& c, msg::RecorderState s) {
  if (!file_.is_open()) open_file();
  const std::int64_t now = clock::wall_ns();
  std::size_t n = 0;
  if (s == msg::RecorderState::Paused) {
    n = window_.drain(now, [&](const PreEventWindow::Sample& h) { file_.write(h.topic, h.log_ns, h.publish_ns, h.data); });
  }
  file_.write_metadata({"event",
                        {{"note", c.note},
                         {"source", c.source},
                         {"time", utc_time(now)},
                         {"time_ns", std::to_string(now)},
                         {"state", std::string(state_name(s))},
                         {"window_messages", std::to_string(n)}}});
  ++events_;
  log::info("event from %s (%s): %zu messages from the window written", c.source.c_str(), c.note.c_str(), n);
}

void Recorder::write_batch(const SampleQueue::Batch& b) {
  const auto s = state_.load();
  for (const auto& x : b.samples) {
    const std::span<const std::uint8_t> d(b.bytes.data() + x.offset, x.size);
    ++received_;
    if (s == msg::RecorderState::Recording) {
      file_.write(x.topic, x.log_ns, x.publish_ns, d);
    } else if (s == msg::RecorderState::Paused) {
      window_.add(x.topic, x.log_ns, x.publish_ns, d);
    }
  }
  if (s == msg::RecorderState::Paused) window_.trim();
}

void Recorder::writer_loop() {
  SampleQueue::Batch batch;
  std::vector<Command> cmds;
  auto step = [&] {
    // Samples first: what arrived before a command is handled in the state
    // the command found.
    queue_.take(batch);
    write_batch(batch);
    batch.clear();
    {
      std::lock_guard lock(commands_mutex_);
      cmds.swap(commands_);
    }
    for (const auto& c : cmds) apply(c);
    cmds.clear();
    if (file_.poll(clock::monotonic_ns()) && state_.load() != msg::RecorderState::Stopped) {
      close_file();
      open_file();
    }
  };
  try {
    while (!stop_writer_.load()) {
      step();
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    step();
    close_file();
  } catch (const std::exception& e) {
    // Disk full, file removed: say so; the service exits non-zero.
    log::error("recording failed: %s", e.what());
    state_ = msg::RecorderState::Stopped;
    ++status_version_;
    failed_ = true;
  }
}

}  // namespace chassis::logger
