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
#include "chassis/config/config.hpp"
#include "chassis/core/exit_code.hpp"
#include "chassis/core/units.hpp"
#include "chassis/plant/plant.hpp"
#include "chassis/service/vehicle.hpp"
#include "controller.hpp"
#include "distributor.hpp"
#include "frontend.hpp"
#include "planner.hpp"
#include "report.hpp"
#include "scenario.hpp"
#include "controller_config.hpp"
#include "sim_config.hpp"

namespace fs = std::filesystem;
namespace cs = chassis;
using cs::config::Node;

namespace {

// Paths in a configuration file are relative to it.
auto relative_to(const fs::path& file) {
  return [dir = file.parent_path()](const std::string& p) { return fs::path(p).is_absolute() ? fs::path(p) : dir / p; };
}

constexpr const char* kSummary =
    "chassis-lockstep — runs one §3 experiment through the stack's own library code in one\n"
    "process, in simulated time, and prints tools/experiment's metrics (tools/lockstep/README.md).";

constexpr const char* kFooter = "Exit status: 0 done, 1 the run failed, 64 usage.";

}  // namespace

static int run(int argc, char** argv) {
  namespace exit_code = cs::exit_code;
  fs::path deploy = CHASSIS_DEPLOY_DIR, scenario, csv_dir;
  std::string experiment = "3.2", tuning = "fuzzy";
  // Phases (ms into each period) and the hop delay.
  double planner_phase_ms = 7.3, fuzzy_phase_ms = 3.1, hop_ms = 0.3;
  cs::cli::App app("chassis-lockstep", kSummary, kFooter);
  app.add_option("--experiment", experiment, "the experiment (default 3.2)")
      ->type_name("ID")
      ->check(cs::cli::one_of({"3.1", "3.2", "3.3", "3.4", "3.5"}));
  app.add_option("--scenario", scenario, "play this scenario file instead of the experiment's own")->type_name("FILE");
  app.add_option("--tuning", tuning, "fuzzy (default) or fixed")->type_name("T")->check(cs::cli::one_of({"fuzzy", "fixed"}));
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
  using cs::experiment::Kind;
  struct Entry { const char* id; Kind kind; const char* file; };
  const Entry catalogue[] = {{"3.1", Kind::Step, "3.1-lateral-0p8.yaml"}, {"3.2", Kind::Sine, "3.2-sine-yaw.yaml"},
                             {"3.3", Kind::Line, "3.3-line-1p0.yaml"},    {"3.4", Kind::Circle, "3.4-circle-r3.yaml"},
                             {"3.5", Kind::Snake, "3.5-snake.yaml"}};
  cs::experiment::ExperimentSpec spec;
  for (const auto& e : catalogue) {
    if (experiment == e.id) {
      spec.id = e.id;
      spec.kind = e.kind;
      if (scenario.empty()) scenario = deploy / "scenarios" / e.file;
    }
  }
  if (spec.id.empty()) return app.usage_error("no experiment " + experiment);

  const auto vehicle = cs::service::load_vehicle(Node::load_file(deploy / "vehicles" / "table1.yaml"));
  const cs::kinematics::Kinematics kin(vehicle.geometry);
  const auto sc = cs::teleop::Scenario::load(Node::load_file(scenario));
  auto pcfg = cs::planner::read_config(Node::load_file(deploy / "config" / "planner.yaml"));
  auto paths = cs::planner::load_paths(Node::load_file(deploy / "scenarios" / "paths.yaml"));
  cs::planner::Planner planner(pcfg, paths);
  const auto dfile = deploy / "config" / "distributor.yaml";
  cs::distributor::Distributor distributor(kin, cs::distributor::read_limits(Node::load_file(dfile), vehicle.max_wheel_speed_radps));
  const auto ffile = deploy / "config" / (tuning == "fixed" ? "fuzzy_pid_fixed.yaml" : "fuzzy_pid.yaml");
  const auto fcfg = Node::load_file(ffile);
  auto cc = cs::fuzzy_pid::read_controller_config(fcfg, relative_to(ffile), vehicle.max_wheel_speed_radps);
  cc.period_s = 1.0 / fcfg.at("loop").get<double>("rate_hz");
  cs::fuzzy_pid::Controller controller(cc, kin);
  const auto sfile = deploy / "sim" / "sim.yaml";
  const auto settings = cs::sim::read_settings(Node::load_file(sfile), relative_to(sfile));
  cs::plant::Plant plant(settings.plant);

  // Time in 100 us ticks.
  constexpr std::int64_t tick_ns = 100'000;
  const std::int64_t t_origin = 1'000'000'000;  // stamps start here (0 means "never")
  const std::int64_t hop = cs::units::ms_to_ns(hop_ms);
  const std::int64_t planner_period = 20'000'000, fuzzy_period = 10'000'000, sim_period = 10'000'000;
  const std::int64_t step_ns = static_cast<std::int64_t>(std::llround(plant.params().step_s * 1e9));
  const auto pp = cs::units::ms_to_ns(planner_phase_ms), fp = cs::units::ms_to_ns(fuzzy_phase_ms);

  cs::experiment::Recording rec;
  rec.origin_ns = t_origin;
  auto ts = [&](std::int64_t t) { return cs::units::ns_to_s(t - t_origin); };

  // Pending hand-overs: (arrival time, message).
  struct Pending { std::int64_t at; int kind; cs::msg::OperatorInput in; cs::msg::WheelTargets wt; cs::msg::WheelState ws; cs::msg::Odometry od; cs::msg::MotorCommands mc; };
  std::vector<Pending> queue;
  cs::fuzzy_pid::Inputs fin;
  std::uint64_t seq = 0;
  const std::int64_t end = t_origin + static_cast<std::int64_t>(sc.end_s() * 1e9);
  cs::fuzzy_pid::Outputs fout;
  for (std::int64_t t = t_origin; t < end; t += tick_ns) {
    // Deliver what has arrived.
    for (std::size_t k = 0; k < queue.size();) {
      if (queue[k].at > t) { ++k; continue; }
      auto& q = queue[k];
      switch (q.kind) {
        case 0: planner.on_input(q.in, t); break;
        case 1: fin.targets = {q.wt, t}; break;
        case 2: fin.state = {q.ws, t}; break;
        case 3: planner.on_odometry(q.od, t); break;
        case 4: {
          const auto dc = cs::sim::drive_commands(q.mc);
          for (int i = 0; i < 4; ++i) plant.command(i, dc[static_cast<std::size_t>(i)]);
          break;
        }
      }
      queue.erase(queue.begin() + static_cast<std::ptrdiff_t>(k));
    }
    const std::int64_t rel = t - t_origin;
    // The plant: one step per step_ns (its state at t is after the steps before t).
    if (rel % step_ns == 0 && rel > 0) plant.step();
    if (rel % sim_period == 0) {
      auto ws = cs::sim::wheel_state(plant);
      ws.header.stamp_ns = t;
      ws.header.seq = ++seq;
      auto tp = cs::sim::true_pose(plant);
      tp.header.stamp_ns = t;
      rec.truth.push_back({ts(t), tp});
      Pending p{}; p.at = t + hop; p.kind = 2; p.ws = ws; queue.push_back(p);
      cs::distributor::Rejection why;
      if (auto o = distributor.odometry(ws, &why)) {
        o->header.stamp_ns = t + hop;
        rec.odometry.push_back({ts(t + hop), *o});
        Pending q{}; q.at = t + 2 * hop; q.kind = 3; q.od = *o; queue.push_back(q);
      }
    }
    if (rel % planner_period == 0) {
      if (auto in = sc.at(ts(t))) {
        in->header.stamp_ns = t;
        rec.input.push_back({ts(t), *in});
        Pending p{}; p.at = t + hop; p.kind = 0; p.in = *in; queue.push_back(p);
      }
    }
    if ((rel - pp) % planner_period == 0 && rel >= pp) {
      auto sp = planner.step(t, 0.02, false);
      (void)planner.take_notices();
      sp.header.stamp_ns = t;
      rec.setpoint.push_back({ts(t), sp});
      cs::distributor::Rejection why;
      if (auto wt = distributor.distribute(sp, &why)) {
        Pending p{}; p.at = t + 2 * hop; p.kind = 1; p.wt = *wt; queue.push_back(p);
      }
    }
    if ((rel - fp) % fuzzy_period == 0 && rel >= fp) {
      controller.cycle(fin, t, fout);
      if (fout.updated) {
        auto st = fout.state;
        st.header.stamp_ns = t;
        rec.controller.push_back({ts(t), st});
      }
      Pending p{}; p.at = t + hop; p.kind = 4; p.mc = fout.commands; queue.push_back(p);
    }
  }

  cs::experiment::Run run;
  run.scenario = scenario.filename().string();
  run.tuning = tuning;
  run.recording = std::move(rec);
  cs::experiment::analyse(spec, run, (deploy / "scenarios" / "paths.yaml").string());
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
