// chassis::can's SocketCAN bus on a real kernel CAN stack (vcan): frames both
// ways with kernel timestamps, kernel filters, error frames, kernel drop
// counts, wake-up, back-pressure through a full queueing discipline, and the
// errors a user gets for a missing or wrong interface.
//
// Needs a kernel with CAN (can-raw, vcan) and the interfaces the VM script
// makes (tests/vm/can-tests.sh); elsewhere every test skips saying what is
// missing.
#include <gtest/gtest.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <ctime>
#include <thread>

#include "chassis/can/error_frame.hpp"
#include "chassis/can/socketcan.hpp"
#include "chassis/core/clock.hpp"

namespace chassis::can {
namespace {

std::int64_t mono_ns() { return clock::monotonic_ns(); }

std::string iface(const char* var, const char* fallback) {
  const char* v = std::getenv(var);
  return v != nullptr && *v != '\0' ? v : fallback;
}

bool has_interface(const std::string& name) { return if_nametoindex(name.c_str()) != 0; }

// Skips unless the kernel has SocketCAN and the interface exists; fails
// instead when CHASSIS_REQUIRE_CAN is set (the VM run: a skip there would
// hide that nothing was tested).
#define REQUIRE_CAN(name)                                                                                   \
  do {                                                                                                      \
    const bool must_ = std::getenv("CHASSIS_REQUIRE_CAN") != nullptr;                                       \
    std::string why_;                                                                                       \
    if (!socketcan_available(&why_)) {                                                                      \
      if (must_) FAIL() << why_;                                                                            \
      GTEST_SKIP() << why_ << "; tests/vm/can-tests.sh runs this in a VM";                                  \
    }                                                                                                       \
    if (!has_interface(name)) {                                                                             \
      if (must_) FAIL() << "no CAN interface '" << (name) << "'";                                           \
      GTEST_SKIP() << "no CAN interface '" << (name) << "' (ip link add dev " << (name)                     \
                   << " type vcan && ip link set " << (name) << " up)";                                     \
    }                                                                                                       \
  } while (0)

std::unique_ptr<Bus> open(const std::string& name, bool own = false) {
  SocketCanOptions o;
  o.interface = name;
  o.receive_own = own;
  return open_socketcan(o);
}

std::vector<Frame> receive_for(Bus& b, std::int64_t ns, std::size_t want = 1'000'000) {
  std::vector<Frame> got;
  std::array<Frame, 32> buf{};
  const std::int64_t end = mono_ns() + ns;
  while (got.size() < want && mono_ns() < end) {
    const auto n = b.receive(buf, end - mono_ns());
    got.insert(got.end(), buf.begin(), buf.begin() + static_cast<long>(n));
  }
  return got;
}

// A raw socket of our own, to write what Bus::send refuses (error frames).
int raw_socket(const std::string& name) {
  const int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, name.c_str(), IFNAMSIZ - 1);
  ioctl(fd, SIOCGIFINDEX, &ifr);
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
  return fd;
}

const std::string kIface = iface("CHASSIS_CAN_IFACE", "vcan0");

TEST(SocketCan, FramesBothWaysWithKernelTimestamps) {
  REQUIRE_CAN(kIface);
  auto a = open(kIface);
  auto b = open(kIface);
  EXPECT_EQ(a->name(), "socketcan:" + kIface);
  const Frame sent = Frame::standard(0x221, {0x0F, 0x00, 0x10, 0x27, 0x00, 0x00});
  Frame ext = Frame::standard(0x1ABCDE, {1, 2, 3});
  ext.extended = true;
  Frame rtr;
  rtr.id = 0x721;
  rtr.remote = true;
  rtr.dlc = 1;
  const std::int64_t before = mono_ns();
  ASSERT_EQ(a->send(sent), SendResult::Sent) << a->last_error();
  ASSERT_EQ(a->send(ext), SendResult::Sent);
  ASSERT_EQ(a->send(rtr), SendResult::Sent);
  const auto got = receive_for(*b, 2'000'000'000, 3);
  const std::int64_t after = mono_ns();
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0], sent);
  EXPECT_EQ(got[1], ext);
  EXPECT_TRUE(got[1].extended);
  EXPECT_EQ(got[2], rtr);
  EXPECT_TRUE(got[2].remote);
  // The kernel's receive time, moved onto CLOCK_MONOTONIC.
  for (const auto& f : got) {
    EXPECT_GE(f.stamp_ns, before - 2'000'000) << "stamp before the send";
    EXPECT_LE(f.stamp_ns, after + 2'000'000);
  }
  EXPECT_TRUE(receive_for(*a, 50'000'000).empty()) << "no echo of our own frames";
  EXPECT_EQ(a->stats().tx_frames, 3u);
  EXPECT_EQ(b->stats().rx_frames, 3u);
}

