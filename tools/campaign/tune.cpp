#include "tune.hpp"

#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "stats.hpp"

namespace chassis::campaign {

std::vector<Parameter> parameters_of(const control::ChannelConfig& w, bool fuzzy) {
  // Base gains inside the channel's gain limits (a base gain outside them is
  // refused), Ki and Kd kept off zero only where the limits allow it.
  std::vector<Parameter> p{
      {"kp", std::max(w.kp_range.min, 0.05), w.kp_range.max, w.base.kp},
      {"ki", std::max(w.ki_range.min, 0.1), w.ki_range.max, w.base.ki},
      {"kd", w.kd_range.min, w.kd_range.max, w.base.kd},
  };
  if (fuzzy) {
    const auto& f = w.fuzzy;
    // The scaling: a factor 4 either side of the shipped value; the output
    // factors stay above zero (at zero the tuner would be off, which is the
    // fixed controller's part of the comparison).
    auto around = [](const char* name, double v) { return Parameter{name, v / 4.0, v * 4.0, v}; };
    p.push_back(around("ke", f.ke));
    p.push_back(around("kec", f.kec));
    p.push_back(around("kup", f.kup));
    p.push_back(around("kui", f.kui));
    p.push_back(around("kud", f.kud));
  }
  for (auto& q : p) q.start = std::clamp(q.start, q.lo, q.hi);
  return p;
}

void apply_parameters(fuzzy_pid::ControllerConfig& cc, const std::vector<Parameter>& p, const std::vector<double>& x) {
  for (auto& w : cc.wheel) {
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double v = x[i];
      const auto& n = p[i].name;
      if (n == "kp") w.base.kp = v;
      if (n == "ki") w.base.ki = v;
      if (n == "kd") w.base.kd = v;
      if (n == "ke") w.fuzzy.ke = v;
      if (n == "kec") w.fuzzy.kec = v;
      if (n == "kup") w.fuzzy.kup = v;
      if (n == "kui") w.fuzzy.kui = v;
      if (n == "kud") w.fuzzy.kud = v;
    }
    control::validate(w);
  }
}

namespace {

Plan plan_for(const Config& c, const Objective& o, std::size_t k) {
  (void)c;
  return {o.seeds, o.scenarios, {k}};
}

// The per-term means of metric / reference over the vehicles.
std::vector<double> term_means(const Config& c, const Objective& o, const std::vector<RunResult>& results) {
  std::vector<double> sum(o.terms.size(), 0.0);
  std::vector<double> count(o.terms.size(), 0.0);
  for (const auto& r : results) {
    for (std::size_t t = 0; t < o.terms.size(); ++t) {
      if (c.scenarios[r.scenario].name != o.terms[t].scenario) continue;
      double v = std::nan("");
      for (const auto& m : r.metrics) {
        if (m.name == o.terms[t].metric) v = m.value;
      }
      sum[t] += std::isfinite(v) ? v / o.reference[t] : 10.0;
      count[t] += 1.0;
    }
  }
  for (std::size_t t = 0; t < sum.size(); ++t) sum[t] = count[t] > 0 ? sum[t] / count[t] : 10.0;
  return sum;
}

}  // namespace

Objective make_objective(const Config& c, const std::vector<std::uint64_t>& seeds, std::size_t fixed_controller,
                         int jobs) {
  Objective o;
  o.terms = c.objective;
  o.seeds = seeds;
  for (const auto& t : o.terms) {
    for (std::size_t s = 0; s < c.scenarios.size(); ++s) {
      if (c.scenarios[s].name == t.scenario && std::find(o.scenarios.begin(), o.scenarios.end(), s) == o.scenarios.end()) {
        o.scenarios.push_back(s);
      }
    }
  }
  const auto results = run_plan(c, plan_for(c, o, fixed_controller), jobs, {});
  for (const auto& t : o.terms) {
    std::vector<double> v;
    for (const auto& r : results) {
      if (c.scenarios[r.scenario].name != t.scenario) continue;
      for (const auto& m : r.metrics) {
        if (m.name == t.metric) v.push_back(m.value);
      }
    }
    const double ref = median_ci(v).median;
    if (!(ref > 0)) throw std::runtime_error("objective term " + t.scenario + "/" + t.metric + ": no positive reference");
    o.reference.push_back(ref);
  }
  return o;
}

double evaluate(const Config& c, const Objective& o, std::size_t k, const fuzzy_pid::ControllerConfig& cc, int jobs,
                std::vector<double>* means) {
  const std::map<std::string, fuzzy_pid::ControllerConfig> overrides{{c.controllers[k].name, cc}};
  const auto results = run_plan(c, plan_for(c, o, k), jobs, {}, overrides);
  const auto m = term_means(c, o, results);
  if (means != nullptr) *means = m;
  double j = 0.0;
  for (double v : m) j += v;
  return j;
}

TuneResult tune(const Config& c, const Objective& o, std::size_t k, int budget, int jobs,
                const std::function<void(int, double, double)>& progress) {
  TuneResult r;
  const auto base = base_setup(c, c.scenarios.at(o.scenarios.front()), c.controllers.at(k));
  const bool fuzzy = base.controller.tuning ? *base.controller.tuning == control::TuningMode::Fuzzy
                                            : base.controller.wheel[0].mode == control::TuningMode::Fuzzy;
  r.parameters = parameters_of(base.controller.wheel[0], fuzzy);
  const std::size_t n = r.parameters.size();
  auto to_x = [&](const std::vector<double>& u) {
    std::vector<double> x(n);
    for (std::size_t i = 0; i < n; ++i) x[i] = r.parameters[i].lo + u[i] * (r.parameters[i].hi - r.parameters[i].lo);
    return x;
  };
  double best = std::numeric_limits<double>::infinity();
  auto f = [&](const std::vector<double>& u) {
    const auto x = to_x(u);
    auto cc = base.controller;
    double j = 1e6;
    try {
      apply_parameters(cc, r.parameters, x);
      j = evaluate(c, o, k, cc, jobs);
    } catch (const std::invalid_argument&) {
      // An invalid channel (cannot happen inside the bounds; kept finite for the optimiser).
    }
    r.history.emplace_back(x, j);
    if (j < best) {
      best = j;
      r.best = x;
      r.best_objective = j;
    }
    if (r.history.size() == 1) r.start_objective = j;
    ++r.evaluations;
    if (progress) progress(r.evaluations, j, best);
    return j;
  };
  std::vector<double> u(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = r.parameters[i];
    u[i] = p.hi > p.lo ? (p.start - p.lo) / (p.hi - p.lo) : 0.0;
  }
  nlopt::opt opt(nlopt::LN_BOBYQA, static_cast<unsigned>(n));
  opt.set_lower_bounds(std::vector<double>(n, 0.0));
  opt.set_upper_bounds(std::vector<double>(n, 1.0));
  opt.set_maxeval(budget);
  opt.set_xtol_rel(1e-6);
  opt.set_initial_step(std::vector<double>(n, 0.1));
  using Fn = decltype(f);
  opt.set_min_objective(
      [](const std::vector<double>& x, std::vector<double>&, void* data) { return (*static_cast<Fn*>(data))(x); }, &f);
  double fmin = 0.0;
  try {
    opt.optimize(u, fmin);
  } catch (const nlopt::roundoff_limited&) {
    // BOBYQA stopped on rounding: the best point so far stands.
  }
  return r;
}

}  // namespace chassis::campaign
