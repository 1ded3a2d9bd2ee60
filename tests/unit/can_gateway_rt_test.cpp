// can_gateway's I/O thread once running: the IoLoop, the Gateway core and the
// hand-off to the publisher allocate nothing (a counting allocator on this
// thread), through every path a running vehicle takes — commands, TPDOs,
// SYNC, WheelState, the periodic statistics, stale commands, an e-stop — and
// the abnormal inputs a babbling or misconfigured node sends at the bus's
// rate: unknown, extended, malformed and out-of-range frames, foreign SYNC
// and NMT, error frames, refused commands. What comes out the other side is
// checked too: the publisher's texts are the ones the core used to make.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <thread>

#include "chassis/can/virtual_bus.hpp"
#include "chassis/canopen/protocol.hpp"
#include "chassis/canopen_sim/virtual_drive.hpp"
#include "chassis/core/clock.hpp"
#include "chassis/core/units.hpp"
#include "chassis/testing/allocations.hpp"
#include "chassis/testing/process.hpp"
#include "can_gateway_outputs.hpp"
#include "gateway.hpp"
#include "handoff.hpp"
#include "io_loop.hpp"

namespace chassis::can_gateway {
namespace {

using namespace std::chrono_literals;

// The gateway's side of the bus, allocation-free: fixed rings in both
// directions, moved to and from a VirtualBus node (which allocates) by the
// test between the counted passes.
class RingBus final : public can::Bus {
 public:
  can::SendResult send(const can::Frame& f) override {
    if (out_n_ == out_.size()) return can::SendResult::Deferred;
    out_[out_n_++] = f;
    ++stats_.tx_frames;
    return can::SendResult::Sent;
  }
  std::size_t receive(std::span<can::Frame> out, std::int64_t) override {
    std::size_t n = 0;
    while (n < out.size() && in_head_ != in_tail_) out[n++] = in_[in_head_++ % in_.size()];
    stats_.rx_frames += n;
    return n;
  }
  void wake() override {}
  void set_filters(std::span<const can::Filter>) override {}
  void set_error_reporting(bool) override {}
  [[nodiscard]] std::size_t backlog() const override { return 0; }
  [[nodiscard]] can::BusStats stats() const override { return stats_; }
  [[nodiscard]] std::string name() const override { return "ring:test"; }
  [[nodiscard]] std::string last_error() const override { return {}; }

  // ---- the test, between passes ----
  bool deliver(const can::Frame& f) {
    if (in_tail_ - in_head_ == in_.size()) return false;
    in_[in_tail_++ % in_.size()] = f;
    return true;
  }
  template <class Fn>
  void take_sent(Fn&& fn) {
    for (std::size_t i = 0; i < out_n_; ++i) fn(out_[i]);
    out_n_ = 0;
  }

