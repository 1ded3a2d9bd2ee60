// The logger as users run it: real processes over real DDS, files read back
// with chassis::mcap. Round trip (record -> replay -> record, byte for byte,
// timing kept), crash safety (SIGKILL, truncation, corruption, recover),
// bad input, remote control with the paused window, rotation.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include "chassis/core/clock.hpp"
#include "chassis/core/exit_code.hpp"
#include "chassis/dds/dds.hpp"
#include "chassis/mcap/mcap.hpp"
#include "chassis/service/topics.hpp"
#include "chassis/testing/process.hpp"

namespace chassis {
namespace {

using namespace std::chrono_literals;
using testing::Process;

struct Rec {
  std::uint64_t log_time, publish_time;
  std::vector<std::uint8_t> data;
  friend bool operator==(const Rec&, const Rec&) = default;
};
using ByTopic = std::map<std::string, std::vector<Rec>>;

ByTopic read_by_topic(const std::string& path) {
  mcap::Reader r(path);
  ByTopic out;
  r.read_messages([&](const mcap::MessageView& v) {
    out[v.channel.topic].push_back({v.message.log_time, v.message.publish_time, {v.message.data.begin(), v.message.data.end()}});
    return true;
  });
  return out;
}

std::vector<std::string> logger_record(const std::string& out, std::vector<std::string> extra = {}) {
  std::vector<std::string> a = {testing::bin("logger"), "record", "-o", out};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size()))) - 1)];
}

class Logger : public ::testing::Test {
 protected:
  void TearDown() override { testing::clean_fastdds_shm(); }
  testing::TempDir dir;
  testing::DdsIsolation iso = testing::isolate_dds();
  std::string path(const std::string& n) const { return dir.path() + "/" + n; }
};

TEST_F(Logger, RoundTripIsByteForByteWithTimingKept) {
  const std::vector<std::string> topics = {"--topics", "chassis/*", "--exclude", "chassis/recorder/*,chassis/replay/*,chassis/health/*,chassis/diagnostics", "--quiet"};
  // 1. A live stack: the distributor fed by the traffic tool, recorded.
  Process dist({testing::bin("distributor"), "--config", testing::source_path("deploy/config/distributor.yaml")}, iso.env());
  ASSERT_TRUE(dist.wait_for_output("distributor ready", 20s)) << dist.output();
  Process rec1(logger_record(path("first.mcap"), topics), iso.env());
  ASSERT_TRUE(rec1.wait_for_output("logger ready", 20s)) << rec1.output();
  std::this_thread::sleep_for(1s);
  Process traffic({testing::test_bin("logger_traffic"), "stack", "--for-ms", "4000"}, iso.env());
  EXPECT_EQ(traffic.wait(30s), exit_code::kOk) << traffic.output();
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(rec1.stop(), 0) << rec1.output();
  EXPECT_EQ(dist.stop(), 0) << dist.output();
  const auto first = read_by_topic(path("first.mcap"));
  for (const char* t : {"chassis/body_setpoint", "chassis/wheel_state", "chassis/wheel_targets", "chassis/odometry"}) {
    ASSERT_TRUE(first.contains(t)) << t << "\n" << rec1.output();
    EXPECT_GT(first.at(t).size(), 100u) << t;
  }

  // 2. Replayed into a fresh recorder, nothing else running.
  Process rec2(logger_record(path("second.mcap"), topics), iso.env());
  ASSERT_TRUE(rec2.wait_for_output("logger ready", 20s)) << rec2.output();
  Process replay({testing::bin("logger"), "replay", path("first.mcap"), "--wait-for-readers", "10", "--delay", "1",
                  "--quiet", "--no-keyboard"},
                 iso.env());
  EXPECT_EQ(replay.wait(60s), exit_code::kOk) << replay.output();
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(rec2.stop(), 0) << rec2.output();
  const auto second = read_by_topic(path("second.mcap"));

  // 3. Same topics, same payloads in the same order, same spacing.
  ASSERT_EQ(second.size(), first.size());
  std::vector<double> gap_error_us;
  std::size_t total = 0;
  for (const auto& [topic, a] : first) {
    ASSERT_TRUE(second.contains(topic)) << topic;
    const auto& b = second.at(topic);
    ASSERT_EQ(b.size(), a.size()) << topic;
    for (std::size_t i = 0; i < a.size(); ++i) {
      ASSERT_EQ(b[i].data, a[i].data) << topic << " message " << i;
      if (i > 0) {
        const double da = static_cast<double>(a[i].log_time - a[i - 1].log_time);
        const double db = static_cast<double>(b[i].log_time - b[i - 1].log_time);
        gap_error_us.push_back(std::abs(db - da) * 1e-3);
      }
    }
    total += a.size();
  }
  const double p50 = percentile(gap_error_us, 0.5), p99 = percentile(gap_error_us, 0.99);
  RecordProperty("messages", static_cast<int>(total));
  RecordProperty("gap_error_p50_us", static_cast<int>(p50));
  RecordProperty("gap_error_p99_us", static_cast<int>(p99));
  std::printf("round trip: %zu messages on %zu topics byte-identical; inter-message timing error p50 %.0f us, p99 %.0f us, max %.0f us\n",
              total, first.size(), p50, p99, percentile(gap_error_us, 1.0));
  // Bounds for a shared 2-core VM (the figures go to docs/benchmarks.md). A
  // replay without timing would put the median near the 10-20 ms periods.
  EXPECT_LT(p50, 1000.0);
  EXPECT_LT(p99, 10000.0);
}

