// chassis::fuzzy readers and writer: the shipped YAML, real FLL and .fis
// files (tests/data/fuzzy), rejected files with the line that is wrong, and
// the FLL round trip.
#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <iterator>
#include <random>
#include <string>

#include "chassis/fuzzy/engine.hpp"
#include "chassis/fuzzy/io.hpp"

namespace chassis::fuzzy {
namespace {

const std::string kData = CHASSIS_SOURCE_DIR "/tests/data/fuzzy/";
const std::string kRules = CHASSIS_SOURCE_DIR "/deploy/control/fuzzy_pid_rules.yaml";

config::Error error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const config::Error& e) {
    return e;
  }
  ADD_FAILURE() << "no config::Error thrown";
  return config::Error("", 0, 0, "", "");
}

EngineSpec yaml(const std::string& text) { return read_yaml(config::Node::parse(text, "test.yaml")); }

// Evaluations of two specs on the same random inputs agree to `tol`.
void expect_same_outputs(const EngineSpec& a, const EngineSpec& b, double tol) {
  Engine ea(a), eb(b);
  ASSERT_EQ(ea.input_count(), eb.input_count());
  ASSERT_EQ(ea.output_count(), eb.output_count());
  std::mt19937_64 rng(3);
  std::vector<double> in(ea.input_count()), oa(ea.output_count()), ob(ea.output_count());
  for (int n = 0; n < 300; ++n) {
    for (std::size_t i = 0; i < in.size(); ++i) {
      std::uniform_real_distribution<double> u(a.inputs[i].min, a.inputs[i].max);
      in[i] = u(rng);
    }
    ea.evaluate(in, oa);
    eb.evaluate(in, ob);
    for (std::size_t o = 0; o < oa.size(); ++o) ASSERT_NEAR(oa[o], ob[o], tol) << "output " << o;
  }
}

// ---- YAML ------------------------------------------------------------------------

TEST(FuzzyYaml, ShippedRuleBase) {
  const EngineSpec s = load_file(kRules);
  EXPECT_EQ(s.name, "fuzzy_pid_gains");
  ASSERT_EQ(s.inputs.size(), 2u);
  ASSERT_EQ(s.outputs.size(), 3u);
  EXPECT_EQ(s.inputs[0].name, "E");
  EXPECT_EQ(s.inputs[1].name, "EC");
  EXPECT_EQ(s.outputs[2].name, "dKd");
  EXPECT_EQ(s.outputs[1].terms.size(), 7u);  // through the YAML alias
  EXPECT_EQ(s.outputs[0].defuzzifier, Defuzzifier::SquaredCentroid);
  EXPECT_EQ(s.outputs[0].resolution, 201);
  ASSERT_EQ(s.rules.size(), 16u);  // 4 x 4 cells, three conclusions each
  EXPECT_EQ(to_string(s.rules[0]), "if E is Z and EC is Z then dKp is PM and dKi is PB and dKd is PM");
  EXPECT_EQ(to_string(s.rules[15]), "if E is B and EC is B then dKp is PS and dKi is NB and dKd is NS");
}

const std::string kSmall = R"(name: small
defuzzifier: centroid
resolution: 101
inputs:
  x:
    range: [0, 1]
    terms:
      lo: {left_shoulder: [0, 1]}
      hi: {points: [[0, 0], [1, 1]]}
outputs:
  y:
    range: [0, 1]
    default: 0.5
    defuzzifier: squared_centroid
    terms:
      a: {triangle: [0, 0, 1]}
      b: {trapezoid: [0, 0.8, 1, 1]}
rules:
  - if x is lo then y is a
  - if x is hi then y is b with 0.5
)";

TEST(FuzzyYaml, ExplicitRulesAndPerOutputOverrides) {
  const EngineSpec s = yaml(kSmall);
  EXPECT_EQ(s.outputs[0].defuzzifier, Defuzzifier::SquaredCentroid);
  EXPECT_EQ(s.outputs[0].resolution, 101);
  EXPECT_EQ(s.inputs[0].terms[1].mf, MembershipFunction::points({{0, 0}, {1, 1}}));
  ASSERT_EQ(s.rules.size(), 2u);
  EXPECT_EQ(s.rules[1].weight, 0.5);
}

