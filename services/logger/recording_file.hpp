// The MCAP files of one recording: their names (one file, rotated as
// NAME_1.mcap, NAME_2.mcap, ..., or files named after the start time in a
// folder), rotation by size or age, the recorder's metadata at the head of
// each file, and in each file one channel per topic (with the topic's schema
// and its writers' QoS as metadata) and one sequence per channel.
//
// Used from one thread (the recorder's writer thread); the counters and the
// file names may be read from any thread.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <vector>

#include "chassis/mcap/mcap.hpp"
#include "chassis/service/topic_catalog.hpp"

namespace chassis::logger {

struct RecordingFileOptions {
  // A file name ending in .mcap or a directory.
  std::string output = ".";
  mcap::WriterOptions writer;
  std::uint64_t split_size_bytes = 0;  // 0: no rotation by size
  std::int64_t split_duration_ns = 0;  // 0: no rotation by time
  mcap::Metadata head;                 // written first in every file
};

class RecordingFile {
 public:
  // `topic(i)` describes topic i of the recording (a TopicCatalog's index).
  RecordingFile(RecordingFileOptions o, std::function<service::CatalogTopic(std::uint32_t)> topic);

  [[nodiscard]] bool is_open() const { return file_ != nullptr; }
  // Opens the next file of the recording.
  void open();
  // Closes the open one (its summary and indexes written); nothing when none is.
  void close();
  // Writes a sample of topic `topic`, adding its channel to this file first.
  void write(std::uint32_t topic, std::int64_t log_ns, std::int64_t publish_ns, std::span<const std::uint8_t> data);
  void write_metadata(const mcap::Metadata& m);
  void flush_chunk();
  // Closes chunks that are old enough; true when the file is due to be
  // rotated (split size or duration reached).
  bool poll(std::int64_t monotonic_now_ns);

  [[nodiscard]] std::uint64_t messages() const { return messages_.load(); }
  [[nodiscard]] std::uint64_t bytes() const { return bytes_.load(); }  // every file, the open one so far
  [[nodiscard]] std::uint32_t file_count() const { return file_count_.load(); }
  [[nodiscard]] std::vector<std::string> files() const;
  [[nodiscard]] std::string current() const;  // empty: none open

 private:
  std::string next_path();
  std::uint16_t channel_for(std::uint32_t topic);

  RecordingFileOptions o_;
  std::function<service::CatalogTopic(std::uint32_t)> topic_;
  std::string stamp_;  // the start time, for names in a directory
  int next_index_ = 0;

  std::unique_ptr<mcap::Writer> file_;
  std::int64_t opened_ns_ = 0;
  std::vector<std::uint16_t> channels_;           // per topic, in the open file; 0: not yet added
  std::map<std::string, std::uint16_t> schemas_;  // type name -> schema id, in the open file
  std::vector<std::uint32_t> sequence_;
  std::uint64_t closed_bytes_ = 0;

  std::atomic<std::uint64_t> messages_{0}, bytes_{0};
  std::atomic<std::uint32_t> file_count_{0};
  mutable std::mutex names_mutex_;
  std::vector<std::string> files_;
  std::string current_;
};

}  // namespace chassis::logger