TEST(SocketCan, OwnFramesOnRequest) {
  REQUIRE_CAN(kIface);
  auto a = open(kIface, true);
  a->send(Frame::standard(0x123, {9}));
  const auto got = receive_for(*a, 1'000'000'000, 1);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].data[0], 9);
}

TEST(SocketCan, KernelFiltersMatchNodeAndIdentifierLength) {
  REQUIRE_CAN(kIface);
  auto tx = open(kIface);
  auto rx = open(kIface);
  const std::vector<Filter> f{{0x021, 0x07F, false}, Filter::exact(0x080)};
  rx->set_filters(f);
  tx->send(Frame::standard(0x1A1, {1}));  // node 0x21: in
  tx->send(Frame::standard(0x1A2, {2}));  // node 0x22: out
  Frame ext = Frame::standard(0x1A1, {3});
  ext.extended = true;                    // 29-bit 0x1A1: out, the length counts
  tx->send(ext);
  tx->send(Frame::standard(0x080, {}));   // SYNC: in
  tx->send(Frame::standard(0x721, {5}));  // node 0x21 heartbeat: in
  const auto got = receive_for(*rx, 300'000'000);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].id, 0x1A1u);
  EXPECT_FALSE(got[0].extended);
  EXPECT_EQ(got[1].id, 0x080u);
  EXPECT_EQ(got[2].id, 0x721u);
  rx->set_filters({});  // empty: everything
  tx->send(Frame::standard(0x1A2, {2}));
  EXPECT_EQ(receive_for(*rx, 300'000'000).size(), 1u);
}