TEST(FuzzyYaml, ErrorsNameLineAndKey) {
  auto edit = [](std::string from, std::string to) {
    std::string t = kSmall;
    t.replace(t.find(from), from.size(), to);
    return t;
  };
  config::Error e = error_of([&] { yaml(edit("resolution: 101", "resolutoin: 101")); });
  EXPECT_EQ(std::string(e.what()), "test.yaml:1: resolution: missing required key (did you mean 'resolutoin' on line 3?)");

  e = error_of([&] { yaml(edit("triangle: [0, 0, 1]", "triangle: [0, 1, 0]")); });
  EXPECT_EQ(std::string(e.what()),
            "test.yaml:16: outputs.y.terms.a.triangle: triangle [0, 1, 0]: breakpoints must be in non-decreasing order");

  e = error_of([&] { yaml(edit("triangle: [0, 0, 1]", "gauss: [0, 1]")); });
  EXPECT_EQ(e.line(), 16);
  EXPECT_NE(std::string(e.what()).find("unknown shape 'gauss'"), std::string::npos) << e.what();

  e = error_of([&] { yaml(edit("if x is hi then y is b", "if x is high then y is b")); });
  EXPECT_EQ(std::string(e.what()),
            "test.yaml:20: rules[1]: rule 'if x is high then y is b with 0.5': input 'x' has no term 'high' (terms: "
            "lo, hi)");

  e = error_of([&] { yaml(edit("    default: 0.5\n", "")); });
  EXPECT_EQ(std::string(e.what()), "test.yaml:11: outputs.y.default: missing required key");

  e = error_of([&] { yaml(edit("rules:", "rulez:")); });
  EXPECT_EQ(e.line(), 1);  // no rules at all is reported first ...
  e = error_of([&] { yaml(kSmall + "colour: blue\n"); });
  EXPECT_EQ(std::string(e.what()), "test.yaml:21: colour: unknown key");  // ... and a stray key once the rest is fine
}

TEST(FuzzyYaml, RuleTableErrors) {
  const std::string head = R"(defuzzifier: centroid
resolution: 101
inputs:
  a: {range: [0, 1], terms: {L: {left_shoulder: [0, 1]}, H: {right_shoulder: [0, 1]}}}
  b: {range: [0, 1], terms: {L: {left_shoulder: [0, 1]}, H: {right_shoulder: [0, 1]}}}
outputs:
  y: {range: [0, 1], default: 0, terms: {N: {triangle: [0, 0, 1]}, P: {triangle: [0, 1, 1]}}}
rule_tables:
  - rows: a
    columns: b
    outputs:
      y:
)";
  EXPECT_EQ(yaml(head + "        L: [N, ~]\n        H: [P, P]\n").rules.size(), 3u);  // ~: no rule
  config::Error e = error_of([&] { yaml(head + "        L: [N, P, P]\n        H: [P, P]\n"); });
  EXPECT_EQ(std::string(e.what()),
            "test.yaml:13: rule_tables[0].outputs.y.L: expected 2 cells, one per term of 'b' (L, H), got 3");
  e = error_of([&] { yaml(head + "        L: [N, Q]\n        H: [P, P]\n"); });
  EXPECT_EQ(std::string(e.what()), "test.yaml:13: rule_tables[0].outputs.y.L[1]: output 'y' has no term 'Q'");
  e = error_of([&] { yaml(head + "        L: [N, P]\n"); });
  EXPECT_EQ(std::string(e.what()),
            "test.yaml:12: rule_tables[0].outputs.y: row 'H' is missing: one row per term of 'a' (use ~ for a cell "
            "without a rule)");
  e = error_of([&] { yaml(head + "        L: [N, P]\n        H: [P, P]\n        M: [P, P]\n"); });
  EXPECT_EQ(std::string(e.what()), "test.yaml:15: rule_tables[0].outputs.y.M: unknown key");
}

