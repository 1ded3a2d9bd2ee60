// fuzzylite Language (FLL), the Mamdani subset: reader and writer.
#include <cmath>
#include <stdexcept>
#include <tuple>

#include "chassis/fuzzy/io.hpp"
#include "text.hpp"

namespace chassis::fuzzy {

namespace {

using Shape = MembershipFunction::Shape;

struct Reader : text::LineErrors {

  double number(std::string_view s, std::string_view what) const {
    const auto v = text::parse_number(s);
    if (!v) fail("expected a number for " + std::string(what) + ", got " + text::quoted(s));
    return *v;
  }

  bool boolean(std::string_view key, std::string_view s) const {
    if (s == "true") return true;
    if (s == "false") return false;
    fail(std::string(key) + ": expected true or false, got " + text::quoted(s));
  }

  void require_only(std::string_view key, std::string_view value, std::initializer_list<std::string_view> ok,
                    std::string_view why) const {
    for (auto o : ok) {
      if (value == o) return;
    }
    fail(std::string(key) + " " + text::quoted(value) + " is not supported: " + std::string(why));
  }

  Term term(std::string_view value) const {
    const auto tok = text::split(value, " \t");
    if (tok.size() < 2) fail("term: expected 'term: NAME Type parameters...', got " + text::quoted(value));
    const std::string name(tok[0]);
    const std::string_view type = tok[1];
    std::vector<double> p;
    for (std::size_t i = 2; i < tok.size(); ++i) p.push_back(number(tok[i], "a term parameter"));
    std::size_t arity = 0;
    Shape shape = Shape::Triangle;
    if (type == "Triangle") {
      arity = 3;
    } else if (type == "Trapezoid") {
      shape = Shape::Trapezoid;
      arity = 4;
    } else if (type == "Ramp") {
      shape = Shape::RightShoulder;
      arity = 2;
    } else if (type == "Rectangle") {
      shape = Shape::Rectangle;
      arity = 2;
    } else if (type == "Discrete") {
      shape = Shape::Points;
      arity = p.size() - p.size() % 2;  // an odd count ends with the height
    } else {
      fail("term " + text::quoted(name) + ": type " + text::quoted(type) +
           " is not supported (supported: Triangle, Trapezoid, Ramp, Rectangle, Discrete)");
    }
    // fuzzylite allows one optional parameter more: the term's height.
    if (p.size() == arity + 1) {
      if (p.back() != 1.0) {
        fail("term " + text::quoted(name) + ": height " + text::number(p.back()) + " is not supported (only 1)");
      }
      p.pop_back();
    }
    if (shape == Shape::RightShoulder && p.size() == 2 && p[0] > p[1]) {
      // A falling Ramp (start > end) is a left shoulder from end to start.
      shape = Shape::LeftShoulder;
      std::swap(p[0], p[1]);
    }
    return {name, checked([&] { return MembershipFunction::make(shape, p); })};
  }

  std::pair<double, double> range(std::string_view value) const {
    const auto tok = text::split(value, " \t");
    if (tok.size() != 2) fail("range: expected two numbers 'min max', got " + text::quoted(value));
    const double lo = number(tok[0], "range"), hi = number(tok[1], "range");
    if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi)) {
      fail("range: expected finite min < max, got " + text::quoted(value));
    }
    return {lo, hi};
  }
};

enum class Section { None, Engine, Input, Output, RuleBlock };

}  // namespace

