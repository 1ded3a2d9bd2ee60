#include "vehicle.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <utility>

#include "chassis/plant/config.hpp"

namespace chassis::campaign {
namespace {

// Uniform in [lo, hi] from the top 53 bits of the generator: the same
// numbers from the same seed everywhere.
class Draw {
 public:
  explicit Draw(std::uint64_t seed) : engine_(seed) {}
  double uniform(double lo, double hi) { return lo + (hi - lo) * (static_cast<double>(engine_() >> 11) * 0x1.0p-53); }
  // `limits`: what the plant's reader accepts for the key the draw goes to
  // (libs/plant/src/disturbance_config.cpp), so that no drawn vehicle is refused.
  double range(const config::Node& n, std::string_view key, config::InRange<double> limits) {
    const auto r = n.get<std::array<double, 2>>(key, limits);
    if (r[0] > r[1]) n.at(key).fail("expected [lo, hi] with lo <= hi");
    return uniform(r[0], r[1]);
  }
  int integer(const config::Node& n, std::string_view key, config::InRange<int> limits) {
    const auto r = n.get<std::array<int, 2>>(key, limits);
    if (r[0] > r[1]) n.at(key).fail("expected [lo, hi] with lo <= hi");
    return r[0] + static_cast<int>(std::floor(uniform(0.0, 1.0) * (r[1] - r[0] + 1) * (1.0 - 1e-15)));
  }

 private:
  std::mt19937_64 engine_;
};

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

std::string four(Draw& d, const config::Node& n, std::string_view key, config::InRange<double> limits) {
  std::string s = "[";
  for (int i = 0; i < 4; ++i) s += (i ? ", " : "") + num(d.range(n, key, limits));
  return s + "]";
}

std::string phases(Draw& d) {
  std::string s = "[";
  for (int i = 0; i < 4; ++i) s += (i ? ", " : "") + num(d.uniform(0.0, 6.283185307179586));
  return s + "]";
}

}  // namespace

std::string draw_vehicle(const config::Node& ranges, std::uint64_t seed) {
  using config::in_range;
  Draw d(seed);
  std::string y = "# chassis-campaign vehicle " + std::to_string(seed) +
                  " (ranges: deploy/campaign/vehicles.yaml; models: libs/plant/README.md)\n";
  y += "disturbances:\n";
  const auto p = ranges.at("payload");
  const double mass = d.range(p, "mass_kg", in_range(0.0, 20000.0));
  const double cx = d.range(p, "cog_x_m", in_range(-5.0, 5.0)), cy = d.range(p, "cog_y_m", in_range(-5.0, 5.0));
  const double per_kg = p.get<double>("yaw_inertia_m2_per_kg", in_range(0.0, 50.0));
  y += "  payload: {mass_kg: " + num(mass) + ", cog_m: [" + num(cx) + ", " + num(cy) +
       "], yaw_inertia_kgm2: " + num(mass * per_kg) + "}\n";
  y += "  wheel_radius_scale: " + four(d, ranges, "wheel_radius_scale", in_range(0.8, 1.2)) + "\n";
  const auto rr = ranges.at("roller_ripple");
  const int rollers = d.integer(rr, "rollers", in_range(1, 100));
  const double ripple = d.range(rr, "amplitude", in_range(0.0, 0.099));
  y += "  roller_ripple: {rollers: " + std::to_string(rollers) + ", amplitude: " + num(ripple) +
       ", phase_rad: " + phases(d) + "}\n";
  const auto dr = ranges.at("drives");
  y += "  drives:\n";
  y += "    gain_scale: " + four(d, dr, "gain_scale", in_range(0.01, 10.0)) + "\n";
  y += "    torque_lag_ms: " + four(d, dr, "torque_lag_ms", in_range(0.0, 1000.0)) + "\n";
  y += "    torque_limit_scale: " + four(d, dr, "torque_limit_scale", in_range(0.01, 2.0)) + "\n";
  const auto tr = ranges.at("torque_ripple");
  y += "  torque_ripple: {amplitude: " + num(d.range(tr, "amplitude", in_range(0.0, 0.99))) +
       ", per_rev: " + std::to_string(tr.get<int>("per_rev", in_range(1, 1000))) + ", phase_rad: " + phases(d) +
       "}\n";
  const auto g = ranges.at("ground");
  y += "  ground:\n";
  y += "    friction_coefficient: " + num(d.range(g, "friction_coefficient", in_range(0.01, 2.0))) + "\n";
  y += "    rolling_resistance: " + num(d.range(g, "rolling_resistance", in_range(0.0, 0.5))) + "\n";
  y += "    slip_stiffness: " + num(d.range(g, "slip_stiffness", in_range(0.1, 1000.0))) + "\n";
  const double grade = d.range(g, "grade_pct", in_range(-50.0, 50.0));
  y += "    slope: {grade_pct: " + num(grade) + ", downhill_heading_deg: " + num(d.uniform(0.0, 360.0)) + "}\n";
  const auto imu = ranges.at("imu");
  y += "imu:\n  enabled: true\n  rate_hz: " + num(imu.get<double>("rate_hz", in_range(1.0, 10000.0))) + "\n  gyro:\n";
  const std::pair<const char*, config::InRange<double>> gyro[] = {
      {"noise_density_dps_per_rthz", in_range(0.0, 10.0)},   {"bias_dps", in_range(-100.0, 100.0)},
      {"bias_random_walk_dps_per_rts", in_range(0.0, 10.0)}, {"bias_drift_dps_per_s", in_range(-10.0, 10.0)},
      {"scale_error", in_range(-0.2, 0.2)}};
  for (const auto& [key, limits] : gyro) y += std::string("    ") + key + ": " + num(d.range(imu, key, limits)) + "\n";
  ranges.check_all_used();
  return y;
}

void apply_disturbances(const config::Node& section, plant::PlantParams& plant) {
  plant::read_disturbances(section, plant.disturbances, plant.chassis);
}

void apply_vehicle(const std::string& vehicle_yaml, const std::string& name, plant::PlantParams& plant,
                   sim::LoopTiming& timing) {
  const auto doc = config::Node::parse(vehicle_yaml, name);
  apply_disturbances(doc.at("disturbances"), plant);
  if (auto imu = doc.child("imu")) {
    plant.imu = plant::read_imu(*imu);
    if (plant.imu.enabled) {
      const double per = 1.0 / (plant.step_s * plant.imu.rate_hz);
      if (std::abs(per - std::round(per)) > 1e-9) imu->at("rate_hz").fail("must divide the plant's step rate");
      timing.steps_per_imu = static_cast<int>(std::lround(per));
    }
  }
  doc.check_all_used();
  try {
    plant.validate();
  } catch (const std::invalid_argument& e) {
    doc.fail(e.what());
  }
}

}  // namespace chassis::campaign