// ---- FLL -------------------------------------------------------------------------

TEST(FuzzyFll, ReadsAHandWrittenFile) {
  const EngineSpec s = load_file(kData + "heater.fll");
  EXPECT_EQ(s.name, "heater");
  EXPECT_EQ(s.description, "heating power from the temperature error and its trend");
  ASSERT_EQ(s.inputs.size(), 2u);
  const auto& err = s.inputs[0].terms;
  EXPECT_EQ(err[0].mf, MembershipFunction::right_shoulder(0, 3));   // Ramp 0 3
  EXPECT_EQ(err[4].mf, MembershipFunction::left_shoulder(-4, -0.5));  // Ramp -0.5 -4
  EXPECT_EQ(s.inputs[1].terms[1].mf, MembershipFunction::rectangle(-0.2, 0.2));
  EXPECT_EQ(s.inputs[1].terms[2].mf, MembershipFunction::right_shoulder(0, 1));  // height 1 dropped
  EXPECT_EQ(s.outputs[0].terms[2].mf, MembershipFunction::points({{30, 0}, {50, 1}, {60, 1}, {80, 0}}));
  EXPECT_EQ(s.outputs[0].resolution, 200);
  EXPECT_EQ(s.outputs[0].defuzzifier, Defuzzifier::Centroid);
  ASSERT_EQ(s.rules.size(), 7u);
  EXPECT_EQ(to_string(s.rules[1]), "if error is cool and trend is not rising then power is medium");
  EXPECT_EQ(to_string(s.rules[3]), "if error is ok and trend is falling then power is low with 0.7");
  EXPECT_EQ(to_string(s.rules[5]), "if error is warm or error is hot then power is off");
  Engine e(s);
  const double cold[] = {4.5, 0.0};
  double p = 0;
  e.evaluate(cold, {&p, 1});
  EXPECT_GT(p, 80.0);  // cold room: high power
}

TEST(FuzzyFll, RejectedFilesNameTheirLine) {
  config::Error e = error_of([] { load_file(kData + "rejected_gaussian.fll"); });
  EXPECT_EQ(std::string(e.what()), kData + "rejected_gaussian.fll:7: term 'high': type 'Gaussian' is not supported "
                                           "(supported: Triangle, Trapezoid, Ramp, Rectangle, Discrete)");
  e = error_of([] { load_file(kData + "rejected_hedge.fll"); });
  EXPECT_EQ(std::string(e.what()),
            kData + "rejected_hedge.fll:15: hedge 'very' is not supported (only 'not', and only in conditions)");
}

const std::string kFll = R"(Engine: ops
InputVariable: x
  range: 0 1
  term: lo Ramp 1 0
  term: hi Ramp 0 1
OutputVariable: y
  range: 0 1
  aggregation: Maximum
  defuzzifier: Centroid 100
  default: 0
  lock-previous: false
  term: A Triangle 0 0.5 1
RuleBlock: b
  conjunction: Minimum
  disjunction: Maximum
  implication: Minimum
  activation: General
  rule: if x is lo or x is hi then y is A
)";

std::string fll_error(const std::string& from, const std::string& to) {
  std::string t = kFll;
  t.replace(t.find(from), from.size(), to);
  return error_of([&] { parse_fll(t, "ops.fll"); }).what();
}

