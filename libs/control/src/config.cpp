#include "chassis/control/config.hpp"

#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <tuple>

#include "chassis/core/log.hpp"
#include "chassis/fuzzy/io.hpp"

namespace chassis::control {

namespace {

using config::Node;

// Plausible ranges, argued in libs/control/README.md ("Channel files"). The
// gains act on one channel's error (rad/s or m/s) and give its command in the
// same unit.
constexpr config::InRange<double> kKp{0.0, 100.0};
constexpr config::InRange<double> kKi{0.0, 1000.0};
constexpr config::InRange<double> kKd{0.0, 10.0};

GainRange read_range(const Node& limits, const char* key, config::InRange<double> range) {
  const auto r = limits.get<std::array<double, 2>>(key, range);
  if (r[0] > r[1]) limits.at(key).fail("expected [min, max] with min <= max");
  return {r[0], r[1]};
}

// Re-raises a std::invalid_argument at `node`.
template <class F>
auto at_node(const Node& node, F&& f) {
  try {
    return f();
  } catch (const std::invalid_argument& e) {
    node.fail(e.what());
  }
}

void read_fuzzy(const Node& node, FuzzyTuning& f) {
  const Node rb = node.at("rule_base");
  std::filesystem::path path = rb.as<std::string>();
  if (path.is_relative()) path = std::filesystem::path(node.file()).parent_path() / path;
  // The substitute for an output the rule base gives no value for when no
  // rule fires (an FLL file's `default: nan`, as fuzzylite and QtFuzzyLite
  // export them): said in the configuration, and said again in a warning.
  fuzzy::LoadOptions options;
  // A gain change (the outputs' universes are within ±1000 on every shipped rule base).
  if (const auto d = node.find<double>("no_rule_default", config::in_range(-1000.0, 1000.0))) {
    options.no_rule_default = *d;
  }
  fuzzy::Engine engine = [&] {
    fuzzy::LoadReport report;
    fuzzy::EngineSpec spec = fuzzy::load_file(path, options, &report);  // its own errors name its own file
    for (const auto& output : report.substituted) {
      log::warn("%s: output '%s' has no value for when no rule fires (default: nan); %s uses %g then "
                "(fuzzy.no_rule_default)",
                path.string().c_str(), output.c_str(), node.where().c_str(), *options.no_rule_default);
    }
    return at_node(rb, [&] { return fuzzy::Engine(std::move(spec)); });
  }();
  if (engine.input_count() != 2 || engine.output_count() != 3) {
    rb.fail("the rule base has " + std::to_string(engine.input_count()) + " inputs and " +
            std::to_string(engine.output_count()) + " outputs; the fuzzy PID needs 2 (|E|, |dE/dt|) and 3 (dKp, dKi, dKd)");
  }
  const Node in = node.at("inputs");
  const Node out = node.at("outputs");
  const auto bind_in = [&](const char* key) {
    const std::string name = in.get<std::string>(key);
    return at_node(in.at(key), [&] { return engine.input_index(name); });
  };
  const auto bind_out = [&](const char* key) {
    const std::string name = out.get<std::string>(key);
    return at_node(out.at(key), [&] { return engine.output_index(name); });
  };
  f.input_abs_error = bind_in("abs_error");
  f.input_abs_error_rate = bind_in("abs_error_rate");
  f.output_kp = bind_out("kp");
  f.output_ki = bind_out("ki");
  f.output_kd = bind_out("kd");
  const Node scale = node.at("scale");
  f.ke = scale.get<double>("ke", config::in_range(0.0001, 10000.0));
  f.kec = scale.get<double>("kec", config::in_range(0.0001, 10000.0));
  // A gain change is no larger than the gain's own range, either way.
  f.kup = scale.get<double>("kup", config::in_range(-kKp.hi, kKp.hi));
  f.kui = scale.get<double>("kui", config::in_range(-kKi.hi, kKi.hi));
  f.kud = scale.get<double>("kud", config::in_range(-kKd.hi, kKd.hi));
  if (const auto qt = node.child("query_table")) {
    fuzzy::QueryTableOptions opt;
    opt.nx = qt->get<int>("nx", config::in_range(2, 4096));
    opt.ny = qt->get<int>("ny", config::in_range(2, 4096));
    if (f.input_abs_error != 0) qt->fail("a query table needs abs_error to be the engine's first input");
    f.table = std::make_shared<const fuzzy::QueryTable>(engine, opt);
  }
  f.engine = std::move(engine);
}

}  // namespace

ChannelConfig read_channel_config(const Node& node) {
  ChannelConfig c;
  c.mode = node.get_enum<TuningMode>("mode", {{"fuzzy", TuningMode::Fuzzy}, {"fixed", TuningMode::Fixed}});
  const Node gains = node.at("gains");
  c.base.kp = gains.get<double>("kp", kKp);
  c.base.ki = gains.get<double>("ki", kKi);
  c.base.kd = gains.get<double>("kd", kKd);
  const Node limits = node.at("gain_limits");
  c.kp_range = read_range(limits, "kp", kKp);
  c.ki_range = read_range(limits, "ki", kKi);
  c.kd_range = read_range(limits, "kd", kKd);
  for (const auto& [key, base, range] : {std::tuple{"kp", c.base.kp, c.kp_range}, std::tuple{"ki", c.base.ki, c.ki_range},
                                         std::tuple{"kd", c.base.kd, c.kd_range}}) {
    if (base < range.min || base > range.max) {
      gains.at(key).fail("the base gain lies outside gain_limits." + std::string(key) + " (" +
                         limits.at(key).where() + ")");
    }
  }
  const auto out = node.get<std::array<double, 2>>("output_limits", config::in_range(-1000.0, 1000.0));
  c.pid.output_min = out[0];
  c.pid.output_max = out[1];
  c.pid.output_rate_limit = node.get<double>("output_rate_limit", config::in_range_or_inf(0.001, 100000.0));
  c.pid.derivative_filter_s = node.get<double>("derivative_filter_s", config::in_range(0.0, 10.0));
  if (const auto f = node.child("fuzzy")) {
    read_fuzzy(*f, c.fuzzy);
  } else if (c.mode == TuningMode::Fuzzy) {
    node.at("fuzzy");  // "missing required key", with a did-you-mean
  }
  node.check_all_used();
  at_node(node, [&] { validate(c); });
  return c;
}

}  // namespace chassis::control
