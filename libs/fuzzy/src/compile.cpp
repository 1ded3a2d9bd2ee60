// Compilation of a validated EngineSpec into Engine::Model (model.hpp), the
// scratch buffers sized once, and the Engine's look-ups by name.
#include <algorithm>
#include <cstdint>
#include <memory>
#include <stdexcept>

#include "chassis/fuzzy/engine.hpp"
#include "model.hpp"
#include "spec_names.hpp"
#include "text.hpp"

namespace chassis::fuzzy {

using detail::name_list;
using detail::sample_point;

namespace {

template <class Var>
std::uint32_t term_index(const Var& v, std::string_view name) {
  for (std::size_t i = 0; i < v.terms.size(); ++i) {
    if (v.terms[i].name == name) return static_cast<std::uint32_t>(i);
  }
  return 0;  // unreachable after validate()
}

template <class Vars>
std::size_t var_index(const Vars& vars, std::string_view name) {
  for (std::size_t i = 0; i < vars.size(); ++i) {
    if (vars[i].name == name) return i;
  }
  return 0;  // unreachable after validate()
}

}  // namespace

Engine::Engine(EngineSpec spec) {
  validate(spec);
  auto m = std::make_shared<Model>();
  m->spec = std::move(spec);
  const EngineSpec& s = m->spec;

  std::vector<std::uint32_t> in_base, out_base;
  for (const auto& in : s.inputs) {
    in_base.push_back(static_cast<std::uint32_t>(m->input_mfs.size()));
    for (const auto& t : in.terms) m->input_mfs.push_back(t.mf);
    m->inputs.push_back({in.min, in.max, in_base.back(), static_cast<std::uint32_t>(m->input_mfs.size())});
  }
  std::uint32_t offset = 0;
  for (const auto& out : s.outputs) {
    Model::Output o{};
    o.term_begin = static_cast<std::uint32_t>(m->out_terms.size());
    o.offset = offset;
    o.n = static_cast<std::uint32_t>(out.resolution);
    o.default_value = out.default_value;
    o.squared = out.defuzzifier == Defuzzifier::SquaredCentroid;
    for (std::uint32_t k = 0; k < o.n; ++k) m->universe.push_back(sample_point(out, static_cast<int>(k)));
    for (const auto& t : out.terms) {
      Model::OutTerm ot{static_cast<std::uint32_t>(m->samples.size()), o.n, 0};
      for (std::uint32_t k = 0; k < o.n; ++k) {
        const double mu = t.mf(m->universe[offset + k]);
        m->samples.push_back(mu);
        if (mu > 0.0) {
          ot.k_begin = std::min(ot.k_begin, k);
          ot.k_end = k + 1;
        }
      }
      m->out_terms.push_back(ot);
    }
    o.term_end = static_cast<std::uint32_t>(m->out_terms.size());
    out_base.push_back(o.term_begin);
    m->outputs.push_back(o);
    offset += o.n;
  }
  for (const Rule& r : s.rules) {
    Model::CompiledRule cr{};
    cr.cond_begin = static_cast<std::uint32_t>(m->conditions.size());
    for (const auto& a : r.antecedents) {
      const std::size_t i = var_index(s.inputs, a.input);
      m->conditions.push_back({in_base[i] + term_index(s.inputs[i], a.term), a.negated});
    }
    cr.cond_end = static_cast<std::uint32_t>(m->conditions.size());
    cr.concl_begin = static_cast<std::uint32_t>(m->conclusions.size());
    for (const auto& c : r.consequents) {
      const std::size_t o = var_index(s.outputs, c.output);
      m->conclusions.push_back(out_base[o] + term_index(s.outputs[o], c.term));
    }
    cr.concl_end = static_cast<std::uint32_t>(m->conclusions.size());
    cr.is_and = r.connective == Connective::And;
    cr.weight = r.weight;
    m->rules.push_back(cr);
  }

  degree_.assign(m->input_mfs.size(), 0.0);
  activation_.assign(m->out_terms.size(), 0.0);
  aggregate_.assign(m->universe.size(), 0.0);
  std::size_t most_terms = 0;
  for (const auto& o : m->outputs) most_terms = std::max<std::size_t>(most_terms, o.term_end - o.term_begin);
  active_mu_.assign(most_terms, nullptr);
  active_a_.assign(most_terms, 0.0);
  active_k_.assign(2 * most_terms, 0);
  model_ = std::move(m);
}

const EngineSpec& Engine::spec() const noexcept { return model_->spec; }
std::size_t Engine::input_count() const noexcept { return model_->inputs.size(); }
std::size_t Engine::output_count() const noexcept { return model_->outputs.size(); }

std::size_t Engine::input_index(std::string_view name) const {
  const auto& v = model_->spec.inputs;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (v[i].name == name) return i;
  }
  throw std::invalid_argument("engine " + text::quoted(model_->spec.name) + " has no input " + text::quoted(name) +
                              " (inputs: " + name_list(v) + ")");
}

std::size_t Engine::output_index(std::string_view name) const {
  const auto& v = model_->spec.outputs;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (v[i].name == name) return i;
  }
  throw std::invalid_argument("engine " + text::quoted(model_->spec.name) + " has no output " + text::quoted(name) +
                              " (outputs: " + name_list(v) + ")");
}
}  // namespace chassis::fuzzy