TEST(SocketCan, ErrorFramesAreDecodedAndOnlyWithReporting) {
  REQUIRE_CAN(kIface);
  auto with = open(kIface);
  auto without = open(kIface);
  without->set_error_reporting(false);
  const int fd = raw_socket(kIface);
  can_frame k{};
  k.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
  k.len = CAN_ERR_DLC;
  ASSERT_EQ(write(fd, &k, sizeof k), static_cast<ssize_t>(sizeof k)) << std::strerror(errno);
  k.can_id = CAN_ERR_FLAG | CAN_ERR_CRTL | CAN_ERR_CNT;
  k.data[1] = CAN_ERR_CRTL_TX_PASSIVE;
  k.data[6] = 130;
  k.data[7] = 2;
  ASSERT_EQ(write(fd, &k, sizeof k), static_cast<ssize_t>(sizeof k));
  close(fd);
  const auto got = receive_for(*with, 1'000'000'000, 2);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_TRUE(got[0].error);
  EXPECT_TRUE(decode_error_frame(got[0]).bus_off);
  const auto passive = decode_error_frame(got[1]);
  EXPECT_EQ(passive.state, BusState::ErrorPassive);
  EXPECT_EQ(passive.tx_error_count, 130);
  EXPECT_EQ(with->stats().rx_error_frames, 2u);
  EXPECT_TRUE(receive_for(*without, 100'000'000).empty());
  EXPECT_EQ(with->send(make_bus_off_frame()), SendResult::Failed) << "the bus never sends error frames itself";
}

TEST(SocketCan, KernelDropsAreCounted) {
  REQUIRE_CAN(kIface);
  auto tx = open(kIface);
  auto rx = open(kIface);
  // A receiver that does not read while 20000 frames go by overflows its socket queue.
  for (int i = 0; i < 20000; ++i) {
    if (tx->send(Frame::standard(0x300, {static_cast<std::uint8_t>(i)})) != SendResult::Sent) {
      std::array<Frame, 1> none{};
      tx->receive(none, 1'000'000);
    }
  }
  const auto got = receive_for(*rx, 500'000'000);
  EXPECT_LT(got.size(), 20000u);
  // The kernel hands the drop count over with the next frame it queues.
  tx->send(Frame::standard(0x301, {}));
  ASSERT_EQ(receive_for(*rx, 500'000'000, 1).size(), 1u);
  EXPECT_EQ(rx->stats().rx_dropped + got.size(), 20000u) << "SO_RXQ_OVFL counts exactly what the kernel dropped";
}

TEST(SocketCan, WakeEndsAReceive) {
  REQUIRE_CAN(kIface);
  auto b = open(kIface);
  b->set_filters(std::vector<Filter>{Filter::exact(0x7FE)});  // nothing will come
  std::thread t([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    b->wake();
  });
  std::array<Frame, 4> buf{};
  const std::int64_t t0 = mono_ns();
  EXPECT_EQ(b->receive(buf, 10'000'000'000), 0u);
  EXPECT_LT(mono_ns() - t0, 5'000'000'000);
  t.join();
  // A timed receive keeps its deadline to well under a millisecond (epoll_pwait2).
  const std::int64_t t1 = mono_ns();
  EXPECT_EQ(b->receive(buf, 3'000'000), 0u);
  const std::int64_t waited = mono_ns() - t1;
  EXPECT_GE(waited, 3'000'000);
  EXPECT_LT(waited, 50'000'000);
}

TEST(SocketCan, FullQueueDefersAndTheNewestCommandWins) {
  // CHASSIS_CAN_SLOW_IFACE: a vcan behind a token-bucket qdisc that lets a
  // few frames a second through (tests/vm/can-tests.sh sets it up), so that
  // the kernel answers ENOBUFS as a real controller's full queue does.
  const std::string slow = iface("CHASSIS_CAN_SLOW_IFACE", "");
  if (slow.empty() && std::getenv("CHASSIS_REQUIRE_CAN") != nullptr) FAIL() << "CHASSIS_CAN_SLOW_IFACE not set";
  if (slow.empty()) GTEST_SKIP() << "CHASSIS_CAN_SLOW_IFACE not set (a vcan behind tc qdisc tbf; tests/vm/can-tests.sh)";
  REQUIRE_CAN(slow);
  auto gw = open(slow);
  auto drive = open(slow);
  int deferred = 0;
  for (int i = 1; i <= 40; ++i) {
    if (gw->send(Frame::standard(0x221, {static_cast<std::uint8_t>(i)})) == SendResult::Deferred) ++deferred;
    if (gw->send(Frame::standard(0x222, {static_cast<std::uint8_t>(100 + i)})) == SendResult::Deferred) ++deferred;
  }
  EXPECT_GT(deferred, 0) << "the qdisc never refused a frame: is the tbf in place?";
  EXPECT_LE(gw->backlog(), 2u) << "one waiting frame per COB-ID";
  // The gateway keeps receiving (as its loop does); the backlog drains as the bucket refills.
  std::vector<Frame> got;
  std::array<Frame, 8> buf{};
  const std::int64_t end = mono_ns() + 8'000'000'000;
  while (mono_ns() < end && (gw->backlog() > 0 || got.empty())) {
    gw->receive(buf, 20'000'000);
    while (const auto n = drive->receive(buf, 0)) got.insert(got.end(), buf.begin(), buf.begin() + static_cast<long>(n));
  }
  const auto tail = receive_for(*drive, 500'000'000);
  got.insert(got.end(), tail.begin(), tail.end());
  EXPECT_EQ(gw->backlog(), 0u);
  int last221 = 0, last222 = 0, n221 = 0;
  for (const auto& f : got) {
    if (f.id == 0x221) {
      EXPECT_GT(f.data[0], last221) << "never an older command after a newer one";
      last221 = f.data[0];
      ++n221;
    } else if (f.id == 0x222) {
      EXPECT_GT(f.data[0], last222);
      last222 = f.data[0];
    }
  }
  EXPECT_EQ(last221, 40) << "the newest command reached the bus";
  EXPECT_EQ(last222, 140);
  EXPECT_LT(n221, 40) << "superseded commands were dropped, not queued";
  const auto s = gw->stats();
  EXPECT_GT(s.tx_superseded, 0u);
  EXPECT_EQ(s.tx_dropped, 0u);
}

TEST(SocketCan, OpeningErrorsSayWhatToDo) {
  std::string why;
  if (!socketcan_available(&why)) {
    // Here the error for a kernel without CAN is the one worth checking.
    try {
      open("vcan0");
      FAIL() << "opened a CAN socket on a kernel without CAN";
    } catch (const BusError& e) {
      EXPECT_NE(std::string(e.what()).find("this kernel cannot open a CAN socket"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("tests/vm/can-tests.sh"), std::string::npos) << e.what();
    }
    return;
  }
  try {
    open("nocan7");
    FAIL();
  } catch (const BusError& e) {
    EXPECT_NE(std::string(e.what()).find("no network interface 'nocan7' (for a virtual bus: ip link add dev nocan7 type vcan"),
              std::string::npos)
        << e.what();
  }
  try {
    open("lo");
    FAIL();
  } catch (const BusError& e) {
    EXPECT_NE(std::string(e.what()).find("'lo' is not a CAN interface"), std::string::npos) << e.what();
  }
  const std::string down = iface("CHASSIS_CAN_DOWN_IFACE", "");
  if (!down.empty() && has_interface(down)) {
    try {
      open(down);
      FAIL();
    } catch (const BusError& e) {
      EXPECT_NE(std::string(e.what()).find("is down"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(open_bus("virtual:x"), BusError);
}

}  // namespace
}  // namespace chassis::can
