// The stop a lost link latches (services/fuzzy_pid/link_latch.hpp), with the
// real controller: targets lost while enabled ramp the wheels to zero and
// keep them there when targets return; only a reset from rest, with targets
// that say stop, releases it. Targets lost while disabled latch nothing.
#include <gtest/gtest.h>

#include "chassis/config/config.hpp"
#include "chassis/control/config.hpp"
#include "chassis/kinematics/geometry.hpp"
#include "chassis/service/authority.hpp"
#include "chassis/testing/allocations.hpp"
#include "chassis/testing/process.hpp"
#include "controller.hpp"
#include "link_latch.hpp"

namespace chassis::fuzzy_pid {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kTimeout = 200 * kMs;

ControllerConfig config() {
  ControllerConfig c;
  const auto w = control::read_channel_config(
      config::Node::load_file(testing::source_path("deploy/control/wheel_speed_pid.yaml")));
  c.wheel = {w, w, w, w};
  c.body = {w, w, w};
  c.tuning = control::TuningMode::Fixed;
  c.max_wheel_speed_radps = 14.0;
  c.targets_timeout_ns = kTimeout;
  c.state_timeout_ns = 100 * kMs;
  c.stale_decel_radps2 = 4.0;
  c.throttle_full_scale_radps = 14.0;
  return c;
}

// The controller and the latch run as in fuzzy_pid's RT loop, at 100 Hz, on
// wheels that follow their command with a first-order lag (a drive in speed mode).
class Loop {
 public:
  explicit Loop(bool latch_enabled = true) : Loop(TargetsLostLatch::Config{latch_enabled, kTimeout, 0.05}) {}
  explicit Loop(const TargetsLostLatch::Config& c)
      : controller_(config(), kinematics::Kinematics(kinematics::ChassisGeometry::mecanum(2.060, 1.680, 0.225))),
        latch_(c) {}

  // The operator's reset button, as fuzzy_pid's reader hands it on: rising
  // edges per writer, from operators only (libs/service authority.hpp).
  void input(const char* source, bool reset) {
    msg::OperatorInput in{};
    in.header.source = source;
    in.reset = reset;
    if (button_.on_input(in, {}) == service::ResetButton::Edge::Reset) latch_.request_reset();
  }

  // One cycle; `targets` are received this cycle unless `lost`, the wheel
  // state unless `state_lost`.
  void step(double target_radps, bool enable = true, bool lost = false, bool state_lost = false) {
    now_ += 10 * kMs;
    if (!lost) {
      in_.targets.msg.enable = enable;
      in_.targets.msg.speed_radps = {target_radps, target_radps, target_radps, target_radps};
      in_.targets.received_ns = now_;
    }
    if (!state_lost) {
      in_.state.msg.speed_radps = {speed_, speed_, speed_, speed_};
      in_.state.msg.header.seq = ++seq_;
      in_.state.msg.header.stamp_ns = now_;
      in_.state.received_ns = now_;
    }
    Inputs in = in_;
    latch_.before_cycle(in, now_, controller_.reference());
    controller_.cycle(in, now_, out_);
    latch_.after_cycle(in, out_, controller_.reference());
    speed_ += (out_.commands.speed_radps[0] - speed_) * 0.01 / 0.1;
  }
  void steps(int n, double target, bool enable = true, bool lost = false, bool state_lost = false) {
    for (int i = 0; i < n; ++i) step(target, enable, lost, state_lost);
  }