EngineSpec parse_fll(std::string_view source, const std::string& file, const LoadOptions& options, LoadReport* report) {
  Reader rd{{file}};
  EngineSpec spec;
  Section section = Section::None;
  struct Pending {
    int line;
    std::string text;
    std::string conjunction, disjunction;
  };
  std::vector<Pending> rules;  // parsed once every variable is known
  std::vector<int> input_line, output_line;
  std::string conjunction, disjunction;
  bool has_range = false, has_defuzzifier = false, has_default = false;

  // A variable is complete when the next section starts (or the text ends).
  const auto finish_variable = [&] {
    if (section == Section::Input) {
      rd.line = input_line.back();
      if (!has_range) rd.fail("input " + text::quoted(spec.inputs.back().name) + ": no 'range: min max'");
      rd.checked([&] { validate(spec.inputs.back()); });
    } else if (section == Section::Output) {
      rd.line = output_line.back();
      const auto& name = spec.outputs.back().name;
      if (!has_range) rd.fail("output " + text::quoted(name) + ": no 'range: min max'");
      if (!has_defuzzifier) rd.fail("output " + text::quoted(name) + ": no 'defuzzifier: Centroid N'");
      if (!has_default) {
        // fuzzylite reads a missing default as nan: the same as writing it.
        if (!options.no_rule_default) {
          rd.fail("output " + text::quoted(name) +
                  ": no 'default: value'; the engine needs a number for when no rule fires (write one, or give the "
                  "substitute in the configuration that loads this file)");
        }
        spec.outputs.back().default_value = *options.no_rule_default;
        if (report != nullptr) report->substituted.push_back(name);
      }
      rd.checked([&] { validate(spec.outputs.back()); });
    }
  };

  std::size_t pos = 0;
  int lineno = 0;  // rd.line also points back at earlier lines (finish_variable)
  while (pos <= source.size()) {
    auto end = source.find('\n', pos);
    if (end == std::string_view::npos) end = source.size();
    std::string_view raw = source.substr(pos, end - pos);
    pos = end + 1;
    rd.line = ++lineno;
    if (const auto hash = raw.find('#'); hash != std::string_view::npos) raw = raw.substr(0, hash);
    const std::string_view line = text::trim(raw);
    if (line.empty()) continue;
    const auto colon = line.find(':');
    if (colon == std::string_view::npos) rd.fail("expected 'key: value', got " + text::quoted(line));
    const std::string_view key = text::trim(line.substr(0, colon));
    const std::string_view value = text::trim(line.substr(colon + 1));

    if (key == "Engine" || key == "InputVariable" || key == "OutputVariable" || key == "RuleBlock") {
      finish_variable();
      rd.line = lineno;
      has_range = has_defuzzifier = has_default = false;
      if (key == "Engine") {
        if (section != Section::None) rd.fail("'Engine:' must come first, once");
        section = Section::Engine;
        spec.name = std::string(value);
      } else if (key == "InputVariable") {
        section = Section::Input;
        spec.inputs.push_back({std::string(value), 0, 0, {}});
        input_line.push_back(rd.line);
      } else if (key == "OutputVariable") {
        section = Section::Output;
        OutputVariable o;
        o.name = std::string(value);
        o.defuzzifier = Defuzzifier::Centroid;
        spec.outputs.push_back(std::move(o));
        output_line.push_back(rd.line);
      } else {
        section = Section::RuleBlock;
        // Each block has its own operators; fuzzylite's default is none.
        conjunction = disjunction = "none";
      }
      continue;
    }
    if (key == "description") {
      if (section == Section::Engine) spec.description = std::string(value);
      continue;  // descriptions of variables and blocks carry no semantics
    }
    if (key == "enabled") {
      if (!rd.boolean(key, value)) rd.fail("enabled: false is not supported: remove the disabled part instead");
      continue;
    }

    switch (section) {
      case Section::None:
      case Section::Engine:
        rd.fail("unexpected " + text::quoted(key) + " before the first InputVariable, OutputVariable or RuleBlock");
      case Section::Input:
      case Section::Output: {
        auto& min = section == Section::Input ? spec.inputs.back().min : spec.outputs.back().min;
        auto& max = section == Section::Input ? spec.inputs.back().max : spec.outputs.back().max;
        auto& terms = section == Section::Input ? spec.inputs.back().terms : spec.outputs.back().terms;
        if (key == "range") {
          std::tie(min, max) = rd.range(value);
          has_range = true;
        } else if (key == "lock-range") {
          // Our inputs are always clamped into their range. For an output the
          // centroid lies inside the range anyway, so either value means the same.
          rd.boolean(key, value);
        } else if (key == "term") {
          terms.push_back(rd.term(value));
        } else if (section == Section::Output && (key == "aggregation" || key == "accumulation")) {
          rd.require_only(key, value, {"Maximum"}, "the paper's aggregation is max (Maximum)");
        } else if (section == Section::Output && key == "defuzzifier") {
          const auto tok = text::split(value, " \t");
          if (tok.empty() || tok[0] != "Centroid") {
            rd.fail("defuzzifier " + text::quoted(value) + " is not supported (only Centroid [resolution])");
          }
          if (tok.size() > 2) rd.fail("defuzzifier: expected 'Centroid N', got " + text::quoted(value));
          int n = 100;  // fuzzylite's default resolution
          if (tok.size() == 2) {
            const double v = rd.number(tok[1], "the resolution");
            if (v != std::floor(v) || v < 2 || v > 100000) rd.fail("defuzzifier: resolution must be an integer in [2, 100000]");
            n = static_cast<int>(v);
          }
          spec.outputs.back().resolution = n;
          has_defuzzifier = true;
        } else if (section == Section::Output && key == "default") {
          double v = rd.number(value, "default");
          if (std::isnan(v) && options.no_rule_default) {
            // fuzzylite's and QtFuzzyLite's usual export: no value when no
            // rule fires. The loader's substitute stands in, and is reported.
            v = *options.no_rule_default;
            if (report != nullptr) report->substituted.push_back(spec.outputs.back().name);
          } else if (std::isnan(v)) {
            rd.fail("default: " + std::string(value) +
                    ": the controller needs a number when no rule fires; write e.g. 'default: 0', or give the "
                    "substitute in the configuration that loads this file");
          } else if (!std::isfinite(v)) {
            rd.fail("default: " + std::string(value) + " is not supported: the value when no rule fires must be finite");
          }
          spec.outputs.back().default_value = v;
          has_default = true;
        } else if (section == Section::Output && (key == "lock-previous" || key == "lock-valid")) {
          if (rd.boolean(key, value)) rd.fail(std::string(key) + ": true is not supported (the engine keeps no state)");
        } else {
          rd.fail("unknown key " + text::quoted(key) + " in " +
                  (section == Section::Input ? "an InputVariable" : "an OutputVariable"));
        }
        break;
      }
      case Section::RuleBlock:
        if (key == "conjunction") {
          rd.require_only(key, value, {"Minimum", "none"}, "the paper's AND is min (Minimum)");
          conjunction = std::string(value);
        } else if (key == "disjunction") {
          rd.require_only(key, value, {"Maximum", "none"}, "the paper's OR is max (Maximum)");
          disjunction = std::string(value);
        } else if (key == "implication" || key == "activation") {
          if (key == "implication") {
            rd.require_only(key, value, {"Minimum"}, "the paper's implication is min (Minimum)");
          } else {
            rd.require_only(key, value, {"General", "none"}, "only General activation (every rule fires) is supported");
          }
        } else if (key == "rule") {
          rules.push_back({rd.line, std::string(value), conjunction, disjunction});
        } else {
          rd.fail("unknown key " + text::quoted(key) + " in a RuleBlock");
        }
        break;
    }
  }
  finish_variable();
  if (section == Section::None) {
    rd.line = 0;
    rd.fail("not an FLL engine: no 'Engine:' line");
  }
  // A name used twice, at the line of its second definition (before the
  // rules, whose names would otherwise resolve to the wrong variable).
  for (std::size_t i = 0; i < spec.inputs.size() + spec.outputs.size(); ++i) {
    const auto& ni = i < spec.inputs.size() ? spec.inputs[i].name : spec.outputs[i - spec.inputs.size()].name;
    for (std::size_t j = 0; j < i; ++j) {
      const auto& nj = j < spec.inputs.size() ? spec.inputs[j].name : spec.outputs[j - spec.inputs.size()].name;
      if (ni == nj) {
        rd.line = i < spec.inputs.size() ? input_line[i] : output_line[i - spec.inputs.size()];
        rd.fail("variable " + text::quoted(ni) + " is defined twice");
      }
    }
  }
  for (const auto& p : rules) {
    rd.line = p.line;
    Rule r = rd.checked([&] { return parse_rule(p.text, spec); });
    if (r.antecedents.size() > 1 && r.connective == Connective::And && p.conjunction == "none") {
      rd.fail("the rule uses 'and' but its RuleBlock has 'conjunction: none'");
    }
    if (r.antecedents.size() > 1 && r.connective == Connective::Or && p.disjunction == "none") {
      rd.fail("the rule uses 'or' but its RuleBlock has 'disjunction: none'");
    }
    spec.rules.push_back(std::move(r));
  }
  rd.line = 0;
  rd.checked([&] { validate(spec); });
  return spec;
}

