#include "chassis/fuzzy/transform.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace chassis::fuzzy {
namespace {

MembershipFunction scaled(const MembershipFunction& mf, double k) {
  const auto p = mf.parameters();
  std::vector<double> q(p.begin(), p.end());
  if (mf.shape() == MembershipFunction::Shape::Points) {
    for (std::size_t i = 0; i < q.size(); i += 2) q[i] *= k;  // x, not mu
  } else {
    for (double& x : q) x *= k;
  }
  return MembershipFunction::make(mf.shape(), q);
}

template <class Var>
void scale(Var& v, double k) {
  if (!(std::isfinite(k) && k > 0)) {
    throw std::invalid_argument("variable '" + v.name + "': a scale factor must be finite and > 0, got " +
                                std::to_string(k));
  }
  v.min *= k;
  v.max *= k;
  for (auto& t : v.terms) t.mf = scaled(t.mf, k);
}

}  // namespace

EngineSpec rescaled(const EngineSpec& spec, std::span<const double> in, std::span<const double> out) {
  if (in.size() != spec.inputs.size() || out.size() != spec.outputs.size()) {
    throw std::invalid_argument("rescaled: " + std::to_string(in.size()) + " input and " + std::to_string(out.size()) +
                                " output factors for an engine with " + std::to_string(spec.inputs.size()) + " and " +
                                std::to_string(spec.outputs.size()));
  }
  EngineSpec s = spec;
  for (std::size_t i = 0; i < s.inputs.size(); ++i) scale(s.inputs[i], in[i]);
  for (std::size_t o = 0; o < s.outputs.size(); ++o) {
    scale(s.outputs[o], out[o]);
    s.outputs[o].default_value *= out[o];
  }
  validate(s);
  return s;
}

}  // namespace chassis::fuzzy
