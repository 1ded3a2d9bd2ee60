// service::TopicCatalog against real DDS writers in this process: what
// discovery reports (topic, type, QoS, schema), what it leaves out (another
// partition, a filtered topic), a writer that offers less than the first,
// and a topic whose writers go away and come back.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <thread>

#include "chassis/dds/dds.hpp"
#include "chassis/service/topic_catalog.hpp"
#include "chassis/testing/process.hpp"

namespace chassis::service {
namespace {

using namespace std::chrono_literals;
using Change = TopicCatalog::Change;

dds::ParticipantOptions options(const testing::DdsIsolation& iso, const std::string& name) {
  dds::ParticipantOptions o;
  o.name = name;
  o.domain_id = iso.domain;
  o.partition = iso.partition;
  return o;
}

// Polls until `pred` holds for what the catalog reported so far.
template <class Pred>
bool poll_until(TopicCatalog& c, std::vector<TopicCatalog::Event>& seen, Pred pred) {
  for (int i = 0; i < 200; ++i) {
    for (const auto& e : c.poll()) seen.push_back(e);
    if (pred()) return true;
    std::this_thread::sleep_for(50ms);
  }
  return false;
}

bool has(const std::vector<TopicCatalog::Event>& seen, Change change, std::uint32_t index) {
  return std::any_of(seen.begin(), seen.end(), [&](const auto& e) { return e.change == change && e.index == index; });
}

TEST(TopicCatalog, ListsWhatDiscoveryFindsWithTypeQosAndSchema) {
  const auto iso = testing::isolate_dds();
  dds::Participant watcher(options(iso, "catalog"));
  TopicCatalog catalog(watcher, {[](std::string_view t) { return t != "test/excluded"; }, 32});
  dds::Participant publisher(options(iso, "publisher"));
  auto other = options(iso, "elsewhere");
  other.partition += "-other";
  dds::Participant elsewhere(other);

  std::vector<TopicCatalog::Event> seen;
  auto reliable = std::make_unique<dds::Writer<msg::WheelState>>(publisher, "test/wheel_state", dds::Qos::latched());
  dds::Writer<msg::EStop> excluded(publisher, "test/excluded", dds::Qos::setpoint());
  dds::Writer<msg::EStop> other_partition(elsewhere, "test/other_partition", dds::Qos::setpoint());
  dds::RawWriter unknown(publisher, "test/unknown", "unknown::Type", dds::Qos::setpoint());
  ASSERT_TRUE(poll_until(catalog, seen, [&] { return catalog.size() == 2; })) << catalog.size();

  std::uint32_t ws = 0, un = 1;
  if (catalog.topic(0).topic != "test/wheel_state") std::swap(ws, un);
  const auto t = catalog.topic(ws);
  EXPECT_EQ(t.topic, "test/wheel_state");
  EXPECT_EQ(t.type_name, "chassis::WheelState");
  EXPECT_EQ(t.partition, iso.partition);
  EXPECT_EQ(t.writers, 1);
  EXPECT_EQ(t.schema.encoding, "omgidl");
  EXPECT_NE(t.schema.text.find("struct WheelState"), std::string_view::npos);
  EXPECT_EQ(t.reader_qos.reliability, dds::Reliability::Reliable);
  EXPECT_EQ(t.reader_qos.durability, dds::Durability::TransientLocal);
  EXPECT_EQ(t.reader_qos.depth, 32);
  EXPECT_TRUE(has(seen, Change::Added, ws));
  const auto u = catalog.topic(un);
  EXPECT_EQ(u.type_name, "unknown::Type");
  EXPECT_TRUE(u.schema.encoding.empty()) << "a type this build does not know has no schema";

  // A second writer that offers less: the reader must ask for less.
  auto best_effort = std::make_unique<dds::Writer<msg::WheelState>>(publisher, "test/wheel_state", dds::Qos::state());
  ASSERT_TRUE(poll_until(catalog, seen, [&] { return has(seen, Change::ReaderQos, ws); }));
  EXPECT_EQ(catalog.topic(ws).reader_qos.reliability, dds::Reliability::BestEffort);
  EXPECT_EQ(catalog.topic(ws).reader_qos.durability, dds::Durability::Volatile);
  EXPECT_EQ(catalog.topic(ws).writers, 2);

  // Its writers go, and one comes back: the topic keeps its index.
  reliable.reset();
  best_effort.reset();
  ASSERT_TRUE(poll_until(catalog, seen, [&] { return has(seen, Change::WritersGone, ws); }));
  EXPECT_EQ(catalog.topic(ws).writers, 0);
  dds::Writer<msg::WheelState> back(publisher, "test/wheel_state", dds::Qos::state());
  ASSERT_TRUE(poll_until(catalog, seen, [&] { return has(seen, Change::WritersBack, ws); }));
  EXPECT_EQ(catalog.size(), 2u);
}

}  // namespace
}  // namespace chassis::service
