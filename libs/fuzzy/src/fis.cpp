// MATLAB Fuzzy Logic Toolbox .fis files, the Mamdani subset: reader.
#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>
#include <stdexcept>
#include <type_traits>

#include "chassis/fuzzy/io.hpp"
#include "text.hpp"

namespace chassis::fuzzy {

namespace {

using Shape = MembershipFunction::Shape;

struct Reader : text::LineErrors {

  // 'text' -> text
  std::string string(std::string_view key, std::string_view v) const {
    if (v.size() < 2 || v.front() != '\'' || v.back() != '\'') {
      fail(std::string(key) + ": expected a quoted string 'like this', got " + text::quoted(v));
    }
    return std::string(v.substr(1, v.size() - 2));
  }

  double number(std::string_view key, std::string_view v) const {
    const auto x = text::parse_number(v);
    if (!x) fail(std::string(key) + ": expected a number, got " + text::quoted(v));
    return *x;
  }

  int integer(std::string_view key, std::string_view v, int lo) const {
    const double x = number(key, v);
    if (x != std::floor(x) || x < lo || x > 1e6) {
      fail(std::string(key) + ": expected an integer >= " + std::to_string(lo) + ", got " + text::quoted(v));
    }
    return static_cast<int>(x);
  }

  // [a b c] or [a, b, c]
  std::vector<double> vector(std::string_view key, std::string_view v) const {
    if (v.size() < 2 || v.front() != '[' || v.back() != ']') {
      fail(std::string(key) + ": expected [numbers], got " + text::quoted(v));
    }
    std::vector<double> out;
    for (auto t : text::split(v.substr(1, v.size() - 2), " \t,")) out.push_back(number(key, t));
    return out;
  }
};

struct Var {
  int line = 0;  // of the [InputN] header
  std::optional<std::string> name;
  std::optional<std::pair<double, double>> range;
  std::optional<int> num_mfs;
  int num_mfs_line = 0;
  std::map<int, std::pair<int, Term>> mfs;  // index -> (line, term)
};

Term parse_mf(const Reader& rd, std::string_view key, std::string_view v) {
  // 'NAME':'type',[params]
  const auto c1 = v.find("':'");
  const auto c2 = v.find("',[");
  if (v.empty() || v.front() != '\'' || c1 == std::string_view::npos || c2 == std::string_view::npos || c2 < c1) {
    rd.fail(std::string(key) + ": expected 'name':'type',[parameters], got " + text::quoted(v));
  }
  const std::string name(v.substr(1, c1 - 1));
  const std::string type(v.substr(c1 + 3, c2 - c1 - 3));
  const std::vector<double> p = rd.vector(key, v.substr(c2 + 2));
  Shape shape = Shape::Triangle;
  if (type == "trimf") {
    shape = Shape::Triangle;
  } else if (type == "trapmf") {
    shape = Shape::Trapezoid;
  } else if (type == "linzmf") {
    shape = Shape::LeftShoulder;  // 1 below a, linear to 0 at b
  } else if (type == "linsmf") {
    shape = Shape::RightShoulder;
  } else {
    rd.fail(std::string(key) + " " + text::quoted(name) + ": membership function type " + text::quoted(type) +
            " is not supported (supported: trimf, trapmf, linzmf, linsmf)");
  }
  return {name, rd.checked([&] { return MembershipFunction::make(shape, p); })};
}

// A trapmf whose flat top runs past the whole universe on one side is a
// shoulder there (how fis_term writes one): read it back as that shape.
Term as_shoulder(Term t, double min, double max) {
  using S = MembershipFunction::Shape;
  if (t.mf.shape() != S::Trapezoid) return t;
  const auto p = t.mf.parameters();
  if (p[0] == p[1] && p[1] < min && p[2] < p[3]) {
    t.mf = MembershipFunction::make(S::LeftShoulder, std::vector<double>{p[2], p[3]});
  } else if (p[2] == p[3] && p[2] > max && p[0] < p[1]) {
    t.mf = MembershipFunction::make(S::RightShoulder, std::vector<double>{p[0], p[1]});
  }
  return t;
}

}  // namespace

EngineSpec parse_fis(std::string_view source, const std::string& file) {
  Reader rd{{file}};
  EngineSpec spec;
  enum class Sec { None, System, Input, Output, Rules } sec = Sec::None;
  std::map<int, Var> inputs, outputs;
  Var* cur = nullptr;
  std::optional<int> num_inputs, num_outputs, num_rules;
  int num_rules_line = 0;
  bool typed = false;
  struct RuleLine {
    int line;
    std::string text;
  };
  std::vector<RuleLine> rule_lines;

  std::size_t pos = 0;
  while (pos <= source.size()) {
    auto end = source.find('\n', pos);
    if (end == std::string_view::npos) end = source.size();
    const std::string_view line = text::trim(source.substr(pos, end - pos));
    pos = end + 1;
    ++rd.line;
    if (line.empty() || line.front() == '%' || line.front() == '#') continue;

    if (line.front() == '[' && line.back() == ']') {
      const std::string_view h = line.substr(1, line.size() - 2);
      const auto numbered = [&](std::string_view prefix, std::map<int, Var>& vars) {
        const int k = rd.integer("section number", h.substr(prefix.size()), 1);
        if (vars.count(k)) rd.fail("section [" + std::string(h) + "] appears twice");
        cur = &vars[k];
        cur->line = rd.line;
      };
      if (h == "System") {
        sec = Sec::System;
      } else if (h.starts_with("Input")) {
        sec = Sec::Input;
        numbered("Input", inputs);
      } else if (h.starts_with("Output")) {
        sec = Sec::Output;
        numbered("Output", outputs);
      } else if (h == "Rules") {
        sec = Sec::Rules;
      } else {
        rd.fail("unknown section [" + std::string(h) + "]");
      }
      continue;
    }
    if (sec == Sec::Rules) {
      rule_lines.push_back({rd.line, std::string(line)});
      continue;
    }
    const auto eq = line.find('=');
    if (eq == std::string_view::npos) rd.fail("expected Key=value, got " + text::quoted(line));
    const std::string_view key = text::trim(line.substr(0, eq));
    const std::string_view value = text::trim(line.substr(eq + 1));

    if (sec == Sec::None) rd.fail("expected [System] before " + text::quoted(key));
    if (sec == Sec::System) {
      const auto method = [&](std::string_view want, std::string_view what) {
        const std::string m = rd.string(key, value);
        if (m != want) {
          rd.fail(std::string(key) + " " + text::quoted(m) + " is not supported: the paper's " + std::string(what) +
                  " is '" + std::string(want) + "'");
        }
      };
      if (key == "Name") {
        spec.name = rd.string(key, value);
      } else if (key == "Type") {
        const std::string t = rd.string(key, value);
        if (t != "mamdani") rd.fail("Type " + text::quoted(t) + " is not supported: only 'mamdani' inference");
        typed = true;
      } else if (key == "Version" || key == "DisableStructuralChecks") {
        // no effect on inference
      } else if (key == "NumInputs") {
        num_inputs = rd.integer(key, value, 1);
      } else if (key == "NumOutputs") {
        num_outputs = rd.integer(key, value, 1);
      } else if (key == "NumRules") {
        num_rules = rd.integer(key, value, 0);
        num_rules_line = rd.line;
      } else if (key == "AndMethod") {
        method("min", "AND");
      } else if (key == "OrMethod") {
        method("max", "OR");
      } else if (key == "ImpMethod") {
        method("min", "implication");
      } else if (key == "AggMethod") {
        method("max", "aggregation");
      } else if (key == "DefuzzMethod") {
        method("centroid", "defuzzification");
      } else {
        rd.fail("unknown key " + text::quoted(key) + " in [System]");
      }
      continue;
    }
    // [InputN] / [OutputN]
    if (key == "Name") {
      cur->name = rd.string(key, value);
    } else if (key == "Range") {
      const auto r = rd.vector(key, value);
      if (r.size() != 2 || !std::isfinite(r[0]) || !std::isfinite(r[1]) || !(r[0] < r[1])) {
        rd.fail("Range: expected [min max] with finite min < max, got " + text::quoted(value));
      }
      cur->range = std::pair(r[0], r[1]);
    } else if (key == "NumMFs") {
      cur->num_mfs = rd.integer(key, value, 1);
      cur->num_mfs_line = rd.line;
    } else if (key.starts_with("MF")) {
      const int k = rd.integer("MF number", key.substr(2), 1);
      if (cur->mfs.count(k)) rd.fail(std::string(key) + " appears twice");
      cur->mfs.emplace(k, std::pair(rd.line, parse_mf(rd, key, value)));
    } else {
      rd.fail("unknown key " + text::quoted(key) + " in [" + (sec == Sec::Input ? "Input" : "Output") + "]");
    }
  }

  rd.line = 0;
  if (!typed) rd.fail("no Type='mamdani' in [System]");
  if (!num_inputs || !num_outputs) rd.fail("[System] must give NumInputs and NumOutputs");

  const auto build = [&](std::map<int, Var>& vars, int count, const char* kind, auto& dest) {
    for (int k = 1; k <= count; ++k) {
      if (!vars.count(k)) rd.fail("[" + std::string(kind) + std::to_string(k) + "] is missing");
    }
    if (static_cast<int>(vars.size()) != count) {
      rd.line = vars.rbegin()->second.line;
      rd.fail("[" + std::string(kind) + std::to_string(vars.rbegin()->first) + "] is beyond Num" + kind + "s=" +
              std::to_string(count));
    }
    for (auto& [k, v] : vars) {
      rd.line = v.line;
      if (!v.name || !v.range || !v.num_mfs) {
        rd.fail("[" + std::string(kind) + std::to_string(k) + "] needs Name, Range and NumMFs");
      }
      typename std::remove_reference_t<decltype(dest)>::value_type var;
      var.name = *v.name;
      var.min = v.range->first;
      var.max = v.range->second;
      for (int m = 1; m <= *v.num_mfs; ++m) {
        if (!v.mfs.count(m)) {
          rd.line = v.num_mfs_line;
          rd.fail("NumMFs=" + std::to_string(*v.num_mfs) + " but MF" + std::to_string(m) + " is missing");
        }
      }
      if (static_cast<int>(v.mfs.size()) != *v.num_mfs) {
        rd.line = v.mfs.rbegin()->second.first;
        rd.fail("MF" + std::to_string(v.mfs.rbegin()->first) + " is beyond NumMFs=" + std::to_string(*v.num_mfs));
      }
      for (auto& [m, lt] : v.mfs) var.terms.push_back(as_shoulder(lt.second, var.min, var.max));
      rd.line = v.line;
      if constexpr (std::is_same_v<decltype(var), OutputVariable>) {
        // MATLAB: an output no rule fires for is the midpoint of its range.
        var.default_value = 0.5 * (var.min + var.max);
        var.defuzzifier = Defuzzifier::Centroid;
        var.resolution = 101;  // MATLAB's default NumSamplePoints
      }
      rd.checked([&] { validate(var); });
      dest.push_back(std::move(var));
    }
  };
  build(inputs, *num_inputs, "Input", spec.inputs);
  build(outputs, *num_outputs, "Output", spec.outputs);

  for (const auto& rl : rule_lines) {
    rd.line = rl.line;
    // "i1 i2 ..., o1 o2 ... (weight) : connection"
    const std::string_view t = rl.text;
    const auto colon = t.rfind(':');
    const auto open = t.find('('), close = t.find(')');
    const auto comma = t.find(',');
    if (colon == std::string_view::npos || open == std::string_view::npos || close == std::string_view::npos ||
        comma == std::string_view::npos || !(comma < open && open < close && close < colon)) {
      rd.fail("expected a rule 'in1 in2 ..., out1 out2 ... (weight) : connection', got " + text::quoted(t));
    }
    const auto ins = text::split(t.substr(0, comma), " \t");
    const auto outs = text::split(t.substr(comma + 1, open - comma - 1), " \t,");
    if (static_cast<int>(ins.size()) != *num_inputs || static_cast<int>(outs.size()) != *num_outputs) {
      rd.fail("the rule has " + std::to_string(ins.size()) + " input and " + std::to_string(outs.size()) +
              " output indices; expected " + std::to_string(*num_inputs) + " and " + std::to_string(*num_outputs));
    }
    Rule rule;
    rule.weight = rd.number("weight", text::trim(t.substr(open + 1, close - open - 1)));
    const int conn = rd.integer("connection", text::trim(t.substr(colon + 1)), 1);
    if (conn > 2) rd.fail("connection must be 1 (AND) or 2 (OR), got " + std::to_string(conn));
    rule.connective = conn == 1 ? Connective::And : Connective::Or;
    for (std::size_t i = 0; i < ins.size(); ++i) {
      const double x = rd.number("input index", ins[i]);
      const auto& in = spec.inputs[i];
      if (x != std::floor(x) || std::abs(x) > static_cast<double>(in.terms.size())) {
        rd.fail("input " + std::to_string(i + 1) + " index " + text::quoted(ins[i]) + ": expected an integer in [-" +
                std::to_string(in.terms.size()) + ", " + std::to_string(in.terms.size()) + "]");
      }
      const int k = static_cast<int>(x);
      if (k == 0) continue;  // input not used by this rule
      rule.antecedents.push_back({in.name, in.terms[std::abs(k) - 1].name, k < 0});
    }
    for (std::size_t o = 0; o < outs.size(); ++o) {
      const double x = rd.number("output index", outs[o]);
      const auto& out = spec.outputs[o];
      if (x < 0) rd.fail("output " + std::to_string(o + 1) + ": a negative index (NOT of an output term) is not supported");
      if (x != std::floor(x) || x > static_cast<double>(out.terms.size())) {
        rd.fail("output " + std::to_string(o + 1) + " index " + text::quoted(outs[o]) + ": expected an integer in [0, " +
                std::to_string(out.terms.size()) + "]");
      }
      const int k = static_cast<int>(x);
      if (k > 0) rule.consequents.push_back({out.name, out.terms[k - 1].name});
    }
    rd.checked([&] { validate(rule, spec); });
    spec.rules.push_back(std::move(rule));
  }
  if (num_rules && *num_rules != static_cast<int>(spec.rules.size())) {
    rd.line = num_rules_line;
    rd.fail("NumRules=" + std::to_string(*num_rules) + " but [Rules] has " + std::to_string(spec.rules.size()));
  }
  rd.line = 0;
  rd.checked([&] { validate(spec); });
  return spec;
}

}  // namespace chassis::fuzzy