// ---- writer ------------------------------------------------------------------

namespace {

std::string fll_term(const Term& t) {
  const auto p = t.mf.parameters();
  std::string s = "  term: " + t.name + " ";
  const auto nums = [&](std::initializer_list<double> v) {
    std::string r;
    for (double x : v) r += " " + text::number(x);
    return r;
  };
  switch (t.mf.shape()) {
    case Shape::Triangle: return s + "Triangle" + nums({p[0], p[1], p[2]});
    case Shape::Trapezoid: return s + "Trapezoid" + nums({p[0], p[1], p[2], p[3]});
    case Shape::LeftShoulder: return s + "Ramp" + nums({p[1], p[0]});  // falling ramp
    case Shape::RightShoulder: return s + "Ramp" + nums({p[0], p[1]});
    case Shape::Rectangle: return s + "Rectangle" + nums({p[0], p[1]});
    case Shape::Points: {
      s += "Discrete";
      for (double x : p) s += " " + text::number(x);
      return s;
    }
  }
  return s;
}

std::string one_line(std::string s) {
  for (char& c : s) {
    if (c == '\n' || c == '\r' || c == '#') c = ' ';
  }
  return s;
}

}  // namespace

std::string to_fll(const EngineSpec& spec) {
  validate(spec);
  for (const auto& o : spec.outputs) {
    if (o.defuzzifier != Defuzzifier::Centroid) {
      throw std::invalid_argument("output " + text::quoted(o.name) +
                                  " uses the squared-weight centroid (paper eq. 8), which FLL cannot express; "
                                  "export a copy with Defuzzifier::Centroid");
    }
  }
  std::string s = "Engine: " + one_line(spec.name) + "\n";
  if (!spec.description.empty()) s += "description: " + one_line(spec.description) + "\n";
  for (const auto& v : spec.inputs) {
    s += "InputVariable: " + v.name + "\n";
    s += "  enabled: true\n";
    s += "  range: " + text::number(v.min) + " " + text::number(v.max) + "\n";
    s += "  lock-range: true\n";
    for (const auto& t : v.terms) s += fll_term(t) + "\n";
  }
  for (const auto& v : spec.outputs) {
    s += "OutputVariable: " + v.name + "\n";
    s += "  enabled: true\n";
    s += "  range: " + text::number(v.min) + " " + text::number(v.max) + "\n";
    s += "  lock-range: false\n";
    s += "  aggregation: Maximum\n";
    s += "  defuzzifier: Centroid " + std::to_string(v.resolution) + "\n";
    s += "  default: " + text::number(v.default_value) + "\n";
    s += "  lock-previous: false\n";
    for (const auto& t : v.terms) s += fll_term(t) + "\n";
  }
  s += "RuleBlock: rules\n";
  s += "  enabled: true\n";
  s += "  conjunction: Minimum\n";
  s += "  disjunction: Maximum\n";
  s += "  implication: Minimum\n";
  s += "  activation: General\n";
  for (const auto& r : spec.rules) s += "  rule: " + to_string(r) + "\n";
  return s;
}

}  // namespace chassis::fuzzy
