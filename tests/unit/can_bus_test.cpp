// chassis::can on the in-process bus: frames, filters, error frames,
// back-pressure that keeps the newest command.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <thread>

#include "chassis/can/backlog.hpp"
#include "chassis/can/bus.hpp"
#include "chassis/can/error_frame.hpp"
#include "chassis/can/virtual_bus.hpp"

namespace chassis::can {
namespace {

std::vector<Frame> drain(Bus& b) {
  std::vector<Frame> out;
  std::array<Frame, 16> buf{};
  while (const auto n = b.receive(buf, 0)) out.insert(out.end(), buf.begin(), buf.begin() + static_cast<long>(n));
  return out;
}

TEST(CanFrame, CandumpNotationRoundTrips) {
  for (const char* text : {"123#DEADBEEF", "1ABCDE00#11", "7FF#", "000#0102", "123#R", "123#R4", "20000040#0000000000000000"}) {
    const auto f = parse_frame(text);
    ASSERT_TRUE(f) << text;
    EXPECT_EQ(to_string(*f), text);
  }
  const auto ext = parse_frame("1ABCDE00#11");
  EXPECT_TRUE(ext->extended);
  EXPECT_EQ(ext->id, 0x1ABCDE00u);
  const auto err = parse_frame("20000040#0000000000000000");
  EXPECT_TRUE(err->error);
  EXPECT_EQ(err->id, 0x40u);
  for (const char* bad : {"", "#12", "12#00", "800#00", "123#0", "123#GG", "123#001122334455667788", "1234#00", "80000000#00"}) {
    EXPECT_FALSE(parse_frame(bad)) << bad;
  }
}

// to_string writes its hex by hand (it runs for every frame the CAN fuzzer
// feeds): the same text as printf's "%03X#" / "%08X#" and "%02X" per byte,
// also for frames no parser makes — an identifier wider than its format,
// a dlc beyond 8, a remote frame's dlc up to 255, every flag combination.
TEST(CanFrame, TextIsPrintfsForEveryFrame) {
  const auto printf_text = [](const Frame& f) {
    char buf[64];
    std::snprintf(buf, sizeof buf, f.error || f.extended ? "%08X#" : "%03X#", f.error ? f.id | 0x20000000u : f.id);
    std::string s = buf;
    if (f.remote) return f.dlc > 0 ? s + "R" + std::to_string(f.dlc) : s + "R";
    for (std::size_t i = 0; i < std::min<std::size_t>(f.dlc, 8); ++i) {
      std::snprintf(buf, sizeof buf, "%02X", f.data[i]);
      s += buf;
    }
    return s;
  };
  Frame f;
  f.id = 0x5;
  EXPECT_EQ(to_string(f), "005#");
  f.id = 0x1234;  // too wide for a standard frame: every digit still shows
  f.dlc = 12;
  f.data = {0x0A, 0xB0, 0, 0xFF, 1, 2, 3, 4};
  EXPECT_EQ(to_string(f), "1234#0AB000FF01020304");
  f.extended = true;
  f.id = 0x5;
  EXPECT_EQ(to_string(f), "00000005#0AB000FF01020304");
  std::uint64_t x = 0x9E3779B97F4A7C15u;
  const auto next = [&x] {
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    return x;
  };
  for (int i = 0; i < 20000; ++i) {
    const std::uint64_t r = next();
    f.id = static_cast<std::uint32_t>(r >> (r & 31));
    f.extended = (r & 0x100) != 0;
    f.remote = (r & 0x200) != 0;
    f.error = (r & 0x400) != 0;
    f.dlc = static_cast<std::uint8_t>(i % 3 == 0 ? r >> 48 : (r >> 48) % 10);
    const std::uint64_t d = next();
    for (std::size_t k = 0; k < 8; ++k) f.data[k] = static_cast<std::uint8_t>(d >> (8 * k));
    ASSERT_EQ(to_string(f), printf_text(f)) << i;
  }
}

TEST(CanFrame, InvalidFramesAreNamed) {
  Frame f = Frame::standard(0x123, {1, 2});
  EXPECT_FALSE(invalid_reason(f));
  f.id = 0x800;
  EXPECT_NE(invalid_reason(f)->find("11 bits"), std::string::npos);
  f.extended = true;
  EXPECT_FALSE(invalid_reason(f));
  f.dlc = 9;
  EXPECT_NE(invalid_reason(f)->find("dlc 9"), std::string::npos);
  EXPECT_EQ(f.payload().size(), 8u) << "payload never reads past the data array";
}

TEST(VirtualBus, DeliversToEveryOtherNodeNotItself) {
  VirtualBus bus;
  auto a = bus.open("a");
  auto b = bus.open("b");
  auto c = bus.open("c");
  EXPECT_EQ(a->send(Frame::standard(0x181, {1, 2, 3})), SendResult::Sent);
  EXPECT_TRUE(drain(*a).empty());
  const auto got_b = drain(*b);
  ASSERT_EQ(got_b.size(), 1u);
  EXPECT_EQ(got_b[0], Frame::standard(0x181, {1, 2, 3}));
  EXPECT_GT(got_b[0].stamp_ns, 0);
  EXPECT_EQ(drain(*c).size(), 1u);
  EXPECT_EQ(bus.trace().size(), 1u);
}

TEST(VirtualBus, FiltersMatchIdentifierLengthToo) {
  VirtualBus bus;
  auto tx = bus.open("tx");
  auto rx = bus.open("rx");
  const std::vector<Filter> filters{{0x021, 0x07F, false}};  // every function code of node 0x21
  rx->set_filters(filters);
  tx->send(Frame::standard(0x1A1, {}));  // TPDO1 of node 0x21
  tx->send(Frame::standard(0x1A2, {}));  // node 0x22: filtered out
  Frame ext = Frame::standard(0x021, {});
  ext.extended = true;                   // same low bits, 29-bit identifier: filtered out
  tx->send(ext);
  const auto got = drain(*rx);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].id, 0x1A1u);
}