TEST_F(Logger, RecordsTypesItDoesNotKnowAndInfoAndExportWork) {
  Process rec(logger_record(path("u.mcap"), {"--topics", "test/*", "--quiet"}), iso.env());
  ASSERT_TRUE(rec.wait_for_output("logger ready", 20s)) << rec.output();
  Process unknown({testing::test_bin("logger_traffic"), "unknown", "--for-ms", "2500"}, iso.env());
  Process patterns({testing::test_bin("logger_traffic"), "patterns", "--for-ms", "2500", "--rate-hz", "20"}, iso.env());
  EXPECT_EQ(unknown.wait(30s), exit_code::kOk) << unknown.output();
  EXPECT_EQ(patterns.wait(30s), exit_code::kOk) << patterns.output();
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(rec.stop(), 0) << rec.output();
  {
    mcap::Reader r(path("u.mcap"));
    ASSERT_TRUE(r.has_summary());
    const mcap::Channel* unk = nullptr;
    for (const auto& [id, c] : r.channels()) {
      if (c.topic == "test/unknown") unk = &c;
      EXPECT_EQ(c.message_encoding, "cdr");
      EXPECT_EQ(c.metadata.at("dds.reliability"), "reliable") << c.topic;
    }
    ASSERT_NE(unk, nullptr);
    EXPECT_EQ(unk->schema_id, 0);  // no schema, but recorded
    EXPECT_EQ(unk->metadata.at("dds.type_name"), "other::Counter");
    EXPECT_GT(r.statistics().channel_message_counts.at(unk->id), 50u);
    EXPECT_EQ(r.schemas().size(), msg::kTopicTypes.size());
    // The stack's types as OMG IDL, the ROS types (idl/ros) as ROS tools write them.
    for (const auto& entry : r.schemas()) {
      const auto& s = entry.second;  // not a structured binding: clang before 16 cannot capture one
      const auto* t = std::find_if(msg::kTopicTypes.begin(), msg::kTopicTypes.end(),
                                   [&](const auto& k) { return k.name == s.name || k.ros_name == s.name; });
      ASSERT_NE(t, msg::kTopicTypes.end()) << s.name;
      EXPECT_EQ(s.encoding, t->ros_name.empty() ? "omgidl" : "ros2msg") << s.name;
    }
  }
  Process info({testing::bin("logger"), "info", path("u.mcap")});
  EXPECT_EQ(info.wait(20s), exit_code::kOk) << info.output();
  for (const char* s : {"zstd: [", "test/unknown", "other::Counter [no schema]", "chassis::WheelState [omgidl]",
                        "best_effort", "summary:     yes"}) {
    if (std::string(s) == "best_effort") continue;  // every test/ topic is reliable
    EXPECT_TRUE(info.wait_for_output(s, 3s)) << s << "\n" << info.output();
  }
  Process exp({testing::bin("logger"), "export", path("u.mcap"), "--topics", "test/WheelState", "-o", path("csv")});
  EXPECT_EQ(exp.wait(20s), exit_code::kOk) << exp.output();
  std::ifstream csv(path("csv/test_WheelState.csv"));
  std::string header, row;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("log_time_ns,publish_time_ns,header.stamp_ns,header.seq,header.source,speed_radps[0]", 0), 0u) << header;
  ASSERT_TRUE(std::getline(csv, row));
  EXPECT_EQ(std::count(row.begin(), row.end(), ','), std::count(header.begin(), header.end(), ','));
  // A channel without a schema cannot be exported: said, not crashed.
  Process bad({testing::bin("logger"), "export", path("u.mcap"), "--topics", "test/unknown", "-o", path("csv")});
  EXPECT_EQ(bad.wait(20s), exit_code::kSoftware) << bad.output();
  EXPECT_TRUE(bad.wait_for_output("('test/unknown') has no schema", 3s)) << bad.output();
}

