// chassis-experiment: runs the paper's §3 experiments through the whole
// stack in simulation and writes a report with metrics and figures.
//
// For each experiment and controller (fuzzy PID, fixed PID) it starts
// deploy/sim.yaml with chassis-launch — teleop playing the scenario, the
// recorder writing MCAP into the run's folder — shows progress while the
// scenario plays, then reads the recording back and computes the metrics.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "analysis.hpp"
#include "chassis/config/config.hpp"
#include "chassis/core/clock.hpp"
#include "chassis/dds/dds.hpp"
#include "chassis/service/topics.hpp"
#include "recording.hpp"
#include "report.hpp"

#ifndef CHASSIS_BIN_DIR
#error "CHASSIS_BIN_DIR must be defined by the build"
#endif
#ifndef CHASSIS_DEPLOY_DIR
#error "CHASSIS_DEPLOY_DIR must be defined by the build"
#endif

extern char** environ;

namespace fs = std::filesystem;
using namespace std::chrono_literals;
namespace cs = chassis;
using cs::experiment::ExperimentSpec;
using cs::experiment::Kind;
using cs::experiment::Run;

namespace {

std::vector<ExperimentSpec> catalogue() {
  return {
      {"3.1", "Straight line at constant speed", Kind::Step, {"3.1-lateral-0p8.yaml"},
       "ωz = 0, vx = 0, vy = 0.8 m/s; speed rise time 2.6 s; steady-state error within ±0.05 m/s, mean "
       "0.008 m/s; yaw-rate steady-state error within ±3 °/s, mean 0.27 °/s."},
      {"3.2", "Sinusoidal yaw rate", Kind::Sine, {"3.2-sine-yaw.yaml"},
       "ωz = 25·sin(2kπT/500) °/s, vx = vy = 0.5 m/s (v ≈ 0.707 m/s); speed rise time 3.4 s; steady-state "
       "error within ±0.05 m/s, mean 0.009 m/s; yaw-rate error within ±3.5 °/s, mean 0.30 °/s. T = 20 ms "
       "here (the paper does not give it): a 10 s period."},
      {"3.3", "Straight-line trajectory", Kind::Line, {"3.3-line-0p5.yaml", "3.3-line-1p0.yaml"},
       "ωz = 0, vy = 0, v = 0.5 m/s and 1 m/s: path followed well, small lateral slip (figure only)."},
      {"3.4", "Steady circular turning", Kind::Circle, {"3.4-circle-r3.yaml"},
       "circle of radius 3 m, ωz = vx/3, vy = 0, vx slowly from 0.1 to 2 m/s: wheel side-slip grows with "
       "speed; understeer (figure of lateral acceleration against turning-radius ratio)."},
      {"3.5", "Snake (slalom)", Kind::Snake, {"3.5-snake.yaml"},
       "y = 2·sin(πx/6) for the first period, y = 2·sin(πx/10) for the second, at 1 m/s: both tracked well "
       "(figure only)."},
  };
}

constexpr const char* kUsage =
    "usage: chassis-experiment [options]\n"
    "\n"
    "Runs the paper's experiments (§3) through the whole stack in simulation, with the\n"
    "fuzzy PID and with the fixed-gain PID, and writes a report with metrics and figures.\n"
    "\n"
    "  --experiment ID     3.1 3.2 3.3 3.4 3.5 or all (repeatable; default 3.1)\n"
    "  --scenario FILE     play this scenario file instead of the experiment's own\n"
    "                      (with exactly one --experiment; for shorter runs)\n"
    "  --tuning T          both (default), fuzzy or fixed\n"
    "  --out DIR           where runs, recordings and the report go\n"
    "                      (default: out/experiments/<date-time>)\n"
    "  --deployment FILE   the stack (default: deploy/sim.yaml)\n"
    "  --strict            exit 1 when a target is missed\n"
    "  --keystore DIR      run the stack under DDS Security with this keystore (chassis-launch\n"
    "                      --keystore); this tool follows the run as the identity\n"
    "                      experiment@<host> of DIR (chassis-security add DIR experiment@local\n"
    "                      --role experiment)\n"
    "  --analyze DIR       compute the report from the recordings of an earlier --out DIR\n"
    "\n"
    "DDS: CHASSIS_DDS and CHASSIS_DDS_DOMAIN as for every service; each run gets a\n"
    "partition of its own.\n";

struct Options {
  std::vector<std::string> experiments;
  std::string scenario;
  std::vector<std::string> tunings{"fuzzy", "fixed"};
  fs::path out;
  fs::path deployment = fs::path(CHASSIS_DEPLOY_DIR) / "sim.yaml";
  fs::path keystore;  // empty: no DDS Security
  bool strict = false;
  bool analyze_only = false;
};

std::atomic<bool> g_interrupted{false};
std::atomic<pid_t> g_launcher{0};
void on_signal(int) {
  g_interrupted = true;
  if (const pid_t p = g_launcher.load(); p > 0) kill(p, SIGINT);
}

// The scenario's length, for the progress line.
double scenario_end_s(const fs::path& file) {
  const auto root = cs::config::Node::load_file(file);
  const double end = root.get<double>("end_s", cs::config::positive);
  root.mark_used();
  return end;
}

fs::path scenario_path(const Options& o, const std::string& name) {
  if (!o.scenario.empty()) return fs::absolute(o.scenario);
  return fs::path(CHASSIS_DEPLOY_DIR) / "scenarios" / name;
}

// teleop's configuration for one scenario (deploy/config/teleop-scenario.yaml's keys).
fs::path write_teleop_config(const fs::path& dir, const fs::path& scenario) {
  const auto file = dir / "teleop.yaml";
  std::ofstream(file) << "# Generated by chassis-experiment: teleop playing " << scenario.filename().string() << "\n"
                      << "source: scenario\nrate_hz: 50\nscenario:\n  file: " << scenario.string()
                      << "\n  wait_for_reader: true\n  wait_timeout_ms: 30000\n  at_end: exit\n";
  return file;
}

// The keystore's experiment@<host> identity directory.
fs::path experiment_identity(const fs::path& keystore) {
  std::vector<fs::path> found;
  for (const auto& host : fs::directory_iterator(keystore)) {
    if (!host.is_directory()) continue;
    for (const auto& id : fs::directory_iterator(host.path())) {
      if (id.path().filename().string().rfind("experiment@", 0) == 0) found.push_back(id.path());
    }
  }
  if (found.size() != 1) {
    throw std::runtime_error(keystore.string() + ": " + (found.empty() ? "no" : "more than one") +
                             " experiment@<host> identity (chassis-security add " + keystore.string() +
                             " experiment@local --role experiment)");
  }
  return found.front();
}

// Runs the stack once; returns whether it ran to the scenario's end.
bool run_stack(const Options& o, const std::string& label, const fs::path& dir, const fs::path& scenario,
               const std::string& tuning) {
  fs::create_directories(dir);
  std::vector<std::string> argv{std::string(CHASSIS_BIN_DIR) + "/chassis-launch",
                                o.deployment.string(),
                                "--exit-with",
                                "teleop",
                                "--quiet",
                                "--no-color",
                                "--log-dir",
                                (dir / "logs").string(),
                                "--config-for",
                                "teleop=" + write_teleop_config(dir, scenario).string(),
                                "--arg-for",
                                "recorder=-o",
                                "--arg-for",
                                "recorder=" + (dir / "run.mcap").string()};
  if (!o.keystore.empty()) {
    argv.push_back("--keystore");
    argv.push_back(o.keystore.string());
  }
  if (tuning == "fixed") {
    argv.push_back("--config-for");
    argv.push_back("fuzzy_pid=" + (fs::path(CHASSIS_DEPLOY_DIR) / "config" / "fuzzy_pid_fixed.yaml").string());
  }
  const std::string partition = "experiment-" + std::to_string(getpid()) + "-" + label;
  const double total_s = scenario_end_s(scenario);

  // Progress comes from the run's own traffic.
  auto po = cs::dds::ParticipantOptions::from_environment("chassis-experiment");
  po.partition = partition;
  if (!o.keystore.empty()) po.security = cs::dds::SecurityFiles::in_directory(experiment_identity(o.keystore).string());
  cs::dds::Participant p(po);
  std::mutex m;
  cs::msg::Odometry truth{};
  cs::msg::BodySetpoint setpoint{};
  std::int64_t first_input_ns = 0;
  auto r1 = cs::topics::reader(p, cs::topics::true_pose, [&](const cs::msg::Odometry& t, const cs::dds::SampleInfo&) {
    std::lock_guard l(m);
    truth = t;
  });
  auto r2 = cs::topics::reader(p, cs::topics::body_setpoint,
                               [&](const cs::msg::BodySetpoint& s, const cs::dds::SampleInfo&) {
                                 std::lock_guard l(m);
                                 setpoint = s;
                               });
  auto r3 = cs::topics::reader(p, cs::topics::operator_input,
                               [&](const cs::msg::OperatorInput&, const cs::dds::SampleInfo&) {
                                 std::lock_guard l(m);
                                 if (first_input_ns == 0) first_input_ns = cs::clock::monotonic_ns();
                               });

  // Everything the child needs is built before fork(): this process has DDS
  // threads, so the child may only make async-signal-safe calls.
  std::vector<std::string> env{"CHASSIS_DDS_PARTITION=" + partition};
  for (char** e = environ; *e != nullptr; ++e) {
    if (std::strncmp(*e, "CHASSIS_DDS_PARTITION=", 22) != 0) env.emplace_back(*e);
  }
  std::vector<char*> envp, args;
  for (auto& e : env) envp.push_back(e.data());
  envp.push_back(nullptr);
  for (auto& a : argv) args.push_back(a.data());
  args.push_back(nullptr);
  const int log_fd = ::open((dir / "launch.log").c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  const pid_t pid = fork();
  if (pid == 0) {
    if (log_fd >= 0) {
      dup2(log_fd, 1);
      dup2(log_fd, 2);
    }
    execve(args[0], args.data(), envp.data());
    _exit(127);
  }
  if (log_fd >= 0) ::close(log_fd);
  g_launcher = pid;
  std::printf("[%s] starting the stack (logs: %s)\n", label.c_str(), (dir / "logs").c_str());
  std::fflush(stdout);
  int status = 0;
  auto last_print = std::chrono::steady_clock::now() - 10s;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    std::this_thread::sleep_for(100ms);
    if (std::chrono::steady_clock::now() - last_print < 2s) continue;
    last_print = std::chrono::steady_clock::now();
    std::lock_guard l(m);
    if (first_input_ns == 0) {
      std::printf("[%s] waiting for the stack to come up...\n", label.c_str());
    } else {
      const double t = static_cast<double>(cs::clock::monotonic_ns() - first_input_ns) * 1e-9;
      const int pct = static_cast<int>(std::min(100.0, 100.0 * t / total_s));
      std::printf("[%s] %5.1f / %.0f s (%3d %%)  speed %.3f m/s (setpoint %.3f)  yaw rate %+6.2f °/s  at (%.2f, %.2f) m\n",
                  label.c_str(), t, total_s, pct, std::hypot(truth.vx_mps, truth.vy_mps),
                  std::hypot(setpoint.vx_mps, setpoint.vy_mps), truth.wz_radps * 180 / M_PI, truth.x_m, truth.y_m);
    }
    std::fflush(stdout);
  }
  g_launcher = 0;
  const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0 && !g_interrupted;
  if (!ok) {
    std::fprintf(stderr, "[%s] the stack did not finish cleanly (%s); the launcher's last words (%s):\n",
                 label.c_str(), WIFEXITED(status) ? ("exit " + std::to_string(WEXITSTATUS(status))).c_str() : "killed",
                 (dir / "launch.log").c_str());
    std::ifstream log(dir / "launch.log");
    std::vector<std::string> lines;
    for (std::string line; std::getline(log, line);) lines.push_back(line);
    for (std::size_t i = lines.size() > 25 ? lines.size() - 25 : 0; i < lines.size(); ++i) {
      std::fprintf(stderr, "  %s\n", lines[i].c_str());
    }
  }
  return ok;
}

std::string timestamp() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  localtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", &tm);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  bool tuning_given = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "chassis-experiment: %s needs a value\n%s", a.c_str(), kUsage);
        std::exit(64);
      }
      return argv[++i];
    };
    if (a == "--experiment") {
      o.experiments.push_back(value());
    } else if (a == "--scenario") {
      o.scenario = value();
    } else if (a == "--tuning") {
      const auto t = value();
      tuning_given = true;
      if (t == "both") {
        o.tunings = {"fuzzy", "fixed"};
      } else if (t == "fuzzy" || t == "fixed") {
        o.tunings = {t};
      } else {
        std::fprintf(stderr, "chassis-experiment: --tuning expects both, fuzzy or fixed, got '%s'\n", t.c_str());
        return 64;
      }
    } else if (a == "--out") {
      o.out = value();
    } else if (a == "--deployment") {
      o.deployment = fs::absolute(value());
    } else if (a == "--strict") {
      o.strict = true;
    } else if (a == "--keystore") {
      o.keystore = fs::absolute(value());
    } else if (a == "--analyze") {
      o.out = value();
      o.analyze_only = true;
    } else if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else {
      std::fprintf(stderr, "chassis-experiment: unknown argument '%s'\n%s", a.c_str(), kUsage);
      return 64;
    }
  }
  (void)tuning_given;
  const auto all = catalogue();
  std::vector<ExperimentSpec> specs;
  if (o.experiments.empty()) o.experiments = {"3.1"};
  for (const auto& id : o.experiments) {
    bool found = false;
    for (const auto& e : all) {
      if (id == "all" || e.id == id) {
        specs.push_back(e);
        found = true;
      }
    }
    if (!found) {
      std::fprintf(stderr, "chassis-experiment: no experiment '%s' (3.1 3.2 3.3 3.4 3.5 all)\n", id.c_str());
      return 64;
    }
  }
  if (!o.scenario.empty()) {
    if (specs.size() != 1) {
      std::fprintf(stderr, "chassis-experiment: --scenario needs exactly one --experiment\n");
      return 64;
    }
    if (!fs::exists(o.scenario)) {
      std::fprintf(stderr, "chassis-experiment: no scenario file %s\n", o.scenario.c_str());
      return 64;
    }
    specs.front().scenarios = {fs::path(o.scenario).filename().string()};
  }
  if (o.out.empty()) o.out = fs::path("out/experiments") / timestamp();
  o.out = fs::absolute(o.out);
  fs::create_directories(o.out);
  signal(SIGINT, on_signal);
  signal(SIGTERM, on_signal);

  const std::string paths_file = (fs::path(CHASSIS_DEPLOY_DIR) / "scenarios" / "paths.yaml").string();
  std::map<std::string, std::vector<Run>> runs;
  std::vector<cs::experiment::Check> checks;
  bool all_ran = true;
  for (const auto& e : specs) {
    for (const auto& scenario : e.scenarios) {
      for (const auto& tuning : o.tunings) {
        Run run;
        run.scenario = scenario;
        run.tuning = tuning;
        run.dir = o.out / (e.id + "-" + fs::path(scenario).stem().string()) / tuning;
        const std::string label = e.id + " " + tuning;
        if (!o.analyze_only) {
          std::printf("== %s %s: %s with the %s PID\n", e.id.c_str(), e.title.c_str(), scenario.c_str(), tuning.c_str());
          std::fflush(stdout);
          if (!run_stack(o, label, run.dir, scenario_path(o, scenario), tuning)) {
            all_ran = false;
            if (g_interrupted) break;
            continue;
          }
        }
        try {
          run.recording = cs::experiment::load_recording((run.dir / "run.mcap").string());
          cs::experiment::analyse(e, run, paths_file);
          runs[e.id].push_back(std::move(run));
        } catch (const std::exception& ex) {
          std::fprintf(stderr, "[%s] cannot analyse the run: %s\n", label.c_str(), ex.what());
          all_ran = false;
        }
      }
      if (g_interrupted) break;
    }
    if (g_interrupted) break;
    if (runs.contains(e.id)) {
      auto c = cs::experiment::checks(e, runs[e.id]);
      checks.insert(checks.end(), c.begin(), c.end());
      std::printf("\n%s\n", cs::experiment::summary_table(e, runs[e.id]).c_str());
    }
  }
  if (g_interrupted) {
    std::fprintf(stderr, "chassis-experiment: interrupted\n");
    return 130;
  }
  const auto report = cs::experiment::write_report(o.out, specs, runs, checks);
  int missed = 0;
  for (const auto& c : checks) {
    std::printf("  %-4s %s  (%s)\n", c.pass ? "pass" : "MISS", c.what.c_str(), c.measured.c_str());
    missed += c.pass ? 0 : 1;
  }
  std::printf("\nreport: %s\nfigures and recordings: %s\n", report.c_str(), o.out.c_str());
  if (!all_ran) return 1;
  return (o.strict && missed > 0) ? 1 : 0;
}
