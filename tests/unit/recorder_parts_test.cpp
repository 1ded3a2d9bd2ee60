// The recorder's parts on their own: the pre-event window, and the
// recording's files (names, rotation, one channel and schema per topic).
// The topic catalog: tests/integration/topic_catalog_test.cpp.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <map>

#include "chassis/mcap/mcap.hpp"
#include "chassis/service/topic_catalog.hpp"
#include "common.hpp"
#include "event_window.hpp"
#include "recording_file.hpp"

namespace chassis::logger {
namespace {

TEST(PreEventWindow, KeepsTheLastSecondsAndHandsThemOverOldestFirst) {
  PreEventWindow w(1.5);
  const std::uint8_t b[2] = {1, 2};
  constexpr std::int64_t kS = 1'000'000'000;
  for (int i = 0; i <= 40; ++i) {
    w.add(static_cast<std::uint32_t>(i % 3), 100 * kS + i * kS / 10, 7, b);  // 10 Hz for 4 s
    w.trim();
  }
  // Trimmed against the newest sample (104 s): from 102.5 s on, 16 samples.
  EXPECT_EQ(w.size(), 16u);
  std::vector<std::int64_t> stamps;
  // An event at 104.5 s writes what is younger than 1.5 s then: from 103 s.
  const auto n = w.drain(104 * kS + kS / 2, [&](const PreEventWindow::Sample& s) {
    stamps.push_back(s.log_ns);
    EXPECT_EQ(s.data.size(), 2u);
  });
  EXPECT_EQ(n, 11u);
  ASSERT_EQ(stamps.size(), 11u);
  EXPECT_EQ(stamps.front(), 103 * kS);
  EXPECT_TRUE(std::is_sorted(stamps.begin(), stamps.end()));
  EXPECT_TRUE(w.empty()) << "the window starts afresh after an event";
}

TEST(RecordingFile, NamesRotatedFilesAndGivesEachTopicItsChannelAndSchema) {
  const auto dir = std::filesystem::temp_directory_path() / ("recording_file_test_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  RecordingFileOptions o;
  o.output = (dir / "run.mcap").string();
  o.head = {"chassis.recorder", {{"recorder", "test"}}};
  service::CatalogTopic known;
  known.topic = "chassis/wheel_state";
  known.type_name = "chassis::WheelState";
  known.writer_qos = dds::Qos::state();
  known.schema = service::schema_for(known.type_name);
  service::CatalogTopic unknown = known;
  unknown.topic = "x/unknown";
  unknown.type_name = "unknown::Type";
  unknown.schema = {};
  RecordingFile f(o, [&](std::uint32_t i) { return i == 0 ? known : unknown; });
  const std::uint8_t data[4] = {0, 1, 0, 0};
  f.open();
  f.write(0, 10, 5, data);
  f.write(1, 11, 5, data);
  f.write(0, 12, 5, data);
  f.close();
  f.open();
  f.write(1, 13, 5, data);
  f.close();
  EXPECT_EQ(f.files(), (std::vector<std::string>{(dir / "run.mcap").string(), (dir / "run_1.mcap").string()}));
  EXPECT_EQ(f.file_count(), 2u);
  EXPECT_EQ(f.messages(), 4u);
  EXPECT_TRUE(f.current().empty());

  mcap::Reader r((dir / "run.mcap").string());
  std::map<std::string, std::uint16_t> schema_of;
  std::map<std::string, std::uint32_t> last_sequence;
  r.read_messages([&](const mcap::MessageView& v) {
    schema_of[v.channel.topic] = v.channel.schema_id;
    last_sequence[v.channel.topic] = v.message.sequence;
    EXPECT_EQ(v.channel.metadata.at(std::string(kMetaTypeName)), v.channel.topic == known.topic ? known.type_name : unknown.type_name);
    return true;
  });
  EXPECT_NE(schema_of.at(known.topic), 0) << "the known type carries its IDL";
  EXPECT_EQ(schema_of.at(unknown.topic), 0) << "an unknown type is recorded without a schema";
  EXPECT_EQ(last_sequence.at(known.topic), 2u) << "one sequence per channel";
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace chassis::logger
