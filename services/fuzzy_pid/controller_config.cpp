#include "controller_config.hpp"

#include <numbers>
#include <string>
#include <vector>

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
    // The channels that run; a channel left out needs no file, and its
    // correction is zero.
    if (auto names = outer.find<std::vector<std::string>>("channels", config::one_of({"vx", "vy", "wz"}))) {
      if (names->empty()) outer.at("channels").fail("expected at least one of vx, vy, wz (or enabled: false)");
      cc.body_channels = {false, false, false};
      for (const auto& n : *names) cc.body_channels[n == "vx" ? 0 : n == "vy" ? 1 : 2] = true;
    }
    const char* keys[3] = {"vx", "vy", "wz"};
    for (std::size_t j = 0; j < 3; ++j) {
      if (cc.body_channels[j]) {
        cc.body[j] = channel(outer, keys[j]);
      } else {
        if (auto n = outer.child(keys[j])) n->mark_used();
        cc.body[j] = wheel;  // never stepped, but built from valid parameters
      }
    }
    cc.yaw_rate.source = outer.get_enum_or<YawRateSource>(
        "yaw_rate", YawRateSource::Encoders, {{"encoders", YawRateSource::Encoders}, {"imu", YawRateSource::Imu}});
    if (auto imu = outer.child("imu")) {
      if (cc.yaw_rate.source != YawRateSource::Imu) {
        imu->mark_used();
      } else {
        auto& y = cc.yaw_rate;
        y.imu_timeout_ns =
            static_cast<std::int64_t>(imu->get_or<double>("timeout_ms", 25.0, config::in_range(1.0, 1000.0)) * 1e6);
        y.standstill_speed_radps =
            imu->get_or<double>("standstill_speed_radps", y.standstill_speed_radps, config::in_range(0.0, 1.0));
        y.rest_memory_s = imu->get_or<double>("bias_rest_memory_s", y.rest_memory_s, config::in_range(0.1, 3600.0));
        y.moving_time_constant_s = imu->get_or<double>("bias_moving_time_constant_s", y.moving_time_constant_s,
                                                       config::in_range(0.0, 36000.0));
        y.max_bias_radps =
            imu->get_or<double>("max_bias_dps", 2.0, config::in_range(0.01, 100.0)) * std::numbers::pi / 180.0;
      }
    }
    if (cc.yaw_rate.source == YawRateSource::Imu && !cc.body_channels[2]) {
      outer.at("yaw_rate").fail("yaw_rate: imu needs the wz channel (channels: [..., wz])");
    }
  } else {
    outer.mark_used();
    cc.body = {wheel, wheel, wheel};  // outer loop off: never stepped, but built from valid parameters
  }
  cc.feedforward = cfg.get_or<bool>("feedforward", true);
  cc.measurement_filter_s = cfg.get_or<double>("measurement_filter_ms", 0.0, config::in_range(0.0, 1000.0)) * 1e-3;
  cc.accel_feedforward_s = cfg.get_or<double>("accel_feedforward_ms", 0.0, config::in_range(0.0, 1000.0)) * 1e-3;
  cc.target_extrapolation_s =
      cfg.get_or<double>("target_extrapolation_ms", 0.0, config::in_range(0.0, 1000.0)) * 1e-3;
  cc.measurement_delay_s = cfg.get_or<double>("measurement_delay_ms", 0.0, config::in_range(0.0, 1000.0)) * 1e-3;
  cc.contact_lead_s = cfg.get_or<double>("contact_lead_ms", 0.0, config::in_range(0.0, 1000.0)) * 1e-3;
  cc.max_wheel_speed_radps = max_wheel_speed_radps;
  const auto timeouts = cfg.at("timeouts");
  cc.targets_timeout_ns =
      units::ms_to_ns(timeouts.get<double>("wheel_targets_ms", config::in_range(5.0, 2000.0)));
  cc.state_timeout_ns = units::ms_to_ns(timeouts.get<double>("wheel_state_ms", config::in_range(5.0, 2000.0)));
  cc.stale_decel_radps2 = cfg.get<double>("stale_decel_radps2", config::in_range(0.1, 100.0));
  // Anti-windup and bumpless transfer (docs/fuzzy_pid.md §7).
  if (auto f = cfg.child("follow")) {
    // A gap below a healthy drive's lag would hold the integrators on every
    // ramp; one beyond the wheel limit would never see a drive that does
    // not follow. The transfer rate spans a gentle 0.02 m/s^2 to beyond any
    // grip (50 rad/s^2 is 11 m/s^2 at the rim).
    cc.follow_gap_radps = f->get_or<double>("gap_radps", cc.follow_gap_radps, config::in_range(0.2, 14.0));
    cc.follow_gap_s = f->get_or<double>("gap_ms", cc.follow_gap_s * 1e3, config::in_range(20.0, 2000.0)) * 1e-3;
    cc.transfer_accel_radps2 =
        f->get_or<double>("transfer_accel_radps2", cc.stale_decel_radps2, config::in_range(0.1, 50.0));
  } else {
    cc.transfer_accel_radps2 = cc.stale_decel_radps2;
  }
  const auto command = cfg.at("command");
  cc.command_mode = command.get_enum<msg::CommandMode>(
      "mode", {{"speed", msg::CommandMode::Speed}, {"throttle", msg::CommandMode::Throttle}});
  cc.throttle_full_scale_radps = command.get_or<double>("throttle_full_scale_radps", max_wheel_speed_radps,
                                                        config::in_range(0.1, 200.0));
  return cc;
}

}  // namespace chassis::fuzzy_pid