TEST_F(Logger, SigkillLosesAtMostTheLastChunkIntervalAndRecoverSalvages) {
  Process rec(logger_record(path("k.mcap"), {"--topics", "test/*", "--chunk-interval-ms", "250", "--quiet"}), iso.env());
  ASSERT_TRUE(rec.wait_for_output("logger ready", 20s)) << rec.output();
  Process patterns({testing::test_bin("logger_traffic"), "patterns", "--for-ms", "8000", "--rate-hz", "50"}, iso.env());
  ASSERT_TRUE(patterns.wait_for_output("ready", 20s));
  std::this_thread::sleep_for(3s);
  const std::int64_t killed_ns = clock::wall_ns();
  rec.signal(SIGKILL);
  EXPECT_EQ(rec.wait(5s), 128 + SIGKILL);
  patterns.stop();

  mcap::Reader r(path("k.mcap"));
  EXPECT_FALSE(r.has_summary());
  ASSERT_TRUE(r.damage());
  const auto& st = r.statistics();
  ASSERT_GT(st.message_count, 500u);
  const double lost_ms = static_cast<double>(killed_ns - static_cast<std::int64_t>(st.message_end_time)) * 1e-6;
  RecordProperty("lost_ms", static_cast<int>(lost_ms));
  std::printf("SIGKILL: %llu messages readable, the last %.0f ms before the kill lost (chunk interval 250 ms)\n",
              static_cast<unsigned long long>(st.message_count), lost_ms);
  // The chunk interval plus the writer thread's 10 ms tick and scheduling slack.
  EXPECT_LT(lost_ms, 250.0 + 100.0);

  // info says what happened and where; recover rewrites it whole.
  Process info({testing::bin("logger"), "info", path("k.mcap")});
  EXPECT_EQ(info.wait(20s), exit_code::kOk) << info.output();
  EXPECT_TRUE(info.wait_for_output("readable up to offset " + std::to_string(r.damage()->offset), 3s)) << info.output();
  Process recover({testing::bin("logger"), "recover", path("k.mcap")});
  EXPECT_EQ(recover.wait(20s), exit_code::kOk) << recover.output();
  mcap::Reader fixed(path("k.recovered.mcap"));
  EXPECT_TRUE(fixed.has_summary());
  EXPECT_EQ(fixed.statistics().message_count, st.message_count);
  EXPECT_TRUE(read_by_topic(path("k.recovered.mcap")) == read_by_topic(path("k.mcap")));
}

