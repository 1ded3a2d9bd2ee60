// The bridge's parts without sockets or DDS readers: flow control, the
// Foxglove protocol's client messages, the channel table, client publish
// decoding and the time base.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "channels.hpp"
#include "chassis/dds/dds.hpp"
#include "chassis/service/topics.hpp"
#include "flow.hpp"
#include "protocol.hpp"
#include "publish.hpp"
#include "timebase.hpp"

namespace chassis::bridge {
namespace {

std::uint64_t next_serial = 0;

SamplePtr sample(std::size_t payload_bytes, std::int64_t mono_ns = 0) {
  auto s = std::make_shared<Sample>();
  s->cdr.assign(payload_bytes, 0xab);
  s->serial = next_serial++;
  s->mono_ns = mono_ns;
  return s;
}

// ---- flow control -----------------------------------------------------------

TEST(ClientQueues, NewestWinsWithinAQueue) {
  ClientQueues q(1 << 20);
  q.add(1, 10, {Priority::State, 2});
  auto a = sample(10), b = sample(10), c = sample(10);
  EXPECT_EQ(q.push(1, a), 0u);
  EXPECT_EQ(q.push(1, b), 0u);
  EXPECT_EQ(q.push(1, c), 1u);  // a goes
  EXPECT_EQ(q.pop(0)->sample, b);
  EXPECT_EQ(q.pop(0)->sample, c);
  EXPECT_FALSE(q.pop(0));
  EXPECT_EQ(q.counts(1).dropped, 1u);
  EXPECT_EQ(q.counts(1).sent, 2u);
  EXPECT_TRUE(q.empty());
}

TEST(ClientQueues, MostImportantClassGoesFirstThenArrivalOrder) {
  ClientQueues q(1 << 20);
  q.add(1, 1, {Priority::Bulk, 10});
  q.add(2, 2, {Priority::State, 10});
  q.add(3, 3, {Priority::Safety, 10});
  q.add(4, 4, {Priority::State, 10});
  auto bulk = sample(5), s1 = sample(5), s2 = sample(5), stop = sample(5);
  q.push(1, bulk);
  q.push(2, s1);
  q.push(4, s2);
  q.push(3, stop);
  EXPECT_EQ(q.pop(0)->sample, stop);
  EXPECT_EQ(q.pop(0)->sample, s1);
  EXPECT_EQ(q.pop(0)->sample, s2);
  EXPECT_EQ(q.pop(0)->sample, bulk);
}

TEST(ClientQueues, TheBudgetEvictsTheLeastImportantNeverTheMoreImportant) {
  const std::size_t one = frame_bytes(*sample(100));
  ClientQueues q(3 * one);
  q.add(1, 1, {Priority::Bulk, 100});
  q.add(2, 2, {Priority::Events, 100});
  q.add(3, 3, {Priority::Safety, 100});
  auto b1 = sample(100), b2 = sample(100), e1 = sample(100);
  q.push(1, b1);
  q.push(1, b2);
  q.push(2, e1);
  EXPECT_EQ(q.bytes(), 3 * one);
  // An e-stop evicts the oldest bulk sample.
  auto stop = sample(100);
  EXPECT_EQ(q.push(3, stop), 1u);
  EXPECT_EQ(q.counts(1).dropped, 1u);
  // Bulk never evicts events or the e-stop: it evicts the older bulk sample
  // (newest wins within its class) ...
  auto b3 = sample(100);
  EXPECT_EQ(q.push(1, b3), 1u);
  EXPECT_EQ(q.counts(1).dropped, 2u);
  EXPECT_EQ(q.counts(2).dropped, 0u);
  // ... and with no bulk left to evict it is refused.
  ClientQueues full(2 * one);
  full.add(2, 2, {Priority::Events, 100});
  full.add(1, 1, {Priority::Bulk, 100});
  full.push(2, sample(100));
  full.push(2, sample(100));
  EXPECT_EQ(full.push(1, sample(100)), 1u);
  EXPECT_EQ(full.counts(1).dropped, 1u);
  EXPECT_EQ(full.counts(2).dropped, 0u);
  EXPECT_EQ(full.pop(0)->subscription, 2u);
}

TEST(ClientQueues, SamplesOlderThanTheirMaximumAgeAreDroppedNotSent) {
  ClientQueues q(1 << 20);
  q.add(1, 1, {Priority::State, 1000, 100});
  q.push(1, sample(10, 1000));
  q.push(1, sample(10, 1050));
  auto fresh = sample(10, 1200);
  EXPECT_EQ(q.push(1, fresh), 2u);  // both older than 100 ns by then
  EXPECT_EQ(q.pop(1250)->sample, fresh);
  q.push(1, sample(10, 1300));
  EXPECT_FALSE(q.pop(1500));  // waited too long
  EXPECT_EQ(q.counts(1).dropped, 3u);
  EXPECT_TRUE(q.empty());
}

TEST(ClientQueues, ABurstToAClientThatKeepsUpLosesNothing) {
  // A thousand samples in one go (DDS delivers in bursts on a busy machine):
  // all within the maximum age, all sent.
  ClientQueues q(1 << 20);
  q.add(1, 1, {Priority::State, 1024, 250'000'000});
  for (int i = 0; i < 1000; ++i) q.push(1, sample(180, 1'000'000 + i * 50'000));
  int sent = 0;
  while (q.pop(1'000'000 + 60'000'000)) ++sent;
  EXPECT_EQ(sent, 1000);
  EXPECT_EQ(q.dropped(), 0u);
}

TEST(ClientQueues, ASampleLargerThanTheBudgetIsRefusedAndCounted) {
  ClientQueues q(64);
  q.add(1, 1, {Priority::Safety, 4});
  EXPECT_EQ(q.push(1, sample(200)), 1u);
  EXPECT_EQ(q.dropped(), 1u);
  EXPECT_TRUE(q.empty());
}

TEST(ClientQueues, RemovingASubscriptionReleasesItsBytes) {
  ClientQueues q(1 << 20);
  q.add(1, 1, {Priority::State, 4});
  q.push(1, sample(50));
  q.push(1, sample(50));
  EXPECT_GT(q.bytes(), 0u);
  q.remove(1);
  EXPECT_EQ(q.bytes(), 0u);
  EXPECT_FALSE(q.pop(0));
  EXPECT_EQ(q.push(1, sample(5)), 0u);  // no such queue: ignored
}

TEST(ClientQueues, ASlowClientSeesOnlyRecentStateAndEveryStop) {
  // 1 kHz WheelState, an e-stop every 100 samples, a client that takes one
  // message per 50 arriving: it gets every stop and only fresh state.
  ClientQueues q(8 * 1024);
  q.add(1, 1, {Priority::State, 4});
  q.add(2, 2, {Priority::Safety, 16});
  int stops = 0;
  std::uint64_t newest_state = 0, oldest_state_sent_age = 0;
  for (int i = 1; i <= 10000; ++i) {
    auto s = sample(150);
    const auto serial = s->serial;
    q.push(1, s);
    newest_state = serial;
    if (i % 100 == 0) q.push(2, sample(140));
    if (i % 50 == 0) {
      auto n = q.pop(0);
      ASSERT_TRUE(n);
      if (n->subscription == 2) {
        ++stops;
      } else {
        oldest_state_sent_age = std::max(oldest_state_sent_age, newest_state - n->sample->serial);
      }
    }
  }
  while (auto n = q.pop(0)) stops += n->subscription == 2 ? 1 : 0;
  EXPECT_EQ(stops, 100);
  EXPECT_LE(oldest_state_sent_age, 4u + 1u);  // never older than its queue's depth
  EXPECT_EQ(q.counts(2).dropped, 0u);
  EXPECT_GT(q.counts(1).dropped, 9000u);
}

TEST(SendWindow, GrowsWithWhatTheClientTakesAndStaysSmallForASlowOne) {
  SendWindow fast(16 * 1024, 4u << 20, 100'000'000);
  // A client that takes 1 MB/s: each millisecond 1000 bytes acknowledged.
  std::int64_t t = 1'000'000'000;
  std::size_t unacked = 0;
  for (int i = 0; i < 2000; ++i, t += 1'000'000) {
    fast.update(t, unacked);
    fast.stopped_at(unacked + 1000);
  }
  EXPECT_NEAR(fast.rate_bytes_per_s(), 1e6, 2e4);
  EXPECT_NEAR(static_cast<double>(fast.window()), 1e5, 2e3);  // a tenth of a second of it
  EXPECT_TRUE(fast.progressed());

  SendWindow slow(16 * 1024, 4u << 20, 100'000'000);
  // 10 kB/s: the window stays at its minimum.
  unacked = 16 * 1024;
  for (int i = 0; i < 200; ++i, t += 10'000'000) {
    slow.update(t, unacked - 100);
    slow.stopped_at(unacked);
  }
  EXPECT_NEAR(slow.rate_bytes_per_s(), 1e4, 500);
  EXPECT_EQ(slow.window(), 16u * 1024);
  // Stalled: nothing acknowledged, no progress.
  slow.update(t + 10'000'000, unacked);
  EXPECT_FALSE(slow.progressed());
}

TEST(Priority, NamesRoundTrip) {
  for (int i = 0; i < kPriorityCount; ++i) {
    const auto p = static_cast<Priority>(i);
    EXPECT_EQ(parse_priority(to_string(p)), p);
  }
  EXPECT_FALSE(parse_priority("urgent"));
}

// ---- protocol -----------------------------------------------------------------

TEST(Protocol, ParsesTheClientOperations) {
  const auto s = std::get<protocol::Subscribe>(
      protocol::parse_client_text(R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":3},{"id":7,"channelId":5}]})"));
  ASSERT_EQ(s.subscriptions.size(), 2u);
  EXPECT_EQ(s.subscriptions[1].id, 7u);
  EXPECT_EQ(s.subscriptions[1].channel, 5u);
  const auto u = std::get<protocol::Unsubscribe>(protocol::parse_client_text(R"({"op":"unsubscribe","subscriptionIds":[7]})"));
  EXPECT_EQ(u.ids, std::vector<std::uint32_t>{7});
  const auto a = std::get<protocol::Advertise>(protocol::parse_client_text(
      R"({"op":"advertise","channels":[{"id":2,"topic":"chassis/operator_input","encoding":"cdr","schemaName":"chassis::OperatorInput"}]})"));
  ASSERT_EQ(a.channels.size(), 1u);
  EXPECT_EQ(a.channels[0].topic, "chassis/operator_input");
  EXPECT_EQ(a.channels[0].schema_encoding, "");
  const auto n = std::get<protocol::NotOffered>(protocol::parse_client_text(R"({"op":"getParameters","parameterNames":[]})"));
  EXPECT_EQ(n.op, "getParameters");
}

TEST(Protocol, RefusesMalformedClientMessagesWithAReason) {
  const auto refused = [](std::string_view text) {
    try {
      protocol::parse_client_text(text);
    } catch (const protocol::Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(refused("{"), "not JSON");
  EXPECT_EQ(refused("[1]"), "expected a JSON object with an 'op'");
  EXPECT_EQ(refused(R"({"op":"dance"})"), "unknown op 'dance'");
  EXPECT_EQ(refused(R"({"op":"subscribe"})"), "subscribe: 'subscriptions' missing");
  EXPECT_EQ(refused(R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":1}]})"),
            "subscribe id: expected an integer 0..4294967295");
  EXPECT_EQ(refused(R"({"op":"subscribe","subscriptions":[{"id":4294967296,"channelId":1}]})"),
            "subscribe id: 4294967296 is beyond 32 bits");
  EXPECT_EQ(refused(R"({"op":"unsubscribe","subscriptionIds":[1.5]})"), "unsubscribe subscriptionIds: expected an integer 0..4294967295");
  EXPECT_EQ(refused(R"({"op":"advertise","channels":[{"id":1,"topic":7,"encoding":"cdr","schemaName":""}]})"),
            "advertise: 'topic' must be a string");
  EXPECT_NE(refused(std::string(protocol::kMaxTextBytes + 1, ' ')), "");
}

TEST(Protocol, BinaryFramesAreLittleEndian) {
  const std::uint8_t frame[] = {1, 0x04, 0x03, 0x02, 0x01, 0xaa, 0xbb};
  const auto d = protocol::parse_client_binary(frame);
  EXPECT_EQ(d.channel, 0x01020304u);
  ASSERT_EQ(d.payload.size(), 2u);
  EXPECT_EQ(d.payload[0], 0xaa);
  EXPECT_THROW(protocol::parse_client_binary(std::span(frame, 3)), protocol::Error);
  const std::uint8_t call[] = {2, 0, 0, 0, 0};
  EXPECT_THROW(protocol::parse_client_binary(call), protocol::Error);

  std::uint8_t head[kFrameHeaderBytes];
  protocol::message_data_header(0x11223344u, 0x0102030405060708ull, head);
  EXPECT_EQ(head[0], 1);
  EXPECT_EQ(head[1], 0x44);
  EXPECT_EQ(head[4], 0x11);
  EXPECT_EQ(head[5], 0x08);
  EXPECT_EQ(head[12], 0x01);
  const auto t = protocol::time_frame(0x0102030405060708ull);
  ASSERT_EQ(t.size(), 9u);
  EXPECT_EQ(static_cast<std::uint8_t>(t[0]), 2);
  EXPECT_EQ(static_cast<std::uint8_t>(t[1]), 0x08);
}

TEST(Protocol, ServerMessagesAreTheSpecificationsJson) {
  protocol::ServerInfo info;
  info.name = "test";
  info.client_publish = true;
  info.supported_encodings = {"cdr", "json"};
  const auto j = nlohmann::json::parse(protocol::server_info(info));
  EXPECT_EQ(j["op"], "serverInfo");
  EXPECT_EQ(j["capabilities"], nlohmann::json::array({"time", "clientPublish"}));
  EXPECT_EQ(j["supportedEncodings"], nlohmann::json::array({"cdr", "json"}));
  info.client_publish = false;
  EXPECT_FALSE(nlohmann::json::parse(protocol::server_info(info)).contains("supportedEncodings"));

  const protocol::Channel c{4, "chassis/estop", "cdr", "chassis::EStop", "module chassis {};", "omgidl"};
  const auto a = nlohmann::json::parse(protocol::advertise(std::span(&c, 1)));
  EXPECT_EQ(a["channels"][0]["schemaEncoding"], "omgidl");
  EXPECT_EQ(a["channels"][0]["id"], 4);
  const auto st = nlohmann::json::parse(protocol::status(protocol::Level::Error, "no"));
  EXPECT_EQ(st["level"], 2);
}

// ---- channels -----------------------------------------------------------------

service::CatalogTopic catalog_topic(std::string topic, std::string type, dds::Qos qos) {
  service::CatalogTopic t;
  t.topic = std::move(topic);
  t.type_name = std::move(type);
  t.writer_qos = qos;
  t.reader_qos = qos;
  t.schema = service::schema_for(t.type_name);
  t.writers = 1;
  return t;
}
using Catalog = service::TopicCatalog::Change;

TEST(ChannelTable, AChannelLivesWhileItsTopicHasWritersAndKeepsItsId) {
  ChannelTable t({});
  const auto ws = catalog_topic("chassis/wheel_state", "chassis::WheelState", dds::Qos::state());
  auto ch = t.apply(Catalog::Added, 4, ws);
  ASSERT_EQ(ch.size(), 1u);
  EXPECT_EQ(ch[0].kind, ChannelTable::Change::Kind::Added);
  EXPECT_EQ(ch[0].channel.id, 5u);
  EXPECT_EQ(ch[0].channel.policy.priority, Priority::State);
  EXPECT_EQ(ch[0].channel.policy.max_age_ns, 250'000'000);
  EXPECT_NE(ch[0].channel.schema.find("struct WheelState"), std::string::npos);
  ASSERT_TRUE(t.find(5));
  ch = t.apply(Catalog::WritersGone, 4, ws);
  ASSERT_EQ(ch.size(), 1u);
  EXPECT_EQ(ch[0].kind, ChannelTable::Change::Kind::Removed);
  EXPECT_FALSE(t.find(5));
  EXPECT_EQ(t.live(), 0u);
  // The service restarts: the same channel id again.
  ch = t.apply(Catalog::WritersBack, 4, ws);
  ASSERT_EQ(ch.size(), 1u);
  EXPECT_EQ(ch[0].kind, ChannelTable::Change::Kind::Added);
  EXPECT_EQ(ch[0].channel.id, 5u);
}

TEST(ChannelTable, ClassesComeFromTheRulesTheTopicTableAndTheQos) {
  ChannelSettings s;
  s.rules.push_back({"test/fast*", Priority::State});
  ChannelTable t(s);
  EXPECT_EQ(t.policy_for(topics::estop.name, dds::Qos::latched()).priority, Priority::Safety);
  EXPECT_EQ(t.policy_for(topics::diagnostics.name, dds::Qos::events()).priority, Priority::Events);
  EXPECT_EQ(t.policy_for(topics::wheel_targets.name, dds::Qos::setpoint()).priority, Priority::Commands);
  EXPECT_EQ(t.policy_for("test/fast_one", dds::Qos::setpoint()).priority, Priority::State);
  EXPECT_EQ(t.policy_for("elsewhere/x", dds::Qos::state()).priority, Priority::State);
  EXPECT_EQ(t.policy_for("elsewhere/x", dds::Qos::events()).priority, Priority::Bulk);
  EXPECT_EQ(t.policy_for(topics::estop.name, {}).depth, 16u);
  EXPECT_EQ(t.policy_for(topics::estop.name, {}).max_age_ns, 0);
}

TEST(ChannelTable, TypesWithoutIdlAreNotOfferedAndFiltersApply) {
  ChannelSettings s;
  s.exclude = {"sim/*"};
  ChannelTable t(s);
  EXPECT_TRUE(t.apply(Catalog::Added, 0, catalog_topic("x/y", "other::Type", {})).empty());
  EXPECT_EQ(t.skipped().count("x/y (other::Type)"), 1u);
  EXPECT_FALSE(t.accepts("sim/true_pose"));
  EXPECT_TRUE(t.accepts("chassis/odometry"));
}

TEST(ChannelTable, AWriterOfferingLessRemakesTheReader) {
  ChannelTable t({});
  auto topic = catalog_topic("test/t", "chassis::EStop", dds::Qos::latched());
  ASSERT_EQ(t.apply(Catalog::Added, 0, topic).size(), 1u);
  topic.reader_qos.durability = dds::Durability::Volatile;
  const auto ch = t.apply(Catalog::ReaderQos, 0, topic);
  ASSERT_EQ(ch.size(), 1u);
  EXPECT_EQ(ch[0].kind, ChannelTable::Change::Kind::ReaderChanged);
  EXPECT_EQ(t.find(1)->reader_qos.durability, dds::Durability::Volatile);
}

// ---- client publish -------------------------------------------------------------

TEST(ClientPublish, OnlyOperatorInputAndOnlyWhenOn) {
  protocol::ClientChannel c{1, std::string(topics::operator_input.name), "cdr", "chassis::OperatorInput", ""};
  EXPECT_FALSE(refuse_client_channel(c, true));
  EXPECT_NE(refuse_client_channel(c, false)->find("client publish is off"), std::string::npos);
  auto other = c;
  other.topic = topics::wheel_targets.name;
  EXPECT_NE(refuse_client_channel(other, true)->find("only 'chassis/operator_input'"), std::string::npos);
  auto enc = c;
  enc.encoding = "protobuf";
  EXPECT_TRUE(refuse_client_channel(enc, true));
  auto type = c;
  type.schema_name = "chassis::WheelTargets";
  EXPECT_TRUE(refuse_client_channel(type, true));
}

TEST(ClientPublish, DecodesCdrAndJsonAndIgnoresTheClientsHeader) {
  msg::OperatorInput in{};
  in.header.source = "somebody@else";
  in.header.seq = 99;
  in.stick_x = 0.5;
  in.deadman = true;
  in.mode = msg::DriveMode::Omni;
  in.path_name = "loop";
  const auto cdr = dds::serialize(in);
  const auto a = decode_operator_input("cdr", cdr);
  EXPECT_EQ(a.stick_x, 0.5);
  EXPECT_TRUE(a.deadman);
  EXPECT_EQ(a.mode, msg::DriveMode::Omni);
  EXPECT_EQ(a.path_name, "loop");
  EXPECT_TRUE(a.header.source.empty());
  EXPECT_EQ(a.header.seq, 0u);

  const std::string json =
      R"({"header":{"seq":5},"stick_x":-0.25,"deadman":true,"mode":"MODE_OMNI","input":1,"path_name":"p","buttons":3})";
  const auto b = decode_operator_input("json", std::span(reinterpret_cast<const std::uint8_t*>(json.data()), json.size()));
  EXPECT_EQ(b.stick_x, -0.25);
  EXPECT_EQ(b.mode, msg::DriveMode::Omni);
  EXPECT_EQ(b.input, msg::InputSource::Joystick);
  EXPECT_EQ(b.buttons, 3u);
  EXPECT_EQ(b.header.seq, 0u);
}

TEST(ClientPublish, RefusesBadInputSayingWhy) {
  const auto refused = [](std::string_view encoding, std::string_view text) {
    try {
      decode_operator_input(encoding, std::span(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
    } catch (const protocol::Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(refused("json", R"({"stick_x":"fast"})"), "stick_x: expected a number");
  EXPECT_EQ(refused("json", R"({"throttle":1})"), "'throttle' is not a field of chassis::OperatorInput");
  EXPECT_EQ(refused("json", R"({"mode":"MODE_WARP"})"), "mode: 'MODE_WARP' is not one of its values");
  EXPECT_EQ(refused("json", R"({"mode":17})"), "mode: expected a value name or 0..5");
  EXPECT_EQ(refused("json", R"({"buttons":-1})"), "buttons: expected an integer 0..4294967295");
  EXPECT_EQ(refused("json", R"({"deadman":1})"), "deadman: expected true or false");
  EXPECT_EQ(refused("json", R"({"path_name":")" + std::string(40, 'x') + "\"}"), "path_name: longer than 31 characters");
  EXPECT_EQ(refused("json", "[]"), "chassis::OperatorInput: expected an object");
  EXPECT_NE(refused("cdr", std::string_view("\x00\x01\x00\x00\x01", 5)), "");
}

TEST(RateLimit, AllowsTheRateAndABurst) {
  RateLimit r(10, 2);
  std::int64_t t = 1'000'000'000;
  EXPECT_TRUE(r.allow(t));
  EXPECT_TRUE(r.allow(t));
  EXPECT_FALSE(r.allow(t));
  EXPECT_TRUE(r.allow(t + 100'000'000));
  EXPECT_FALSE(r.allow(t + 110'000'000));
}

// ---- time base ----------------------------------------------------------------

TEST(TimeBase, LiveClockUnlessAReplayRuns) {
  TimeBase tb(2'000'000'000);
  EXPECT_EQ(tb.at(1'000, 5), 1'000);
  msg::ReplayStatus s{};
  s.state = msg::ReplayState::Playing;
  s.rate = 2.0;
  s.header.stamp_ns = 10'000'000'000;
  s.recording_time_ns = 500'000'000'000;
  s.file = "run.mcap";
  tb.on_replay_status(s, 1'000'000'000);
  EXPECT_TRUE(tb.replaying(1'500'000'000));
  // One wall second later, two seconds of recording went by.
  EXPECT_EQ(tb.at(11'000'000'000, 1'500'000'000), 502'000'000'000);
  EXPECT_EQ(tb.replay_file(1'500'000'000), "run.mcap");
  // Paused: the recording's clock stands still.
  s.state = msg::ReplayState::Paused;
  tb.on_replay_status(s, 2'000'000'000);
  EXPECT_EQ(tb.at(20'000'000'000, 2'100'000'000), 500'000'000'000);
  // Silent for longer than allowed, or finished: live again.
  EXPECT_EQ(tb.at(20'000'000'000, 4'100'000'000), 20'000'000'000);
  s.state = msg::ReplayState::Finished;
  tb.on_replay_status(s, 5'000'000'000);
  EXPECT_FALSE(tb.replaying(5'000'000'000));
}

}  // namespace
}  // namespace chassis::bridge
