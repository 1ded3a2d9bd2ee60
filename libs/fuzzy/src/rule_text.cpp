// The rule grammar shared by FLL "rule:" lines and the YAML "rules:" list,
// both ways: text to Rule (parse_rule) and Rule to text (to_string), and the
// defuzzifiers' names as the formats spell them.
#include <stdexcept>

#include "chassis/fuzzy/io.hpp"
#include "text.hpp"

namespace chassis::fuzzy {

namespace {

bool is_hedge(std::string_view w) {
  return w == "very" || w == "somewhat" || w == "seldom" || w == "extremely" || w == "any";
}

}  // namespace

std::string_view defuzzifier_name(Defuzzifier d) noexcept {
  return d == Defuzzifier::Centroid ? "centroid" : "squared_centroid";
}

std::string to_string(const Rule& rule) {
  std::string s = "if ";
  for (std::size_t i = 0; i < rule.antecedents.size(); ++i) {
    const Antecedent& a = rule.antecedents[i];
    if (i > 0) s += rule.connective == Connective::And ? " and " : " or ";
    s += a.input + (a.negated ? " is not " : " is ") + a.term;
  }
  s += " then ";
  for (std::size_t i = 0; i < rule.consequents.size(); ++i) {
    if (i > 0) s += " and ";
    s += rule.consequents[i].output + " is " + rule.consequents[i].term;
  }
  if (rule.weight != 1.0) s += " with " + text::number(rule.weight);
  return s;
}

Rule parse_rule(std::string_view rule_text, const EngineSpec& spec) {
  const std::string_view body = text::trim(rule_text);
  if (body.find_first_of("()") != std::string_view::npos) {
    throw std::invalid_argument("parentheses are not supported: use one connective (and | or) per rule, "
                                "and split a mixed condition into several rules");
  }
  // "then a is X, b is Y" is accepted as "then a is X and b is Y".
  std::string spaced;
  for (char ch : body) {
    if (ch == ',') {
      spaced += " , ";
    } else {
      spaced += ch;
    }
  }
  const auto tok = text::split(spaced, " \t");
  std::size_t i = 0;
  const auto at = [&](std::size_t k) -> std::string_view { return k < tok.size() ? tok[k] : std::string_view{}; };
  const auto expect = [&](std::string_view what) -> std::string_view {
    if (i >= tok.size()) throw std::invalid_argument("expected " + std::string(what) + " at the end of the rule");
    return tok[i++];
  };
  const auto expect_word = [&](std::string_view word) {
    const std::string_view t = expect("'" + std::string(word) + "'");
    if (t != word) {
      throw std::invalid_argument("expected '" + std::string(word) + "', got " + text::quoted(t));
    }
  };
  const auto expect_term = [&](bool consequent) -> std::string_view {
    const std::string_view t = expect("a term");
    if (is_hedge(t)) {
      throw std::invalid_argument("hedge " + text::quoted(t) + " is not supported (only 'not', and only in conditions)");
    }
    if (consequent && t == "not") {
      throw std::invalid_argument("'not' in a conclusion is not supported (the complement of an output term)");
    }
    return t;
  };

  Rule rule;
  expect_word("if");
  bool have_connective = false;
  for (;;) {
    Antecedent a;
    a.input = std::string(expect("an input name"));
    expect_word("is");
    if (at(i) == "not") {
      a.negated = true;
      ++i;
    }
    a.term = std::string(expect_term(false));
    rule.antecedents.push_back(std::move(a));
    const std::string_view next = expect("'and', 'or' or 'then'");
    if (next == "then") break;
    if (next != "and" && next != "or") {
      throw std::invalid_argument("expected 'and', 'or' or 'then', got " + text::quoted(next));
    }
    const Connective c = next == "and" ? Connective::And : Connective::Or;
    if (have_connective && c != rule.connective) {
      throw std::invalid_argument("the condition mixes 'and' and 'or': use one connective per rule "
                                  "(an 'or' condition is the same as several rules)");
    }
    rule.connective = c;
    have_connective = true;
  }
  for (;;) {
    Consequent c;
    c.output = std::string(expect("an output name"));
    expect_word("is");
    c.term = std::string(expect_term(true));
    rule.consequents.push_back(std::move(c));
    if (i == tok.size()) break;
    const std::string_view next = tok[i++];
    if (next == "with") {
      const std::string_view w = expect("a weight");
      const auto v = text::parse_number(w);
      if (!v) throw std::invalid_argument("weight " + text::quoted(w) + " is not a number");
      rule.weight = *v;
      if (i != tok.size()) throw std::invalid_argument("unexpected " + text::quoted(tok[i]) + " after the weight");
      break;
    }
    if (next != "and" && next != ",") {
      throw std::invalid_argument("expected 'and', ',' or 'with' after a conclusion, got " + text::quoted(next));
    }
  }
  validate(rule, spec);
  return rule;
}

}  // namespace chassis::fuzzy