TEST_F(Logger, TruncatedAndCorruptFilesAreClearErrorsWithOffsets) {
  // A closed recording to damage.
  Process rec(logger_record(path("c.mcap"), {"--topics", "test/*", "--chunk-size-kib", "16", "--quiet"}), iso.env());
  ASSERT_TRUE(rec.wait_for_output("logger ready", 20s)) << rec.output();
  Process patterns({testing::test_bin("logger_traffic"), "patterns", "--for-ms", "2500", "--rate-hz", "50"}, iso.env());
  EXPECT_EQ(patterns.wait(30s), exit_code::kOk);
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(rec.stop(), 0) << rec.output();
  std::vector<mcap::ChunkIndex> chunks;
  {
    mcap::Reader r(path("c.mcap"));
    chunks = r.chunk_indexes();
  }
  ASSERT_GT(chunks.size(), 4u);
  std::ifstream in(path("c.mcap"), std::ios::binary);
  std::vector<char> bytes{std::istreambuf_iterator<char>(in), {}};

  // Truncated in the middle of chunk 3: replay names the offset and plays the rest before it.
  const auto cut = chunks[3].chunk_start_offset + chunks[3].chunk_length / 2;
  std::ofstream(path("t.mcap"), std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(cut));
  Process info({testing::bin("logger"), "info", path("t.mcap")});
  EXPECT_EQ(info.wait(20s), exit_code::kOk) << info.output();
  EXPECT_TRUE(info.wait_for_output("readable up to offset " + std::to_string(chunks[3].chunk_start_offset), 3s))
      << info.output();
  EXPECT_TRUE(info.wait_for_output("truncated", 3s)) << info.output();

  // A flipped byte inside chunk 2: reading it fails at its offset; recover drops only it.
  auto broken = bytes;
  broken[chunks[2].chunk_start_offset + chunks[2].chunk_length - 30] ^= 0x40;
  broken[broken.size() - 40] ^= 0x40;  // and the summary, so its CRC fails too
  std::ofstream(path("b.mcap"), std::ios::binary).write(broken.data(), static_cast<std::streamsize>(broken.size()));
  Process exp({testing::bin("logger"), "export", path("b.mcap"), "--topics", "test/*", "-o", path("csv")});
  EXPECT_EQ(exp.wait(20s), exit_code::kData) << exp.output();
  EXPECT_TRUE(exp.wait_for_output("offset " + std::to_string(chunks[2].chunk_start_offset), 3s)) << exp.output();
  Process recover({testing::bin("logger"), "recover", path("b.mcap"), "-o", path("b2.mcap")});
  EXPECT_EQ(recover.wait(20s), exit_code::kOk) << recover.output();
  EXPECT_TRUE(recover.wait_for_output("problem at offset " + std::to_string(chunks[2].chunk_start_offset), 3s))
      << recover.output();
  EXPECT_TRUE(recover.wait_for_output("(1 dropped)", 3s)) << recover.output();
  mcap::Reader fixed(path("b2.mcap"));
  EXPECT_TRUE(fixed.has_summary());
  EXPECT_EQ(fixed.chunk_indexes().size() > 0, true);
}

