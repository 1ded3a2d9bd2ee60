// chassis::control::FuzzyPid: the fixed baseline, the fuzzy tuner's gains
// (bounded, following the rule base's heuristics), the query-table mode,
// configuration, and a closed wheel-speed loop on a first-order-plus-delay
// plant where both the tuned and the fixed PID must converge.
#include <gtest/gtest.h>

#include <cmath>
#include <array>
#include <fstream>
#include <iterator>
#include <functional>
#include <string>

#include "chassis/testing/allocations.hpp"
#include "chassis/control/config.hpp"
#include "chassis/control/fuzzy_pid.hpp"
#include "chassis/control/msg.hpp"

namespace chassis::control {
namespace {

const std::string kDeploy = CHASSIS_SOURCE_DIR "/deploy/control/";
constexpr double kDt = 0.01;  // 100 Hz, the fuzzy_pid loop's default rate

ChannelConfig shipped(TuningMode mode, bool table = false) {
  auto text = [&] {
    std::ifstream in(kDeploy + "wheel_speed_pid.yaml");
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }();
  if (table) text.replace(text.find("# query_table"), 13, "query_table");
  // Parsed under the deploy file's own name, so the rule base resolves beside it.
  ChannelConfig c = read_channel_config(config::Node::parse(text, kDeploy + "wheel_speed_pid.yaml"));
  c.mode = mode;
  return c;
}

// A wheel whose drive follows its speed command like a first-order lag with
// dead time: tau·y' + y = K·u(t − L), discretised exactly for a command held
// over each step (zero-order hold).
class Wheel {
 public:
  Wheel(double tau_s, double delay_s, double gain)
      : a_(std::exp(-kDt / tau_s)), k_(gain), delay_(static_cast<int>(std::lround(delay_s / kDt))) {}
  double step(double command) {
    // A fixed ring (no allocation: the no-allocation test runs this too).
    const double u = delay_ == 0 ? command : queue_[head_];
    if (delay_ > 0) {
      queue_[head_] = command;
      head_ = (head_ + 1) % delay_;
    }
    y_ = a_ * y_ + (1.0 - a_) * k_ * u;
    return y_;
  }
  double speed() const { return y_; }

