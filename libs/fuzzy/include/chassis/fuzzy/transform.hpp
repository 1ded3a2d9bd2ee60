// Changes of an engine's units: every variable's universe and the breakpoints
// of its terms multiplied by a factor. An input scaled by 1/k reads x where
// the original read k·x; an output scaled by k gives k times the original's
// result (the centroid of a set stretched by k is k times as far, both
// centroids). The fuzzy PID's scaling (ke, kec in; kup, kui, kud out) folded
// in this way gives the same engine in physical units: the rule base as the
// controller runs it, for the tools engineers tune rule bases in.
#pragma once

#include <span>

#include "chassis/fuzzy/engine.hpp"

namespace chassis::fuzzy {

// Factors per input and per output (in the spec's order), each > 0 and
// finite; outputs' defaults are scaled with them. Throws std::invalid_argument
// for a wrong count or factor.
EngineSpec rescaled(const EngineSpec& spec, std::span<const double> input_factors,
                    std::span<const double> output_factors);

}  // namespace chassis::fuzzy