  Controller controller_;
  TargetsLostLatch latch_;
  service::ResetButton button_{service::Operators({"teleop", "a"})};
  Inputs in_;
  Outputs out_;
  std::int64_t now_ = 1'000 * kMs;
  std::uint64_t seq_ = 0;
  double speed_ = 0;
};

TEST(TargetsLostLatch, LossWhileMovingStopsAndHoldsUntilAResetFromRest) {
  Loop l;
  l.steps(200, 3.0);  // from rest, through the bumpless start
  ASSERT_NEAR(l.speed_, 3.0, 0.1);
  EXPECT_FALSE(l.latch_.latched());

  // The link goes: within the timeout the last targets hold, then the ramp.
  l.steps(19, 0, true, /*lost=*/true);
  EXPECT_FALSE(l.latch_.latched()) << "latched before the targets' timeout";
  l.steps(2, 0, true, true);
  EXPECT_TRUE(l.latch_.latched());
  EXPECT_TRUE(l.out_.conditions & kTargetsLost);
  EXPECT_FALSE(l.out_.conditions & kLatchedAtRest) << "still ramping";
  const double ramping = l.controller_.reference()[0];
  EXPECT_GT(ramping, 2.9);

  // The link comes back with the operator still commanding 3 rad/s: the
  // ramp goes on to zero and stays there.
  l.steps(50, 3.0);
  EXPECT_LT(l.controller_.reference()[0], ramping - 1.9) << "the returning targets were followed";
  l.steps(100, 3.0);
  EXPECT_EQ(l.controller_.reference()[0], 0.0);
  EXPECT_NEAR(l.speed_, 0.0, 0.05);
  EXPECT_TRUE(l.out_.conditions & kLatchedAtRest);
  EXPECT_TRUE(l.out_.conditions & kTargetsStale) << "the targets stay hidden from the controller";

  // A reset while the targets still command motion is refused.
  l.input("teleop@planning", true);
  l.step(3.0);
  EXPECT_EQ(l.latch_.take_reset_outcome(), TargetsLostLatch::Outcome::RefusedTargets);
  EXPECT_TRUE(l.latch_.latched());
  // A held button is one press: no second reset without a release.
  l.input("teleop@planning", true);
  l.steps(5, 0.0, false);
  EXPECT_EQ(l.latch_.take_reset_outcome(), TargetsLostLatch::Outcome::None);
  EXPECT_TRUE(l.latch_.latched());

  // Released, then pressed with the targets at stop: released.
  l.input("teleop@planning", false);
  l.input("teleop@planning", true);
  l.step(0.0, false);
  EXPECT_EQ(l.latch_.take_reset_outcome(), TargetsLostLatch::Outcome::Released);
  EXPECT_FALSE(l.latch_.latched());
  EXPECT_FALSE(l.out_.conditions & (kTargetsLost | kLatchedAtRest));

  // And the vehicle follows again.
  l.steps(100, 2.0);
  EXPECT_EQ(l.controller_.reference()[0], 2.0);
  EXPECT_NEAR(l.speed_, 2.0, 0.1);
}

TEST(TargetsLostLatch, ResetWhileStillRampingIsRefused) {
  Loop l;
  l.steps(100, 3.0);
  l.steps(25, 0, true, true);  // lost: latched, ramping
  ASSERT_TRUE(l.latch_.latched());
  l.input("a", true);
  l.step(0.0, false);  // the targets say stop, but the wheels are not at rest
  EXPECT_EQ(l.latch_.take_reset_outcome(), TargetsLostLatch::Outcome::RefusedMoving);
  EXPECT_TRUE(l.latch_.latched());
}

TEST(TargetsLostLatch, LossWhileDisabledAtRestLatchesNothing) {
  Loop l;
  l.steps(50, 0.0, /*enable=*/false);
  l.steps(100, 0, false, /*lost=*/true);  // e.g. the distributor restarted while parked
  EXPECT_FALSE(l.latch_.latched());
  EXPECT_FALSE(l.out_.conditions & kTargetsLost);
  l.steps(100, 2.0);
  EXPECT_EQ(l.controller_.reference()[0], 2.0) << "targets after a loss at rest are followed";
}

TEST(TargetsLostLatch, EnabledAtStandstillCountsAsMoving) {
  // The operator holds the deadman with the sticks at neutral: the chain is
  // armed, and a link lost now must not let the next stick push move it.
  Loop l;
  l.steps(50, 0.0, /*enable=*/true);
  l.steps(30, 0, true, true);
  EXPECT_TRUE(l.latch_.latched());
  l.steps(100, 2.0);
  EXPECT_EQ(l.controller_.reference()[0], 0.0);
  EXPECT_NEAR(l.speed_, 0.0, 1e-6);
}

TEST(TargetsLostLatch, DisabledLatchKeepsThePlainStaleRamp) {
  Loop l(/*latch_enabled=*/false);
  l.steps(100, 3.0);
  l.steps(200, 0, true, true);
  EXPECT_EQ(l.controller_.reference()[0], 0.0);
  l.steps(100, 2.0);
  EXPECT_EQ(l.controller_.reference()[0], 2.0) << "without the latch, returning targets are followed";
}

TEST(StartLatch, AStartedControllerHoldsZeroWhateverTargetsWaitUntilAReset) {
  TargetsLostLatch::Config c{true, kTimeout, 0.05};
  c.at_start = true;
  c.state_timeout_ns = 100 * kMs;
  Loop l(c);
  // Targets at speed are waiting (the planner was commanding when the
  // controller restarted): nothing moves.
  l.steps(200, 3.0);
  EXPECT_TRUE(l.latch_.latched());
  EXPECT_TRUE(l.out_.conditions & kStartLatched);
  EXPECT_TRUE(l.out_.conditions & kLatchedAtRest) << "at rest from the start: the e-stop is engaged at once";
  EXPECT_EQ(l.controller_.reference()[0], 0.0);
  EXPECT_NEAR(l.speed_, 0.0, 1e-9);
  for (double v : l.out_.commands.speed_radps) EXPECT_EQ(v, 0.0);
  // A stranger's reset does nothing; the operator's, with the targets still
  // at speed, is refused.
  l.input("rogue@laptop", true);
  l.step(3.0);
  EXPECT_EQ(l.latch_.take_reset_outcome(), TargetsLostLatch::Outcome::None);
  l.input("teleop@console", true);
  l.step(3.0);
  EXPECT_EQ(l.latch_.take_reset_outcome(), TargetsLostLatch::Outcome::RefusedTargets);
  EXPECT_TRUE(l.latch_.latched());
  // The operator lets go (the planner zeroes the targets under the e-stop) and resets.
  l.input("teleop@console", false);
  l.steps(10, 0.0, false);
  l.input("teleop@console", true);
  l.step(0.0, false);
  EXPECT_EQ(l.latch_.take_reset_outcome(), TargetsLostLatch::Outcome::Released);
  EXPECT_FALSE(l.out_.conditions & (kStartLatched | kLatchedAtRest));
  l.steps(200, 2.0);
  EXPECT_NEAR(l.speed_, 2.0, 0.1) << "follows after the reset";
}

TEST(StartLatch, WheelStateLostWhileEnabledLatchesUntilAReset) {
  TargetsLostLatch::Config c{true, kTimeout, 0.05};
  c.on_state_lost = true;
  c.state_timeout_ns = 100 * kMs;
  Loop l(c);
  l.steps(150, 3.0);
  ASSERT_NEAR(l.speed_, 3.0, 0.1);
  l.steps(20, 3.0, true, false, /*state_lost=*/true);  // the vehicle interface went away (or restarted)
  EXPECT_TRUE(l.latch_.latched());
  EXPECT_TRUE(l.out_.conditions & kStateLost);
  // It comes back with the planner still at 3 rad/s: nothing moves.
  l.steps(100, 3.0);
  EXPECT_EQ(l.controller_.reference()[0], 0.0);
  // Near zero: in the service the e-stop it engages at rest then holds an exact zero.
  for (double v : l.out_.commands.speed_radps) EXPECT_NEAR(v, 0.0, 0.05);
  EXPECT_NEAR(l.speed_, 0.0, 0.05);
  l.input("a", true);
  l.step(0.0, false);
  EXPECT_EQ(l.latch_.take_reset_outcome(), TargetsLostLatch::Outcome::Released);
  l.steps(200, 2.0);
  EXPECT_NEAR(l.speed_, 2.0, 0.1);
}

TEST(TargetsLostLatch, NoHeapAllocationInTheLoop) {
  Loop l;
  l.steps(10, 3.0);
  testing::AllocationCounter allocations;
  l.steps(100, 3.0);
  l.steps(300, 0, true, true);
  l.steps(100, 3.0);
  EXPECT_EQ(allocations.count(), 0);
}

}  // namespace
}  // namespace chassis::fuzzy_pid
