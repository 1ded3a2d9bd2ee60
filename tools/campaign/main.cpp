// chassis-campaign: Monte-Carlo campaigns of controllers on randomised
// vehicles (tools/campaign/README.md, docs/campaign.md), in simulated time
// through chassis::lockstep.
//
//   chassis-campaign run     vehicles x scenarios x controllers -> results.csv, report.md, figures
//   chassis-campaign report  the report again from a campaign's results.csv
//   chassis-campaign replay  one (vehicle, scenario, controller) through the whole stack
//   chassis-campaign tune    fair tuning of the fuzzy and the fixed controller
//   chassis-campaign bench   lockstep runs per second
//   chassis-campaign vehicle one vehicle's YAML
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <numbers>
#include <sstream>
#include <thread>

#include "campaign.hpp"
#include "campaign_report.hpp"
#include "chassis/cli/cli.hpp"
#include "chassis/core/clock.hpp"
#include "chassis/core/exit_code.hpp"
#include "chassis/fuzzy/io.hpp"
#include "chassis/fuzzy/transform.hpp"
#include "overlay.hpp"
#include "tune.hpp"
#include "vehicle.hpp"

#ifndef CHASSIS_DEPLOY_DIR
#error "CHASSIS_DEPLOY_DIR must be defined by the build"
#endif
#ifndef CHASSIS_BIN_DIR
#error "CHASSIS_BIN_DIR must be defined by the build"
#endif

namespace fs = std::filesystem;
namespace cs = chassis;
using namespace cs::campaign;