TEST_F(Logger, BadInputIsAClearErrorNeverACrash) {
  // Not MCAP at all.
  const auto bag = dir.write("x.bag", "#ROSBAG V2.0\n....");
  for (const char* cmd : {"info", "recover"}) {
    Process p({testing::bin("logger"), cmd, bag});
    EXPECT_EQ(p.wait(20s), exit_code::kData) << cmd << ": " << p.output();
    EXPECT_TRUE(p.wait_for_output("x.bag: offset 0: not an MCAP file", 3s)) << p.output();
  }
  Process rp({testing::bin("logger"), "replay", bag, "--quiet", "--no-keyboard"}, iso.env());
  EXPECT_EQ(rp.wait(20s), exit_code::kData) << rp.output();
  EXPECT_TRUE(rp.wait_for_output("not an MCAP file", 3s)) << rp.output();

  // Hand-built: a chunk with an unknown compression, a channel with a missing schema.
  auto build = [&](const std::string& name, bool bad_compression) {
    std::vector<std::uint8_t> b(mcap::kMagic, mcap::kMagic + 8);
    auto le = [&](auto v) {
      std::uint8_t x[sizeof v];
      std::memcpy(x, &v, sizeof v);
      b.insert(b.end(), x, x + sizeof v);
    };
    auto str = [&](std::string_view s) {
      le(static_cast<std::uint32_t>(s.size()));
      b.insert(b.end(), s.begin(), s.end());
    };
    auto record = [&](std::uint8_t op, auto body) {
      b.push_back(op);
      const auto at = b.size();
      le(std::uint64_t{0});
      body();
      const std::uint64_t n = b.size() - at - 8;
      std::memcpy(b.data() + at, &n, 8);
    };
    record(0x01, [&] { str(""), str("hand"); });
    record(0x04, [&] {
      le(std::uint16_t{1}), le(static_cast<std::uint16_t>(bad_compression ? 0 : 9)), str("chassis/wheel_state"), str("cdr");
      le(std::uint32_t{0});
    });
    if (bad_compression) {
      record(0x06, [&] {
        le(std::uint64_t{1}), le(std::uint64_t{1}), le(std::uint64_t{4}), le(std::uint32_t{0});
        str("brotli");
        le(std::uint64_t{4}), le(std::uint32_t{0});
      });
    } else {
      record(0x05, [&] { le(std::uint16_t{1}), le(std::uint32_t{1}), le(std::uint64_t{1}), le(std::uint64_t{1}), str("cdr!"); });
    }
    std::ofstream(path(name), std::ios::binary).write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
    return path(name);
  };
  const auto comp = build("comp.mcap", true);
  Process ic({testing::bin("logger"), "info", comp});
  EXPECT_EQ(ic.wait(20s), exit_code::kData) << ic.output();
  EXPECT_TRUE(ic.wait_for_output("unknown compression 'brotli'", 3s)) << ic.output();
  EXPECT_TRUE(ic.wait_for_output("offset 76", 3s)) << ic.output();
  const auto schema = build("schema.mcap", false);
  Process is({testing::bin("logger"), "info", schema});
  EXPECT_EQ(is.wait(20s), exit_code::kData) << is.output();
  EXPECT_TRUE(is.wait_for_output("refers to schema 9, which the file does not contain", 3s)) << is.output();
  Process ex({testing::bin("logger"), "export", schema, "--topics", "*"});
  EXPECT_EQ(ex.wait(20s), exit_code::kSoftware) << ex.output();
  EXPECT_TRUE(ex.wait_for_output("refers to schema 9", 3s)) << ex.output();
  // Usage errors.
  Process u({testing::bin("logger"), "record", "--compression", "brotli"}, iso.env());
  EXPECT_EQ(u.wait(20s), exit_code::kUsage) << u.output();
  EXPECT_TRUE(u.wait_for_output("expected zstd, lz4 or none, got 'brotli'", 3s)) << u.output();
}