 private:
  std::array<can::Frame, 512> out_{};
  std::size_t out_n_ = 0;
  std::array<can::Frame, 512> in_{};
  std::size_t in_head_ = 0, in_tail_ = 0;
  can::BusStats stats_{};
};

using testing_support::config_for;

can::Frame frame(std::uint32_t id, std::initializer_list<std::uint8_t> bytes, bool extended = false) {
  can::Frame f;
  f.id = id;
  f.extended = extended;
  f.dlc = static_cast<std::uint8_t>(bytes.size());
  std::copy(bytes.begin(), bytes.end(), f.data.begin());
  return f;
}

TEST(CanGatewayRealTime, NoHeapAllocationOnTheIoThreadOnceRunning) {
  const GatewayConfig config = config_for("deploy/config/can_gateway.yaml");
  RingBus ring;
  can::VirtualBus medium;
  auto gateway_node = medium.open("gateway");
  auto drive_node = medium.open("drives");
  std::vector<std::unique_ptr<canopen_sim::FirstOrderPlant>> plants;
  std::vector<std::unique_ptr<canopen_sim::VirtualDrive>> drives;
  for (const auto& d : config.drives) {
    plants.push_back(std::make_unique<canopen_sim::FirstOrderPlant>(0.05));
    drives.push_back(std::make_unique<canopen_sim::VirtualDrive>(d, *plants.back()));
  }
  Handoff handoff;
  Gateway gateway(config, ring, handoff);
  IoLoop loop(gateway, ring);
  Narrator narrator(config, gateway.links(), ring.name());
  testing_support::Recorder texts;

  // The drives' side of one pass: what the gateway sent reaches the drives,
  // what they answer comes back. Uncounted: the simulated drives allocate.
  std::vector<can::Frame> answers;
  auto pump = [&] {
    const auto now = clock::monotonic_ns();
    answers.clear();
    ring.take_sent([&](const can::Frame& f) {
      for (auto& d : drives) d->on_frame(f, now, answers);
    });
    for (auto& d : drives) d->poll(now, answers);
    for (auto f : answers) {
      f.stamp_ns = now;
      ring.deliver(f);
    }
  };
  auto publish = [&] {
    handoff.drain(
        0, [&](const Event& e) { narrator.narrate(e, texts); }, [&](const msg::WheelState& w) { texts.states.push_back(w); });
  };
  std::vector<can::Frame> power_on;
  for (auto& d : drives) d->power_on(clock::monotonic_ns(), power_on);
  for (const auto& f : power_on) ring.deliver(f);

  msg::MotorCommands cmd{};
  cmd.enable = true;
  cmd.mode = msg::CommandMode::Speed;
  gateway.start(clock::monotonic_ns());
  const auto give_up = clock::monotonic_ns() + 20 * units::kNsPerS;
  while (gateway.state() != State::Running && clock::monotonic_ns() < give_up) {
    loop.cycle();
    pump();
    publish();
    std::this_thread::sleep_for(200us);
  }
  ASSERT_EQ(gateway.state(), State::Running) << gateway.fault_reason();
  ASSERT_TRUE(texts.started_called);
  // Shipped with latch_at_start: the operator's reset releases the drives.
  ASSERT_TRUE(config.latch_at_start);
  loop.post_reset();
  loop.cycle();
  pump();
  publish();
  ASSERT_FALSE(texts.message("latch.released").empty()) << "the start latch did not release";

  // Warm up: a zero command opens the restart interlock, then motion; every
  // path below once, so that reused buffers have reached their size. The
  // counted part runs past the 10 s statistics report.
  auto run = [&](std::int64_t for_ns, bool counted, long* allocations) {
    const auto until = clock::monotonic_ns() + for_ns;
    for (int i = 0; clock::monotonic_ns() < until; ++i) {
      const double t = 0.01 * i;
      cmd.speed_radps = {std::sin(t), 1.0, -1.0, 0.5};
      if (i % 400 < 5 || i % 400 == 270) cmd.speed_radps = {0, 0, 0, 0};  // re-arms after each stop
      if (i % 5 == 0 || i % 400 == 270) loop.post_command(cmd, clock::monotonic_ns());
      // The abnormal inputs, every few passes, at a rate no real node would.
      if (i % 7 == 0) {
        ring.deliver(frame(0x6F0, {1, 2, 3}));                         // no configured drive
        ring.deliver(frame(0x1234567, {1}, true));                     // extended
        ring.deliver(frame(0x080, {}));                                // a foreign SYNC
        ring.deliver(frame(0x000, {0x02, 0x7E}));                      // an NMT for another node
        ring.deliver(frame(0x1A1, {1, 2}));                            // drive 1's TPDO1, wrong DLC
        ring.deliver(frame(0x721, {0x05, 0x00}));                      // drive 1's heartbeat, malformed
        ring.deliver(frame(0x0A1, {1, 2, 3}));                         // drive 1's EMCY, malformed
        ring.deliver(frame(0x5A1, {0x60, 0, 0, 0, 0, 0, 0, 0}));       // an SDO answer outside a transfer
        can::Frame err;
        err.error = true;
        err.id = 0x004;  // controller problem
        err.dlc = 8;
        err.data[1] = 0x04;
        ring.deliver(err);
      }
      if (i % 97 == 0) {
        msg::MotorCommands bad = cmd;
        bad.speed_radps[2] = std::nan("");
        loop.post_command(bad, clock::monotonic_ns());  // refused
      }
      if (i % 400 == 200) loop.post_external_stop(true, "test: another process's e-stop");
      if (i % 400 == 260) loop.post_external_stop(false, "");
      if (counted) {
        testing::AllocationCounter a;
        loop.cycle();
        *allocations += a.count();
      } else {
        loop.cycle();
      }
      pump();
      publish();
      std::this_thread::sleep_for(300us);
    }
  };
  long warm = 0;
  run(units::kNsPerS, false, &warm);
  long allocations = 0;
  run(10'500 * units::kNsPerMs, true, &allocations);
  EXPECT_EQ(allocations, 0) << "heap allocations on the I/O thread while running";
  EXPECT_EQ(gateway.state(), State::Running) << gateway.fault_reason();
  EXPECT_EQ(handoff.dropped(), 0u);

  // What the publisher made of it is what the core used to say.
  EXPECT_GT(texts.states.size(), 100u);
  EXPECT_NE(texts.message("can.frame.unknown").find("frame from no configured drive: 6F0#010203"), std::string::npos)
      << texts.message("can.frame.unknown");
  EXPECT_NE(texts.message("can.foreign_sync").find("a SYNC from another producer"), std::string::npos);
  EXPECT_NE(texts.message("can.foreign_nmt").find("(two NMT masters on one bus?)"), std::string::npos);
  EXPECT_NE(texts.message("wheel1.tpdo.dlc").find("with 2 data bytes, the profile says"), std::string::npos)
      << texts.message("wheel1.tpdo.dlc");
  EXPECT_NE(texts.message("wheel1.heartbeat.malformed").find("heartbeat with 2 data bytes (expected 1)"), std::string::npos)
      << texts.message("wheel1.heartbeat.malformed");
  EXPECT_NE(texts.message("wheel1.emcy.malformed").find("EMCY with 3 data bytes (expected 8)"), std::string::npos);
  EXPECT_NE(texts.message("wheel1.sdo.unexpected").find("SDO response outside a transfer"), std::string::npos);
  EXPECT_NE(texts.message("motor_commands.not_finite").find("speed_radps[2] is nan"), std::string::npos);
  EXPECT_NE(texts.message("estop").find("e-stop"), std::string::npos);
  EXPECT_FALSE(texts.message("can.error_state").empty());
  EXPECT_NE(texts.message("can.stats").find("ring:test: tx "), std::string::npos) << texts.message("can.stats");
  // At most one a second per kind came through, with the count so far.
  std::size_t unknown = 0;
  for (const auto& [k, m] : texts.diags) unknown += k == "can.frame.unknown" ? 1 : 0;
  EXPECT_LT(unknown, 20u) << "rate-limited on the I/O thread, before any text is made";
}

}  // namespace
}  // namespace chassis::can_gateway