// ---- the writer --------------------------------------------------------------

namespace chassis::fuzzy {
namespace {

std::string fis_numbers(std::span<const double> p) {
  std::string s = "[";
  for (std::size_t i = 0; i < p.size(); ++i) s += (i ? " " : "") + text::number(p[i]);
  return s + "]";
}

// Shoulders go out as trapmf reaching one universe width past the range:
// linzmf/linsmf are newer than what fuzzylite's .fis importer knows, and a
// trapezoid is read the same by every tool on the whole universe.
std::string fis_term(const Term& t, double min, double max) {
  using S = MembershipFunction::Shape;
  const auto p = t.mf.parameters();
  const double width = max - min;
  std::string type;
  std::vector<double> q(p.begin(), p.end());
  switch (t.mf.shape()) {
    case S::Triangle: type = "trimf"; break;
    case S::Trapezoid: type = "trapmf"; break;
    case S::LeftShoulder:
      type = "trapmf";
      q = {std::min(min, p[0]) - width, std::min(min, p[0]) - width, p[0], p[1]};
      break;
    case S::RightShoulder:
      type = "trapmf";
      q = {p[0], p[1], std::max(max, p[1]) + width, std::max(max, p[1]) + width};
      break;
    case S::Rectangle:
      type = "trapmf";
      q = {p[0], p[0], p[1], p[1]};
      break;
    case S::Points:
      throw std::invalid_argument("term " + text::quoted(t.name) + " (" + t.mf.describe() +
                                  "): .fis has no piecewise-linear 'points' shape");
  }
  return "'" + t.name + "':'" + type + "'," + fis_numbers(q);
}

template <class Var>
std::string fis_variable(std::string_view kind, std::size_t k, const Var& v) {
  std::string s = "[" + std::string(kind) + std::to_string(k + 1) + "]\n";
  s += "Name='" + v.name + "'\n";
  s += "Range=[" + text::number(v.min) + " " + text::number(v.max) + "]\n";
  s += "NumMFs=" + std::to_string(v.terms.size()) + "\n";
  for (std::size_t m = 0; m < v.terms.size(); ++m) s += "MF" + std::to_string(m + 1) + "=" + fis_term(v.terms[m], v.min, v.max) + "\n";
  return s + "\n";
}

template <class Var>
int term_number(const Var& v, const std::string& name) {
  for (std::size_t i = 0; i < v.terms.size(); ++i) {
    if (v.terms[i].name == name) return static_cast<int>(i) + 1;
  }
  return 0;
}

}  // namespace

std::string to_fis(const EngineSpec& spec) {
  validate(spec);
  for (const auto& o : spec.outputs) {
    if (o.defuzzifier != Defuzzifier::Centroid) {
      throw std::invalid_argument("output " + text::quoted(o.name) +
                                  " uses the squared-weight centroid (paper eq. 8), which .fis cannot express; "
                                  "export a copy with Defuzzifier::Centroid");
    }
  }
  std::string name = spec.name;
  for (char& c : name) {
    if (c == '\'' || c == '\n' || c == '\r') c = '_';
  }
  std::string s = "[System]\nName='" + name + "'\nType='mamdani'\nVersion=2.0\n";
  s += "NumInputs=" + std::to_string(spec.inputs.size()) + "\n";
  s += "NumOutputs=" + std::to_string(spec.outputs.size()) + "\n";
  s += "NumRules=" + std::to_string(spec.rules.size()) + "\n";
  s += "AndMethod='min'\nOrMethod='max'\nImpMethod='min'\nAggMethod='max'\nDefuzzMethod='centroid'\n\n";
  for (std::size_t i = 0; i < spec.inputs.size(); ++i) s += fis_variable("Input", i, spec.inputs[i]);
  for (std::size_t i = 0; i < spec.outputs.size(); ++i) s += fis_variable("Output", i, spec.outputs[i]);
  s += "[Rules]\n";
  for (const auto& r : spec.rules) {
    std::string line;
    for (const auto& in : spec.inputs) {
      int k = 0;
      for (const auto& a : r.antecedents) {
        if (a.input == in.name) k = term_number(in, a.term) * (a.negated ? -1 : 1);
      }
      line += (line.empty() ? "" : " ") + std::to_string(k);
    }
    line += ",";
    for (const auto& out : spec.outputs) {
      int k = 0;
      for (const auto& c : r.consequents) {
        if (c.output == out.name) k = term_number(out, c.term);
      }
      line += " " + std::to_string(k);
    }
    line += " (" + text::number(r.weight) + ") : " + (r.connective == Connective::And ? "1" : "2");
    s += line + "\n";
  }
  return s;
}

}  // namespace chassis::fuzzy
