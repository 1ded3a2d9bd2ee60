// A campaign (tools/campaign/README.md): randomised vehicles × scenarios ×
// controllers through chassis::lockstep, spread over the cores, with progress
// and ETA; the results in a CSV that `report` turns into statistics and
// figures and `replay` turns back into one run of the whole stack.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "chassis/config/config.hpp"
#include "lockstep.hpp"
#include "metrics.hpp"

namespace chassis::campaign {

struct ScenarioSpec {
  std::string name;                     // "3.1", "disturbance", ...
  std::string experiment;               // lockstep's id: its analysis (and scenario, unless given)
  std::filesystem::path scenario;       // empty: the experiment's own
  std::filesystem::path disturbances;   // a file applied on top of each vehicle's (payload step, ice)
};

struct ControllerSpec {
  std::string name;                // "fuzzy", "fixed-tuned+imu", ...
  std::filesystem::path fuzzy_pid;  // its fuzzy_pid configuration
  bool imu = false;                // with the gyro yaw-rate loop (campaign.yaml's imu_loop)
};

struct ObjectiveTerm {
  std::string scenario;
  std::string metric;
};

struct Config {
  std::filesystem::path file;     // the campaign file itself
  std::filesystem::path deploy;   // the deploy folder runs start from
  std::filesystem::path vehicles; // the ranges
  std::uint64_t tuning_first = 1, tuning_last = 40;
  std::uint64_t campaign_first = 1001, campaign_last = 1200;
  std::vector<ScenarioSpec> scenarios;
  std::vector<ControllerSpec> controllers;  // the imu variants included, after their base
  std::filesystem::path imu_channel;        // the wz channel file of the imu variants
  double imu_timeout_ms = 25.0;
  std::vector<std::pair<std::string, std::string>> comparisons;  // (a, b): is a better than b?
  int tuning_budget = 120;
  std::vector<ObjectiveTerm> objective;
};

// Reads a campaign file (deploy/campaign/campaign.yaml); paths in it are
// relative to it. Throws config::Error.
Config read_config(const std::filesystem::path& file);

// The lockstep Setup of one scenario and controller on the nominal vehicle,
// through the services' own readers.
lockstep::Setup base_setup(const Config& c, const ScenarioSpec& s, const ControllerSpec& k);

// Makes `k` an IMU variant of `cc`: the outer loop's wz channel alone, on the
// gyro (the imu_loop section), the wheel loops untouched.
void add_imu_loop(const Config& c, fuzzy_pid::ControllerConfig& cc);

// One vehicle on one Setup: its YAML applied (vehicle.hpp), the scenario's
// disturbances on top, the plant's noise seeded by the vehicle's seed.
lockstep::Setup vehicle_setup(const lockstep::Setup& base, const std::string& vehicle_yaml, std::uint64_t seed,
                              const std::optional<config::Node>& scenario_disturbances);

struct RunResult {
  std::uint64_t seed = 0;
  std::size_t scenario = 0, controller = 0;
  std::vector<Metric> metrics;
  std::string error;  // the run threw: what it said
};

// A pool of `jobs` threads over every (seed, scenario, controller), calling
// `progress(done, total)` from the calling thread about twice a second.
struct Plan {
  std::vector<std::uint64_t> seeds;
  std::vector<std::size_t> scenarios;    // indices into Config::scenarios
  std::vector<std::size_t> controllers;  // indices into Config::controllers
};
std::vector<RunResult> run_plan(const Config& c, const Plan& plan, int jobs,
                                const std::function<void(std::size_t, std::size_t)>& progress,
                                const std::map<std::string, fuzzy_pid::ControllerConfig>& overrides = {});

// A progress bar with rate and ETA on stderr: redrawn in place on a
// terminal, a line every 5 % otherwise.
class ProgressBar {
 public:
  explicit ProgressBar(std::string label);
  void operator()(std::size_t done, std::size_t total);
  void finish(std::size_t total);

 private:
  std::string label_;
  std::int64_t start_ns_;
  bool tty_;
  int last_pct_ = -1;
};

// results.csv: seed,scenario,controller,metric,value (one row per metric).
void write_results(const std::filesystem::path& file, const Config& c, const std::vector<RunResult>& results);
struct ResultRow {
  std::uint64_t seed;
  std::string scenario, controller, metric;
  double value;
};
std::vector<ResultRow> read_results(const std::filesystem::path& file);

}  // namespace chassis::campaign
