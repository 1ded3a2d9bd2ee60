// Engine::Model, the compiled form of an EngineSpec: flat arrays of
// membership functions, conditions, conclusions and output samples, built by
// compile.cpp and read by the hot path in evaluate.cpp.
#pragma once

#include <cstdint>
#include <vector>

#include "chassis/fuzzy/engine.hpp"

namespace chassis::fuzzy {

struct Engine::Model {
  EngineSpec spec;

  struct Input {
    double min, max;
    std::uint32_t term_begin, term_end;  // into input_mfs / degree_
  };
  std::vector<Input> inputs;
  std::vector<MembershipFunction> input_mfs;

  struct Condition {
    std::uint32_t term;  // flat input-term index
    bool negated;
  };
  struct CompiledRule {
    std::uint32_t cond_begin, cond_end;
    std::uint32_t concl_begin, concl_end;
    bool is_and;
    double weight;
  };
  std::vector<Condition> conditions;
  std::vector<std::uint32_t> conclusions;  // flat output-term indices
  std::vector<CompiledRule> rules;

  struct OutTerm {
    std::uint32_t sample_offset;  // into samples
    std::uint32_t k_begin, k_end;  // samples where mu > 0
  };
  struct Output {
    std::uint32_t term_begin, term_end;  // into out_terms / activation_
    std::uint32_t offset;                // into universe / aggregate_
    std::uint32_t n;
    double default_value;
    bool squared;
  };
  std::vector<Output> outputs;
  std::vector<OutTerm> out_terms;
  std::vector<double> samples;   // μ of every output term at its output's sample points
  std::vector<double> universe;  // u_k of every output
};

}  // namespace chassis::fuzzy
