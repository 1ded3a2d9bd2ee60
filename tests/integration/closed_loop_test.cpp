// The control core closing the loop over DDS: sim + distributor + fuzzy_pid
// as real processes. A 0.8 m/s body setpoint step (experiment 3.1's vy) is
// reached and held on the simulated chassis's true motion; killing fuzzy_pid
// leaves the simulated drives at zero command within their watchdog.
#include <gtest/gtest.h>
#include <signal.h>

#include <cmath>
#include <mutex>
#include <thread>

#include "chassis/core/clock.hpp"
#include "chassis/dds/dds.hpp"
#include "chassis/service/topics.hpp"
#include "chassis/testing/process.hpp"

namespace chassis {
namespace {

using namespace std::chrono_literals;
using testing::Process;

struct Sample {
  std::int64_t t_ns;  // monotonic, at reception
  msg::Odometry truth;
};

class ClosedLoop : public ::testing::TestWithParam<const char*> {
 protected:
  void start(const std::string& pid_config) {
    const auto env = iso_.env();
    sim_ = std::make_unique<Process>(
        std::vector<std::string>{testing::bin("sim"), "--config", testing::source_path("deploy/sim/sim.yaml")}, env);
    distributor_ = std::make_unique<Process>(
        std::vector<std::string>{testing::bin("distributor"), "--config",
                                 testing::source_path("deploy/config/distributor.yaml")},
        env);
    pid_ = std::make_unique<Process>(
        std::vector<std::string>{testing::bin("fuzzy_pid"), "--config", testing::source_path(pid_config)}, env);
    ASSERT_TRUE(sim_->wait_for_output("sim ready", 20s)) << sim_->output();
    ASSERT_TRUE(distributor_->wait_for_output("distributor ready", 20s)) << distributor_->output();
    ASSERT_TRUE(pid_->wait_for_output("fuzzy_pid ready", 20s)) << pid_->output();
  }

  void TearDown() override {
    for (auto* p : {pid_.get(), distributor_.get(), sim_.get()}) {
      if (p != nullptr) p->stop();
    }
  }

