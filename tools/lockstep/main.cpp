// chassis-lockstep: the stack of deploy/sim.yaml in one process, in simulated
// time, deterministic: teleop's scenario, the planner, the distributor,
// fuzzy_pid's control law and the plant, each called at its own rate and
// phase with the hand-over delays a DDS hop adds. For tuning: a §3 run takes
// a second instead of a minute, and the same inputs give the same numbers.
// The metrics are tools/experiment's, computed on the same kind of recording.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "analysis.hpp"
#include "chassis/cli/cli.hpp"
#include "chassis/core/exit_code.hpp"
#include "lockstep.hpp"

namespace fs = std::filesystem;
namespace cs = chassis;

namespace {

constexpr const char* kSummary =
    "chassis-lockstep — runs one §3 experiment through the stack's own library code in one\n"
    "process, in simulated time, and prints tools/experiment's metrics (tools/lockstep/README.md).";

constexpr const char* kFooter = "Exit status: 0 done, 1 the run failed, 64 usage.";

}  // namespace

static int run(int argc, char** argv) {
  namespace exit_code = cs::exit_code;
  fs::path deploy = CHASSIS_DEPLOY_DIR, scenario, csv_dir, fuzzy_pid_file, sim_file;
  std::string experiment = "3.2", tuning = "fuzzy";
  // Phases (ms into each period) and the hop delay.
  double planner_phase_ms = 7.3, fuzzy_phase_ms = 3.1, hop_ms = 0.3;
  cs::cli::App app("chassis-lockstep", kSummary, kFooter);
  app.add_option("--experiment", experiment, "the experiment (default 3.2)")
      ->type_name("ID")
      ->check(cs::cli::one_of({"3.1", "3.2", "3.3", "3.4", "3.5"}));
  app.add_option("--scenario", scenario, "play this scenario file instead of the experiment's own")->type_name("FILE");
  app.add_option("--tuning", tuning, "fuzzy (default) or fixed")->type_name("T")->check(cs::cli::one_of({"fuzzy", "fixed"}));
  app.add_option("--fuzzy-pid", fuzzy_pid_file, "fuzzy_pid's configuration file (default: --tuning's)")->type_name("FILE");
  app.add_option("--sim", sim_file, "the simulator's configuration file (default: DIR/sim/sim.yaml)")->type_name("FILE");
  app.add_option("--deploy", deploy, "the deploy/ folder to read (default: the build's)")->type_name("DIR");
  app.add_option("--csv", csv_dir, "also write the run's samples as CSV into DIR")->type_name("DIR");
  app.add_option("--planner-phase-ms", planner_phase_ms, "the planner's phase in its period (default 7.3)")
      ->type_name("MS")
      ->check(cs::cli::at_least(0));
  app.add_option("--fuzzy-phase-ms", fuzzy_phase_ms, "fuzzy_pid's phase in its period (default 3.1)")
      ->type_name("MS")
      ->check(cs::cli::at_least(0));
  app.add_option("--hop-ms", hop_ms, "the delay of one DDS hop (default 0.3)")->type_name("MS")->check(cs::cli::at_least(0));
  if (auto code = app.parse_command_line(argc, argv)) return *code;
  cs::lockstep::Files files;
  files.deploy = deploy;
  files.experiment = experiment;
  files.scenario = scenario;
  files.fuzzy_pid = !fuzzy_pid_file.empty() ? fuzzy_pid_file
                    : tuning == "fixed"     ? deploy / "config" / "fuzzy_pid_fixed.yaml"
                                            : fs::path{};
  files.sim = sim_file;
  auto setup = cs::lockstep::load(files, {planner_phase_ms, fuzzy_phase_ms, hop_ms});
  setup.tuning = tuning;
  const auto run = cs::lockstep::run(setup);
  if (run.tracking) {
    const auto& t = *run.tracking;
    std::printf("speed band %.4f mean %.4f m/s  yaw band %.3f mean %.3f deg/s (held: %.3f %.3f)", t.speed_band_mps,
                t.speed_mean_mps, t.yaw_band_degps, t.yaw_mean_degps, t.yaw_band_held_degps, t.yaw_mean_held_degps);
    if (run.rise && run.rise->rise_10_90_s && run.rise->bound_10_90_s)
      std::printf("  rise %.2f s (setpoint %.2f s)", *run.rise->rise_10_90_s, *run.rise->bound_10_90_s);
    std::printf("\n");
  }
  if (run.path) {
    std::printf("path %s: max %.2f cm  rms %.2f cm  odometry max %.2f cm  end %.1f cm\n", run.path->path_name.c_str(),
                run.path->max_lateral_m * 100, run.path->rms_lateral_m * 100, run.path->max_lateral_odometry_m * 100,
                run.path->end_error_m * 100);
  }
  if (run.circle) std::printf("circle slope %.3f %%/(m/s^2) grows %d\n", run.circle->slope_per_mps2 * 100, run.circle->grows);
  if (!csv_dir.empty()) {
    fs::create_directories(csv_dir);
    std::ofstream o(csv_dir / "series.csv");
    o.precision(10);
    o << "t,true_x,true_y,true_yaw,true_vx,true_vy,true_wz,odo_x,odo_y,odo_yaw,odo_vx,odo_vy,odo_wz,sp_vx,sp_vy,sp_wz,sp_mode\n";
    const auto& r = run.recording;
    for (const auto& s : r.truth) {
      const auto& od = cs::experiment::at(r.odometry, s.t_s);
      const auto& sp = cs::experiment::at(r.setpoint, s.t_s);
      o << s.t_s << ',' << s.msg.x_m << ',' << s.msg.y_m << ',' << s.msg.yaw_rad << ',' << s.msg.vx_mps << ','
        << s.msg.vy_mps << ',' << s.msg.wz_radps << ',' << od.x_m << ',' << od.y_m << ',' << od.yaw_rad << ','
        << od.vx_mps << ',' << od.vy_mps << ',' << od.wz_radps << ',' << sp.vx_mps << ',' << sp.vy_mps << ','
        << sp.wz_radps << ',' << static_cast<int>(sp.mode) << '\n';
    }
    std::ofstream sp(csv_dir / "setpoint.csv");
    sp.precision(10);
    sp << "t,vx,vy,wz,ax,ay,awz,mode\n";
    for (const auto& s : r.setpoint) {
      sp << s.t_s << ',' << s.msg.vx_mps << ',' << s.msg.vy_mps << ',' << s.msg.wz_radps << ',' << s.msg.ax_mps2 << ','
         << s.msg.ay_mps2 << ',' << s.msg.awz_radps2 << ',' << static_cast<int>(s.msg.mode) << '\n';
    }
    if (run.path) {
      std::ofstream pd(csv_dir / "desired.csv");
      pd.precision(10);
      pd << "x,y,heading\n";
      for (const auto& p : run.path->desired) pd << p.x_m << ',' << p.y_m << ',' << p.yaw_rad << '\n';
    }
    std::ofstream c(csv_dir / "controller.csv");
    c.precision(10);
    c << "t";
    for (int i = 0; i < 4; ++i) c << ",sp" << i << ",meas" << i << ",out" << i;
    c << "\n";
    for (const auto& s : r.controller) {
      c << s.t_s;
      for (const auto& w : s.msg.wheel) c << ',' << w.setpoint << ',' << w.measurement << ',' << w.output;
      c << "\n";
    }
  }
  return exit_code::kOk;
}

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "chassis-lockstep: %s\n", e.what());
    return cs::exit_code::kFailure;
  }
}