namespace {

constexpr const char* kSummary =
    "chassis-campaign — randomised vehicles x scenarios x controllers through the stack's own code in\n"
    "simulated time (chassis::lockstep), with statistics, figures and a replay through the whole stack.";
constexpr const char* kFooter =
    "Long runs are tools a person runs: give them `nice -n 10` on a shared machine.\n"
    "Exit status: 0 done, 1 a run or a file failed, 64 usage.";

// A command-line name that is not in the campaign: a usage error (64).
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::string machine_note(int jobs) {
  double load[3] = {0, 0, 0};
  std::ifstream("/proc/loadavg") >> load[0] >> load[1] >> load[2];
  char b[200];
  std::snprintf(b, sizeof b, "%d worker threads on %u cores; load average %.2f %.2f %.2f when it ended.", jobs,
                std::thread::hardware_concurrency(), load[0], load[1], load[2]);
  return b;
}

std::vector<std::uint64_t> seed_range(std::uint64_t first, std::uint64_t count) {
  std::vector<std::uint64_t> s;
  for (std::uint64_t i = 0; i < count; ++i) s.push_back(first + i);
  return s;
}

std::string command_line(int argc, char** argv) {
  std::string s;
  for (int i = 0; i < argc; ++i) s += (i ? " " : "") + std::string(i == 0 ? "chassis-campaign" : argv[i]);
  return s;
}

std::size_t index_of(const std::vector<std::string>& names, const std::string& n) {
  return static_cast<std::size_t>(std::find(names.begin(), names.end(), n) - names.begin());
}

// Comma-separated names, each one of `known` (empty: all).
std::vector<std::size_t> pick(const std::string& list, const std::vector<std::string>& known, const char* what) {
  std::vector<std::size_t> out;
  if (list.empty()) {
    for (std::size_t i = 0; i < known.size(); ++i) out.push_back(i);
    return out;
  }
  std::stringstream s(list);
  std::string name;
  while (std::getline(s, name, ',')) {
    const auto i = index_of(known, name);
    if (i == known.size()) throw UsageError(std::string("no ") + what + " '" + name + "' (" + cs::cli::join_choices(known) + ")");
    out.push_back(i);
  }
  return out;
}

std::vector<std::string> scenario_names(const Config& c) {
  std::vector<std::string> n;
  for (const auto& s : c.scenarios) n.push_back(s.name);
  return n;
}
std::vector<std::string> controller_names(const Config& c) {
  std::vector<std::string> n;
  for (const auto& k : c.controllers) n.push_back(k.name);
  return n;
}

// A campaign folder remembers its campaign file.
fs::path campaign_file_of(const fs::path& dir) {
  std::ifstream in(dir / "campaign-file.txt");
  std::string f;
  std::getline(in, f);
  if (f.empty()) throw std::runtime_error(dir.string() + " is not a campaign folder (no campaign-file.txt)");
  return f;
}

int cmd_run(const fs::path& file, const fs::path& out, std::uint64_t vehicles, std::uint64_t first,
            const std::string& scenarios, const std::string& controllers, int jobs, const std::string& cmdline) {
  const auto c = read_config(file);
  Plan plan;
  plan.seeds = seed_range(first != 0 ? first : c.campaign_first,
                          vehicles != 0 ? vehicles : c.campaign_last - c.campaign_first + 1);
  if (first == 0) {
    // Held out by construction: the campaign's range never meets the tuning's.
    for (auto s : plan.seeds) {
      if (s >= c.tuning_first && s <= c.tuning_last) throw UsageError("vehicle seeds overlap the tuning seeds");
    }
  }
  plan.scenarios = pick(scenarios, scenario_names(c), "scenario");
  plan.controllers = pick(controllers, controller_names(c), "controller");
  fs::create_directories(out);
  std::ofstream(out / "campaign-file.txt") << fs::absolute(file).string() << "\n";
  // The vehicles, for the record and for replays.
  const auto ranges = cs::config::Node::load_file(c.vehicles);
  fs::create_directories(out / "vehicles");
  for (auto seed : plan.seeds) std::ofstream(out / "vehicles" / ("seed-" + std::to_string(seed) + ".yaml")) << draw_vehicle(ranges, seed);
  const auto total = plan.seeds.size() * plan.scenarios.size() * plan.controllers.size();
  std::fprintf(stderr, "%zu vehicles x %zu scenarios x %zu controllers = %zu lockstep runs on %d threads\n",
               plan.seeds.size(), plan.scenarios.size(), plan.controllers.size(), total, jobs);
  ProgressBar bar("campaign");
  const auto t0 = cs::clock::monotonic_ns();
  const auto results = run_plan(c, plan, jobs, [&](std::size_t d, std::size_t t) { bar(d, t); });
  bar.finish(total);
  const double wall = static_cast<double>(cs::clock::monotonic_ns() - t0) * 1e-9;
  write_results(out / "results.csv", c, results);
  ReportInfo info;
  info.command = cmdline;
  info.machine = machine_note(jobs);
  info.wall_s = wall;
  for (const auto& r : results) {
    if (!r.error.empty()) {
      ++info.failed;
      std::fprintf(stderr, "seed %llu %s %s: %s\n", static_cast<unsigned long long>(r.seed),
                   c.scenarios[r.scenario].name.c_str(), c.controllers[r.controller].name.c_str(), r.error.c_str());
    }
  }
  std::ofstream(out / "run-info.txt") << info.command << "\n" << info.machine << "\n" << wall << "\n" << info.failed << "\n";
  const auto report = write_campaign_report(out, c, read_results(out / "results.csv"), info);
  std::printf("%zu runs in %.1f s (%.1f runs/s); results %s; report %s\n", total, wall, static_cast<double>(total) / wall,
              (out / "results.csv").c_str(), report.c_str());
  return info.failed == 0 ? cs::exit_code::kOk : cs::exit_code::kFailure;
}

int cmd_report(const fs::path& dir) {
  const auto c = read_config(campaign_file_of(dir));
  ReportInfo info;
  std::ifstream in(dir / "run-info.txt");
  std::getline(in, info.command);
  std::getline(in, info.machine);
  in >> info.wall_s >> info.failed;
  const auto report = write_campaign_report(dir, c, read_results(dir / "results.csv"), info);
  std::printf("%s\n", report.c_str());
  return cs::exit_code::kOk;
}

int cmd_replay(const fs::path& dir, std::uint64_t seed, const std::string& scenario, const std::string& controller,
               bool dry_run, const std::string& cmdline) {
  const auto c = read_config(campaign_file_of(dir));
  const auto si = pick(scenario, scenario_names(c), "scenario").at(0);
  const auto ki = pick(controller, controller_names(c), "controller").at(0);
  const auto& s = c.scenarios[si];
  const auto& k = c.controllers[ki];
  const auto ranges = cs::config::Node::load_file(c.vehicles);
  const std::string vehicle = draw_vehicle(ranges, seed);
  const fs::path out = fs::absolute(dir / "replay" / (std::to_string(seed) + "-" + s.name + "-" + k.name));
  const std::string header = "Written by `" + cmdline + "`:\nvehicle " + std::to_string(seed) + " of " +
                             c.vehicles.filename().string() + ", scenario " + s.name + ", controller " + k.name + ".";
  write_sim(c.deploy / "sim" / "sim.yaml", out / "sim.yaml", vehicle,
            s.disturbances.empty() ? std::nullopt : std::optional<fs::path>(s.disturbances), seed, header);
  write_fuzzy_pid(k.fuzzy_pid, out / "fuzzy_pid.yaml", std::nullopt,
                  k.imu ? std::optional<fs::path>(c.imu_channel) : std::nullopt, c.imu_timeout_ms, header);
  // What the campaign measured for it, to set beside the whole stack's.
  std::printf("vehicle %llu, scenario %s, controller %s; lockstep (from %s):\n", static_cast<unsigned long long>(seed),
              s.name.c_str(), k.name.c_str(), (dir / "results.csv").c_str());
  for (const auto& r : read_results(dir / "results.csv")) {
    if (r.seed == seed && r.scenario == s.name && r.controller == k.name) std::printf("  %s = %g\n", r.metric.c_str(), r.value);
  }
  std::vector<std::string> argv{std::string(CHASSIS_BIN_DIR) + "/chassis-experiment", "--experiment", s.experiment,
                                "--tuning", "fuzzy", "--config-for", "sim=" + (out / "sim.yaml").string(),
                                "--config-for", "fuzzy_pid=" + (out / "fuzzy_pid.yaml").string(), "--out",
                                (out / "experiment").string()};
  if (!s.scenario.empty()) {
    argv.insert(argv.begin() + 3, {"--scenario", s.scenario.string()});
  }
  std::string shown;
  for (const auto& a : argv) shown += (shown.empty() ? "" : " ") + a;
  std::printf("configuration: %s/{sim,fuzzy_pid}.yaml\nwhole stack: %s\n(the report's 'fuzzy' column is controller %s)\n",
              out.c_str(), shown.c_str(), k.name.c_str());
  std::fflush(stdout);
  if (dry_run) return cs::exit_code::kOk;
  std::vector<char*> args;
  for (auto& a : argv) args.push_back(a.data());
  args.push_back(nullptr);
  execv(args[0], args.data());
  std::perror(args[0]);
  return cs::exit_code::kFailure;
}

int cmd_tune(const fs::path& file, const fs::path& out, fs::path channels_out, int budget, std::uint64_t train, int jobs,
             const std::string& controllers, std::uint64_t validate, const std::string& cmdline) {
  if (channels_out.empty()) channels_out = out;
  const auto c = read_config(file);
  const auto names = controller_names(c);
  const auto fixed = index_of(names, "fixed");
  if (fixed == names.size()) throw UsageError("the campaign has no controller 'fixed' (the objective's reference)");
  const auto train_seeds = seed_range(c.tuning_first, train != 0 ? train : c.tuning_last - c.tuning_first + 1);
  if (budget == 0) budget = c.tuning_budget;
  fs::create_directories(out);
  fs::create_directories(channels_out);
  std::fprintf(stderr, "reference: the shipped fixed PID on %zu training vehicles\n", train_seeds.size());
  const auto objective = make_objective(c, train_seeds, fixed, jobs);
  // Held out: the first `validate` campaign vehicles.
  auto held = objective;
  held.seeds = seed_range(c.campaign_first, validate);
  std::ofstream summary(out / "tuning.md");
  summary << "# Tuning\n\nMade by `" << cmdline << "`. Optimiser: NLopt BOBYQA, " << budget
          << " evaluations each, normalised bounds, started from the shipped values. Objective: the mean over "
          << train_seeds.size() << " training vehicles (seeds " << train_seeds.front() << "–" << train_seeds.back()
          << ") of the sum of these terms, each over its reference (the shipped fixed PID's median on the same "
             "vehicles):\n\n| scenario | metric | reference |\n|---|---|---|\n";
  for (std::size_t t = 0; t < objective.terms.size(); ++t) {
    summary << "| " << objective.terms[t].scenario << " | " << objective.terms[t].metric << " | "
            << objective.reference[t] << " |\n";
  }
  summary << "\nHeld out: " << held.seeds.size() << " campaign vehicles (seeds " << held.seeds.front() << "–"
          << held.seeds.back() << "), never seen by the optimiser.\n\n"
          << "| controller | parameters | J start (train) | J tuned (train) | J start (held out) | J tuned (held out) | evaluations |\n"
          << "|---|---|---|---|---|---|---|\n";
  for (auto ki : pick(controllers.empty() ? "fixed,fuzzy" : controllers, names, "controller")) {
    const auto& k = c.controllers[ki];
    std::fprintf(stderr, "tuning %s: budget %d evaluations of %zu vehicles x %zu scenarios\n", k.name.c_str(), budget,
                 train_seeds.size(), objective.scenarios.size());
    const auto t0 = cs::clock::monotonic_ns();
    const auto r = tune(c, objective, ki, budget, jobs, [&](int n, double j, double best) {
      const double el = static_cast<double>(cs::clock::monotonic_ns() - t0) * 1e-9;
      std::fprintf(stderr, "\r%s: evaluation %d/%d  J %.4f  best %.4f  elapsed %.0f s  ETA %.0f s   ", k.name.c_str(), n,
                   budget, j, best, el, el / n * (budget - n));
      std::fflush(stderr);
    });
    std::fputc('\n', stderr);
    {
      std::ofstream h(out / (k.name + "-history.csv"));
      h << "evaluation";
      for (const auto& p : r.parameters) h << ',' << p.name;
      h << ",objective\n";
      for (std::size_t i = 0; i < r.history.size(); ++i) {
        h << i + 1;
        for (double x : r.history[i].first) h << ',' << x;
        h << ',' << r.history[i].second << '\n';
      }
    }
    // The tuned files, beside the shipped ones they come from.
    const auto base = base_setup(c, c.scenarios.at(objective.scenarios.front()), k);
    auto tuned = base.controller;
    apply_parameters(tuned, r.parameters, r.best);
    std::vector<double> start_x;
    for (const auto& p : r.parameters) start_x.push_back(p.start);
    auto start = base.controller;
    apply_parameters(start, r.parameters, start_x);
    const double held_start = evaluate(c, held, ki, start, jobs), held_tuned = evaluate(c, held, ki, tuned, jobs);
    ChannelValues v{r.best[0], r.best[1], r.best[2], {}, {}, {}, {}, {}};
    if (r.parameters.size() > 3) {
      v.ke = r.best[3];
      v.kec = r.best[4];
      v.kup = r.best[5];
      v.kui = r.best[6];
      v.kud = r.best[7];
    }
    const std::string header = "Tuned by `" + cmdline + "` (" + std::to_string(r.evaluations) +
                               " evaluations; docs/campaign.md, \"Tuning\").";
    const auto pid_yaml = cs::config::Node::load_file(k.fuzzy_pid);
    const fs::path wheel_base = k.fuzzy_pid.parent_path() / pid_yaml.get<std::string>("wheel");
    pid_yaml.mark_used();
    const fs::path channel = channels_out / ("wheel_speed_pid_" + k.name + "_tuned.yaml");
    write_channel(wheel_base, channel, v, header);
    write_fuzzy_pid(k.fuzzy_pid, out / ("fuzzy_pid_" + k.name + "_tuned.yaml"), channel, std::nullopt, 0, header);
    summary << "| " << k.name << " | ";
    for (std::size_t i = 0; i < r.parameters.size(); ++i) {
      char b[64];
      std::snprintf(b, sizeof b, "%s%s %.4g (from %.4g)", i ? ", " : "", r.parameters[i].name.c_str(), r.best[i],
                    r.parameters[i].start);
      summary << b;
    }
    summary << " | " << r.start_objective << " | " << r.best_objective << " | " << held_start << " | " << held_tuned
            << " | " << r.evaluations << " |\n";
    // A fuzzy channel's rule base as tuned, in the tools people tune them in:
    // the scaling folded into the universes (inputs |e| and |de/dt| in rad/s
    // and rad/s^2, outputs the gain changes themselves).
    if (tuned.wheel[0].fuzzy.engine && r.parameters.size() > 3) {
      const auto& f = tuned.wheel[0].fuzzy;
      auto spec = f.engine->spec();
      std::vector<double> in(spec.inputs.size(), 1.0), outs(spec.outputs.size(), 1.0);
      in[f.input_abs_error] = 1.0 / f.ke;
      in[f.input_abs_error_rate] = 1.0 / f.kec;
      outs[f.output_kp] = f.kup;
      outs[f.output_ki] = f.kui;
      outs[f.output_kd] = f.kud;
      spec = cs::fuzzy::rescaled(spec, in, outs);
      spec.name = "wheel_speed_" + k.name + "_tuned";
      spec.description = "the wheel-speed fuzzy tuner of chassis fuzzy_pid, tuned (" + header + "), in physical units";
      for (auto& o : spec.outputs) o.defuzzifier = cs::fuzzy::Defuzzifier::Centroid;
      std::ofstream(channels_out / (spec.name + ".fll")) << cs::fuzzy::to_fll(spec);
      std::ofstream(channels_out / (spec.name + ".fis")) << cs::fuzzy::to_fis(spec);
      summary << "\nRule base as tuned, scaling folded into its universes (standard centroid: FLL and .fis have no "
                 "squared-weight one): `"
              << spec.name << ".fll`, `" << spec.name << ".fis`.\n";
    }
  }
  std::printf("%s\n", (out / "tuning.md").c_str());
  return cs::exit_code::kOk;
}

int cmd_bench(const fs::path& file, const std::string& scenario, const std::string& controller, std::uint64_t runs) {
  const auto c = read_config(file);
  const auto si = pick(scenario, scenario_names(c), "scenario");
  const auto ki = pick(controller, controller_names(c), "controller");
  std::printf("lockstep runs of %s with %s on randomised vehicles (seeds %llu-%llu)\n", scenario.c_str(),
              controller.c_str(), static_cast<unsigned long long>(c.campaign_first),
              static_cast<unsigned long long>(c.campaign_first + runs - 1));
  double rate1 = 0;
  for (int jobs : {1, 2}) {
    Plan plan{seed_range(c.campaign_first, runs), si, ki};
    const auto t0 = cs::clock::monotonic_ns();
    const auto results = run_plan(c, plan, jobs, {});
    const double s = static_cast<double>(cs::clock::monotonic_ns() - t0) * 1e-9;
    const double rate = static_cast<double>(results.size()) / s;
    if (jobs == 1) rate1 = rate;
    std::printf("  %d thread%s: %zu runs in %.2f s = %.2f runs/s%s; 1000 runs would take %.0f s\n", jobs,
                jobs > 1 ? "s" : "", results.size(), s, rate,
                jobs > 1 ? (" (" + std::to_string(rate / rate1).substr(0, 4) + " x one thread)").c_str() : "",
                1000.0 / rate);
  }
  std::printf("  %s\n", machine_note(2).c_str());
  return cs::exit_code::kOk;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string cmdline = command_line(argc, argv);
  fs::path file = fs::path(CHASSIS_DEPLOY_DIR) / "campaign" / "campaign.yaml";
  fs::path out, dir, channels_out;
  std::uint64_t vehicles = 0, first = 0, seed = 0, runs = 200, train = 0, validate = 40;
  std::string scenarios, controllers, scenario = "3.1", controller = "fuzzy";
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  int budget = 0;
  bool dry_run = false;
  cs::cli::App app("chassis-campaign", kSummary, kFooter);
  app.require_subcommand(1);
  auto* run = app.add_subcommand("run", "vehicles x scenarios x controllers: results.csv, report.md, figures/");
  run->add_option("--campaign", file, "the campaign file (default deploy/campaign/campaign.yaml)")->type_name("FILE");
  run->add_option("--out", out, "the campaign folder")->type_name("DIR")->required();
  run->add_option("--vehicles", vehicles, "how many (default: the campaign file's range)")->check(cs::cli::at_least(1));
  run->add_option("--first-seed", first, "the first vehicle seed (default: the campaign file's)")->check(cs::cli::at_least(1));
  run->add_option("--scenarios", scenarios, "comma-separated (default: all)");
  run->add_option("--controllers", controllers, "comma-separated (default: all)");
  run->add_option("--jobs", jobs, "worker threads (default: the cores)")->check(cs::cli::at_least(1));
  auto* rep = app.add_subcommand("report", "the report again from a campaign folder's results.csv");
  rep->add_option("dir", dir, "the campaign folder")->required();
  auto* replay = app.add_subcommand("replay", "one vehicle, scenario and controller through the whole stack");
  replay->add_option("dir", dir, "the campaign folder")->required();
  replay->add_option("--seed", seed, "the vehicle")->required();
  replay->add_option("--scenario", scenario, "its scenario")->required();
  replay->add_option("--controller", controller, "its controller")->required();
  replay->add_flag("--dry-run", dry_run, "write the configuration and print the command, do not run it");
  auto* tune = app.add_subcommand("tune", "one optimiser, one budget, one training set for the fixed and the fuzzy PID");
  tune->add_option("--campaign", file, "the campaign file")->type_name("FILE");
  tune->add_option("--out", out, "where the tuned fuzzy_pid files and tuning.md go")->type_name("DIR")->required();
  tune->add_option("--channels-out", channels_out, "where the tuned channel files and rule bases go (default: --out)")
      ->type_name("DIR");
  tune->add_option("--budget", budget, "objective evaluations per controller (default: the campaign file's)")
      ->check(cs::cli::at_least(1));
  tune->add_option("--train", train, "training vehicles (default: the campaign file's tuning range)")->check(cs::cli::at_least(1));
  tune->add_option("--validate", validate, "held-out vehicles for the summary (default 40)")->check(cs::cli::at_least(1));
  tune->add_option("--controllers", controllers, "comma-separated (default fixed,fuzzy)");
  tune->add_option("--jobs", jobs, "worker threads (default: the cores)")->check(cs::cli::at_least(1));
  auto* bench = app.add_subcommand("bench", "lockstep runs per second on randomised vehicles, 1 and 2 threads");
  bench->add_option("--campaign", file, "the campaign file")->type_name("FILE");
  bench->add_option("--scenario", scenario, "default 3.1");
  bench->add_option("--controller", controller, "default fuzzy");
  bench->add_option("--runs", runs, "default 200")->check(cs::cli::at_least(1));
  auto* veh = app.add_subcommand("vehicle", "one randomised vehicle's YAML (as sim.yaml takes it)");
  veh->add_option("--campaign", file, "the campaign file")->type_name("FILE");
  veh->add_option("--seed", seed, "the vehicle")->required();
  if (auto code = app.parse_command_line(argc, argv)) return *code;
  try {
    if (run->parsed()) return cmd_run(file, out, vehicles, first, scenarios, controllers, jobs, cmdline);
    if (rep->parsed()) return cmd_report(dir);
    if (replay->parsed()) return cmd_replay(dir, seed, scenario, controller, dry_run, cmdline);
    if (tune->parsed()) return cmd_tune(file, out, channels_out, budget, train, jobs, controllers, validate, cmdline);
    if (bench->parsed()) return cmd_bench(file, scenario, controller, runs);
    if (veh->parsed()) {
      std::fputs(draw_vehicle(cs::config::Node::load_file(read_config(file).vehicles), seed).c_str(), stdout);
      return cs::exit_code::kOk;
    }
  } catch (const UsageError& e) {
    return app.usage_error(e.what());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "chassis-campaign: %s\n", e.what());
    return cs::exit_code::kFailure;
  }
  return cs::exit_code::kUsage;
}
