#include "recording_file.hpp"

#include <algorithm>
#include <ctime>
#include <filesystem>

#include "chassis/core/clock.hpp"
#include "chassis/core/log.hpp"
#include "chassis/core/units.hpp"
#include "common.hpp"

namespace chassis::logger {

namespace fs = std::filesystem;

RecordingFile::RecordingFile(RecordingFileOptions o, std::function<service::CatalogTopic(std::uint32_t)> topic)
    : o_(std::move(o)), topic_(std::move(topic)) {
  const time_t s = static_cast<time_t>(clock::wall_ns() / units::kNsPerS);
  tm t{};
  gmtime_r(&s, &t);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", &t);
  stamp_ = buf;
}

std::string RecordingFile::next_path() {
  const int i = next_index_++;
  const fs::path out(o_.output);
  if (out.extension() == ".mcap") {
    if (i == 0) return out.string();
    return (out.parent_path() / (out.stem().string() + "_" + std::to_string(i) + ".mcap")).string();
  }
  fs::create_directories(out);
  return (out / (stamp_ + "_" + std::to_string(i) + ".mcap")).string();
}

void RecordingFile::open() {
  const std::string path = next_path();
  file_ = std::make_unique<mcap::Writer>(path, o_.writer);
  channels_.clear();
  schemas_.clear();
  sequence_.clear();
  opened_ns_ = clock::monotonic_ns();
  mcap::Metadata head = o_.head;
  head.metadata["started"] = utc_time(clock::wall_ns());
  file_->write_metadata(head);
  {
    std::lock_guard lock(names_mutex_);
    files_.push_back(path);
    current_ = path;
  }
  ++file_count_;
  log::info("writing %s", path.c_str());
}

void RecordingFile::close() {
  if (!file_) return;
  file_->close();
  closed_bytes_ += file_->file_size();
  bytes_ = closed_bytes_;
  log::info("closed %s: %llu messages, %s", file_->path().c_str(),
            static_cast<unsigned long long>(file_->statistics().message_count),
            human_bytes(static_cast<double>(file_->file_size())).c_str());
  file_.reset();
  std::lock_guard lock(names_mutex_);
  current_.clear();
}

std::uint16_t RecordingFile::channel_for(std::uint32_t topic) {
  if (topic < channels_.size() && channels_[topic] != 0) return channels_[topic];
  const service::CatalogTopic info = topic_(topic);
  if (channels_.size() <= topic) {
    channels_.resize(topic + 1, 0);
    sequence_.resize(topic + 1, 0);
  }
  // A type this build does not know is recorded all the same, as a channel
  // without a schema. A ROS type (its schema is ros2msg, service::schema_for)
  // as rosbag2 records it: the topic by its ROS name, the writers' QoS also
  // as offered_qos_profiles.
  const bool ros = info.schema.encoding == "ros2msg";
  std::uint16_t schema = 0;
  if (!info.schema.encoding.empty()) {
    auto it = schemas_.find(info.type_name);
    if (it == schemas_.end()) {
      it = schemas_.emplace(info.type_name, file_->add_schema(info.schema.name, info.schema.encoding, info.schema.text)).first;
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

void RecordingFile::write(std::uint32_t topic, std::int64_t log_ns, std::int64_t publish_ns,
                          std::span<const std::uint8_t> data) {
  const std::uint16_t ch = channel_for(topic);
  mcap::Message m;
  m.channel_id = ch;
  m.sequence = ++sequence_[topic];
  m.log_time = static_cast<std::uint64_t>(log_ns);
  m.publish_time = static_cast<std::uint64_t>(std::max<std::int64_t>(publish_ns, 0));
  m.data = data;
  file_->write(m);
  ++messages_;
}

void RecordingFile::write_metadata(const mcap::Metadata& m) { file_->write_metadata(m); }

void RecordingFile::flush_chunk() {
  if (file_) file_->flush_chunk();
}

bool RecordingFile::poll(std::int64_t now) {
  if (!file_) return false;
  file_->poll(now);
  bytes_ = closed_bytes_ + file_->file_size();
  const bool by_size = o_.split_size_bytes > 0 && file_->file_size() >= o_.split_size_bytes;
  const bool by_time = o_.split_duration_ns > 0 && now - opened_ns_ >= o_.split_duration_ns;
  return by_size || by_time;
}

std::vector<std::string> RecordingFile::files() const {
  std::lock_guard lock(names_mutex_);
  return files_;
}

std::string RecordingFile::current() const {
  std::lock_guard lock(names_mutex_);
  return current_;
}

}  // namespace chassis::logger
