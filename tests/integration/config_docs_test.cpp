// Every number of the shipped configuration has a range, and the READMEs'
// parameter tables state the range the reader enforces (issue #11 item 7).
//
// What each reader asks of each key is recorded by chassis::config
// (Node::rules, CHASSIS_CONFIG_RULES): every service of every shipped
// deployment is started with its shipped configuration, as the launcher
// would start it (and every other shipped service configuration by the
// service its name says), and writes its rules when it exits (the files its
// configuration names — vehicle, channels, drive list, profiles, paths, rule
// base — included); the scenario files, the channel files, the
// deployments themselves and the campaign's files (by chassis-campaign's
// own readers, tools/campaign) are read here, in process. Then:
//   - every YAML file under deploy/ was read by some reader;
//   - no service refused its shipped configuration;
//   - every number was read with a two-sided range (`in [lo, hi]`);
//   - each such key has a row in the README that documents its file (the
//     most specific row whose key pattern matches), and that row states the
//     range as the error message would ("[10, 2000]").
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "chassis/config/config.hpp"
#include "chassis/control/config.hpp"
#include "campaign.hpp"
#include "chassis/testing/process.hpp"
#include "deployment.hpp"
#include "scenario.hpp"
#include "vehicle.hpp"

namespace chassis {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

const fs::path kSource = testing::source_path("");

// file (relative to the source tree) -> its rules
using Rules = std::map<std::string, std::set<std::pair<std::string, std::string>>>;

std::string relative(const std::string& file) {
  std::error_code ec;
  const fs::path p = fs::weakly_canonical(file, ec);
  return (ec ? fs::path(file) : p).lexically_relative(fs::weakly_canonical(kSource)).string();
}

void add(Rules& into, const std::string& file, const std::string& path, const std::string& expected) {
  into[relative(file)].insert({path, expected});
}

std::vector<fs::path> shipped(const std::string& folder, bool recursive) {
  std::vector<fs::path> out;
  auto take = [&](const fs::directory_entry& e) {
    if (e.is_regular_file() && e.path().extension() == ".yaml") out.push_back(e.path());
  };
  if (recursive) {
    for (const auto& e : fs::recursive_directory_iterator(kSource / folder)) take(e);
  } else {
    for (const auto& e : fs::directory_iterator(kSource / folder)) take(e);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// ---- collecting ----------------------------------------------------------

struct Refusal {
  std::string what;
};

// A recorder writes where its configuration says (next to the shipped
// files): here, into the test's folder instead.
void keep_recordings_out_of_the_tree(std::vector<std::string>& argv, const testing::TempDir& tmp) {
  if (std::find(argv.begin(), argv.end(), "record") != argv.end()) argv.insert(argv.end(), {"--output", tmp.path()});
}

// Starts every distinct service of every shipped deployment with
// CHASSIS_CONFIG_RULES; each writes its rules as it exits.
void collect_from_services(Rules& rules, std::vector<Refusal>& refused) {
  const auto isolation = testing::isolate_dds();
  testing::TempDir tmp;
  std::set<std::vector<std::string>> seen;
  struct Run {
    std::string label;
    std::string rules_file;
    std::unique_ptr<testing::Process> process;
  };
  std::vector<Run> runs;
  for (const auto& file : shipped("deploy", false)) {
    const auto d = launcher::load_deployment(file, testing::bin(""));
    for (const auto& h : d.hosts) {
      for (const auto* s : d.services_on(h.name)) {
        auto argv = launcher::command_line(*s);
        if (!seen.insert(argv).second) continue;
        keep_recordings_out_of_the_tree(argv, tmp);
        auto env = isolation.env();
        for (const auto& [k, v] : s->env) env[k] = v;
        Run r;
        r.label = file.filename().string() + ": " + s->name;
        r.rules_file = tmp.path() + "/rules_" + std::to_string(runs.size()) + ".txt";
        env["CHASSIS_CONFIG_RULES"] = r.rules_file;
        r.process = std::make_unique<testing::Process>(argv, env);
        runs.push_back(std::move(r));
      }
    }
  }
  // Shipped service configurations no deployment names (the experiments' and
  // the hardware's): started by the service their name says.
  const std::vector<std::pair<std::string, std::vector<std::string>>> by_name = {
      {"planner", {"planner"}},         {"teleop", {"teleop"}},          {"fuzzy_pid", {"fuzzy_pid"}},
      {"distributor", {"distributor"}}, {"can_gateway", {"can_gateway"}}, {"recorder", {"logger", "record"}},
      {"replay_operator", {"logger", "replay"}}, {"bridge", {"bridge"}}, {"ros_adapter", {"ros_adapter"}}};
  std::set<std::string> started;
  for (const auto& argv : seen) {
    for (std::size_t i = 0; i + 1 < argv.size(); ++i) {
      if (argv[i] == "--config") started.insert(fs::weakly_canonical(argv[i + 1]).string());
    }
  }
  for (const auto& f : shipped("deploy/config", false)) {
    if (started.contains(fs::weakly_canonical(f).string())) continue;
    const auto stem = f.stem().string();
    const auto it = std::find_if(by_name.begin(), by_name.end(), [&](const auto& e) { return stem.starts_with(e.first); });
    ASSERT_NE(it, by_name.end()) << f << ": which service reads it? (add it to by_name)";
    std::vector<std::string> argv{testing::bin(it->second.front())};
    argv.insert(argv.end(), it->second.begin() + 1, it->second.end());
    argv.insert(argv.end(), {"--config", f.string()});
    keep_recordings_out_of_the_tree(argv, tmp);
    auto env = isolation.env();
    Run r;
    r.label = f.filename().string() + ": " + it->second.front();
    r.rules_file = tmp.path() + "/rules_" + std::to_string(runs.size()) + ".txt";
    env["CHASSIS_CONFIG_RULES"] = r.rules_file;
    r.process = std::make_unique<testing::Process>(argv, env);
    runs.push_back(std::move(r));
  }
  ASSERT_GE(runs.size(), 8u) << "the shipped deployments name fewer services than expected";
  // A service's configuration is read before it says "ready"; one that
  // cannot run here (no CAN bus, no terminal) exits on its own once it has
  // read it. All run at once; each is stopped once it is past that point.
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  std::vector<bool> done(runs.size(), false);
  for (std::size_t left = runs.size(); left > 0 && std::chrono::steady_clock::now() < deadline;) {
    for (std::size_t i = 0; i < runs.size(); ++i) {
      if (done[i]) continue;
      auto& p = *runs[i].process;
      if (p.wait_for_output("ready", 0ms) || p.wait(0ms) != -1) done[i] = true, --left;
    }
    std::this_thread::sleep_for(50ms);
  }
  for (auto& r : runs) {
    const int status = r.process->stop(5s);
    if (status == 78) refused.push_back({r.label + ": " + r.process->output()});
    std::ifstream in(r.rules_file);
    ASSERT_TRUE(in) << r.label << " wrote no rules (status " << status << ")\n" << r.process->output();
    for (std::string line; std::getline(in, line);) {
      const auto a = line.find('\t'), b = line.find('\t', a + 1);
      if (a == std::string::npos || b == std::string::npos) continue;
      add(rules, line.substr(0, a), line.substr(a + 1, b - a - 1), line.substr(b + 1));
    }
  }
}

// The scenario files (teleop plays one at a time; the experiments name the
// others) and the deployments, read here.
void collect_in_process(Rules& rules) {
  config::collect_rules(true);
  for (const auto& f : shipped("deploy/scenarios", false)) {
    if (f.filename() == "paths.yaml") continue;  // the planner's, read by the planner
    (void)teleop::Scenario::load(config::Node::load_file(f));
  }
  for (const auto& f : shipped("deploy", false)) (void)launcher::load_deployment(f, testing::bin(""));
  // Channel files: the body-velocity channels are read only when a
  // configuration turns the outer loop on, which none shipped does.
  for (const auto& f : shipped("deploy/control", false)) {
    if (f.stem().string().ends_with("_pid")) (void)control::read_channel_config(config::Node::load_file(f));
  }
  // The campaign's files, by chassis-campaign's own readers (tools/campaign), as a run reads
  // them: the campaign, the ranges its vehicles are drawn from, and one vehicle drawn from
  // them on every scenario and controller with the scenario's disturbances on top.
  {
    const auto c = campaign::read_config(kSource / "deploy/campaign/campaign.yaml");
    const auto vehicle = campaign::draw_vehicle(config::Node::load_file(c.vehicles), c.campaign_first);
    for (const auto& s : c.scenarios) {
      const auto extra = s.disturbances.empty() ? std::nullopt
                                                : std::optional<config::Node>(config::Node::load_file(s.disturbances));
      for (const auto& k : c.controllers) {
        (void)campaign::vehicle_setup(campaign::base_setup(c, s, k), vehicle, c.campaign_first, extra);
      }
    }
  }
  for (const auto& fr : config::collected_rules()) {
    for (const auto& r : fr.rules) add(rules, fr.file, r.path, r.expected);
  }
  config::collect_rules(false);
}

// ---- the READMEs ---------------------------------------------------------

// Which README documents a shipped file's keys; docs/deployment.md also
// documents every service's `dds:` section.
std::vector<std::string> readmes_for(const std::string& file) {
  const std::vector<std::pair<std::regex, std::string>> table = {
      {std::regex(R"(deploy/[^/]+\.yaml)"), "docs/deployment.md"},
      {std::regex(R"(deploy/config/planner.*\.yaml)"), "services/planner/README.md"},
      {std::regex(R"(deploy/config/teleop.*\.yaml)"), "services/teleop/README.md"},
      {std::regex(R"(deploy/config/replay_operator\.yaml)"), "services/logger/README.md"},
      {std::regex(R"(deploy/config/recorder.*\.yaml)"), "services/logger/README.md"},
      {std::regex(R"(deploy/config/distributor.*\.yaml)"), "services/distributor/README.md"},
      {std::regex(R"(deploy/config/fuzzy_pid.*\.yaml)"), "services/fuzzy_pid/README.md"},
      {std::regex(R"(deploy/config/can_gateway.*\.yaml)"), "services/can_gateway/README.md"},
      {std::regex(R"(deploy/config/ros_adapter.*\.yaml)"), "services/ros_adapter/README.md"},
      {std::regex(R"(deploy/config/bridge.*\.yaml)"), "services/bridge/README.md"},
      {std::regex(R"(deploy/sim/.*\.yaml)"), "services/sim/README.md"},
      {std::regex(R"(deploy/scenarios/.*\.yaml)"), "deploy/scenarios/README.md"},
      {std::regex(R"(deploy/vehicles/.*\.yaml)"), "deploy/vehicles/README.md"},
      {std::regex(R"(deploy/drives/.*\.yaml)"), "deploy/drives/README.md"},
      {std::regex(R"(deploy/control/fuzzy_pid_rules\.yaml)"), "libs/fuzzy/README.md"},
      // a channel file, and the tuned ones chassis-campaign tune writes beside it
      {std::regex(R"(deploy/control/.*_pid(_[a-z]+_tuned)?\.yaml)"), "libs/control/README.md"},
      {std::regex(R"(deploy/campaign/(campaign|vehicles)\.yaml)"), "tools/campaign/README.md"},
      // A scenario's disturbances: the plant's `disturbances:` keys.
      {std::regex(R"(deploy/campaign/disturbance-.*\.yaml)"), "libs/plant/README.md"},
  };
  std::vector<std::string> out;
  for (const auto& [re, readme] : table) {
    if (std::regex_match(file, re)) out.push_back(readme);
  }
  if (file.starts_with("deploy/") && std::find(out.begin(), out.end(), "docs/deployment.md") == out.end()) {
    out.push_back("docs/deployment.md");
  }
  return out;
}

// A table row: the key patterns of its first cell, and the row's text.
struct Row {
  std::vector<std::vector<std::string>> keys;  // components; "<...>", "*" match any one
  std::string text;
  std::string where;
};

std::vector<std::string> components(const std::string& key) {
  std::vector<std::string> out;
  std::string part;
  for (std::size_t i = 0; i <= key.size(); ++i) {
    if (i == key.size() || key[i] == '.') {
      // a[i], a[] and a[0] are one component, written a[]
      const auto bracket = part.find('[');
      if (bracket != std::string::npos) part = part.substr(0, bracket) + "[]";
      if (!part.empty()) out.push_back(part);
      part.clear();
    } else {
      part += key[i];
    }
  }
  return out;
}

// `a.b`, `.c`, `d` (after a full key: replaces its last part), `x.<n>.y`.
std::vector<std::vector<std::string>> keys_of(const std::string& cell) {
  std::vector<std::vector<std::string>> out;
  static const std::regex tick("`([^`]+)`");
  std::vector<std::string> last;
  for (auto it = std::sregex_iterator(cell.begin(), cell.end(), tick); it != std::sregex_iterator(); ++it) {
    std::string k = (*it)[1];
    if (k.find(' ') != std::string::npos || k.find(':') != std::string::npos) continue;  // an example, not a key
    std::vector<std::string> c;
    if (k.starts_with(".") && !last.empty()) {
      c = last;
      c.pop_back();
      for (const auto& p : components(k)) c.push_back(p);
    } else if (k.find('.') == std::string::npos && !last.empty() && last.size() > 1) {
      c = last;
      c.back() = components(k).front();
    } else {
      c = components(k);
    }
    if (c.empty()) continue;
    out.push_back(c);
    last = c;
  }
  return out;
}

std::vector<Row> rows_of(const std::string& readme) {
  std::ifstream in(kSource / readme);
  std::vector<Row> rows;
  int n = 0;
  for (std::string line; std::getline(in, line);) {
    ++n;
    if (!line.starts_with("| `")) continue;
    const auto end = line.find(" |", 2);
    if (end == std::string::npos) continue;
    Row r{keys_of(line.substr(2, end - 2)), line, readme + ":" + std::to_string(n)};
    if (!r.keys.empty()) rows.push_back(std::move(r));
  }
  return rows;
}

// How many trailing components of `path` the pattern matches (0: none).
std::size_t match(const std::vector<std::string>& pattern, const std::vector<std::string>& path) {
  if (pattern.size() > path.size()) return 0;
  const std::size_t off = path.size() - pattern.size();
  for (std::size_t i = 0; i < pattern.size(); ++i) {
    const auto& p = pattern[i];
    const bool wild = p == "*" || (p.starts_with("<") && p.ends_with(">")) ||
                      (p.starts_with("<") && p.ends_with(">[]") && path[off + i].ends_with("[]"));
    if (!wild && p != path[off + i]) return 0;
  }
  return pattern.size();
}

// The most specific row documenting `path`; a sequence's elements
// (points_m[]) are documented by the sequence's row (points_m).
const Row* documenting(const std::vector<Row>& rows, const std::string& path) {
  const auto c = components(path);
  auto plain = c;
  if (!plain.empty() && plain.back().ends_with("[]")) plain.back().resize(plain.back().size() - 2);
  const Row* best = nullptr;
  std::size_t best_n = 0;
  for (const auto& r : rows) {
    for (const auto& k : r.keys) {
      const auto n = std::max(match(k, c), match(k, plain));
      if (n > best_n) best = &r, best_n = n;
    }
  }
  return best;
}

bool is_number(const std::string& expected) {
  return expected.starts_with("a number") || expected.starts_with("an integer");
}

std::string range_of(const std::string& expected) {
  static const std::regex re(R"([\[(][^\[\]()]*\])");
  std::smatch m;
  return std::regex_search(expected, m, re) ? m.str() : "";
}

TEST(ConfigDocs, EveryShippedNumberHasARangeAndItsReadmeStatesIt) {
  Rules rules;
  std::vector<Refusal> refused;
  collect_from_services(rules, refused);
  collect_in_process(rules);
  for (const auto& r : refused) ADD_FAILURE() << "a service refused its shipped configuration: " << r.what;

  for (const auto& f : shipped("deploy", true)) {
    const auto rel = f.lexically_relative(kSource).string();
    EXPECT_TRUE(rules.contains(rel)) << rel << " is read by no reader this test runs";
  }

  std::size_t checked = 0;
  for (const auto& [file, set] : rules) {
    if (!file.starts_with("deploy/")) continue;
    std::vector<Row> rows;
    for (const auto& readme : readmes_for(file)) {
      auto r = rows_of(readme);
      rows.insert(rows.end(), r.begin(), r.end());
    }
    ASSERT_FALSE(rows.empty()) << file << ": no README with a parameter table documents it";
    for (const auto& [path, expected] : set) {
      if (!is_number(expected)) continue;
      const std::string range = range_of(expected);
      EXPECT_FALSE(range.empty()) << file << ": " << path << " is read as '" << expected
                                  << "': a number needs a range (config::in_range)";
      if (range.empty()) continue;
      const Row* row = documenting(rows, path);
      if (row == nullptr) {
        ADD_FAILURE() << file << ": " << path << " (" << expected << ") has no row in " << readmes_for(file).front();
        continue;
      }
      EXPECT_NE(row->text.find(range), std::string::npos)
          << file << ": " << path << " is read as '" << expected << "', but " << row->where << " does not say "
          << range << ":\n  " << row->text;
      ++checked;
    }
  }
  EXPECT_GE(checked, 150u);
  RecordProperty("ranged_keys", static_cast<int>(checked));
}

}  // namespace
}  // namespace chassis
