#include "recorder.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "chassis/core/clock.hpp"
#include "chassis/core/log.hpp"
#include "chassis/service/service.hpp"
#include "chassis/service/topics.hpp"

namespace chassis::logger {

namespace fs = std::filesystem;

bool SampleQueue::push(std::uint32_t topic, std::int64_t log_ns, std::int64_t publish_ns,
                       std::span<const std::uint8_t> cdr) {
  std::lock_guard lock(mutex_);
  if (in_.bytes.size() + cdr.size() > max_bytes_) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  in_.samples.push_back({topic, log_ns, publish_ns, in_.bytes.size(), static_cast<std::uint32_t>(cdr.size())});
  in_.bytes.insert(in_.bytes.end(), cdr.begin(), cdr.end());
  return true;
}

void SampleQueue::take(Batch& out) {
  std::lock_guard lock(mutex_);
  std::swap(in_, out);
}

namespace {

std::string_view state_name(msg::RecorderState s) {
  switch (s) {
    case msg::RecorderState::Stopped: return "stopped";
    case msg::RecorderState::Recording: return "recording";
    case msg::RecorderState::Paused: return "paused";
  }
  return "?";
}

// A reader that matches `w` and gets what it offers: same reliability and
// durability, deadline and liveliness left unrequested (the recorder must
// never refuse a writer for a QoS it does not care about).
dds::Qos reader_qos_for(const dds::Qos& w, std::int32_t depth) {
  dds::Qos q;
  q.reliability = w.reliability;
  q.durability = w.durability;
  q.depth = std::max(depth, w.depth);
  return q;
}

// Whether a reader with QoS r matches a writer offering w.
bool matches(const dds::Qos& r, const dds::Qos& w) {
  if (r.reliability == dds::Reliability::Reliable && w.reliability != dds::Reliability::Reliable) return false;
  if (r.durability == dds::Durability::TransientLocal && w.durability != dds::Durability::TransientLocal) return false;
  return true;
}

}  // namespace

Recorder::Recorder(dds::Participant& p, RecordOptions o)
    : participant_(p), o_(std::move(o)), recording_([&] {
        auto opt = p.options();
        opt.name += "/recording";
        return opt;
      }()),
      queue_(o_.max_queue_bytes) {
  const std::int64_t now = clock::wall_ns();
  const time_t s = static_cast<time_t>(now / 1'000'000'000);
  tm t{};
  gmtime_r(&s, &t);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", &t);
  stamp_ = buf;
  state_ = o_.start_paused ? msg::RecorderState::Paused : msg::RecorderState::Recording;
  status_ = topics::writer(participant_, topics::recorder_status);
  commands_ = topics::reader(participant_, topics::recorder_command,
                             [this](const msg::RecorderCommand& c, const dds::SampleInfo&) {
                               if (!c.target.empty() && c.target.view() != o_.name) return;
                               std::lock_guard lock(remote_mutex_);
                               remote_.push_back({c.action, c.note.str(), c.header.source.str()});
                             });
  if (state_ == msg::RecorderState::Recording) open_file();
  writer_ = std::thread([this] { writer_loop(); });
  recording_.watch_discovery([this](const dds::DiscoveredEndpoint& e) { on_endpoint(e); });
}

Recorder::~Recorder() { shutdown(); }

void Recorder::shutdown() {
  if (shut_down_) return;
  shut_down_ = true;
  // A no-op, not an empty function: the backend replays known endpoints to it.
  recording_.watch_discovery([](const dds::DiscoveredEndpoint&) {});
  {
    std::lock_guard lock(topics_mutex_);
    readers_.clear();  // no callback runs after this
  }
  stop_writer_ = true;
  if (writer_.joinable()) writer_.join();
  if (o_.progress) print_progress(true);
  publish_status();
}

void Recorder::on_endpoint(const dds::DiscoveredEndpoint& e) {
  // Discovery thread: only note it; readers are created on poll()'s thread.
  if (e.kind != dds::DiscoveredEndpoint::Kind::Writer || !e.alive) return;
  std::lock_guard lock(discovery_mutex_);
  discovered_.push_back(e);
}

void Recorder::add_or_update_topic(const dds::DiscoveredEndpoint& e) {
  const auto& mine = participant_.options().partition;
  const bool same_partition = mine.empty() ? (e.partitions.empty() || std::find(e.partitions.begin(), e.partitions.end(), "") != e.partitions.end())
                                           : std::find(e.partitions.begin(), e.partitions.end(), mine) != e.partitions.end();
  if (!same_partition || !o_.filter.accepts(e.topic)) return;
  const std::string key = e.topic + "\n" + e.type_name;
  std::unique_lock lock(topics_mutex_);
  auto it = topic_index_.find(key);
  std::uint32_t index = 0;
  if (it == topic_index_.end()) {
    index = static_cast<std::uint32_t>(topics_.size());
    topics_.push_back({e.topic, e.type_name, e.qos, reader_qos_for(e.qos, o_.reader_depth), mine});
    topic_index_[key] = index;
    log::info("recording '%s' (%s, %s)", e.topic.c_str(), e.type_name.c_str(), dds::to_string(e.qos).c_str());
  } else {
    index = it->second;
    auto& t = topics_[index];
    if (matches(t.reader_qos, e.qos)) return;
    // A second writer offers less than the first: the reader must ask for
    // less, or this writer's samples would never reach it.
    if (e.qos.reliability == dds::Reliability::BestEffort) t.reader_qos.reliability = dds::Reliability::BestEffort;
    if (e.qos.durability == dds::Durability::Volatile) t.reader_qos.durability = dds::Durability::Volatile;
    log::warn("'%s': a writer offers %s; recording reader now asks for %s", e.topic.c_str(),
              dds::to_string(e.qos).c_str(), dds::to_string(t.reader_qos).c_str());
    readers_.erase(index);
  }
  const TopicInfo info = topics_[index];
  lock.unlock();
  dds::RawReader r(recording_, info.topic, info.type_name, info.reader_qos,
                   [this, index](std::span<const std::uint8_t> cdr, const dds::SampleInfo& si) {
                     // The whole of the recorder's work on a DDS thread.
                     queue_.push(index, clock::wall_ns(), si.source_stamp_ns, cdr);
                   });
  lock.lock();
  readers_[index] = std::move(r);
}

void Recorder::poll() {
  std::vector<dds::DiscoveredEndpoint> found;
  {
    std::lock_guard lock(discovery_mutex_);
    found.swap(discovered_);
  }
  for (const auto& e : found) {
    try {
      add_or_update_topic(e);
    } catch (const dds::Error& err) {
      log::error("cannot record '%s' (%s): %s", e.topic.c_str(), e.type_name.c_str(), err.what());
    }
  }
  std::vector<WriterCommand> remote;
  {
    std::lock_guard lock(remote_mutex_);
    remote.swap(remote_);
  }
  for (auto& c : remote) {
    std::lock_guard lock(cmd_mutex_);
    writer_cmds_.push_back(std::move(c));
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
  std::lock_guard lock(cmd_mutex_);
  writer_cmds_.push_back({a, note, "local"});
}

std::vector<std::string> Recorder::files() const {
  std::lock_guard lock(files_mutex_);
  return files_;
}

void Recorder::publish_status() {
  msg::RecorderStatus s{};
  s.state = state_.load();
  {
    std::lock_guard lock(files_mutex_);
    s.file = current_file_;
  }
  {
    std::lock_guard lock(topics_mutex_);
    s.topics = static_cast<std::uint32_t>(topics_.size());
  }
  s.messages = written_.load();
  s.bytes = bytes_.load();
  s.rate_msgps = rate_msgps_;
  s.dropped = queue_.dropped();
  s.files = file_count_.load();
  s.events = events_.load();
  s.window_s = o_.window_s;
  published_version_ = status_version_.load();
  status_.write(s);
}

void Recorder::print_progress(bool final_line) {
  std::size_t topics = 0;
  {
    std::lock_guard lock(topics_mutex_);
    topics = topics_.size();
  }
  std::string file;
  {
    std::lock_guard lock(files_mutex_);
    file = current_file_.empty() && final_line && !files_.empty() ? files_.back() : current_file_;
  }
  const bool tty = isatty(STDOUT_FILENO) != 0;
  std::printf("%s%s %s: %zu topics, %llu messages, %s, %.0f msg/s, %llu dropped%s", tty ? "\r\033[K" : "",
              final_line ? "recorded" : std::string(state_name(state_.load())).c_str(),
              file.empty() ? "(no file)" : file.c_str(), topics, static_cast<unsigned long long>(written_.load()),
              human_bytes(static_cast<double>(bytes_.load())).c_str(), rate_msgps_,
              static_cast<unsigned long long>(queue_.dropped()), (tty && !final_line) ? "" : "\n");
  std::fflush(stdout);
}

// ---- writer thread ----------------------------------------------------------

std::string Recorder::next_path() {
  const int i = next_index_++;
  const fs::path out(o_.output);
  if (out.extension() == ".mcap") {
    if (i == 0) return out.string();
    return (out.parent_path() / (out.stem().string() + "_" + std::to_string(i) + ".mcap")).string();
  }
  fs::create_directories(out);
  return (out / (stamp_ + "_" + std::to_string(i) + ".mcap")).string();
}

void Recorder::open_file() {
  const std::string path = next_path();
  file_ = std::make_unique<mcap::Writer>(path, o_.writer);
  channels_.clear();
  schemas_.clear();
  sequence_.clear();
  file_opened_ns_ = clock::monotonic_ns();
  const auto& po = participant_.options();
  file_->write_metadata({"chassis.recorder",
                         {{"recorder", o_.name},
                          {"host", service::host_name()},
                          {"dds.vendor", std::string(dds::to_string(po.vendor))},
                          {"dds.domain", std::to_string(po.domain_id)},
                          {"dds.partition", po.partition},
                          {"started", utc_time(clock::wall_ns())}}});
  {
    std::lock_guard lock(files_mutex_);
    files_.push_back(path);
    current_file_ = path;
  }
  ++file_count_;
  ++status_version_;
  log::info("writing %s", path.c_str());
}

void Recorder::close_file() {
  if (!file_) return;
  file_->close();
  closed_bytes_ += file_->file_size();
  bytes_ = closed_bytes_;
  log::info("closed %s: %llu messages, %s", file_->path().c_str(),
            static_cast<unsigned long long>(file_->statistics().message_count),
            human_bytes(static_cast<double>(file_->file_size())).c_str());
  file_.reset();
  {
    std::lock_guard lock(files_mutex_);
    current_file_.clear();
  }
  ++status_version_;
}

std::uint16_t Recorder::channel_for(std::uint32_t topic) {
  if (topic < channels_.size() && channels_[topic] != 0) return channels_[topic];
  TopicInfo info;
  {
    std::lock_guard lock(topics_mutex_);
    info = topics_[topic];
  }
  if (channels_.size() <= topic) {
    channels_.resize(topic + 1, 0);
    sequence_.resize(topic + 1, 0);
  }
  // The IDL text where this build knows the type; a type it does not know
  // is recorded all the same, as a channel without a schema. ROS types as
  // rosbag2 records them: a ros2msg schema (.msg definitions) named
  // pkg/msg/Name, the topic by its ROS name, the writers' QoS as
  // offered_qos_profiles.
  std::uint16_t schema = 0;
  bool ros = false;
  for (const auto& t : msg::kTopicTypes) {
    if (t.name != info.type_name) continue;
    ros = !t.ros_name.empty();
    auto it = schemas_.find(info.type_name);
    if (it == schemas_.end()) {
      const auto id = ros ? file_->add_schema(t.ros_name, "ros2msg", t.ros2msg) : file_->add_schema(t.name, "omgidl", t.idl);
      it = schemas_.emplace(info.type_name, id).first;
    }
    schema = it->second;
  }
  mcap::KeyValues meta;
  meta[std::string(kMetaTypeName)] = info.type_name;
  meta[std::string(kMetaPartition)] = info.partition;
  qos_to_metadata(info.writer_qos, meta);
  if (ros) meta[std::string(kMetaRosQos)] = ros2_qos_profiles(info.writer_qos);
  channels_[topic] = file_->add_channel(schema, recorded_topic_name(info.topic, ros), "cdr", meta);
  return channels_[topic];
}

void Recorder::write_sample(std::uint32_t topic, std::int64_t log_ns, std::int64_t publish_ns,
                            std::span<const std::uint8_t> d) {
  const std::uint16_t ch = channel_for(topic);
  mcap::Message m;
  m.channel_id = ch;
  m.sequence = ++sequence_[topic];
  m.log_time = static_cast<std::uint64_t>(log_ns);
  m.publish_time = static_cast<std::uint64_t>(std::max<std::int64_t>(publish_ns, 0));
  m.data = d;
  file_->write(m);
  ++written_;
}

void Recorder::apply(const WriterCommand& c) {
  const auto s = state_.load();
  switch (c.action) {
    case msg::RecorderAction::Start:
      if (s == msg::RecorderState::Recording) return;
      window_.clear();
      if (!file_) open_file();
      state_ = msg::RecorderState::Recording;
      break;
    case msg::RecorderAction::Pause:
      if (s == msg::RecorderState::Paused) return;
      if (file_) file_->flush_chunk();
      state_ = msg::RecorderState::Paused;
      break;
    case msg::RecorderAction::Stop:
      if (s == msg::RecorderState::Stopped) return;
      window_.clear();
      close_file();
      state_ = msg::RecorderState::Stopped;
      break;
    case msg::RecorderAction::Event: {
      if (s == msg::RecorderState::Stopped) {
        log::warn("EVENT from %s ignored: the recorder is stopped", c.source.c_str());
        return;
      }
      if (!file_) open_file();
      const std::int64_t now = clock::wall_ns();
      std::size_t n = 0;
      if (s == msg::RecorderState::Paused) {
        // The seconds before the event, oldest first; then the window starts afresh.
        const auto from = now - static_cast<std::int64_t>(o_.window_s * 1e9);
        for (const auto& h : window_) {
          if (h.log_ns < from) continue;
          write_sample(h.topic, h.log_ns, h.publish_ns, h.data);
          ++n;
        }
        window_.clear();
      }
      file_->write_metadata({"event",
                             {{"note", c.note},
                              {"source", c.source},
                              {"time", utc_time(now)},
                              {"time_ns", std::to_string(now)},
                              {"state", std::string(state_name(s))},
                              {"window_messages", std::to_string(n)}}});
      ++events_;
      log::info("event from %s (%s): %zu messages from the window written", c.source.c_str(), c.note.c_str(), n);
      break;
    }
  }
  ++status_version_;
}

void Recorder::write_batch(SampleQueue::Batch& b) {
  const auto s = state_.load();
  for (const auto& x : b.samples) {
    const std::span<const std::uint8_t> d(b.bytes.data() + x.offset, x.size);
    ++received_;
    if (s == msg::RecorderState::Recording) {
      write_sample(x.topic, x.log_ns, x.publish_ns, d);
    } else if (s == msg::RecorderState::Paused) {
      window_.push_back({x.topic, x.log_ns, x.publish_ns, {d.begin(), d.end()}});
    }
  }
  if (s == msg::RecorderState::Paused && !window_.empty()) {
    const auto from = window_.back().log_ns - static_cast<std::int64_t>(o_.window_s * 1e9);
    while (!window_.empty() && window_.front().log_ns < from) window_.pop_front();
  }
}

void Recorder::writer_loop() {
  SampleQueue::Batch batch;
  std::vector<WriterCommand> cmds;
  auto step = [&] {
    // Samples first: what arrived before a command is handled in the state
    // the command found.
    queue_.take(batch);
    write_batch(batch);
    batch.clear();
    {
      std::lock_guard lock(cmd_mutex_);
      cmds.swap(writer_cmds_);
    }
    for (const auto& c : cmds) apply(c);
    cmds.clear();
    if (file_) {
      const auto now = clock::monotonic_ns();
      file_->poll(now);
      bytes_ = closed_bytes_ + file_->file_size();
      const bool by_size = o_.split_size_bytes > 0 && file_->file_size() >= o_.split_size_bytes;
      const bool by_time = o_.split_duration_ns > 0 && now - file_opened_ns_ >= o_.split_duration_ns;
      if ((by_size || by_time) && state_.load() != msg::RecorderState::Stopped) {
        close_file();
        open_file();
      }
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
    file_.reset();
    failed_ = true;
  }
}

}  // namespace chassis::logger
