// The hot path: one inference over the compiled model (model.hpp). Nothing
// here allocates, locks or throws; the real-time loop calls it every period.
// Built with its own vectoriser setting (libs/fuzzy/CMakeLists.txt).
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "chassis/fuzzy/engine.hpp"
#include "model.hpp"

namespace chassis::fuzzy {

std::span<const double> Engine::aggregated(std::size_t o) const noexcept {
  const auto& out = model_->outputs[o];
  return {aggregate_.data() + out.offset, out.n};
}

std::span<const double> Engine::universe(std::size_t o) const noexcept {
  const auto& out = model_->outputs[o];
  return {model_->universe.data() + out.offset, out.n};
}

Engine::Status Engine::evaluate(std::span<const double> in, std::span<double> out) noexcept {
  const Model& m = *model_;
  const auto defaults = [&] {
    for (std::size_t o = 0; o < std::min(out.size(), m.outputs.size()); ++o) out[o] = m.outputs[o].default_value;
    return Status::InvalidInput;
  };
  if (in.size() != m.inputs.size() || out.size() != m.outputs.size()) return defaults();

  // Fuzzification, inputs clamped into their universes.
  for (std::size_t i = 0; i < m.inputs.size(); ++i) {
    const auto& v = m.inputs[i];
    if (std::isnan(in[i])) return defaults();
    const double x = std::clamp(in[i], v.min, v.max);
    for (std::uint32_t t = v.term_begin; t < v.term_end; ++t) degree_[t] = m.input_mfs[t](x);
  }

  // Rule strengths: AND = min, OR = max, times the weight. Implication (min)
  // and aggregation (max) commute with grouping the rules by conclusion:
  // max_r min(α_r, μ_T(u)) = min(max_r α_r, μ_T(u)) over the rules r that
  // conclude T, so one activation per output term carries every rule.
  std::fill(activation_.begin(), activation_.end(), 0.0);
  for (const auto& r : m.rules) {
    double s = r.is_and ? 1.0 : 0.0;
    for (std::uint32_t c = r.cond_begin; c < r.cond_end; ++c) {
      const auto& cond = m.conditions[c];
      const double d = cond.negated ? 1.0 - degree_[cond.term] : degree_[cond.term];
      s = r.is_and ? std::min(s, d) : std::max(s, d);
    }
    s *= r.weight;
    if (s > 0.0) {
      for (std::uint32_t c = r.concl_begin; c < r.concl_end; ++c) {
        activation_[m.conclusions[c]] = std::max(activation_[m.conclusions[c]], s);
      }
    }
  }

  Status status = Status::Ok;
  for (std::size_t o = 0; o < m.outputs.size(); ++o) {
    const auto& v = m.outputs[o];
    double* agg = aggregate_.data() + v.offset;
    const double* u = m.universe.data() + v.offset;
    // The terms that fired, and the sample range where any of them is > 0.
    std::size_t n_active = 0;
    std::uint32_t lo = v.n, hi = 0;
    for (std::uint32_t t = v.term_begin; t < v.term_end; ++t) {
      if (activation_[t] <= 0.0) continue;
      const auto& ot = m.out_terms[t];
      active_mu_[n_active] = m.samples.data() + ot.sample_offset;
      active_a_[n_active] = activation_[t];
      active_k_[2 * n_active] = ot.k_begin;
      active_k_[2 * n_active + 1] = ot.k_end;
      ++n_active;
      lo = std::min(lo, ot.k_begin);
      hi = std::max(hi, ot.k_end);
    }
    if (n_active == 0) {
      std::fill(agg, agg + v.n, 0.0);
      out[o] = v.default_value;
      status = Status::NoRuleFired;
      continue;
    }
    // Aggregate: each fired term, clipped at its activation, over its own
    // support only; then weight and sum over the union of the supports.
    std::fill(agg, agg + v.n, 0.0);
    for (std::size_t j = 0; j < n_active; ++j) {
      const double a = active_a_[j];
      const double* mu = active_mu_[j];
      for (std::uint32_t k = active_k_[2 * j]; k < active_k_[2 * j + 1]; ++k) agg[k] = std::max(agg[k], std::min(a, mu[k]));
    }
    // Two partial sums each (even and odd k), so consecutive additions do
    // not wait on each other.
    double w0a = 0, w0b = 0, wua = 0, wub = 0;
    std::uint32_t k = lo;
    if (v.squared) {
      for (; k + 1 < hi; k += 2) {
        const double wa = agg[k] * agg[k], wb = agg[k + 1] * agg[k + 1];  // eq. (8): weight μ²
        w0a += wa;
        w0b += wb;
        wua += wa * u[k];
        wub += wb * u[k + 1];
      }
      if (k < hi) {
        w0a += agg[k] * agg[k];
        wua += agg[k] * agg[k] * u[k];
      }
    } else {
      for (; k + 1 < hi; k += 2) {
        w0a += agg[k];
        w0b += agg[k + 1];
        wua += agg[k] * u[k];
        wub += agg[k + 1] * u[k + 1];
      }
      if (k < hi) {
        w0a += agg[k];
        wua += agg[k] * u[k];
      }
    }
    const double sw = w0a + w0b;
    if (sw > 0.0) {
      out[o] = (wua + wub) / sw;
    } else {
      out[o] = v.default_value;
      status = Status::NoRuleFired;
    }
  }
  return status;
}
}  // namespace chassis::fuzzy