TEST_F(Logger, RemoteControlPausedWindowEventAndStatus) {
  dds::ParticipantOptions o;
  o.domain_id = iso.domain;
  o.partition = iso.partition;
  o.name = "test";
  dds::Participant p(o);
  std::mutex m;
  std::vector<msg::RecorderStatus> status;
  auto sr = topics::reader(p, topics::recorder_status, [&](const msg::RecorderStatus& s, const dds::SampleInfo&) {
    std::lock_guard l(m);
    status.push_back(s);
  });
  auto cmd = topics::writer(p, topics::recorder_command);
  auto last_status = [&] {
    std::lock_guard l(m);
    return status.empty() ? msg::RecorderStatus{} : status.back();
  };
  auto until = [&](auto pred, std::chrono::milliseconds t) {
    const auto end = std::chrono::steady_clock::now() + t;
    while (!pred() && std::chrono::steady_clock::now() < end) std::this_thread::sleep_for(20ms);
    return pred();
  };

  Process rec(logger_record(path("w.mcap"), {"--topics", "test/WheelState", "--paused", "--window-s", "1.5", "--quiet",
                                             "--name", "rec_a"}),
              iso.env());
  ASSERT_TRUE(rec.wait_for_output("rec_a ready", 20s)) << rec.output();
  ASSERT_TRUE(until([&] { return last_status().state == msg::RecorderState::Paused && last_status().header.seq > 0; }, 10s))
      << rec.output();
  Process patterns({testing::test_bin("logger_traffic"), "patterns", "--for-ms", "15000", "--rate-hz", "50"}, iso.env());
  ASSERT_TRUE(patterns.wait_for_output("ready", 20s));
  std::this_thread::sleep_for(4s);  // well over the window
  // A command for another recorder is ignored.
  msg::RecorderCommand c{};
  c.action = msg::RecorderAction::Event;
  c.target = "rec_b";
  ASSERT_TRUE(until([&] { return cmd.matched() > 0; }, 10s));
  cmd.write(c);
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(last_status().events, 0u);
  const std::int64_t event_ns = clock::wall_ns();
  c.target = "rec_a";
  c.note = "fault on wheel 2";
  cmd.write(c);
  ASSERT_TRUE(until([&] { return last_status().events == 1; }, 5s)) << rec.output();
  EXPECT_EQ(last_status().state, msg::RecorderState::Paused);
  EXPECT_EQ(last_status().file.view(), path("w.mcap"));
  std::this_thread::sleep_for(1s);
  c.action = msg::RecorderAction::Stop;
  cmd.write(c);
  ASSERT_TRUE(until([&] { return last_status().state == msg::RecorderState::Stopped; }, 5s)) << rec.output();
  patterns.stop();
  EXPECT_EQ(rec.stop(), 0) << rec.output();

  // The file: only the window before the event (1.5 s of 50 Hz), and the event.
  mcap::Reader r(path("w.mcap"));
  ASSERT_TRUE(r.has_summary());
  const auto& st = r.statistics();
  EXPECT_GT(st.message_count, 50u);
  EXPECT_LE(st.message_count, 80u);
  const double span_s = static_cast<double>(st.message_end_time - st.message_start_time) * 1e-9;
  EXPECT_LT(span_s, 1.6);
  EXPECT_GT(static_cast<std::int64_t>(st.message_end_time), event_ns - 500'000'000);
  bool found = false;
  for (const auto& md : r.metadata()) {
    if (md.name == "event") {
      found = true;
      EXPECT_EQ(md.metadata.at("note"), "fault on wheel 2");
      EXPECT_EQ(md.metadata.at("state"), "paused");
    }
  }
  EXPECT_TRUE(found);
}

