// fuzzy_tool — check, convert and evaluate fuzzy engines from the command line.
//
//   fuzzy_tool check ENGINE                      validate; print variables and rule count
//   fuzzy_tool export-fll ENGINE [--centroid]    FLL on stdout (fuzzylite reads it)
//   fuzzy_tool random-inputs ENGINE N [SEED]     N uniform random input rows (FLD) on stdout
//   fuzzy_tool eval ENGINE [--centroid] [--table NX NY] < rows
//                                                one output row per input row
//   fuzzy_tool table ENGINE NX NY                query-table deviation from direct inference
//
// ENGINE is a .yaml/.yml, .fll or .fis file. --centroid replaces the
// squared-weight centroid (eq. 8) by the standard one, which FLL can express.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "chassis/cli/cli.hpp"
#include "chassis/core/exit_code.hpp"
#include "chassis/core/log.hpp"
#include "chassis/fuzzy/engine.hpp"
#include "chassis/fuzzy/io.hpp"
#include "chassis/fuzzy/query_table.hpp"

namespace fz = chassis::fuzzy;

namespace {

namespace exit_code = chassis::exit_code;

fz::EngineSpec load(const std::string& path, bool centroid) {
  fz::EngineSpec spec = fz::load_file(path);
  if (centroid) {
    for (auto& o : spec.outputs) o.defuzzifier = fz::Defuzzifier::Centroid;
  }
  return spec;
}

struct Args {
  std::string engine;
  bool centroid = false;
  int rows = 0;
  std::optional<std::uint64_t> seed;
  std::vector<int> table;  // eval --table NX NY
  int nx = 0, ny = 0;      // table NX NY
};

int check(const Args& a) {
  const fz::EngineSpec spec = load(a.engine, a.centroid);
  const fz::Engine e(spec);
  std::printf("%s: %zu inputs, %zu outputs, %zu rules\n", spec.name.c_str(), spec.inputs.size(), spec.outputs.size(),
              spec.rules.size());
  for (const auto& v : spec.inputs) std::printf("  input  %-8s [%g, %g] %zu terms\n", v.name.c_str(), v.min, v.max, v.terms.size());
  for (const auto& v : spec.outputs) {
    std::printf("  output %-8s [%g, %g] %zu terms, %s over %d points, default %g\n", v.name.c_str(), v.min, v.max,
                v.terms.size(), std::string(fz::defuzzifier_name(v.defuzzifier)).c_str(), v.resolution,
                v.default_value);
  }
  return exit_code::kOk;
}

int export_fll(const Args& a) {
  std::cout << fz::to_fll(load(a.engine, a.centroid));
  return exit_code::kOk;
}

int random_inputs(const Args& a) {
  const fz::EngineSpec spec = load(a.engine, a.centroid);
  std::mt19937_64 rng(a.seed.value_or(1u));
  for (int r = 0; r < a.rows; ++r) {
    for (std::size_t i = 0; i < spec.inputs.size(); ++i) {
      std::uniform_real_distribution<double> u(spec.inputs[i].min, spec.inputs[i].max);
      std::printf(i == 0 ? "%.17g" : " %.17g", u(rng));
    }
    std::printf("\n");
  }
  return exit_code::kOk;
}

int eval(const Args& a) {
  fz::Engine e(load(a.engine, a.centroid));
  std::optional<fz::QueryTable> qt;
  if (a.table.size() == 2) qt.emplace(e, fz::QueryTableOptions{a.table[0], a.table[1], 1, 0, 1});
  std::vector<double> in(e.input_count()), out(e.output_count());
  std::string line;
  while (std::getline(std::cin, line)) {
    std::istringstream row(line);
    std::size_t k = 0;
    while (k < in.size() && row >> in[k]) ++k;
    if (k == 0) continue;
    if (k != in.size()) throw std::invalid_argument("input row '" + line + "': expected " + std::to_string(in.size()) + " numbers");
    if (qt) {
      qt->evaluate(in[0], in[1], out);
    } else {
      e.evaluate(in, out);
    }
    for (std::size_t o = 0; o < out.size(); ++o) std::printf(o == 0 ? "%.17g" : " %.17g", out[o]);
    std::printf("\n");
  }
  return exit_code::kOk;
}

int table(const Args& a) {
  const fz::Engine e(load(a.engine, a.centroid));
  const fz::QueryTable qt(e, {a.nx, a.ny});
  std::printf("%s\n", qt.accuracy().summary().c_str());
  return exit_code::kOk;
}

}  // namespace

int main(int argc, char** argv) {
  chassis::log::set_component("fuzzy_tool");
  Args a;
  chassis::cli::App app("fuzzy_tool", "fuzzy_tool — check, convert and evaluate fuzzy engines",
                        "ENGINE is a .yaml/.yml, .fll or .fis file. --centroid replaces the squared-weight\n"
                        "centroid (eq. 8) by the standard one, which FLL can express.");
  auto engine = [&](CLI::App* c) {
    c->add_option("engine", a.engine, "the engine file")->type_name("ENGINE")->required();
  };
  auto centroid = [&](CLI::App* c) { c->add_flag("--centroid", a.centroid, "the standard centroid instead of eq. 8"); };
  auto* c_check = app.add_subcommand("check", "validate; print variables and rule count");
  engine(c_check);
  auto* c_fll = app.add_subcommand("export-fll", "FLL on stdout (fuzzylite reads it)");
  engine(c_fll);
  centroid(c_fll);
  auto* c_random = app.add_subcommand("random-inputs", "N uniform random input rows (FLD) on stdout");
  engine(c_random);
  c_random->add_option("rows", a.rows, "how many rows")->type_name("N")->required()->check(chassis::cli::at_least(0));
  c_random->add_option("seed", a.seed, "the random generator's seed (default 1)")->type_name("SEED");
  auto* c_eval = app.add_subcommand("eval", "one output row per input row read from stdin");
  engine(c_eval);
  centroid(c_eval);
  c_eval->add_option("--table", a.table, "evaluate through an NX by NY query table")->type_name("NX NY")->expected(2);
  auto* c_table = app.add_subcommand("table", "query-table deviation from direct inference");
  engine(c_table);
  c_table->add_option("nx", a.nx, "table columns")->type_name("NX")->required();
  c_table->add_option("ny", a.ny, "table rows")->type_name("NY")->required();
  app.require_subcommand(1);
  if (auto code = app.parse_command_line(argc, argv)) return *code;
  try {
    if (c_check->parsed()) return check(a);
    if (c_fll->parsed()) return export_fll(a);
    if (c_random->parsed()) return random_inputs(a);
    if (c_eval->parsed()) return eval(a);
    return table(a);
  } catch (const std::exception& e) {
    chassis::log::error("%s", e.what());
    return exit_code::kFailure;
  }
}
