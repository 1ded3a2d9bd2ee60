// One fuzzy inference (2 inputs, 3 outputs, the shipped rule base), direct
// and through the query table, and one fuzzy-PID step. fuzzy_vs_fuzzylite.sh
// runs this beside `fuzzylite benchmark` on the same engine and inputs.
//
//   fuzzy_bench [--engine=FILE] [--inputs=FILE.fld] [benchmark flags...]
//
// --engine defaults to deploy/control/fuzzy_pid_rules.yaml, --inputs to
// 10000 uniform random rows over the input universes (seed 1). Every
// benchmark cycles through the same rows, one inference per iteration.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "chassis/cli/cli.hpp"
#include "chassis/control/config.hpp"
#include "chassis/core/exit_code.hpp"
#include "chassis/control/fuzzy_pid.hpp"
#include "chassis/fuzzy/engine.hpp"
#include "chassis/fuzzy/io.hpp"
#include "chassis/fuzzy/query_table.hpp"

namespace {

namespace fz = chassis::fuzzy;

std::string g_engine = CHASSIS_SOURCE_DIR "/deploy/control/fuzzy_pid_rules.yaml";
std::string g_inputs;
std::vector<double> g_rows;  // flattened pairs

void load_rows(const fz::EngineSpec& spec) {
  if (!g_inputs.empty()) {
    std::ifstream in(g_inputs);
    if (!in) throw std::runtime_error("cannot open " + g_inputs);
    std::string line;
    while (std::getline(in, line)) {
      std::istringstream row(line);
      double x = 0, y = 0;
      if (row >> x >> y) {
        g_rows.push_back(x);
        g_rows.push_back(y);
      }
    }
    if (g_rows.empty()) throw std::runtime_error("no input rows in " + g_inputs);
    return;
  }
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> ux(spec.inputs[0].min, spec.inputs[0].max);
  std::uniform_real_distribution<double> uy(spec.inputs[1].min, spec.inputs[1].max);
  for (int i = 0; i < 10000; ++i) {
    g_rows.push_back(ux(rng));
    g_rows.push_back(uy(rng));
  }
}

fz::EngineSpec spec_with(fz::Defuzzifier d) {
  fz::EngineSpec s = fz::load_file(g_engine);
  for (auto& o : s.outputs) o.defuzzifier = d;
  return s;
}

void direct(benchmark::State& state, fz::Defuzzifier d) {
  fz::Engine e(spec_with(d));
  double out[3];
  std::size_t i = 0;
  for (auto _ : state) {
    e.evaluate(std::span<const double>(&g_rows[i], 2), out);
    benchmark::DoNotOptimize(out);
    i = (i + 2) % g_rows.size();
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_Direct_Centroid(benchmark::State& s) { direct(s, fz::Defuzzifier::Centroid); }
void BM_Direct_SquaredCentroid(benchmark::State& s) { direct(s, fz::Defuzzifier::SquaredCentroid); }

void BM_Table(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const fz::Engine e(spec_with(fz::Defuzzifier::SquaredCentroid));
  const fz::QueryTable t(e, {.nx = n, .ny = n, .probe_subdivision = 1, .random_probes = 0});
  double out[3];
  std::size_t i = 0;
  for (auto _ : state) {
    t.evaluate(g_rows[i], g_rows[i + 1], out);
    benchmark::DoNotOptimize(out);
    i = (i + 2) % g_rows.size();
  }
  state.SetItemsProcessed(state.iterations());
}

// A whole channel step: error, filtered rate, tuner, PID.
void pid_step(benchmark::State& state, bool table) {
  std::ifstream in(CHASSIS_SOURCE_DIR "/deploy/control/wheel_speed_pid.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (table) text.replace(text.find("# query_table"), 13, "query_table");
  chassis::control::FuzzyPid c(chassis::control::read_channel_config(
      chassis::config::Node::parse(text, CHASSIS_SOURCE_DIR "/deploy/control/wheel_speed_pid.yaml")));
  std::size_t i = 0;
  for (auto _ : state) {
    // A new measurement every step from the input rows: |e| spread over
    // its universe, |de/dt| mostly beyond it (clamped), as in a noisy loop.
    benchmark::DoNotOptimize(c.step(3.0, g_rows[i], 0.01));
    i = (i + 2) % g_rows.size();
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_FuzzyPidStep_Direct(benchmark::State& s) { pid_step(s, false); }
void BM_FuzzyPidStep_Table(benchmark::State& s) { pid_step(s, true); }

}  // namespace

BENCHMARK(BM_Direct_Centroid);
BENCHMARK(BM_Direct_SquaredCentroid);
BENCHMARK(BM_Table)->Arg(41)->Arg(101);
BENCHMARK(BM_FuzzyPidStep_Direct);
BENCHMARK(BM_FuzzyPidStep_Table);

int main(int argc, char** argv) {
  namespace exit_code = chassis::exit_code;
  chassis::cli::App app("fuzzy_bench", "fuzzy_bench — fuzzy inference, direct and by table, and a fuzzy-PID step",
                        "Google Benchmark's own flags (--benchmark_filter=..., --benchmark_repetitions=...) are\n"
                        "passed on to it.");
  app.add_option("--engine", g_engine, "the rule base (default deploy/control/fuzzy_pid_rules.yaml)")->type_name("FILE");
  app.add_option("--inputs", g_inputs, "input rows to evaluate (default: random ones)")->type_name("FILE");
  app.allow_extras();
  if (auto code = app.parse_command_line(argc, argv)) return *code;
  std::vector<std::string> rest_args = app.remaining();
  std::vector<char*> rest{argv[0]};
  for (auto& a : rest_args) rest.push_back(a.data());
  try {
    load_rows(fz::load_file(g_engine));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzzy_bench: %s\n", e.what());
    return exit_code::kFailure;
  }
  int n = static_cast<int>(rest.size());
  benchmark::Initialize(&n, rest.data());
  if (benchmark::ReportUnrecognizedArguments(n, rest.data())) return exit_code::kUsage;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return exit_code::kOk;
}