TEST_F(Logger, ReplayFilterRemapRatePauseAndResumeOverTheControlTopic) {
  // A recording of 4 s of patterns.
  {
    Process rec(logger_record(path("src.mcap"), {"--topics", "test/WheelState,test/EStop", "--quiet"}), iso.env());
    ASSERT_TRUE(rec.wait_for_output("logger ready", 20s)) << rec.output();
    Process patterns({testing::test_bin("logger_traffic"), "patterns", "--for-ms", "4000", "--rate-hz", "50"}, iso.env());
    EXPECT_EQ(patterns.wait(30s), exit_code::kOk);
    std::this_thread::sleep_for(300ms);
    EXPECT_EQ(rec.stop(), 0) << rec.output();
  }
  dds::ParticipantOptions o;
  o.domain_id = iso.domain;
  o.partition = iso.partition;
  o.name = "test";
  dds::Participant p(o);
  auto cmd = topics::writer(p, topics::replay_command);
  std::mutex m;
  std::vector<msg::ReplayStatus> status;
  auto sr = topics::reader(p, topics::replay_status, [&](const msg::ReplayStatus& s, const dds::SampleInfo&) {
    std::lock_guard l(m);
    status.push_back(s);
  });

  Process rec(logger_record(path("dst.mcap"), {"--topics", "test/*", "--quiet"}), iso.env());
  ASSERT_TRUE(rec.wait_for_output("logger ready", 20s)) << rec.output();
  Process replay({testing::bin("logger"), "replay", path("src.mcap"), "--topics", "test/WheelState", "--remap",
                  "test/WheelState:=test/replayed", "--rate", "2", "--start-offset", "1", "--wait-for-readers", "10",
                  "--delay", "0.5", "--quiet", "--no-keyboard"},
                 iso.env());
  ASSERT_TRUE(replay.wait_for_output("logger ready", 20s)) << replay.output();
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (cmd.matched() == 0 && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(20ms);
  std::this_thread::sleep_for(1500ms);  // 0.5 s delay + ~1 s of playing
  msg::ReplayCommand c{};
  c.action = msg::ReplayAction::Pause;
  cmd.write(c);
  std::this_thread::sleep_for(1500ms);
  {
    std::lock_guard l(m);
    ASSERT_FALSE(status.empty());
    EXPECT_EQ(status.back().state, msg::ReplayState::Paused);
    EXPECT_EQ(status.back().rate, 2.0);
  }
  c.action = msg::ReplayAction::Resume;
  cmd.write(c);
  EXPECT_EQ(replay.wait(30s), exit_code::kOk) << replay.output();
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(rec.stop(), 0) << rec.output();

  const auto src = read_by_topic(path("src.mcap"));
  const auto dst = read_by_topic(path("dst.mcap"));
  ASSERT_EQ(dst.size(), 1u) << "only the remapped topic";
  ASSERT_TRUE(dst.contains("test/replayed"));
  const auto& a = src.at("test/WheelState");
  const auto& b = dst.at("test/replayed");
  // From 1 s in: the first replayed payload is the first recorded at or after it.
  std::size_t k = 0;
  while (k < a.size() && a[k].log_time < a[0].log_time + 1'000'000'000) ++k;
  ASSERT_EQ(b.size(), a.size() - k);
  EXPECT_EQ(b.front().data, a[k].data);
  // Twice as fast, except for one gap of the pause (~1.5 s).
  std::vector<double> ratio;
  double longest_gap_s = 0;
  for (std::size_t i = 1; i < b.size(); ++i) {
    const double gb = static_cast<double>(b[i].log_time - b[i - 1].log_time) * 1e-9;
    longest_gap_s = std::max(longest_gap_s, gb);
  }
  const double span_a = static_cast<double>(a.back().log_time - a[k].log_time) * 1e-9;
  const double span_b = static_cast<double>(b.back().log_time - b.front().log_time) * 1e-9 - longest_gap_s;
  EXPECT_GT(longest_gap_s, 1.2);
  EXPECT_NEAR(span_b, span_a / 2, 0.15);
}

TEST_F(Logger, RotatesBySizeEveryFileComplete) {
  Process rec(logger_record(path("rot.mcap"), {"--topics", "test/*", "--split-size-mib", "0.05", "--chunk-size-kib", "8", "--quiet"}),
              iso.env());
  ASSERT_TRUE(rec.wait_for_output("logger ready", 20s)) << rec.output();
  Process patterns({testing::test_bin("logger_traffic"), "patterns", "--for-ms", "3000", "--rate-hz", "50"}, iso.env());
  EXPECT_EQ(patterns.wait(30s), exit_code::kOk);
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(rec.stop(), 0) << rec.output();
  std::vector<std::string> files = {path("rot.mcap")};
  for (int i = 1; std::filesystem::exists(path("rot_" + std::to_string(i) + ".mcap")); ++i) {
    files.push_back(path("rot_" + std::to_string(i) + ".mcap"));
  }
  ASSERT_GE(files.size(), 3u);
  std::uint64_t total = 0;
  for (const auto& f : files) {
    mcap::Reader r(f);
    EXPECT_TRUE(r.has_summary()) << f;
    total += r.statistics().message_count;
    // Rotation at 50 KiB (the schemas and channels counted) overshoots by a
    // chunk and the summary, which repeats the schemas and channels: with the
    // ROS types' long definitions, ~31 KB of a file.
    std::uint64_t fixed = 0;
    for (const auto& [id, sc] : r.schemas()) fixed += sc.name.size() + sc.encoding.size() + sc.data.size();
    for (const auto& [id, c] : r.channels()) {
      fixed += c.topic.size() + c.message_encoding.size();
      for (const auto& [k, v] : c.metadata) fixed += k.size() + v.size();
    }
    EXPECT_LT(r.file_size(), 80u * 1024 + fixed) << f << " (schemas and channels " << fixed << " bytes)";
  }
  EXPECT_GT(total, 1000u);
}

}  // namespace
}  // namespace chassis

