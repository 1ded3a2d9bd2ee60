// fuzzy_pid's gyro yaw-rate channel as real processes: the sim publishing
// ImuState with a scheduled silence (its imu.fault.silent_s), fuzzy_pid with
// outer_loop.yaw_rate: imu, WheelTargets from this test. When the IMU falls
// silent the controller's state says it measures the odometry and an
// imu.silent Diagnostic comes; when it speaks again the gyro is back, with
// an info Diagnostic. (The exact timing — the first control cycle after the
// timeout — is tests/unit/fuzzy_pid_imu_test.cpp's; here it is the service.)
#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>

#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include "chassis/dds/dds.hpp"
#include "chassis/service/topics.hpp"
#include "chassis/testing/process.hpp"

namespace chassis {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using testing::Process;

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A deploy-shaped folder whose config files are the shipped ones plus the
// lines given, and whose other folders link to the shipped ones, so that
// the relative paths inside the files still resolve.
std::string write_config(const testing::TempDir& dir, const std::string& sub, const std::string& name,
                         const std::string& shipped, const std::string& replace, const std::string& with,
                         const std::string& append) {
  for (const char* d : {"vehicles", "control"}) {
    const fs::path link = fs::path(dir.path()) / d;
    if (!fs::exists(link)) fs::create_directory_symlink(testing::source_path(std::string("deploy/") + d), link);
  }
  fs::create_directories(fs::path(dir.path()) / sub);
  std::string text = read(testing::source_path(shipped));
  if (!replace.empty()) {
    const auto at = text.find(replace);
    if (at == std::string::npos) throw std::runtime_error(shipped + " has no '" + replace + "' any more: update the test");
    text.replace(at, replace.size(), with);
  }
  const auto path = fs::path(dir.path()) / sub / name;
  std::ofstream(path) << text << append;
  return path.string();
}

// The calling thread under SCHED_FIFO `priority` while this lives (threads
// it starts meanwhile inherit it); its policy before, afterwards.
class RealTime {
 public:
  explicit RealTime(int priority) {
    pthread_getschedparam(pthread_self(), &policy_, &param_);
    sched_param p{};
    p.sched_priority = priority;
    granted_ = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) == 0;
  }
  ~RealTime() {
    if (granted_) pthread_setschedparam(pthread_self(), policy_, &param_);
  }
  RealTime(const RealTime&) = delete;
  RealTime& operator=(const RealTime&) = delete;
  [[nodiscard]] bool granted() const { return granted_; }

 private:
  int policy_ = SCHED_OTHER;
  sched_param param_{};
  bool granted_ = false;
};