  testing::DdsIsolation iso_ = testing::isolate_dds();
  std::unique_ptr<Process> sim_, distributor_, pid_;
};

TEST_P(ClosedLoop, StepOfPoint8MetresPerSecondIsReachedAndHeld) {
  ASSERT_NO_FATAL_FAILURE(start(GetParam()));
  dds::ParticipantOptions o;
  o.domain_id = iso_.domain;
  o.partition = iso_.partition;
  o.name = "closed_loop_test";
  dds::Participant p(o);
  std::mutex m;
  std::vector<Sample> truth;
  std::vector<msg::WheelState> wheel_states;
  auto truth_reader = topics::reader(p, topics::true_pose, [&](const msg::Odometry& t, const dds::SampleInfo&) {
    std::lock_guard l(m);
    truth.push_back({clock::monotonic_ns(), t});
  });
  auto ws_reader = topics::reader(p, topics::wheel_state, [&](const msg::WheelState& w, const dds::SampleInfo&) {
    std::lock_guard l(m);
    wheel_states.push_back(w);
  });
  auto setpoints = topics::writer(p, topics::body_setpoint);

  // fuzzy_pid comes up latched: the operator's reset first, with the
  // setpoints saying stop (as a planner's do under the e-stop).
  o.name = "teleop@test";
  dds::Participant console(o);
  auto operator_input = topics::writer(console, topics::operator_input);
  msg::BodySetpoint stop{};
  for (int i = 0; i < 100 && !pid_->wait_for_output("latched stop is released", 20ms); ++i) {
    setpoints.write(stop);
    msg::OperatorInput in{};
    in.reset = i % 20 < 10;  // a press every 0.4 s until the controller has released
    operator_input.write(in);
  }
  ASSERT_TRUE(pid_->wait_for_output("latched stop is released", 1s)) << pid_->output();

  // As a planner would: a setpoint stream at 50 Hz; the step is the first.
  msg::BodySetpoint sp{};
  sp.enable = true;
  sp.mode = msg::DriveMode::Straight;
  sp.vy_mps = 0.8;
  const auto step_at = clock::monotonic_ns();
  for (int i = 0; i < 500; ++i) {  // 10 s
    setpoints.write(sp);
    std::this_thread::sleep_for(20ms);
  }
  {
    std::lock_guard l(m);
    ASSERT_GT(truth.size(), 500u) << sim_->output();
    // Settling: the first time after which |vy - 0.8| stays within 2 %.
    double settled_s = -1;
    for (std::size_t i = 0; i < truth.size(); ++i) {
      bool inside = true;
      for (std::size_t j = i; j < truth.size(); ++j) inside = inside && std::abs(truth[j].truth.vy_mps - 0.8) <= 0.016;
      if (inside) {
        settled_s = static_cast<double>(truth[i].t_ns - step_at) * 1e-9;
        break;
      }
    }
    // Steady state: the last 3 s.
    double max_err = 0, sum_err = 0, max_wz = 0, max_vx = 0, sum_wz = 0;
    int n = 0;
    for (const auto& s : truth) {
      if (s.t_ns < step_at + 7'000'000'000) continue;
      const double e = std::abs(s.truth.vy_mps - 0.8);
      max_err = std::max(max_err, e);
      sum_err += e;
      max_wz = std::max(max_wz, std::abs(s.truth.wz_radps));
      sum_wz += std::abs(s.truth.wz_radps);
      max_vx = std::max(max_vx, std::abs(s.truth.vx_mps));
      ++n;
    }
    ASSERT_GT(n, 100);
    // On failure, the trace and what the services said.
    std::string trace;
    for (std::size_t i = 0; i < truth.size(); i += 25) {
      char line[96];
      std::snprintf(line, sizeof line, "t=%.2f vy=%.4f wz=%.5f\n", static_cast<double>(truth[i].t_ns - step_at) * 1e-9,
                    truth[i].truth.vy_mps, truth[i].truth.wz_radps);
      trace += line;
    }
    const std::string context = "\ntrace:\n" + trace + "\nsim:\n" + sim_->output() + "\ndistributor:\n" +
                                distributor_->output() + "\nfuzzy_pid:\n" + pid_->output();
    RecordProperty("settling_s", std::to_string(settled_s));
    RecordProperty("steady_max_error_mps", std::to_string(max_err));
    RecordProperty("steady_mean_error_mps", std::to_string(sum_err / n));
    RecordProperty("steady_max_yaw_rate_degps", std::to_string(max_wz * 180 / 3.141592653589793));
    RecordProperty("steady_mean_yaw_rate_degps", std::to_string(sum_wz / n * 180 / 3.141592653589793));
    EXPECT_GT(settled_s, 0) << "never settled within 2 %" << context;
    EXPECT_LT(settled_s, 5.0);
    EXPECT_LT(max_err, 0.01) << "steady-state band" << context;
    EXPECT_LT(sum_err / n, 0.002) << "steady-state mean |error|";
    EXPECT_LT(max_wz, 0.5 * 3.14159 / 180) << "yaw rate while crabbing straight";
    EXPECT_LT(max_vx, 0.01);
  }

  // SIGKILL: no goodbye command. The drives' watchdog (100 ms in
  // deploy/sim/drive_curtis1236.yaml) must zero them.
  const auto killed_at = clock::monotonic_ns();
  pid_->signal(SIGKILL);
  std::int64_t faulted_ns = 0;
  const auto until = std::chrono::steady_clock::now() + 3s;
  while (std::chrono::steady_clock::now() < until && faulted_ns == 0) {
    {
      std::lock_guard l(m);
      for (auto it = wheel_states.rbegin(); it != wheel_states.rend(); ++it) {
        bool all = true;
        for (auto f : it->fault_code) all = all && f == 72;
        if (all) {
          faulted_ns = clock::monotonic_ns();
          break;
        }
      }
    }
    std::this_thread::sleep_for(5ms);
  }
  ASSERT_NE(faulted_ns, 0) << "the drives never timed out\n" << sim_->output();
  const double after_ms = static_cast<double>(faulted_ns - killed_at) * 1e-6;
  RecordProperty("zero_command_after_ms", std::to_string(after_ms));
  EXPECT_LT(after_ms, 100 + 150) << "watchdog 100 ms plus delivery";
  // And the vehicle stops.
  std::this_thread::sleep_for(3s);
  std::lock_guard l(m);
  EXPECT_LT(std::abs(truth.back().truth.vy_mps), 0.02) << "still moving after the drives timed out";
}

INSTANTIATE_TEST_SUITE_P(Tuning, ClosedLoop,
                         ::testing::Values("deploy/config/fuzzy_pid.yaml", "deploy/config/fuzzy_pid_fixed.yaml"),
                         [](const auto& info) { return std::string(info.index == 0 ? "fuzzy" : "fixed"); });

}  // namespace
}  // namespace chassis
