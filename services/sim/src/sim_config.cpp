#include "sim_config.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <stdexcept>

#include "chassis/plant/config.hpp"
#include "chassis/service/vehicle.hpp"

namespace chassis::sim {
namespace {

// A drive given as a file name (resolved against the configuration) or inline.
plant::DriveParams load_drive(const Resolve& resolve, const config::Node& node) {
  if (node.is_scalar()) {
    const auto doc = config::Node::load_file(resolve(node.as<std::string>()));
    auto p = plant::read_drive(doc);
    doc.check_all_used();
    return p;
  }
  return plant::read_drive(node);
}

}  // namespace

Settings read_settings(const config::Node& cfg, const Resolve& resolve) {
  Settings out;
  {
    // load_vehicle checks the vehicle file for unknown keys itself.
    const auto vehicle =
        service::load_vehicle(config::Node::load_file(resolve(cfg.get<std::string>("vehicle"))));
    out.plant.geometry = vehicle.geometry;
    out.plant.inertia = vehicle.inertia;
    out.vehicle_max_wheel_speed_radps = vehicle.max_wheel_speed_radps;
    out.limits = service::InputLimits::from_vehicle(vehicle);
    out.vehicle_name = vehicle.name;
  }
  out.plant.drive = load_drive(resolve, cfg.at("drive"));

  const auto plant = cfg.at("plant");
  // At least 1 kHz: the drives run their speed loops at this period, and the
  // shipped gains keep a free-spinning wheel stable only below ~4 ms.
  const double step_hz = plant.get_or<double>("step_hz", 1000.0, config::in_range(1000.0, 20000.0));
  const double publish_hz = cfg.get_or<double>("publish_rate_hz", 100.0, config::in_range(1.0, 20000.0));
  const double ratio = step_hz / publish_hz;
  if (std::abs(ratio - std::round(ratio)) > 1e-9) {
    char text[160];
    std::snprintf(text, sizeof text,
                  "plant.step_hz (%g) must be a whole multiple of publish_rate_hz (%g), so that every publish falls "
                  "on a step",
                  step_hz, publish_hz);
    cfg.at("publish_rate_hz").fail(text);
  }
  out.timing.step_ns = std::llround(1e9 / step_hz);
  out.timing.steps_per_publish = static_cast<int>(std::lround(ratio));
  out.plant.step_s = static_cast<double>(out.timing.step_ns) * 1e-9;
  out.plant.command_delay_s = plant.get_or<double>("command_delay_ms", 4.0, config::in_range(0.0, 1000.0)) * 1e-3;
  out.plant.seed = plant.get_or<std::uint64_t>("seed", 1, config::in_range<std::uint64_t>(0, UINT64_MAX));
  out.plant.chassis = plant::read_chassis(plant);
  out.plant.encoder = plant::read_encoder(cfg.at("encoder"));
  // Off unless the file says otherwise: the paper's nominal vehicle.
  // One section, or several applied in turn (a vehicle's, then a scenario's).
  if (auto d = cfg.child("disturbances")) {
    if (d->is_sequence()) {
      for (const auto& part : d->items()) plant::read_disturbances(part, out.plant.disturbances, out.plant.chassis);
    } else {
      plant::read_disturbances(*d, out.plant.disturbances, out.plant.chassis);
    }
  }
  if (auto imu = cfg.child("imu")) {
    out.plant.imu = plant::read_imu(*imu);
    if (out.plant.imu.enabled) {
      const double per = step_hz / out.plant.imu.rate_hz;
      if (std::abs(per - std::round(per)) > 1e-9) {
        char text[160];
        std::snprintf(text, sizeof text,
                      "imu.rate_hz (%g) must divide plant.step_hz (%g), so that every sample falls on a step",
                      out.plant.imu.rate_hz, step_hz);
        imu->at("rate_hz").fail(text);
      }
      out.timing.steps_per_imu = static_cast<int>(std::lround(per));
    }
  }
  try {
    out.plant.validate();
  } catch (const std::invalid_argument& e) {
    plant.fail(e.what());
  }
  return out;
}

}  // namespace chassis::sim