TEST(VirtualBus, ErrorFramesOnlyWithErrorReporting) {
  VirtualBus bus;
  auto a = bus.open("a");
  auto b = bus.open("b");
  b->set_error_reporting(false);
  bus.inject(make_bus_off_frame());
  const auto got = drain(*a);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_TRUE(got[0].error);
  EXPECT_TRUE(drain(*b).empty());
  EXPECT_EQ(a->stats().rx_error_frames, 1u);
}

TEST(VirtualBus, ErrorFramesCannotBeSent) {
  VirtualBus bus;
  auto a = bus.open("a");
  EXPECT_EQ(a->send(make_bus_off_frame()), SendResult::Failed);
  EXPECT_NE(a->last_error().find("error frames"), std::string::npos);
}

TEST(VirtualBus, BackPressureKeepsTheNewestCommandPerIdentifier) {
  VirtualBus bus;
  auto gw = bus.open("gateway");
  auto drive = bus.open("drive");
  VirtualNode::hold_transmit_queue(*gw, 2);  // the controller's queue takes two frames, then is full
  EXPECT_EQ(gw->send(Frame::standard(0x221, {1})), SendResult::Sent);
  EXPECT_EQ(gw->send(Frame::standard(0x222, {1})), SendResult::Sent);
  // Full: these wait, and newer commands for the same drive replace older ones.
  EXPECT_EQ(gw->send(Frame::standard(0x223, {1})), SendResult::Deferred);
  EXPECT_EQ(gw->send(Frame::standard(0x221, {2})), SendResult::Deferred);
  EXPECT_EQ(gw->send(Frame::standard(0x221, {3})), SendResult::Deferred);
  EXPECT_EQ(gw->send(Frame::standard(0x223, {4})), SendResult::Deferred);
  EXPECT_EQ(gw->backlog(), 2u);
  EXPECT_TRUE(drain(*drive).empty()) << "nothing reaches the bus while the queue is held";
  VirtualNode::hold_transmit_queue(*gw, 0);  // the bus drains
  const auto got = drain(*drive);
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(got[0], Frame::standard(0x221, {1}));
  EXPECT_EQ(got[1], Frame::standard(0x222, {1}));
  // Held-back frames keep their place; each carries the newest data.
  EXPECT_EQ(got[2], Frame::standard(0x223, {4}));
  EXPECT_EQ(got[3], Frame::standard(0x221, {3}));
  const auto s = gw->stats();
  EXPECT_EQ(s.tx_frames, 4u);
  EXPECT_EQ(s.tx_deferred, 4u);
  EXPECT_EQ(s.tx_superseded, 2u);
  EXPECT_EQ(gw->backlog(), 0u);
}