TEST(FuzzyPidImu, ASilentImuIsDiagnosedAndTheGyroTakenBackWhenItReturns) {
  const testing::TempDir dir;
  fs::create_directories(fs::path(dir.path()) / "sim");
  fs::create_symlink(testing::source_path("deploy/sim/drive_curtis1236.yaml"),
                     fs::path(dir.path()) / "sim" / "drive_curtis1236.yaml");
  // The sim's IMU falls silent from 6 s to 7 s of its time.
  const auto sim_config = write_config(dir, "sim", "sim.yaml", "deploy/sim/sim.yaml", "", "",
                                       "\nimu:\n  enabled: true\n  rate_hz: 100\n"
                                       "  gyro: {noise_density_dps_per_rthz: 0.008, bias_dps: 0.3}\n"
                                       "  fault: {silent_s: [6, 7]}\n");
  const auto pid_config = write_config(dir, "config", "fuzzy_pid.yaml", "deploy/config/fuzzy_pid.yaml",
                                       "  enabled: false ",
                                       "  enabled: true\n  channels: [wz]\n  yaw_rate: imu\n  imu: {timeout_ms: 60}\n  #", "");
  {
    // The latches on a lost input off (the start latch stays, released below as an operator
    // would): this machine can stall every process for about 100 ms at once (the sim, at
    // SCHED_FIFO 70, has reported 98.6 ms late periods in this test), and by the latches' rule
    // that is a lost wheel state and lost targets, held until an operator's reset; the rest of
    // the run would then have no control update to judge. They have tests of their own
    // (tests/unit/fuzzy_pid_latch_test.cpp, tests/integration/fault_injection_test.cpp); here
    // such a stall is one more short fall-back to the odometry, which the judgement allows.
    std::string text = read(pid_config);
    for (const std::string key : {"latch_on_targets_lost", "latch_on_state_lost"}) {
      const auto at = text.find(key + ": true");
      if (at == std::string::npos) throw std::runtime_error("fuzzy_pid.yaml has no '" + key + ": true' any more: update the test");
      text.replace(at, key.size() + 6, key + ": false");
    }
    std::ofstream(pid_config) << text;
  }
  const auto iso = testing::isolate_dds();
  // Every process at the priorities the deployments give it (deploy/sim.yaml):
  // the sim under SCHED_FIFO 70 (process_priority); fuzzy_pid's loop at its
  // configured 80 and the rest of it (DDS threads, publisher) at SCHED_FIFO 1,
  // as chassis-launch starts it; this test's writers, in the distributor's
  // place, at its 60 (below). At normal priority on a loaded machine a
  // process is held off the CPU for 50-100 ms at a time (fuzzy_pid's
  // WheelState and ImuState came more than 100 ms apart so, measured, while
  // the sim sent them on time): each time a real (short) silence of the IMU
  // and a stale wheel state.
  Process sim({"/usr/bin/chrt", "-f", "70", testing::bin("sim"), "--config", sim_config}, iso.env());
  Process pid({"/usr/bin/chrt", "-f", "1", testing::bin("fuzzy_pid"), "--config", pid_config}, iso.env());
  ASSERT_TRUE(sim.wait_for_output("sim ready", 20s)) << sim.output();
  ASSERT_TRUE(pid.wait_for_output("fuzzy_pid ready", 20s)) << pid.output();
  // This thread, and the DDS threads of the participants made below (they
  // inherit its policy), at the distributor's SCHED_FIFO 60, back to normal
  // at the end of the test.
  const RealTime rt(60);
  ASSERT_TRUE(rt.granted()) << "SCHED_FIFO 60 refused to this test's thread (the sim and fuzzy_pid got theirs through chrt)";

  auto o = dds::ParticipantOptions::from_environment("fuzzy_pid_imu_test");
  o.domain_id = iso.domain;
  o.partition = iso.partition;
  dds::Participant p(o);
  // Everything is recorded, then judged: on a loaded machine a sample can
  // still come later than the 60 ms timeout, and the controller then rightly
  // measures the odometry for a moment; the scheduled silence is the one gap
  // of about a second.
  struct State {
    std::int64_t stamp_ns;
    bool from_imu;
  };
  struct Diag {
    std::int64_t t_ns;
    msg::DiagnosticLevel level;
  };
  std::mutex m;
  std::vector<std::int64_t> imu_stamps;
  std::vector<State> states;
  std::vector<Diag> diags;
  auto imu_reader = topics::reader(p, topics::imu, [&](const msg::ImuState& s, const dds::SampleInfo&) {
    std::lock_guard l(m);
    imu_stamps.push_back(s.header.stamp_ns);
  });
  auto state_reader =
      topics::reader(p, topics::controller_state, [&](const msg::ControllerState& s, const dds::SampleInfo&) {
        std::lock_guard l(m);
        states.push_back({s.header.stamp_ns, s.yaw_rate_from_imu});
      });
  auto diag_reader = topics::reader(p, topics::diagnostics, [&](const msg::Diagnostic& d, const dds::SampleInfo&) {
    std::lock_guard l(m);
    if (d.key.str() == "imu.silent" || d.key.str() == "imu.silent.cleared") diags.push_back({d.header.stamp_ns, d.level});
  });
  // As the distributor would: the vehicle held at rest, enabled, at 50 Hz,
  // until well after the silence (6-7 s of the sim's time).
  auto targets = topics::writer(p, topics::wheel_targets);
  msg::WheelTargets t{};
  t.enable = true;
  t.scale = 1.0;
  // The controller runs with the shipped latches: it comes up holding zero
  // (its e-stop engaged, no control update, so no ControllerState) until an
  // operator's reset, as on the vehicle. Press it, with the targets saying
  // stop; while it held, the gyro's bias was learnt at rest.
  o.name = "teleop@test";
  dds::Participant console(o);
  auto operator_input = topics::writer(console, topics::operator_input);
  for (int i = 0; i < 100 && !pid.wait_for_output("latched stop is released", 20ms); ++i) {
    targets.write(t);
    msg::OperatorInput in{};
    in.reset = i % 20 < 10;  // a press every 0.4 s until the controller has released
    operator_input.write(in);
  }
  ASSERT_TRUE(pid.wait_for_output("latched stop is released", 1s)) << pid.output();
  const auto until = std::chrono::steady_clock::now() + 10s;
  while (std::chrono::steady_clock::now() < until) {
    targets.write(t);
    std::this_thread::sleep_for(20ms);
  }
  std::lock_guard l(m);
  const std::string context = "\nsim:\n" + sim.output() + "\nfuzzy_pid:\n" + pid.output();
  ASSERT_GT(imu_stamps.size(), 300u) << context;
  // The scheduled silence: the longest gap between samples (all stamps are
  // this machine's wall clock).
  std::size_t gap = 0;
  for (std::size_t i = 1; i < imu_stamps.size(); ++i) {
    if (imu_stamps[i] - imu_stamps[i - 1] > imu_stamps[gap + 1] - imu_stamps[gap]) gap = i - 1;
  }
  const std::int64_t last = imu_stamps[gap], back = imu_stamps[gap + 1];
  ASSERT_GT(back - last, 800'000'000) << "no second of silence seen" << context;
  // Before it the gyro was measured; during it never (from the 60 ms
  // timeout + a control period + the hop after the last sample, with 65 ms
  // to spare for this machine); after it, again.
  int before = 0, during = 0, during_imu = 0, after_imu = 0;
  for (const auto& st : states) {
    if (st.stamp_ns < last && st.from_imu) ++before;
    if (st.stamp_ns > last + 135'000'000 && st.stamp_ns < back) {
      ++during;
      if (st.from_imu) ++during_imu;
    }
    if (st.stamp_ns > back + 100'000'000 && st.from_imu) ++after_imu;
  }
  // When what happened, in ms from the first ImuState seen.
  const std::int64_t t0 = imu_stamps.front();
  auto ms = [&](std::int64_t t) { return std::to_string((t - t0) / 1'000'000); };
  std::int64_t first_state = 0, first_imu_state = 0;
  for (const auto& st : states) {
    if (first_state == 0) first_state = st.stamp_ns;
    if (first_imu_state == 0 && st.from_imu) first_imu_state = st.stamp_ns;
  }
  const std::string timeline = "\ntimeline (ms): silence " + ms(last) + " to " + ms(back) + ", first state " +
                               (first_state ? ms(first_state) : "none") + ", first from the gyro " +
                               (first_imu_state ? ms(first_imu_state) : "none") + "; states " +
                               std::to_string(states.size()) + ", before/during/after " + std::to_string(before) +
                               "/" + std::to_string(during) + "/" + std::to_string(after_imu);
  EXPECT_GT(before, 100) << "the wz channel never measured the gyro" << timeline << context;
  EXPECT_GT(during, 50) << timeline << context;
  EXPECT_EQ(during_imu, 0) << "the gyro was used while it was silent" << context;
  EXPECT_GT(after_imu, 50) << "the gyro was not taken back" << timeline << context;
  // Said so: a warning for it, an info once back (imu.silent.cleared).
  // Service::diagnose sends a key at most once a second, so after a
  // load-made fall-back just before the silence its warning may be held
  // back: allow for a second.
  bool warned = false, told_back = false;
  for (const auto& d : diags) {
    if (d.level == msg::DiagnosticLevel::Warn && d.t_ns > last && d.t_ns < last + 1'200'000'000) warned = true;
    if (d.level == msg::DiagnosticLevel::Info && d.t_ns > back && d.t_ns < back + 1'200'000'000) told_back = true;
  }
  EXPECT_TRUE(warned) << "no imu.silent warning for the silence" << context;
  EXPECT_TRUE(told_back) << "no imu.silent info when the gyro was back" << context;
}

}  // namespace
}  // namespace chassis
