#include "controller_config.hpp"

#include "chassis/control/config.hpp"
#include "chassis/core/units.hpp"

namespace chassis::fuzzy_pid {

ControllerConfig read_controller_config(const config::Node& cfg,
                                        const std::function<std::filesystem::path(const std::string&)>& resolve,
                                        double max_wheel_speed_radps) {
  auto channel = [&](const config::Node& n, const char* key) {
    return control::read_channel_config(config::Node::load_file(resolve(n.get<std::string>(key))));
  };
  ControllerConfig cc;
  if (auto t = cfg.find<std::string>("tuning", config::one_of({"fuzzy", "fixed", "per_channel"}))) {
    if (*t == "fuzzy") cc.tuning = control::TuningMode::Fuzzy;
    if (*t == "fixed") cc.tuning = control::TuningMode::Fixed;
  }
  const auto wheel = channel(cfg, "wheel");
  cc.wheel = {wheel, wheel, wheel, wheel};
  const auto outer = cfg.at("outer_loop");
  cc.outer_loop = outer.get<bool>("enabled");
  if (cc.outer_loop) {
    cc.body = {channel(outer, "vx"), channel(outer, "vy"), channel(outer, "wz")};
  } else {
    outer.mark_used();
    cc.body = {wheel, wheel, wheel};  // outer loop off: never stepped, but built from valid parameters
  }
  cc.feedforward = cfg.get_or<bool>("feedforward", true);
  cc.measurement_filter_s = cfg.get_or<double>("measurement_filter_ms", 0.0, config::non_negative) * 1e-3;
  cc.accel_feedforward_s = cfg.get_or<double>("accel_feedforward_ms", 0.0, config::non_negative) * 1e-3;
  cc.target_extrapolation_s =
      cfg.get_or<double>("target_extrapolation_ms", 0.0, config::in_range(0.0, 1000.0)) * 1e-3;
  cc.measurement_delay_s = cfg.get_or<double>("measurement_delay_ms", 0.0, config::in_range(0.0, 1000.0)) * 1e-3;
  cc.contact_lead_s = cfg.get_or<double>("contact_lead_ms", 0.0, config::in_range(0.0, 1000.0)) * 1e-3;
  cc.max_wheel_speed_radps = max_wheel_speed_radps;
  const auto timeouts = cfg.at("timeouts");
  cc.targets_timeout_ns =
      units::ms_to_ns(timeouts.get<double>("wheel_targets_ms", config::positive));
  cc.state_timeout_ns = units::ms_to_ns(timeouts.get<double>("wheel_state_ms", config::positive));
  cc.stale_decel_radps2 = cfg.get<double>("stale_decel_radps2", config::positive);
  const auto command = cfg.at("command");
  cc.command_mode = command.get_enum<msg::CommandMode>(
      "mode", {{"speed", msg::CommandMode::Speed}, {"throttle", msg::CommandMode::Throttle}});
  cc.throttle_full_scale_radps = command.get_or<double>("throttle_full_scale_radps", max_wheel_speed_radps,
                                                        config::positive);
  return cc;
}

}  // namespace chassis::fuzzy_pid