TEST(VirtualBus, BackloggedFramesGoOutBeforeNewOnes) {
  VirtualBus bus;
  auto gw = bus.open("gateway");
  auto drive = bus.open("drive");
  VirtualNode::hold_transmit_queue(*gw, 1);
  gw->send(Frame::standard(0x100, {}));
  gw->send(Frame::standard(0x101, {}));  // deferred
  VirtualNode::transmit(*gw, 1);         // 0x100 on the bus, 0x101 moves into the queue
  gw->send(Frame::standard(0x102, {}));  // queue full again: deferred behind nothing
  VirtualNode::hold_transmit_queue(*gw, 0);
  const auto got = drain(*drive);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].id, 0x100u);
  EXPECT_EQ(got[1].id, 0x101u);
  EXPECT_EQ(got[2].id, 0x102u);
}

TEST(TxBacklog, DropsTheOldestWhenFullAndCountsIt) {
  TxBacklog b;
  for (std::uint32_t i = 0; i < TxBacklog::kCapacity + 3; ++i) b.put(Frame::standard(i, {}));
  EXPECT_EQ(b.size(), TxBacklog::kCapacity);
  EXPECT_EQ(b.dropped(), 3u);
  std::vector<std::uint32_t> ids;
  b.flush([&](const Frame& f) {
    ids.push_back(f.id);
    return TxBacklog::Write::Ok;
  });
  EXPECT_EQ(ids.front(), 3u);
  EXPECT_EQ(ids.back(), TxBacklog::kCapacity + 2);
}

TEST(TxBacklog, ADeviceErrorDropsThatFrameOnly) {
  TxBacklog b;
  b.put(Frame::standard(1, {}));
  b.put(Frame::standard(2, {}));
  int calls = 0;
  b.flush([&](const Frame&) { return ++calls == 1 ? TxBacklog::Write::Error : TxBacklog::Write::Ok; });
  EXPECT_EQ(b.failed(), 1u);
  EXPECT_EQ(b.size(), 1u);
}

TEST(VirtualBus, WakeEndsAWaitingReceive) {
  VirtualBus bus;
  auto a = bus.open("a");
  std::thread t([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    a->wake();
  });
  std::array<Frame, 4> buf{};
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(a->receive(buf, 10'000'000'000), 0u);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5));
  t.join();
}

TEST(ErrorFrame, BusOffPassiveWarningRestartDecoded) {
  const auto off = decode_error_frame(make_bus_off_frame());
  EXPECT_TRUE(off.bus_off);
  EXPECT_EQ(off.state, BusState::BusOff);
  EXPECT_EQ(off.description, "bus-off");

  const auto passive = decode_error_frame(make_controller_state_frame(BusState::ErrorPassive, 130, 7));
  EXPECT_EQ(passive.state, BusState::ErrorPassive);
  EXPECT_EQ(passive.tx_error_count, 130);
  EXPECT_EQ(passive.rx_error_count, 7);
  EXPECT_NE(passive.description.find("tx error passive (tx 130, rx 7)"), std::string::npos) << passive.description;

  const auto warning = decode_error_frame(make_controller_state_frame(BusState::ErrorWarning, 97, 0));
  EXPECT_EQ(warning.state, BusState::ErrorWarning);
  const auto active = decode_error_frame(make_controller_state_frame(BusState::ErrorActive, 0, 0));
  EXPECT_EQ(active.state, BusState::ErrorActive);

  const auto restarted = decode_error_frame(make_restarted_frame());
  EXPECT_TRUE(restarted.restarted);
  EXPECT_EQ(restarted.state, BusState::ErrorActive);

  Frame ack;
  ack.error = true;
  ack.id = 0x20 | 0x08;  // no ACK, protocol violation
  ack.dlc = 8;
  ack.data[2] = 0x04;
  ack.data[3] = 0x0A;
  const auto a = decode_error_frame(ack);
  EXPECT_TRUE(a.no_ack);
  EXPECT_TRUE(a.protocol_violation);
  EXPECT_FALSE(a.state);
  EXPECT_NE(a.description.find("no acknowledgement"), std::string::npos);

  Frame truncated = make_bus_off_frame();
  truncated.dlc = 2;  // a short error frame reads as zeros, never past its end
  EXPECT_TRUE(decode_error_frame(truncated).bus_off);
  EXPECT_EQ(decode_error_frame(Frame::standard(0x40, {})).description, "not an error frame");
}

}  // namespace
}  // namespace chassis::can
