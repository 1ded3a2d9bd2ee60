// Validation of an EngineSpec: every check Engine's constructor makes, with
// messages naming the variable, term or rule at fault (engine.hpp).
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "chassis/fuzzy/engine.hpp"
#include "spec_names.hpp"
#include "text.hpp"

namespace chassis::fuzzy {

using detail::find_term;
using detail::name_list;
using detail::sample_point;
using detail::term_list;

namespace {

constexpr int kMaxResolution = 100000;

bool is_keyword(std::string_view s) {
  // FLL's rule vocabulary: a variable or term spelled like one could not be
  // written back as a rule.
  static constexpr std::string_view words[] = {"if",  "is",   "then",     "and",    "or",       "with",
                                               "not", "any",  "very",     "somewhat", "seldom", "extremely"};
  for (auto w : words) {
    if (s == w) return true;
  }
  return false;
}

void check_name(std::string_view what, std::string_view name) {
  if (!text::is_identifier(name)) {
    throw std::invalid_argument(std::string(what) + " name " + text::quoted(name) +
                                ": expected letters, digits and '_', not starting with a digit");
  }
  if (is_keyword(name)) {
    throw std::invalid_argument(std::string(what) + " name " + text::quoted(name) +
                                " is a word of the rule language; choose another");
  }
}

void check_range(std::string_view what, std::string_view name, double lo, double hi) {
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi)) {
    throw std::invalid_argument(std::string(what) + " " + text::quoted(name) + ": range [" + text::number(lo) +
                                ", " + text::number(hi) + "] must be finite with min < max");
  }
}

template <class Var>
void check_terms(std::string_view what, const Var& v) {
  if (v.terms.empty()) throw std::invalid_argument(std::string(what) + " " + text::quoted(v.name) + " has no terms");
  for (std::size_t i = 0; i < v.terms.size(); ++i) {
    const Term& t = v.terms[i];
    check_name("term", t.name);
    for (std::size_t j = 0; j < i; ++j) {
      if (v.terms[j].name == t.name) {
        throw std::invalid_argument(std::string(what) + " " + text::quoted(v.name) + ": term " +
                                    text::quoted(t.name) + " is defined twice");
      }
    }
    if (!t.mf.overlaps(v.min, v.max)) {
      throw std::invalid_argument(std::string(what) + " " + text::quoted(v.name) + ", term " + text::quoted(t.name) +
                                  " (" + t.mf.describe() + ") is 0 over the whole range [" + text::number(v.min) +
                                  ", " + text::number(v.max) + "]: it could never fire");
    }
  }
}

}  // namespace

void validate(const InputVariable& in) {
  check_name("input", in.name);
  check_range("input", in.name, in.min, in.max);
  check_terms("input", in);
}

void validate(const OutputVariable& out) {
  check_name("output", out.name);
  check_range("output", out.name, out.min, out.max);
  if (out.resolution < 2 || out.resolution > kMaxResolution) {
    throw std::invalid_argument("output " + text::quoted(out.name) + ": resolution " + std::to_string(out.resolution) +
                                " must be in [2, " + std::to_string(kMaxResolution) + "]");
  }
  if (!std::isfinite(out.default_value)) {
    throw std::invalid_argument("output " + text::quoted(out.name) +
                                ": the default (the value when no rule fires) must be a finite number");
  }
  check_terms("output", out);
  for (const Term& t : out.terms) {
    bool seen = false;
    for (int k = 0; k < out.resolution && !seen; ++k) seen = t.mf(sample_point(out, k)) > 0.0;
    if (!seen) {
      throw std::invalid_argument("output " + text::quoted(out.name) + ", term " + text::quoted(t.name) + " (" +
                                  t.mf.describe() + ") is 0 at all " + std::to_string(out.resolution) +
                                  " sample points: widen it or raise the resolution");
    }
  }
}

void validate(const Rule& rule, const EngineSpec& spec) {
  const std::string where = "rule '" + to_string(rule) + "'";
  if (rule.antecedents.empty()) throw std::invalid_argument(where + ": no condition");
  if (rule.consequents.empty()) throw std::invalid_argument(where + ": no conclusion");
  if (!(rule.weight > 0.0 && rule.weight <= 1.0)) {
    throw std::invalid_argument(where + ": weight " + text::number(rule.weight) + " must be in (0, 1]");
  }
  for (const Antecedent& a : rule.antecedents) {
    const auto it = std::find_if(spec.inputs.begin(), spec.inputs.end(), [&](const auto& v) { return v.name == a.input; });
    if (it == spec.inputs.end()) {
      throw std::invalid_argument(where + ": no input named " + text::quoted(a.input) + " (inputs: " +
                                  name_list(spec.inputs) + ")");
    }
    if (!find_term(*it, a.term)) {
      throw std::invalid_argument(where + ": input " + text::quoted(a.input) + " has no term " + text::quoted(a.term) +
                                  " (terms: " + term_list(*it) + ")");
    }
  }
  for (std::size_t i = 0; i < rule.consequents.size(); ++i) {
    const Consequent& c = rule.consequents[i];
    const auto it =
        std::find_if(spec.outputs.begin(), spec.outputs.end(), [&](const auto& v) { return v.name == c.output; });
    if (it == spec.outputs.end()) {
      throw std::invalid_argument(where + ": no output named " + text::quoted(c.output) + " (outputs: " +
                                  name_list(spec.outputs) + ")");
    }
    if (!find_term(*it, c.term)) {
      throw std::invalid_argument(where + ": output " + text::quoted(c.output) + " has no term " +
                                  text::quoted(c.term) + " (terms: " + term_list(*it) + ")");
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (rule.consequents[j].output == c.output) {
        throw std::invalid_argument(where + ": output " + text::quoted(c.output) + " is concluded twice");
      }
    }
  }
}

void validate(const EngineSpec& spec) {
  if (spec.name.find('\n') != std::string::npos) throw std::invalid_argument("engine name must be one line");
  if (spec.inputs.empty()) throw std::invalid_argument("engine " + text::quoted(spec.name) + " has no inputs");
  if (spec.outputs.empty()) throw std::invalid_argument("engine " + text::quoted(spec.name) + " has no outputs");
  std::vector<std::string_view> names;
  for (const auto& in : spec.inputs) {
    validate(in);
    names.push_back(in.name);
  }
  for (const auto& out : spec.outputs) {
    validate(out);
    names.push_back(out.name);
  }
  for (std::size_t i = 0; i < names.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (names[i] == names[j]) {
        throw std::invalid_argument("variable name " + text::quoted(names[i]) + " is used twice");
      }
    }
  }
  if (spec.rules.empty()) {
    throw std::invalid_argument("engine " + text::quoted(spec.name) + " has no rules: every output would be its default");
  }
  for (const Rule& r : spec.rules) validate(r, spec);
}
}  // namespace chassis::fuzzy
