// The YAML schema of an engine (documented in libs/fuzzy/README.md).
#include <stdexcept>

#include "chassis/fuzzy/io.hpp"
#include "text.hpp"

namespace chassis::fuzzy {

namespace {

using config::Node;
using Shape = MembershipFunction::Shape;

// Universes, shape parameters and defaults: a variable's own numbers, with no
// unit the loader knows (the PID scales them). The range keeps them far inside
// a double's, so that centroids and query tables stay finite (libs/fuzzy/README.md).
constexpr config::InRange<double> kValue{-1e6, 1e6};

constexpr std::pair<std::string_view, Shape> kShapes[] = {
    {"triangle", Shape::Triangle},         {"trapezoid", Shape::Trapezoid},
    {"left_shoulder", Shape::LeftShoulder}, {"right_shoulder", Shape::RightShoulder},
    {"rectangle", Shape::Rectangle},       {"points", Shape::Points},
};

Defuzzifier read_defuzzifier(const Node& node) {
  return node.get_enum<Defuzzifier>("defuzzifier", {{"centroid", Defuzzifier::Centroid},
                                                    {"squared_centroid", Defuzzifier::SquaredCentroid}});
}

// Runs a check that throws std::invalid_argument and re-raises it at `node`.
template <class F>
auto at_node(const Node& node, F&& f) {
  try {
    return f();
  } catch (const std::invalid_argument& e) {
    node.fail(e.what());
  }
}

MembershipFunction read_mf(const Node& node) {
  if (!node.is_map()) node.fail_expected("a mapping {shape: [breakpoints]}, e.g. {triangle: [0, 0.5, 1]}");
  const auto entries = node.entries();
  if (entries.size() != 1) {
    node.fail("expected exactly one shape (triangle, trapezoid, left_shoulder, right_shoulder, rectangle, points), got " +
              std::to_string(entries.size()) + " keys");
  }
  const auto& [key, value] = entries.front();
  Shape shape = Shape::Triangle;
  bool known = false;
  for (const auto& [name, s] : kShapes) {
    if (key == name) {
      shape = s;
      known = true;
    }
  }
  if (!known) {
    value.fail("unknown shape " + text::quoted(key) +
               " (supported: triangle, trapezoid, left_shoulder, right_shoulder, rectangle, points)");
  }
  std::vector<double> p;
  if (shape == Shape::Points) {
    for (const Node& item : value.items()) {
      const auto xy = item.as<std::array<double, 2>>(kValue);
      p.push_back(xy[0]);
      p.push_back(xy[1]);
    }
  } else {
    p = value.as<std::vector<double>>(kValue);
  }
  return at_node(value, [&] { return MembershipFunction::make(shape, p); });
}

template <class Var>
void read_variable(const Node& node, Var& v) {
  const auto range = node.get<std::array<double, 2>>("range", kValue);
  v.min = range[0];
  v.max = range[1];
  const Node terms = node.at("terms");
  if (!terms.is_map()) terms.fail_expected("a mapping of term names to shapes");
  for (const auto& [name, t] : terms.entries()) v.terms.push_back({name, read_mf(t)});
}

std::vector<Rule> read_table(const Node& node, const EngineSpec& spec) {
  RuleTable table;
  table.row_input = node.get<std::string>("rows");
  table.column_input = node.get<std::string>("columns");
  table.weight = node.get_or<double>("weight", 1.0, config::satisfies("in (0, 1]", [](double w) { return w > 0 && w <= 1; }));
  const auto find_input = [&](const std::string& name, const char* key) -> const InputVariable& {
    for (const auto& in : spec.inputs) {
      if (in.name == name) return in;
    }
    node.at(key).fail("no input named " + text::quoted(name));
  };
  const InputVariable& rows = find_input(table.row_input, "rows");
  const InputVariable& cols = find_input(table.column_input, "columns");
  for (const auto& t : rows.terms) table.row_terms.push_back(t.name);
  for (const auto& t : cols.terms) table.column_terms.push_back(t.name);

  std::string col_names;
  for (const auto& c : table.column_terms) col_names += (col_names.empty() ? "" : ", ") + c;
  const Node outputs = node.at("outputs");
  if (!outputs.is_map()) outputs.fail_expected("a mapping of output names to tables");
  for (const auto& [out_name, grid] : outputs.entries()) {
    const OutputVariable* out = nullptr;
    for (const auto& o : spec.outputs) {
      if (o.name == out_name) out = &o;
    }
    if (!out) grid.fail("no output named " + text::quoted(out_name));
    if (!grid.is_map()) grid.fail_expected("a mapping from each term of '" + rows.name + "' to a row of cells");
    RuleTable::OutputCells cells{out_name, {}};
    for (const auto& row_term : table.row_terms) {
      if (!grid.has(row_term)) {
        grid.fail("row " + text::quoted(row_term) + " is missing: one row per term of " + text::quoted(rows.name) +
                  " (use ~ for a cell without a rule)");
      }
      const Node row = grid.at(row_term);
      const auto items = row.items();
      if (items.size() != table.column_terms.size()) {
        row.fail("expected " + std::to_string(table.column_terms.size()) + " cells, one per term of " +
                 text::quoted(cols.name) + " (" + col_names + "), got " + std::to_string(items.size()));
      }
      std::vector<std::string> r;
      for (const Node& cell : items) {
        if (cell.is_null()) {
          r.emplace_back();
          continue;
        }
        std::string term = cell.as<std::string>();
        bool found = false;
        for (const auto& t : out->terms) found = found || t.name == term;
        if (!found) cell.fail("output " + text::quoted(out_name) + " has no term " + text::quoted(term));
        r.push_back(std::move(term));
      }
      cells.cells.push_back(std::move(r));
    }
    grid.check_all_used();  // a row named after no term
    table.outputs.push_back(std::move(cells));
  }
  return at_node(node, [&] { return expand(table); });
}

}  // namespace

EngineSpec read_yaml(const Node& root) {
  EngineSpec spec;
  spec.name = root.get_or<std::string>("name", "engine");
  spec.description = root.get_or<std::string>("description", "");
  const auto resolution = root.find<int>("resolution", config::in_range(2, 100000));
  // Read here even if every output overrides it, so it never looks unused.
  const bool engine_defuzzifier = root.has("defuzzifier");
  const Defuzzifier defuzzifier = engine_defuzzifier ? read_defuzzifier(root) : Defuzzifier::Centroid;

  const Node inputs = root.at("inputs");
  if (!inputs.is_map()) inputs.fail_expected("a mapping of input names to variables");
  for (const auto& [name, node] : inputs.entries()) {
    InputVariable v;
    v.name = name;
    read_variable(node, v);
    at_node(node, [&] { validate(v); });
    spec.inputs.push_back(std::move(v));
  }
  const Node outputs = root.at("outputs");
  if (!outputs.is_map()) outputs.fail_expected("a mapping of output names to variables");
  for (const auto& [name, node] : outputs.entries()) {
    OutputVariable v;
    v.name = name;
    read_variable(node, v);
    v.default_value = node.get<double>("default", kValue);
    const auto res = node.find<int>("resolution", config::in_range(2, 100000));
    // Neither level set: the loader's own "missing key" error, which
    // suggests a misspelt key if there is one.
    v.resolution = res ? *res : resolution ? *resolution : root.get<int>("resolution", config::in_range(2, 100000));
    if (node.has("defuzzifier") || !engine_defuzzifier) {
      v.defuzzifier = read_defuzzifier(node.has("defuzzifier") ? node : root);  // root: "missing key"
    } else {
      v.defuzzifier = defuzzifier;
    }
    at_node(node, [&] { validate(v); });
    spec.outputs.push_back(std::move(v));
  }

  if (const auto tables = root.child("rule_tables")) {
    for (const Node& t : tables->items()) {
      for (auto& r : read_table(t, spec)) spec.rules.push_back(std::move(r));
    }
  }
  if (const auto rules = root.child("rules")) {
    for (const Node& r : rules->items()) {
      const std::string line = r.as<std::string>();
      spec.rules.push_back(at_node(r, [&] { return parse_rule(line, spec); }));
    }
  }
  if (spec.rules.empty()) root.fail("no rules: give 'rule_tables', 'rules' or both");
  at_node(root, [&] { validate(spec); });
  root.check_all_used();
  return spec;
}

}  // namespace chassis::fuzzy