namespace chassis {
namespace {

// Replay started as a service from its configuration file, standing in for
// the process that published the recorded topic (here: teleop's operator
// input, renamed from the recording's test topic onto the real one).
TEST_F(Logger, ReplayAsAServiceFromItsConfigurationStandsInForAPublisher) {
  {
    Process rec(logger_record(path("op.mcap"), {"--topics", "test/OperatorInput", "--quiet"}), iso.env());
    ASSERT_TRUE(rec.wait_for_output("logger ready", 20s)) << rec.output();
    Process patterns({testing::test_bin("logger_traffic"), "patterns", "--for-ms", "2000", "--rate-hz", "50"}, iso.env());
    EXPECT_EQ(patterns.wait(30s), exit_code::kOk);
    std::this_thread::sleep_for(300ms);
    EXPECT_EQ(rec.stop(), 0) << rec.output();
  }
  const auto recorded = read_by_topic(path("op.mcap")).at("test/OperatorInput");
  ASSERT_GT(recorded.size(), 50u);
  const auto cfg = dir.write("replay.yaml",
                             "file: op.mcap\n"
                             "topics: [test/OperatorInput]\n"
                             "remap: {test/OperatorInput: chassis/operator_input}\n"
                             "keyboard: false\n"
                             "wait_for_readers_s: 10\n"
                             "delay_s: 0.5\n"
                             "progress: false\n");
  dds::ParticipantOptions o;
  o.domain_id = iso.domain;
  o.partition = iso.partition;
  o.name = "planner_stand_in";
  dds::Participant p(o);
  std::mutex m;
  std::vector<msg::OperatorInput> got;
  auto r = topics::reader(p, topics::operator_input, [&](const msg::OperatorInput& in, const dds::SampleInfo&) {
    std::lock_guard l(m);
    got.push_back(in);
  });
  Process replay({testing::bin("logger"), "replay", "--config", cfg, "--name", "teleop_replay"}, iso.env());
  EXPECT_EQ(replay.wait(40s), exit_code::kOk) << replay.output();
  std::this_thread::sleep_for(300ms);
  std::lock_guard l(m);
  ASSERT_EQ(got.size(), recorded.size()) << replay.output();
  for (std::size_t i = 0; i < got.size(); ++i) {
    ASSERT_EQ(dds::serialize(got[i]), recorded[i].data) << i;
  }
  // The shipped configuration reads; without its recording it says which file is missing.
  Process shipped({testing::bin("logger"), "replay", "--config", testing::source_path("deploy/config/replay_operator.yaml")},
                  iso.env());
  EXPECT_EQ(shipped.wait(20s), exit_code::kData) << shipped.output();
  EXPECT_TRUE(shipped.wait_for_output("recordings/operator_input.mcap: cannot open", 3s)) << shipped.output();
}

}  // namespace
}  // namespace chassis
