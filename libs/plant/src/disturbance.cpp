#include "chassis/plant/disturbance.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

namespace chassis::plant {
namespace {

void require(bool ok, std::string_view field, double value, std::string_view rule) {
  if (ok) return;
  std::ostringstream msg;
  msg << "Disturbances: " << field << " must be " << rule << ", got " << value;
  throw std::invalid_argument(msg.str());
}

void check_payload(std::string_view what, const Payload& p, bool may_remove) {
  const std::string field(what);
  require(std::isfinite(p.mass_kg) && (may_remove || p.mass_kg >= 0.0) && std::abs(p.mass_kg) <= 20000.0,
          field + ".mass_kg", p.mass_kg, may_remove ? "finite, |m| <= 20 t" : "in [0, 20000] kg");
  require(std::isfinite(p.cog_m.x()) && std::isfinite(p.cog_m.y()), field + ".cog_m", p.cog_m.norm(), "finite");
  require(std::isfinite(p.yaw_inertia_kgm2) && (may_remove || p.yaw_inertia_kgm2 >= 0.0), field + ".yaw_inertia_kgm2",
          p.yaw_inertia_kgm2, may_remove ? "finite" : ">= 0 kg m^2");
}

}  // namespace

Payload combined(const Payload& a, const Payload& b) {
  const double m = a.mass_kg + b.mass_kg;
  if (!(std::isfinite(m) && m > 0.0)) {
    std::ostringstream msg;
    msg << "Payload: the combined mass must be > 0 kg, got " << m;
    throw std::invalid_argument(msg.str());
  }
  Payload out;
  out.mass_kg = m;
  out.cog_m = (a.mass_kg * a.cog_m + b.mass_kg * b.cog_m) / m;
  out.yaw_inertia_kgm2 = a.yaw_inertia_kgm2 + a.mass_kg * (a.cog_m - out.cog_m).squaredNorm() + b.yaw_inertia_kgm2 +
                         b.mass_kg * (b.cog_m - out.cog_m).squaredNorm();
  if (!(std::isfinite(out.yaw_inertia_kgm2) && out.yaw_inertia_kgm2 > 0.0)) {
    std::ostringstream msg;
    msg << "Payload: the combined yaw inertia must be > 0 kg m^2, got " << out.yaw_inertia_kgm2;
    throw std::invalid_argument(msg.str());
  }
  return out;
}

void Disturbances::validate() const {
  check_payload("payload", payload, false);
  if (payload_step.enabled) {
    require(std::isfinite(payload_step.at_s) && payload_step.at_s >= 0.0, "payload_step.at_s", payload_step.at_s,
            ">= 0 s");
    check_payload("payload_step", payload_step.change, true);
  }
  for (std::size_t i = 0; i < 4; ++i) {
    const std::string wheel = "[" + std::to_string(i + 1) + "]";
    const double r = wheel_radius_scale[i];
    require(std::isfinite(r) && r >= 0.8 && r <= 1.2, "wheel_radius_scale" + wheel, r, "in [0.8, 1.2]");
    const auto& d = drives[i];
    require(std::isfinite(d.gain_scale) && d.gain_scale > 0.0 && d.gain_scale <= 10.0, "drives.gain_scale" + wheel,
            d.gain_scale, "in (0, 10]");
    require(std::isfinite(d.torque_lag_s) && d.torque_lag_s >= 0.0 && d.torque_lag_s <= 1.0,
            "drives.torque_lag_s" + wheel, d.torque_lag_s, "in [0, 1] s");
    require(std::isfinite(d.torque_limit_scale) && d.torque_limit_scale > 0.0 && d.torque_limit_scale <= 2.0,
            "drives.torque_limit_scale" + wheel, d.torque_limit_scale, "in (0, 2]");
    const auto& e = encoders[i];
    if (e.kind != EncoderFaultKind::None) {
      require(std::isfinite(e.from_s) && e.from_s >= 0.0, "encoders.from_s" + wheel, e.from_s, ">= 0 s");
      require(!std::isnan(e.until_s) && e.until_s > e.from_s, "encoders.until_s" + wheel, e.until_s,
              "after from_s (or absent: for good)");
      require(std::isfinite(e.speed_noise_radps) && e.speed_noise_radps >= 0.0, "encoders.speed_noise_radps" + wheel,
              e.speed_noise_radps, ">= 0 rad/s");
    }
  }
  require(std::isfinite(torque_ripple.amplitude) && torque_ripple.amplitude >= 0.0 && torque_ripple.amplitude < 1.0,
          "torque_ripple.amplitude", torque_ripple.amplitude, "in [0, 1) of the torque");
  require(torque_ripple.per_rev >= 0 && torque_ripple.per_rev <= 1000, "torque_ripple.per_rev", torque_ripple.per_rev,
          "in [0, 1000]");
}

}  // namespace chassis::plant