TEST(FuzzyFll, RejectsOperatorsAndSettingsOutsideThePaper) {
  EXPECT_EQ(parse_fll(kFll, "ops.fll").rules.size(), 1u);
  EXPECT_EQ(fll_error("conjunction: Minimum", "conjunction: AlgebraicProduct"),
            "ops.fll:14: conjunction 'AlgebraicProduct' is not supported: the paper's AND is min (Minimum)");
  EXPECT_EQ(fll_error("disjunction: Maximum", "disjunction: none"),
            "ops.fll:18: the rule uses 'or' but its RuleBlock has 'disjunction: none'");
  EXPECT_EQ(fll_error("implication: Minimum", "implication: AlgebraicProduct"),
            "ops.fll:16: implication 'AlgebraicProduct' is not supported: the paper's implication is min (Minimum)");
  EXPECT_EQ(fll_error("aggregation: Maximum", "aggregation: AlgebraicSum"),
            "ops.fll:8: aggregation 'AlgebraicSum' is not supported: the paper's aggregation is max (Maximum)");
  EXPECT_EQ(fll_error("activation: General", "activation: Highest 2"),
            "ops.fll:17: activation 'Highest 2' is not supported: only General activation (every rule fires) is "
            "supported");
  EXPECT_EQ(fll_error("Centroid 100", "Bisector 100"),
            "ops.fll:9: defuzzifier 'Bisector 100' is not supported (only Centroid [resolution])");
  EXPECT_EQ(fll_error("default: 0", "default: nan"),
            "ops.fll:10: default: nan: the controller needs a number when no rule fires; write e.g. 'default: 0', "
            "or give the substitute in the configuration that loads this file");
  EXPECT_EQ(fll_error("lock-previous: false", "lock-previous: true"),
            "ops.fll:11: lock-previous: true is not supported (the engine keeps no state)");
  EXPECT_EQ(fll_error("term: A Triangle 0 0.5 1", "term: A Triangle 0 0.5 1 0.5"),
            "ops.fll:12: term 'A': height 0.5 is not supported (only 1)");
  EXPECT_EQ(fll_error("term: A Triangle 0 0.5 1", "term: A Triangle 0 1 0.5"),
            "ops.fll:12: triangle [0, 1, 0.5]: breakpoints must be in non-decreasing order");
  EXPECT_EQ(fll_error("  range: 0 1\n  aggregation", "  aggregation"), "ops.fll:6: output 'y': no 'range: min max'");
  EXPECT_EQ(fll_error("  default: 0\n", ""),
            "ops.fll:6: output 'y': no 'default: value'; the engine needs a number for when no rule fires (write one, "
            "or give the substitute in the configuration that loads this file)");
  EXPECT_EQ(fll_error("range: 0 1\n  term: lo", "range: 1 0\n  term: lo"),
            "ops.fll:3: range: expected finite min < max, got '1 0'");
  EXPECT_EQ(fll_error("lock-previous", "lock-prev"), "ops.fll:11: unknown key 'lock-prev' in an OutputVariable");
  EXPECT_EQ(fll_error("OutputVariable: y", "OutputVariable: x"), "ops.fll:6: variable 'x' is defined twice");
}

TEST(FuzzyFll, ExportImportRoundTripsExactly) {
  for (const std::string& path : {kRules, kData + "heater.fll", kData + "pid_gains.fis", kData + "shoulders.fis"}) {
    EngineSpec s = load_file(path);
    for (auto& o : s.outputs) o.defuzzifier = Defuzzifier::Centroid;
    const std::string fll = to_fll(s);
    const EngineSpec back = parse_fll(fll, "exported.fll");
    EXPECT_EQ(back, s) << path << "\n" << fll;
    EXPECT_EQ(to_fll(back), fll) << path;
  }
}

TEST(FuzzyFll, ExportRefusesTheSquaredCentroid) {
  try {
    to_fll(load_file(kRules));
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()),
              "output 'dKp' uses the squared-weight centroid (paper eq. 8), which FLL cannot express; export a copy "
              "with Defuzzifier::Centroid");
  }
}

// ---- .fis ----------------------------------------------------------------------

TEST(FuzzyFis, ReadsAMatlabFileAsTheSameEngineAsItsFllTwin) {
  const EngineSpec fis = load_file(kData + "pid_gains.fis");
  ASSERT_EQ(fis.inputs.size(), 2u);
  ASSERT_EQ(fis.outputs.size(), 3u);
  EXPECT_EQ(fis.outputs[0].resolution, 101);
  EXPECT_EQ(fis.outputs[0].default_value, 1.25);  // MATLAB: midpoint of [0.5, 2]
  EXPECT_EQ(fis.outputs[0].defuzzifier, Defuzzifier::Centroid);
  EXPECT_EQ(to_string(fis.rules[8]), "if e is S and ec is B then kp is M and ki is M and kd is S with 0.8");
  EngineSpec fll = load_file(kData + "pid_gains.fll");
  fll.name = fis.name;
  EXPECT_EQ(fll, fis);
  expect_same_outputs(fis, fll, 0.0);
}

