// The stack of deploy/sim.yaml in one process, in simulated time (README.md):
// teleop's scenario, the planner, the distributor, fuzzy_pid's control law
// and the plant, each at its own rate and phase, with the hand-over delay of
// a DDS hop. Deterministic: the same Setup gives the same Run to the last
// digit. chassis-lockstep runs one; chassis-campaign runs thousands.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>

#include "distributor.hpp"
#include "planner.hpp"
#include "chassis/service/vehicle.hpp"
#include "controller.hpp"
#include "report.hpp"
#include "scenario.hpp"
#include "sim_config.hpp"

namespace chassis::lockstep {

// The experiments the tools know: id, the analysis it gets, its scenario file.
struct Experiment {
  std::string id;
  experiment::Kind kind;
  std::string scenario;  // in deploy/scenarios/
};
// nullopt for an unknown id. "3.3" is the 1 m/s line.
std::optional<Experiment> find_experiment(std::string_view id);

// Where a run's configuration is read from; empty paths mean the deploy
// folder's own (config/fuzzy_pid.yaml, sim/sim.yaml, the experiment's
// scenario). Every file goes through its service's own reader.
struct Files {
  std::filesystem::path deploy;
  std::string experiment = "3.2";
  std::filesystem::path scenario;
  std::filesystem::path fuzzy_pid;
  std::filesystem::path sim;
};

// Where in their periods the planner and fuzzy_pid run (against the sim's
// publishing at 0), and the delay of one hand-over.
struct Timing {
  double planner_phase_ms = 7.3;
  double fuzzy_phase_ms = 3.1;
  double hop_ms = 0.3;
};

// Everything a run is built from, as loaded; change fields to vary a run
// (the campaign varies sim.plant and controller).
struct Setup {
  experiment::ExperimentSpec spec;
  std::string scenario_name;  // the file's name, for the report
  std::string paths_file;     // the planner's path file, for the analysis
  teleop::Scenario scenario;
  service::VehicleConfig vehicle;
  planner::PlannerConfig planner;
  std::map<std::string, planner::PathSpec> paths;
  distributor::Limits limits;
  fuzzy_pid::ControllerConfig controller;
  sim::Settings sim;
  Timing timing;
  std::string tuning;  // a label for the report
};

// Throws config::Error (file, line, key) or std::invalid_argument.
Setup load(const Files& files, const Timing& timing = {});

// One run through the whole scenario, analysed with tools/experiment's metrics.
experiment::Run run(const Setup& setup);

}  // namespace chassis::lockstep
