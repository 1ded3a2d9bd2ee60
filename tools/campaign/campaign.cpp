#include "campaign.hpp"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "chassis/control/config.hpp"
#include "chassis/core/clock.hpp"
#include "vehicle.hpp"

namespace chassis::campaign {
namespace fs = std::filesystem;
using config::Node;

namespace {

fs::path relative_to(const fs::path& file, const std::string& p) {
  return fs::path(p).is_absolute() ? fs::path(p) : file.parent_path() / p;
}

std::string duration(double s) {
  char b[32];
  if (s >= 3600) {
    std::snprintf(b, sizeof b, "%dh%02dm", static_cast<int>(s / 3600), static_cast<int>(std::fmod(s, 3600) / 60));
  } else if (s >= 60) {
    std::snprintf(b, sizeof b, "%dm%02ds", static_cast<int>(s / 60), static_cast<int>(std::fmod(s, 60)));
  } else {
    std::snprintf(b, sizeof b, "%.0fs", s);
  }
  return b;
}

}  // namespace

Config read_config(const fs::path& file) {
  const auto root = Node::load_file(file);
  Config c;
  c.file = fs::absolute(file);
  c.deploy = fs::weakly_canonical(relative_to(c.file, root.get<std::string>("deploy")));
  c.vehicles = relative_to(c.file, root.get<std::string>("vehicles"));
  const auto seeds = root.at("seeds");
  const auto seed_range = config::in_range<std::uint64_t>(0, 1'000'000'000);
  const auto tuning = seeds.get<std::array<std::uint64_t, 2>>("tuning", seed_range);
  const auto campaign = seeds.get<std::array<std::uint64_t, 2>>("campaign", seed_range);
  if (tuning[0] > tuning[1]) seeds.at("tuning").fail("expected [first, last]");
  if (campaign[0] > campaign[1]) seeds.at("campaign").fail("expected [first, last]");
  if (!(tuning[1] < campaign[0] || campaign[1] < tuning[0])) {
    seeds.fail("the tuning and campaign seeds overlap: the campaign must judge on vehicles the tuning never saw");
  }
  c.tuning_first = tuning[0];
  c.tuning_last = tuning[1];
  c.campaign_first = campaign[0];
  c.campaign_last = campaign[1];
  for (const auto& s : root.at("scenarios").items()) {
    ScenarioSpec spec;
    spec.name = s.get<std::string>("name");
    spec.experiment = s.get<std::string>("experiment");
    if (!lockstep::find_experiment(spec.experiment)) s.at("experiment").fail("no experiment " + spec.experiment);
    if (auto f = s.find<std::string>("scenario")) spec.scenario = relative_to(c.file, *f);
    if (auto f = s.find<std::string>("disturbances")) spec.disturbances = relative_to(c.file, *f);
    for (const auto& other : c.scenarios) {
      if (other.name == spec.name) s.at("name").fail("scenario " + spec.name + " is listed twice");
    }
    c.scenarios.push_back(std::move(spec));
  }
  const auto imu = root.at("imu_loop");
  c.imu_channel = relative_to(c.file, imu.get<std::string>("channel"));
  c.imu_timeout_ms = imu.get_or<double>("timeout_ms", 25.0, config::in_range(1.0, 1000.0));
  const bool variants = imu.get_or<bool>("variants", true);
  for (const auto& k : root.at("controllers").items()) {
    ControllerSpec spec;
    spec.name = k.get<std::string>("name");
    if (spec.name.find('+') != std::string::npos) k.at("name").fail("'+' is kept for the +imu variants");
    spec.fuzzy_pid = relative_to(c.file, k.get<std::string>("fuzzy_pid"));
    c.controllers.push_back(spec);
    if (variants) {
      spec.name += "+imu";
      spec.imu = true;
      c.controllers.push_back(spec);
    }
  }
  auto known = [&](const std::string& name) {
    for (const auto& k : c.controllers) {
      if (k.name == name) return true;
    }
    return false;
  };
  if (auto cmp = root.child("comparisons")) {
    for (const auto& pair : cmp->items()) {
      const auto ab = pair.as<std::array<std::string, 2>>();
      for (const auto& name : ab) {
        if (!known(name)) pair.fail("no controller " + name);
      }
      c.comparisons.emplace_back(ab[0], ab[1]);
    }
  }
  const auto t = root.at("tuning");
  c.tuning_budget = t.get<int>("budget", config::in_range(1, 100000));
  for (const auto& term : t.at("objective").items()) {
    ObjectiveTerm o{term.get<std::string>("scenario"), term.get<std::string>("metric")};
    const ScenarioSpec* s = nullptr;
    for (const auto& sc : c.scenarios) {
      if (sc.name == o.scenario) s = &sc;
    }
    if (s == nullptr) term.at("scenario").fail("no scenario " + o.scenario + " in this campaign");
    const auto names = metric_names(lockstep::find_experiment(s->experiment)->kind);
    if (std::find(names.begin(), names.end(), o.metric) == names.end()) {
      term.at("metric").fail("scenario " + o.scenario + " has no metric " + o.metric);
    }
    c.objective.push_back(o);
  }
  root.check_all_used();
  return c;
}

void add_imu_loop(const Config& c, fuzzy_pid::ControllerConfig& cc) {
  cc.outer_loop = true;
  cc.body_channels = {false, false, true};
  cc.body[2] = control::read_channel_config(Node::load_file(c.imu_channel));
  cc.yaw_rate = fuzzy_pid::YawRateConfig{};
  cc.yaw_rate.source = fuzzy_pid::YawRateSource::Imu;
  cc.yaw_rate.imu_timeout_ns = static_cast<std::int64_t>(c.imu_timeout_ms * 1e6);
}

lockstep::Setup base_setup(const Config& c, const ScenarioSpec& s, const ControllerSpec& k) {
  lockstep::Files f;
  f.deploy = c.deploy;
  f.experiment = s.experiment;
  f.scenario = s.scenario;
  f.fuzzy_pid = k.fuzzy_pid;
  auto setup = lockstep::load(f);
  if (k.imu) add_imu_loop(c, setup.controller);
  setup.tuning = k.name;
  return setup;
}

lockstep::Setup vehicle_setup(const lockstep::Setup& base, const std::string& vehicle_yaml, std::uint64_t seed,
                              const std::optional<Node>& scenario_disturbances) {
  lockstep::Setup s = base;
  s.sim.plant.seed = seed;
  apply_vehicle(vehicle_yaml, "vehicle " + std::to_string(seed), s.sim.plant, s.sim.timing);
  if (scenario_disturbances) apply_disturbances(*scenario_disturbances, s.sim.plant);
  return s;
}

std::vector<RunResult> run_plan(const Config& c, const Plan& plan, int jobs,
                                const std::function<void(std::size_t, std::size_t)>& progress,
                                const std::map<std::string, fuzzy_pid::ControllerConfig>& overrides) {
  // Everything read from files once, before the threads start.
  const auto ranges = Node::load_file(c.vehicles);
  std::map<std::uint64_t, std::string> vehicles;
  for (auto seed : plan.seeds) vehicles[seed] = draw_vehicle(ranges, seed);
  std::map<std::pair<std::size_t, std::size_t>, lockstep::Setup> bases;
  std::map<std::size_t, std::optional<Node>> extra;
  for (auto si : plan.scenarios) {
    const auto& s = c.scenarios.at(si);
    extra[si] = s.disturbances.empty() ? std::nullopt : std::optional<Node>(Node::load_file(s.disturbances));
    for (auto ki : plan.controllers) {
      auto setup = base_setup(c, s, c.controllers.at(ki));
      if (auto o = overrides.find(c.controllers.at(ki).name); o != overrides.end()) {
        setup.controller = o->second;
        if (c.controllers.at(ki).imu) add_imu_loop(c, setup.controller);
      }
      bases.emplace(std::pair{si, ki}, std::move(setup));
    }
  }
  struct Job {
    std::uint64_t seed;
    std::size_t scenario, controller;
  };
  std::vector<Job> list;
  for (auto seed : plan.seeds) {
    for (auto si : plan.scenarios) {
      for (auto ki : plan.controllers) list.push_back({seed, si, ki});
    }
  }
  std::vector<RunResult> results(list.size());
  std::atomic<std::size_t> next{0}, done{0};
  auto worker = [&] {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= list.size()) return;
      const Job& j = list[i];
      RunResult& r = results[i];
      r.seed = j.seed;
      r.scenario = j.scenario;
      r.controller = j.controller;
      const auto kind = lockstep::find_experiment(c.scenarios[j.scenario].experiment)->kind;
      try {
        const auto setup = vehicle_setup(bases.at({j.scenario, j.controller}), vehicles.at(j.seed), j.seed, extra.at(j.scenario));
        r.metrics = metrics_of(lockstep::run(setup), kind);
      } catch (const std::exception& e) {
        r.error = e.what();
        for (const auto& name : metric_names(kind)) r.metrics.push_back({name, std::nan("")});
      }
      done.fetch_add(1);
    }
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < std::max(1, jobs); ++t) threads.emplace_back(worker);
  while (done.load() < list.size()) {
    if (progress) progress(done.load(), list.size());
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  for (auto& t : threads) t.join();
  if (progress) progress(list.size(), list.size());
  return results;
}

ProgressBar::ProgressBar(std::string label)
    : label_(std::move(label)), start_ns_(clock::monotonic_ns()), tty_(isatty(STDERR_FILENO) != 0) {}

void ProgressBar::operator()(std::size_t done, std::size_t total) {
  if (total == 0) return;
  const double elapsed = static_cast<double>(clock::monotonic_ns() - start_ns_) * 1e-9;
  const double rate = elapsed > 0 ? static_cast<double>(done) / elapsed : 0.0;
  const double eta = rate > 0 ? static_cast<double>(total - done) / rate : 0.0;
  const int pct = static_cast<int>(100.0 * static_cast<double>(done) / static_cast<double>(total));
  if (!tty_ && pct / 5 == last_pct_ / 5 && done != total) return;
  last_pct_ = pct;
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(kWidth * static_cast<double>(done) / static_cast<double>(total));
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(kWidth, '.');
  std::fprintf(stderr, "%s%s [%s] %zu/%zu runs %3d%%  %.1f runs/s  elapsed %s  ETA %s%s", tty_ ? "\r" : "",
               label_.c_str(), bar.c_str(), done, total, pct, rate, duration(elapsed).c_str(),
               done == total ? "0s" : duration(eta).c_str(), tty_ ? "  " : "\n");
  std::fflush(stderr);
}

void ProgressBar::finish(std::size_t total) {
  (*this)(total, total);
  if (tty_) std::fputc('\n', stderr);
}

void write_results(const fs::path& file, const Config& c, const std::vector<RunResult>& results) {
  std::ofstream out(file);
  out.precision(10);
  out << "seed,scenario,controller,metric,value\n";
  for (const auto& r : results) {
    for (const auto& m : r.metrics) {
      out << r.seed << ',' << c.scenarios[r.scenario].name << ',' << c.controllers[r.controller].name << ',' << m.name
          << ',';
      if (std::isnan(m.value)) {
        out << "nan";
      } else {
        out << m.value;
      }
      out << '\n';
    }
  }
  if (!out) throw std::runtime_error("cannot write " + file.string());
}

std::vector<ResultRow> read_results(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot read " + file.string());
  std::vector<ResultRow> rows;
  std::string line;
  std::getline(in, line);
  int n = 1;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    std::stringstream s(line);
    ResultRow r{};
    std::string seed, value;
    if (!std::getline(s, seed, ',') || !std::getline(s, r.scenario, ',') || !std::getline(s, r.controller, ',') ||
        !std::getline(s, r.metric, ',') || !std::getline(s, value)) {
      throw std::runtime_error(file.string() + ":" + std::to_string(n) + ": expected seed,scenario,controller,metric,value");
    }
    r.seed = std::stoull(seed);
    r.value = value == "nan" ? std::nan("") : std::stod(value);
    rows.push_back(std::move(r));
  }
  return rows;
}

}  // namespace chassis::campaign