TEST(FuzzyFis, ReadsShouldersDontCareNotAndOr) {
  const EngineSpec s = load_file(kData + "shoulders.fis");
  EXPECT_EQ(s.inputs[0].terms[0].mf, MembershipFunction::left_shoulder(1, 6));
  EXPECT_EQ(s.inputs[0].terms[1].mf, MembershipFunction::right_shoulder(4, 9));
  ASSERT_EQ(s.rules.size(), 4u);
  EXPECT_EQ(to_string(s.rules[2]), "if distance is far then brake is none");  // speed index 0: not used
  EXPECT_EQ(to_string(s.rules[3]), "if distance is not near or speed is fast then brake is some with 0.5");
}

TEST(FuzzyFis, RejectedFilesNameTheirLine) {
  config::Error e = error_of([] { load_file(kData + "rejected_sugeno.fis"); });
  EXPECT_EQ(std::string(e.what()),
            kData + "rejected_sugeno.fis:3: Type 'sugeno' is not supported: only 'mamdani' inference");
  e = error_of([] { load_file(kData + "rejected_prod.fis"); });
  EXPECT_EQ(std::string(e.what()),
            kData + "rejected_prod.fis:7: AndMethod 'prod' is not supported: the paper's AND is 'min'");
}

std::string fis_error(const std::string& from, const std::string& to) {
  std::ifstream in(kData + "pid_gains.fis");
  std::string t((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  t.replace(t.find(from), from.size(), to);
  return error_of([&] { parse_fis(t, "g.fis"); }).what();
}

TEST(FuzzyFis, StructuralErrors) {
  EXPECT_EQ(fis_error("'trimf',[0 0.5 1]", "'gaussmf',[0.2 0.5]"),
            "g.fis:19: MF2 'M': membership function type 'gaussmf' is not supported (supported: trimf, trapmf, linzmf, "
            "linsmf)");
  EXPECT_EQ(fis_error("DefuzzMethod='centroid'", "DefuzzMethod='bisector'"),
            "g.fis:12: DefuzzMethod 'bisector' is not supported: the paper's defuzzification is 'centroid'");
  EXPECT_EQ(fis_error("NumRules=9", "NumRules=8"), "g.fis:7: NumRules=8 but [Rules] has 9");
  EXPECT_EQ(fis_error("3 1, 3 1 1 (1) : 1", "3 1, 3 1 (1) : 1"),
            "g.fis:55: the rule has 2 input and 2 output indices; expected 2 and 3");
  EXPECT_EQ(fis_error("3 1, 3 1 1 (1) : 1", "4 1, 3 1 1 (1) : 1"),
            "g.fis:55: input 1 index '4': expected an integer in [-3, 3]");
  EXPECT_EQ(fis_error("3 1, 3 1 1 (1) : 1", "3 1, -3 1 1 (1) : 1"),
            "g.fis:55: output 1: a negative index (NOT of an output term) is not supported");
  EXPECT_EQ(fis_error("3 1, 3 1 1 (1) : 1", "3 1, 3 1 1 (1) : 3"), "g.fis:55: connection must be 1 (AND) or 2 (OR), got 3");
  EXPECT_EQ(fis_error("NumMFs=3\nMF1='S':'trimf',[-0.5 0 0.5]", "NumMFs=4\nMF1='S':'trimf',[-0.5 0 0.5]"),
            "g.fis:17: NumMFs=4 but MF4 is missing");
  EXPECT_EQ(fis_error("Range=[0 1]", "Range=[1 0]"), "g.fis:16: Range: expected [min max] with finite min < max, got '[1 0]'");
}

}  // namespace
}  // namespace chassis::fuzzy
