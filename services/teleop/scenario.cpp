#include "scenario.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

namespace chassis::teleop {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
// Plausible ranges, argued in deploy/scenarios/README.md.
constexpr config::InRange<double> kParameter{-1e6, 1e6};
constexpr config::InRange<double> kTime_s{0.0, 86400.0};

const config::Choices<msg::DriveMode> kModes = {
    {"idle", msg::DriveMode::Idle},         {"omni", msg::DriveMode::Omni},     {"straight", msg::DriveMode::Straight},
    {"oblique", msg::DriveMode::Oblique},   {"rotate", msg::DriveMode::Rotate}, {"path", msg::DriveMode::Path},
};

bool identifier(std::string_view s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  return std::all_of(s.begin(), s.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
}

// A number or an expression, read from a scalar.
Expression read_value(const config::Node& n, const std::vector<std::string>& variables) {
  if (!n.is_scalar() || n.is_null()) n.fail_expected("a number or an expression in quotes");
  const std::string text = n.as<std::string>();
  try {
    return Expression::compile(text, variables);
  } catch (const ExpressionError& e) {
    n.fail(std::string("expression '") + text + "': " + e.what());
  }
}

}  // namespace

Scenario Scenario::load(const config::Node& root, const std::optional<config::Node>& overrides) {
  Scenario sc;
  sc.name_ = root.get_or<std::string>("name", "");
  (void)root.find<std::string>("description");

  sc.variables_ = {"t", "time"};
  if (auto params = root.child("parameters")) {
    for (const auto& [name, node] : params->entries()) {
      if (!identifier(name) || name == "t" || name == "time" || name == "pi") {
        node.fail("a parameter name is an identifier other than t, time and pi");
      }
      sc.parameters_[name] = node.as<double>(kParameter);
    }
  }
  if (overrides) {
    for (const auto& [name, node] : overrides->entries()) {
      auto it = sc.parameters_.find(name);
      if (it == sc.parameters_.end()) {
        std::string known;
        for (const auto& [k, v] : sc.parameters_) known += (known.empty() ? "" : ", ") + k;
        node.fail("the scenario has no parameter '" + name + "' (it declares: " + (known.empty() ? "none" : known) + ")");
      }
      it->second = node.as<double>(kParameter);
    }
  }
  for (const auto& [k, v] : sc.parameters_) {
    sc.variables_.push_back(k);
    sc.parameter_values_.push_back(v);
  }

  const auto steps = root.at("steps");
  const auto items = steps.items();
  if (items.empty()) steps.fail("a scenario needs at least one step");
  for (const auto& n : items) {
    ScenarioStep st;
    st.where = n.where();
    st.at_s = n.get<double>("at_s", kTime_s);
    if (sc.steps_.empty() && st.at_s != 0) n.at("at_s").fail("the first step starts at 0");
    if (!sc.steps_.empty() && !(st.at_s > sc.steps_.back().at_s)) {
      n.at("at_s").fail("steps must be in time order: this one starts no later than the one before");
    }
    st.mode = n.get_enum<msg::DriveMode>("mode", kModes);

    const bool velocity = n.has("vx_mps") || n.has("vy_mps") || n.has("wz_radps") || n.has("wz_degps");
    const bool stick = n.has("stick_x") || n.has("stick_y") || n.has("stick_yaw");
    if (velocity && stick) n.fail("a step gives either body velocities (vx_mps, vy_mps, wz_radps) or sticks, not both");
    st.direct_velocity = !stick;
    auto channel = [&](std::initializer_list<const char*> keys) {
      for (const char* k : keys) {
        if (auto c = n.child(k)) return read_value(*c, sc.variables_);
      }
      return Expression::constant(0.0);
    };
    if (stick) {
      st.channels = {channel({"stick_x"}), channel({"stick_y"}), channel({"stick_yaw"})};
    } else {
      if (n.has("wz_radps") && n.has("wz_degps")) n.fail("give wz_radps or wz_degps, not both");
      st.wz_scale = n.has("wz_degps") ? kDegToRad : 1.0;
      st.channels = {channel({"vx_mps"}), channel({"vy_mps"}), channel({"wz_radps", "wz_degps"})};
    }

    if (auto a = n.find<double>("oblique_angle_deg", config::in_range(-180.0, 180.0))) {
      if (st.mode != msg::DriveMode::Oblique) n.at("oblique_angle_deg").fail("only applies to mode: oblique");
      st.oblique_angle_rad = *a * kDegToRad;
    }
    if (auto p = n.find<std::string>("path")) {
      if (st.mode != msg::DriveMode::Path) n.at("path").fail("only applies to mode: path");
      if (p->empty() || p->size() > 31) n.at("path").fail("a path name has 1 to 31 characters");
      st.path = *p;
    } else if (st.mode == msg::DriveMode::Path) {
      n.fail("mode: path needs `path:`, the name of one of the planner's paths");
    }
    st.deadman = n.get_or<bool>("deadman", true);
    st.turbo = n.get_or<bool>("turbo", false);
    st.estop = n.get_or<bool>("estop", false);
    st.reset = n.get_or<bool>("reset", false);
    n.check_all_used();
    sc.steps_.push_back(std::move(st));
  }
  sc.end_s_ = root.get<double>("end_s", kTime_s);
  if (!(sc.end_s_ > sc.steps_.back().at_s)) root.at("end_s").fail("end_s must come after the last step's at_s");
  return sc;
}

std::optional<msg::OperatorInput> Scenario::at(double time_s) const {
  if (time_s >= end_s_ || time_s < 0) return std::nullopt;
  const auto it = std::upper_bound(steps_.begin(), steps_.end(), time_s,
                                   [](double t, const ScenarioStep& s) { return t < s.at_s; });
  const ScenarioStep& st = *(it - 1);
  std::vector<double> values{time_s - st.at_s, time_s};
  values.insert(values.end(), parameter_values_.begin(), parameter_values_.end());

  std::array<double, 3> v{};
  static constexpr const char* kVelocity[] = {"vx_mps", "vy_mps", "wz"};
  static constexpr const char* kStick[] = {"stick_x", "stick_y", "stick_yaw"};
  for (std::size_t i = 0; i < 3; ++i) {
    v[i] = st.channels[i].evaluate(values);
    const char* channel = st.direct_velocity ? kVelocity[i] : kStick[i];
    char buf[256];
    if (!std::isfinite(v[i])) {
      std::snprintf(buf, sizeof buf, "%s: %s = '%s' is not finite at t = %.3f s", st.where.c_str(), channel,
                    st.channels[i].text().c_str(), time_s - st.at_s);
      throw std::runtime_error(buf);
    }
    if (!st.direct_velocity && std::abs(v[i]) > 1.0) {
      std::snprintf(buf, sizeof buf, "%s: %s = %.3f is outside [-1, 1] at t = %.3f s", st.where.c_str(), channel, v[i],
                    time_s - st.at_s);
      throw std::runtime_error(buf);
    }
  }
  msg::OperatorInput in{};
  in.input = msg::InputSource::Scenario;
  in.mode = st.mode;
  in.direct_velocity = st.direct_velocity;
  if (st.direct_velocity) {
    in.vx_mps = v[0];
    in.vy_mps = v[1];
    in.wz_radps = v[2] * st.wz_scale;
  } else {
    in.stick_x = v[0];
    in.stick_y = v[1];
    in.stick_yaw = v[2];
  }
  in.oblique_angle_rad = st.oblique_angle_rad;
  in.path_name = st.path;
  in.deadman = st.deadman;
  in.turbo = st.turbo;
  in.estop = st.estop;
  in.reset = st.reset;
  return in;
}

}  // namespace chassis::teleop
