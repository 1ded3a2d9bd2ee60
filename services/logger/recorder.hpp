// The recorder: every topic on the domain (or those a filter lets through),
// as serialized samples, into MCAP files. Its parts:
//
//   service::TopicCatalog  what discovery found: topic, type, QoS, schema
//   SampleQueue            the samples, from the DDS threads to the writer thread
//   RecordingFile          the MCAP files: names, rotation, channels, schemas
//   PreEventWindow         the seconds kept in memory while paused
//   Recorder (this file)   the states (recording, paused, stopped), the
//                          commands that move between them, status and progress
//
// Threads: DDS listener threads only copy each sample's bytes into the queue;
// one writer thread writes the file and applies commands; the caller's
// thread (poll()) creates readers for what the catalog found and publishes
// the status.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "chassis/dds/dds.hpp"
#include "chassis/mcap/mcap.hpp"
#include "chassis/msg/types.hpp"
#include "chassis/service/topic_catalog.hpp"
#include "common.hpp"
#include "event_window.hpp"
#include "recording_file.hpp"
#include "sample_queue.hpp"

namespace chassis::logger {

struct RecordOptions {
  // A file name ending in .mcap (rotated files get _1, _2, ... before the
  // extension) or a directory (files named after the start time).
  std::string output = ".";
  TopicFilter filter;
  mcap::WriterOptions writer;
  std::uint64_t split_size_bytes = 0;  // 0: no rotation by size
  std::int64_t split_duration_ns = 0;  // 0: no rotation by time
  bool start_paused = false;           // wait for START or EVENT before writing
  double window_s = 10.0;              // kept in memory while paused
  std::int32_t reader_depth = 128;     // keep-last depth of each recording reader
  std::uint64_t max_queue_bytes = 256u << 20;  // samples waiting for the writer thread
  std::chrono::milliseconds status_interval{1000};
  bool progress = true;                // a line on stdout each status interval
  std::string name = "logger";         // RecorderCommand.target that addresses this recorder
};

class Recorder {
 public:
  Recorder(dds::Participant& p, RecordOptions o);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  // From the caller's thread, every few tens of ms: readers for new topics,
  // status and progress.
  void poll();
  // The same as a RecorderCommand from the control topic.
  void command(msg::RecorderAction a, const std::string& note = {});
  // Stops the readers, writes what is queued and closes the file.
  void shutdown();

  [[nodiscard]] msg::RecorderState state() const { return state_.load(); }
  // The writer thread hit an error it cannot recover from (disk full, ...).
  [[nodiscard]] bool failed() const { return failed_.load(); }
  [[nodiscard]] std::vector<std::string> files() const { return file_.files(); }

 private:
  struct Command {
    msg::RecorderAction action;
    std::string note;
    std::string source;
  };

  void read_topic(std::uint32_t index);
  void writer_loop();
  void write_batch(const SampleQueue::Batch& b);
  void apply(const Command& c);
  void event(const Command& c, msg::RecorderState s);
  void open_file();
  void close_file();
  void publish_status();
  void print_progress(bool final_line);

  dds::Participant& participant_;  // control and status
  RecordOptions o_;
  // The recording readers have a participant of their own: a raw reader
  // cannot share a participant with a typed endpoint of the same topic
  // (Cyclone refuses the second topic: "inconsistent policy"), and the
  // service's own diagnostics writer is such an endpoint.
  dds::Participant recording_;
  service::TopicCatalog catalog_;
  SampleQueue queue_;
  std::map<std::uint32_t, dds::RawReader> readers_;  // caller's thread

  // Writer thread.
  RecordingFile file_;
  PreEventWindow window_;

  std::mutex commands_mutex_;
  std::vector<Command> commands_;  // from the caller's and the DDS threads to the writer thread
  std::atomic<bool> stop_writer_{false};
  std::atomic<bool> failed_{false};
  std::thread writer_;

  std::atomic<msg::RecorderState> state_{msg::RecorderState::Recording};
  std::atomic<std::uint64_t> received_{0};
  std::atomic<std::uint32_t> events_{0}, status_version_{0};

  dds::Writer<msg::RecorderStatus> status_;
  dds::Reader<msg::RecorderCommand> remote_;
  std::chrono::steady_clock::time_point last_status_{};
  std::uint64_t last_received_ = 0;
  double rate_msgps_ = 0;
  std::uint32_t published_version_ = ~0u;
  bool shut_down_ = false;
};

}  // namespace chassis::logger
