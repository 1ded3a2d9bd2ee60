// Reading and writing engine descriptions: our YAML schema (through
// chassis::config), fuzzylite's FLL, MATLAB's .fis — the Mamdani subset this
// engine evaluates exactly — and an FLL writer so that fuzzylite can evaluate
// the same engine.
//
// Every reader throws chassis::config::Error naming the file, the line and
// (for YAML) the key: a construct the engine cannot evaluate exactly (Sugeno,
// operators other than min/max, other membership shapes, hedges, ...) is an
// error, never approximated.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "chassis/config/config.hpp"
#include "chassis/fuzzy/engine.hpp"

namespace chassis::fuzzy {

// The YAML schema (libs/fuzzy/README.md): `node` is the engine's own mapping;
// every key below it must be known (check_all_used).
EngineSpec read_yaml(const config::Node& node);

// An output whose file gives no number for when no rule fires — fuzzylite's
// and QtFuzzyLite's usual `default: nan`, or no `default:` at all, which
// fuzzylite reads as nan — gets `no_rule_default` when it is set, and is
// listed in LoadReport::substituted so that the caller can say so; without
// it, it is an error naming the output (a controller needs a number).
struct LoadOptions {
  std::optional<double> no_rule_default;
};
struct LoadReport {
  std::vector<std::string> substituted;  // outputs that took no_rule_default
};

// fuzzylite FLL text (fuzzylite 6 syntax). `file` names the source in errors.
EngineSpec parse_fll(std::string_view text, const std::string& file, const LoadOptions& options = {},
                     LoadReport* report = nullptr);
// MATLAB Fuzzy Logic Toolbox .fis text. MATLAB has no default output value:
// as in MATLAB, an output takes the midpoint of its range when no rule
// fires. Resolution 101, MATLAB's default number of sample points.
EngineSpec parse_fis(std::string_view text, const std::string& file);

// By extension: .yaml/.yml (the whole document is the engine), .fll, .fis.
// `options` concern FLL files (YAML requires a number; .fis has MATLAB's rule).
EngineSpec load_file(const std::filesystem::path& path, const LoadOptions& options = {}, LoadReport* report = nullptr);

// FLL text fuzzylite 6 reads back to the same engine: numbers in their
// shortest exact form, inputs with lock-range (our inputs are clamped).
// Throws std::invalid_argument for an output with the squared-weight centroid
// (eq. 8), which FLL cannot express: export a copy set to Defuzzifier::Centroid.
std::string to_fll(const EngineSpec& spec);

// MATLAB .fis text that parse_fis, MATLAB and fuzzylite read back: triangle
// trimf, trapezoid trapmf, shoulders linzmf / linsmf, rectangle as a trapmf
// with vertical edges. What .fis cannot carry: the squared-weight centroid
// and `points` terms (std::invalid_argument, as to_fll), the resolution and
// the default (readers take their own: 101 points and the range's midpoint
// in MATLAB and parse_fis, nan in fuzzylite).
std::string to_fis(const EngineSpec& spec);

// Rule text, the grammar of FLL's "rule:" lines:
//   if E is Z and EC is not B then dKp is PB and dKi is Z with 0.5
// One connective per rule (and | or), "not" the only hedge, no parentheses;
// conclusions may also be separated by commas ("then a is X, b is Y").
// Throws std::invalid_argument with the reason; names are checked against
// `spec` (validate(rule, spec)).
Rule parse_rule(std::string_view text, const EngineSpec& spec);

}  // namespace chassis::fuzzy
