// Fair tuning (docs/campaign.md, "Tuning"): one optimiser, the same budget,
// the same training vehicles and the same objective for the fuzzy channel's
// scaling and base gains as for the fixed PID's gains.
//
// The optimiser is NLopt's BOBYQA (Debian's libnlopt: derivative-free,
// bounded, deterministic — our objective is a deterministic function of the
// parameters, since every lockstep run is), in coordinates normalised to
// [0, 1] per parameter, started from the shipped values.
//
// The objective: the mean over the training vehicles of
//   sum over the terms (scenario, metric) of  metric / reference(term),
// reference = the median of that metric over the training vehicles under the
// shipped fixed PID, measured once before either optimisation and the same
// for both: it only puts the terms on one scale. A run that fails costs 10
// per term.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "campaign.hpp"

namespace chassis::campaign {

struct Parameter {
  std::string name;  // kp ki kd ke kec kup kui kud
  double lo, hi, start;
};

// The tunable parameters of a wheel channel: base gains, and the scaling
// when the channel is fuzzy; bounds within its gain limits.
std::vector<Parameter> parameters_of(const control::ChannelConfig& wheel, bool fuzzy);
// Sets them on every wheel channel of `cc`.
void apply_parameters(fuzzy_pid::ControllerConfig& cc, const std::vector<Parameter>& p, const std::vector<double>& x);

struct Objective {
  std::vector<ObjectiveTerm> terms;
  std::vector<double> reference;
  std::vector<std::uint64_t> seeds;
  std::vector<std::size_t> scenarios;  // the terms' scenarios, once each
};
// The terms' references from the shipped fixed PID on `seeds`.
Objective make_objective(const Config& c, const std::vector<std::uint64_t>& seeds, std::size_t fixed_controller,
                         int jobs);
// J for controller `k` with configuration `cc` (and the per-term means).
double evaluate(const Config& c, const Objective& o, std::size_t k, const fuzzy_pid::ControllerConfig& cc, int jobs,
                std::vector<double>* term_means = nullptr);

struct TuneResult {
  std::vector<Parameter> parameters;
  std::vector<double> best;
  double start_objective = 0, best_objective = 0;
  int evaluations = 0;
  std::vector<std::pair<std::vector<double>, double>> history;
};
TuneResult tune(const Config& c, const Objective& o, std::size_t k, int budget, int jobs,
                const std::function<void(int, double, double)>& progress);

}  // namespace chassis::campaign
