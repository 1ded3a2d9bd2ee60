#include "campaign_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "stats.hpp"

namespace chassis::campaign {
namespace fs = std::filesystem;
namespace {

std::string fmt(double v) {
  if (std::isnan(v)) return "–";
  char b[32];
  const double a = std::abs(v);
  if (a != 0 && (a < 0.01 || a >= 10000)) {
    std::snprintf(b, sizeof b, "%.3g", v);
  } else if (a < 1) {
    std::snprintf(b, sizeof b, "%.4f", v);
  } else if (a < 100) {
    std::snprintf(b, sizeof b, "%.3f", v);
  } else {
    std::snprintf(b, sizeof b, "%.1f", v);
  }
  return b;
}

std::string fmt_p(double p) {
  char b[32];
  if (p < 1e-4) {
    std::snprintf(b, sizeof b, "%.1e", p);
  } else {
    std::snprintf(b, sizeof b, "%.4f", p);
  }
  return b;
}

bool have_gnuplot() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

// values[controller][seed index], NaN where missing.
struct Table {
  std::vector<std::uint64_t> seeds;
  std::map<std::string, std::vector<double>> by_controller;
};

std::string safe(const std::string& s) {
  std::string out;
  for (char ch : s) out += (std::isalnum(static_cast<unsigned char>(ch)) != 0) ? ch : '_';
  return out;
}

}  // namespace

fs::path write_campaign_report(const fs::path& dir, const Config& c, const std::vector<ResultRow>& rows,
                               const ReportInfo& info) {
  // (scenario, metric) -> table; metrics in first-seen order.
  std::map<std::pair<std::string, std::string>, Table> tables;
  std::vector<std::pair<std::string, std::string>> order;
  std::set<std::uint64_t> all_seeds;
  for (const auto& r : rows) all_seeds.insert(r.seed);
  const std::vector<std::uint64_t> seeds(all_seeds.begin(), all_seeds.end());
  std::map<std::uint64_t, std::size_t> seed_index;
  for (std::size_t i = 0; i < seeds.size(); ++i) seed_index[seeds[i]] = i;
  // What these results hold, which may be a part of the campaign file
  // (`run --scenarios`, `--controllers`): its scenarios and controllers
  // that have a row.
  std::size_t scenarios = 0;
  for (const auto& s : c.scenarios) {
    if (std::any_of(rows.begin(), rows.end(), [&](const ResultRow& r) { return r.scenario == s.name; })) ++scenarios;
  }
  std::vector<std::string> controllers;
  for (const auto& k : c.controllers) {
    if (std::any_of(rows.begin(), rows.end(), [&](const ResultRow& r) { return r.controller == k.name; })) {
      controllers.push_back(k.name);
    }
  }
  for (const auto& r : rows) {
    const auto key = std::pair{r.scenario, r.metric};
    auto [it, fresh] = tables.try_emplace(key);
    if (fresh) {
      order.push_back(key);
      it->second.seeds = seeds;
    }
    auto& v = it->second.by_controller[r.controller];
    if (v.empty()) v.assign(seeds.size(), std::nan(""));
    v[seed_index[r.seed]] = r.value;
  }
  // Scenarios in the campaign's order.
  std::stable_sort(order.begin(), order.end(), [&](const auto& a, const auto& b) {
    auto pos = [&](const std::string& s) {
      for (std::size_t i = 0; i < c.scenarios.size(); ++i) {
        if (c.scenarios[i].name == s) return i;
      }
      return c.scenarios.size();
    };
    return pos(a.first) < pos(b.first);
  });

  fs::create_directories(dir / "figures");
  const bool plots = have_gnuplot();
  std::ostringstream md;
  md << "# Campaign report\n\n";
  md << "Made by `" << info.command << "`";
  if (info.wall_s > 0) md << " in " << fmt(info.wall_s) << " s";
  md << ". " << info.machine << "\n\n";
  md << seeds.size() << " vehicles (seeds " << (seeds.empty() ? 0 : seeds.front()) << "–"
     << (seeds.empty() ? 0 : seeds.back()) << ", drawn from `" << c.vehicles.filename().string() << "`), "
     << scenarios << " scenarios, " << controllers.size() << " controllers: "
     << rows.size() << " metric values";
  if (info.failed > 0) md << "; " << info.failed << " runs failed (their metrics are missing, not zero)";
  md << ".\n\n";

  // ---- distributions ----
  md << "## Distributions over the vehicles\n\n"
        "Per metric: the median over the vehicles with its 95 % interval (order statistics), the 90th "
        "percentile and the worst vehicle. Lower is better for every metric.\n";
  std::string last_scenario;
  for (const auto& key : order) {
    const auto& [scenario, metric] = key;
    const auto& t = tables[key];
    if (scenario != last_scenario) {
      md << "\n### " << scenario << "\n";
      last_scenario = scenario;
    }
    md << "\n**" << describe_metric(metric) << "**\n\n";
    md << "| controller | n | median [95 % CI] | p90 | worst (seed) |\n|---|---|---|---|---|\n";
    for (const auto& k : controllers) {
      const auto it = t.by_controller.find(k);
      if (it == t.by_controller.end()) continue;
      const auto ci = median_ci(it->second);
      std::vector<double> sorted;
      std::size_t worst = 0;
      for (std::size_t i = 0; i < it->second.size(); ++i) {
        if (std::isnan(it->second[i])) continue;
        sorted.push_back(it->second[i]);
        if (std::isnan(it->second[worst]) || it->second[i] > it->second[worst]) worst = i;
      }
      std::sort(sorted.begin(), sorted.end());
      md << "| " << k << " | " << ci.n << " | " << fmt(ci.median) << " [" << fmt(ci.lo) << ", " << fmt(ci.hi)
         << "] | " << fmt(quantile(sorted, 0.9)) << " | " << fmt(sorted.empty() ? std::nan("") : sorted.back()) << " ("
         << t.seeds[worst] << ") |\n";
    }
    // The box plot.
    const std::string base = safe(scenario) + "-" + safe(metric);
    {
      std::ofstream d(dir / "figures" / (base + ".dat"));
      d << "#";
      for (const auto& k : controllers) d << ' ' << k;
      d << '\n';
      for (std::size_t i = 0; i < t.seeds.size(); ++i) {
        for (const auto& k : controllers) {
          const auto it = t.by_controller.find(k);
          const double v = it == t.by_controller.end() ? std::nan("") : it->second[i];
          d << (std::isnan(v) ? std::string("NaN") : fmt(v)) << ' ';
        }
        d << '\n';
      }
    }
    bool positive = true;
    double lo = INFINITY, hi = 0;
    for (const auto& [k, v] : t.by_controller) {
      for (double x : v) {
        if (std::isnan(x)) continue;
        positive = positive && x > 0;
        lo = std::min(lo, x);
        hi = std::max(hi, x);
      }
    }
    {
      std::ofstream g(dir / "figures" / (base + ".gp"));
      g << "set terminal pngcairo size 1000,560 noenhanced font 'DejaVu Sans,10'\n"
        << "set output '" << (dir / "figures" / (base + ".png")).string() << "'\n"
        << "set title '" << scenario << ": " << describe_metric(metric) << ", " << seeds.size() << " vehicles'\n"
        << "set style fill solid 0.3 border -1\nset style boxplot outliers pointtype 7\nset style data boxplot\n"
        << "set boxwidth 0.5\nset pointsize 0.35\nset grid ytics\nset key off\nset xtics rotate by -25\n";
      if (positive && hi > 20 * lo) g << "set logscale y\n";
      g << "set xtics (";
      for (std::size_t i = 0; i < controllers.size(); ++i) g << (i ? ", " : "") << "'" << controllers[i] << "' " << i + 1;
      g << ")\nset xrange [0.3:" << controllers.size() + 0.7 << "]\n";
      g << "plot for [i=1:" << controllers.size() << "] '" << (dir / "figures" / (base + ".dat")).string()
        << "' using (i):i\n";
    }
    if (plots) {
      const std::string cmd = "gnuplot '" + (dir / "figures" / (base + ".gp")).string() + "' 2>/dev/null";
      if (std::system(cmd.c_str()) == 0) md << "\n![" << scenario << " " << metric << "](figures/" << base << ".png)\n";
    }
  }

  // ---- paired comparisons ----
  if (!c.comparisons.empty()) {
    struct Line {
      std::string a, b, scenario, metric;
      Paired p;
      double median_a, median_b;
    };
    std::vector<Line> lines;
    for (const auto& [a, b] : c.comparisons) {
      for (const auto& key : order) {
        const auto& t = tables[key];
        const auto ia = t.by_controller.find(a), ib = t.by_controller.find(b);
        if (ia == t.by_controller.end() || ib == t.by_controller.end()) continue;
        lines.push_back({a, b, key.first, key.second, paired(ia->second, ib->second), median_ci(ia->second).median,
                         median_ci(ib->second).median});
      }
    }
    std::vector<double> ps;
    for (const auto& l : lines) ps.push_back(l.p.p);
    const auto adjusted = holm(ps);
    md << "\n## Paired differences on the same vehicles\n\n"
          "a − b per vehicle (negative: a is better): the median difference with its 95 % interval, "
          "the share of vehicles on which a did better, Wilcoxon's signed-rank p (two-sided) and the "
          "same after Holm's adjustment over all "
       << lines.size() << " tests of this table. Significant: Holm p < 0.05.\n\n";
    md << "| a − b | scenario | metric | median a | median b | median (a − b) [95 % CI] | a better | p | Holm p |\n"
          "|---|---|---|---|---|---|---|---|---|\n";
    for (std::size_t i = 0; i < lines.size(); ++i) {
      const auto& l = lines[i];
      md << "| " << l.a << " − " << l.b << " | " << l.scenario << " | " << l.metric << " | " << fmt(l.median_a) << " | "
         << fmt(l.median_b) << " | " << fmt(l.p.difference.median) << " [" << fmt(l.p.difference.lo) << ", "
         << fmt(l.p.difference.hi) << "] | " << static_cast<int>(std::lround(100 * l.p.share_a_lower)) << " % | "
         << fmt_p(l.p.p) << " | " << fmt_p(adjusted[i]) << (adjusted[i] < 0.05 ? " *" : "") << " |\n";
    }
  }

  // ---- worst cases ----
  md << "\n## Worst vehicles, and how to replay one\n\n"
        "For each scenario, the three vehicles with the largest value of its first metric, per controller. "
        "`chassis-campaign replay` writes that vehicle's sim.yaml and the controller's fuzzy_pid.yaml and "
        "runs the same scenario through the whole stack with chassis-experiment (real processes, DDS, real "
        "time), to confirm what the lock-step run found.\n\n";
  md << "| scenario | metric | controller | seed | value | replay |\n|---|---|---|---|---|---|\n";
  std::set<std::string> done_scenarios;
  for (const auto& key : order) {
    if (!done_scenarios.insert(key.first).second) continue;  // the scenario's first metric only
    const auto& t = tables[key];
    for (const auto& k : controllers) {
      const auto it = t.by_controller.find(k);
      if (it == t.by_controller.end()) continue;
      std::vector<std::size_t> idx;
      for (std::size_t i = 0; i < it->second.size(); ++i) {
        if (!std::isnan(it->second[i])) idx.push_back(i);
      }
      std::sort(idx.begin(), idx.end(), [&](std::size_t x, std::size_t y) { return it->second[x] > it->second[y]; });
      for (std::size_t n = 0; n < std::min<std::size_t>(3, idx.size()); ++n) {
        const auto seed = t.seeds[idx[n]];
        md << "| " << key.first << " | " << key.second << " | " << k << " | " << seed << " | " << fmt(it->second[idx[n]])
           << " | `chassis-campaign replay " << dir.string() << " --seed " << seed << " --scenario " << key.first
           << " --controller " << k << "` |\n";
      }
    }
  }
  const fs::path report = dir / "report.md";
  std::ofstream(report) << md.str();
  return report;
}

}  // namespace chassis::campaign