 private:
  double a_, k_, y_ = 0.0;
  int delay_, head_ = 0;
  std::array<double, 64> queue_{};
};

struct Response {
  double rise_time_s = NAN;  // 10 % to 90 % of the step
  double overshoot = 0.0;    // fraction of the step
  double steady_error = 0.0; // mean |r − y| over the last second, fraction of the step
  double peak_output = 0.0;
};

Response step_response(FuzzyPid& c, double target, double duration_s, double plant_gain = 1.0) {
  Wheel wheel(0.3, 0.02, plant_gain);
  Response r;
  double t10 = NAN, t90 = NAN, err = 0;
  int n_last = 0;
  const int steps = static_cast<int>(duration_s / kDt);
  for (int k = 0; k < steps; ++k) {
    const double t = k * kDt;
    const double u = c.step(target, wheel.speed(), kDt);
    const double y = wheel.step(u);
    r.peak_output = std::max(r.peak_output, std::abs(u));
    if (std::isnan(t10) && y >= 0.1 * target) t10 = t;
    if (std::isnan(t90) && y >= 0.9 * target) t90 = t;
    r.overshoot = std::max(r.overshoot, (y - target) / target);
    if (t >= duration_s - 1.0) {
      err += std::abs(target - y);
      ++n_last;
    }
  }
  r.rise_time_s = t90 - t10;
  r.steady_error = err / n_last / target;
  return r;
}

TEST(FuzzyPid, FixedModeIsThePlainPidWithTheBaseGains) {
  const ChannelConfig cfg = shipped(TuningMode::Fixed);
  FuzzyPid c(cfg);
  Pid reference(cfg.pid);
  Wheel w(0.3, 0.02, 1.0);
  for (int k = 0; k < 300; ++k) {
    const double u = c.step(5.0, w.speed(), kDt);
    EXPECT_EQ(u, reference.step(5.0, w.speed(), kDt, cfg.base));
    EXPECT_EQ(c.state().kp, cfg.base.kp);
    EXPECT_EQ(c.state().ki, cfg.base.ki);
    EXPECT_EQ(c.state().kd, cfg.base.kd);
    EXPECT_FALSE(c.state().fuzzy);
    w.step(u);
  }
}

TEST(FuzzyPid, TunedGainsFollowTheRuleBaseAndStayInTheirLimits) {
  FuzzyPid c(shipped(TuningMode::Fuzzy));
  const ChannelConfig& cfg = c.config();
  // A big error, not changing: large Kp, small Ki, small Kd (docs/fuzzy_pid.md).
  const Gains big = c.tuned_gains(6.0, 0.0);
  EXPECT_GT(big.kp, cfg.base.kp + 0.5);
  EXPECT_LT(big.ki, cfg.base.ki - 2.0);
  EXPECT_LT(big.kd, cfg.base.kd);
  // A small, steady error: larger Ki than the base for steady-state accuracy,
  // larger Kd when |de/dt| is small than when it is large.
  const Gains small = c.tuned_gains(0.0, 0.0);
  EXPECT_GT(small.ki, cfg.base.ki + 2.0);
  EXPECT_GT(small.kp, cfg.base.kp);
  EXPECT_GT(small.kd, c.tuned_gains(0.0, 40.0).kd);
  // A medium error: Kp below the base.
  EXPECT_LT(c.tuned_gains(2.7, 10.0).kp, cfg.base.kp);
  for (double e = 0; e <= 10; e += 0.25) {
    for (double ed = 0; ed <= 60; ed += 1.5) {
      const Gains g = c.tuned_gains(e, ed);
      EXPECT_GE(g.kp, cfg.kp_range.min);
      EXPECT_LE(g.kp, cfg.kp_range.max);
      EXPECT_GE(g.ki, cfg.ki_range.min);
      EXPECT_LE(g.ki, cfg.ki_range.max);
      EXPECT_GE(g.kd, cfg.kd_range.min);
      EXPECT_LE(g.kd, cfg.kd_range.max);
    }
  }
  // Clamped to the configured range even when the tuner asks for more.
  ChannelConfig tight = shipped(TuningMode::Fuzzy);
  tight.kp_range = {1.9, 2.1};
  FuzzyPid t(tight);
  EXPECT_EQ(t.tuned_gains(6.0, 0.0).kp, 2.1);
}

TEST(FuzzyPid, QueryTableModeTracksDirectInference) {
  FuzzyPid direct(shipped(TuningMode::Fuzzy));
  FuzzyPid table(shipped(TuningMode::Fuzzy, true));
  ASSERT_NE(table.config().fuzzy.table, nullptr);
  const auto& acc = table.config().fuzzy.table->accuracy();
  const auto& f = table.config().fuzzy;
  for (double e = 0; e <= 5; e += 0.37) {
    for (double ed = 0; ed <= 25; ed += 1.3) {
      const Gains a = direct.tuned_gains(e, ed), b = table.tuned_gains(e, ed);
      EXPECT_LE(std::abs(a.kp - b.kp), f.kup * acc.outputs[0].max_abs + 1e-12);
      EXPECT_LE(std::abs(a.ki - b.ki), f.kui * acc.outputs[1].max_abs + 1e-12);
      EXPECT_LE(std::abs(a.kd - b.kd), f.kud * acc.outputs[2].max_abs + 1e-12);
    }
  }
}

TEST(FuzzyPid, ClosedWheelLoopConvergesTunedAndFixed) {
  // Paper §3.1 drives at 0.8 m/s: 3.6 rad/s at the wheel. A 10 % weaker
  // drive than modelled (gain 0.9) needs the integral to remove the error.
  for (const double gain : {1.0, 0.9}) {
    for (const bool table : {false, true}) {
      for (const TuningMode mode : {TuningMode::Fixed, TuningMode::Fuzzy}) {
        if (table && mode == TuningMode::Fixed) continue;
        FuzzyPid c(shipped(mode, table));
        const Response r = step_response(c, 3.6, 4.0, gain);
        const char* name = mode == TuningMode::Fixed ? "fixed" : table ? "fuzzy (table)" : "fuzzy";
        std::printf("plant gain %.1f, %-13s: rise %.3f s, overshoot %.1f %%, steady error %.4f %%, peak command %.2f\n",
                    gain, name, r.rise_time_s, 100 * r.overshoot, 100 * r.steady_error, r.peak_output);
        EXPECT_LT(r.rise_time_s, 0.6) << name;   // the open drive alone: 2.2·tau = 0.66 s
        EXPECT_GT(r.rise_time_s, 0.02) << name;
        EXPECT_LT(r.overshoot, 0.25) << name;
        EXPECT_LT(r.steady_error, 0.005) << name;  // paper §3.1: ±0.05 of 0.8 m/s is 6 %
      }
    }
  }
}

TEST(FuzzyPid, SwitchingModesIsBumplessAtTheSetPoint) {
  FuzzyPid c(shipped(TuningMode::Fuzzy));
  Wheel w(0.3, 0.02, 0.9);
  for (int k = 0; k < 400; ++k) w.step(c.step(3.6, w.speed(), kDt));
  const double before = c.state().output;
  ASSERT_TRUE(c.set_mode(TuningMode::Fixed));
  const double after = c.step(3.6, w.speed(), kDt);
  EXPECT_NEAR(after, before, 1e-3);
  EXPECT_FALSE(c.state().fuzzy);

  FuzzyPid fixed_only([] {
    ChannelConfig cfg = shipped(TuningMode::Fixed);
    cfg.fuzzy = {};
    return cfg;
  }());
  EXPECT_FALSE(fixed_only.set_mode(TuningMode::Fuzzy));
  EXPECT_EQ(fixed_only.mode(), TuningMode::Fixed);
}

TEST(FuzzyPid, StateIsWhatGetsPublished) {
  FuzzyPid c(shipped(TuningMode::Fuzzy));
  c.step(3.0, 1.0, kDt);
  c.step(3.0, 1.2, kDt);
  const ChannelState& s = c.state();
  EXPECT_EQ(s.setpoint, 3.0);
  EXPECT_EQ(s.measurement, 1.2);
  EXPECT_DOUBLE_EQ(s.error, 1.8);
  EXPECT_LT(s.error_rate, 0.0);
  EXPECT_TRUE(s.fuzzy);
  const msg::ChannelState m = to_msg(s);
  EXPECT_EQ(m.error, s.error);
  EXPECT_EQ(m.error_rate, s.error_rate);
  EXPECT_EQ(m.kp, s.kp);
  EXPECT_EQ(m.ki, s.ki);
  EXPECT_EQ(m.kd, s.kd);
  EXPECT_EQ(m.output, s.output);
  EXPECT_EQ(m.saturated, s.saturated);
  // An invalid sample holds the output and says so.
  const double u = s.output;
  EXPECT_EQ(c.step(3.0, std::nan(""), kDt), u);
  EXPECT_TRUE(c.state().held);
}

TEST(FuzzyPid, StepDoesNotAllocateInEitherMode) {
  for (const bool table : {false, true}) {
    FuzzyPid c(shipped(TuningMode::Fuzzy, table));
    Wheel w(0.3, 0.02, 1.0);
    testing::AllocationCounter allocations;
    double u = 0;
    for (int k = 0; k < 500; ++k) u = c.step(3.6, w.step(u), kDt);
    EXPECT_EQ(allocations.count(), 0) << (table ? "table" : "direct");
  }
}

config::Error config_error(const std::string& from, const std::string& to) {
  std::ifstream in(kDeploy + "wheel_speed_pid.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  text.replace(text.find(from), from.size(), to);
  try {
    read_channel_config(config::Node::parse(text, kDeploy + "wheel_speed_pid.yaml"));
  } catch (const config::Error& e) {
    return e;
  }
  ADD_FAILURE() << "no error for " << to;
  return config::Error("", 0, 0, "", "");
}

TEST(FuzzyPidConfig, ErrorsNameTheLineAndKey) {
  const std::string f = kDeploy + "wheel_speed_pid.yaml";
  EXPECT_EQ(std::string(config_error("abs_error: E,", "abs_error: Err,").what()),
            f + ":18: fuzzy.inputs.abs_error: engine 'fuzzy_pid_gains' has no input 'Err' (inputs: E, EC)");
  EXPECT_EQ(std::string(config_error("mode: fuzzy", "mode: fuzy").what()),
            f + ":7: mode: expected one of 'fuzzy', 'fixed', got 'fuzy' (did you mean 'fuzzy'?)");
  EXPECT_EQ(std::string(config_error("kp: [0.5, 4.0]", "kp: [2.5, 4.0]").what()),
            f + ":8: gains.kp: the base gain lies outside gain_limits.kp (" + f + ":10)");
  EXPECT_EQ(std::string(config_error("kd: [0.0, 0.1]", "kd: [-0.1, 0.1]").what()),
            f + ":12: gain_limits.kd[0]: expected a number in [0, 10], got '-0.1'");
  EXPECT_EQ(std::string(config_error("kec: 0.15", "kec: 0").what()),
            f + ":22: fuzzy.scale.kec: expected a number in [0.0001, 10000], got '0'");
  EXPECT_EQ(std::string(config_error("kud: 0.005", "kud: 0.005\n    kdd: 1").what()),
            f + ":26: fuzzy.scale.kdd: unknown key (did you mean 'kud'?)");
  const config::Error missing = config_error("rule_base: fuzzy_pid_rules.yaml", "rule_base: nowhere.yaml");
  EXPECT_NE(std::string(missing.what()).find("nowhere.yaml: cannot open"), std::string::npos) << missing.what();
}

}  // namespace
}  // namespace chassis::control
