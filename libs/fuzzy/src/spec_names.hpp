// What the validation, the compiler and their messages share about a spec:
// an output's sample points and the names of its variables and terms.
#pragma once

#include <string>
#include <string_view>

#include "chassis/fuzzy/engine.hpp"

namespace chassis::fuzzy::detail {

// u_k, the centre of cell k of an output's discrete universe (engine.hpp).
inline double sample_point(const OutputVariable& o, int k) {
  return o.min + (k + 0.5) * (o.max - o.min) / o.resolution;
}

template <class Var>
const Term* find_term(const Var& v, std::string_view name) {
  for (const Term& t : v.terms) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

template <class Var>
std::string term_list(const Var& v) {
  std::string s;
  for (const Term& t : v.terms) s += (s.empty() ? "" : ", ") + t.name;
  return s;
}

template <class Vars>
std::string name_list(const Vars& vars) {
  std::string s;
  for (const auto& v : vars) s += (s.empty() ? "" : ", ") + v.name;
  return s;
}

}  // namespace chassis::fuzzy::detail
