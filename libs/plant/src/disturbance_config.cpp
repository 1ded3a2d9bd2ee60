// The `disturbances` and `imu` sections of a simulator configuration
// (deploy/sim/sim.yaml, libs/plant/README.md "Disturbances") into the
// plant's parameters. Units are in the key names: degrees per second for
// rates (as gyro data sheets give them), per cent for a grade, ms for lags.
// Every key is optional: what is absent is not disturbed.
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "chassis/plant/config.hpp"

namespace chassis::plant {
namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180.0;

// One value for all four wheels, or four; absent: as they were.
template <class C>
std::array<double, 4> per_wheel(const config::Node& section, std::string_view key, const std::array<double, 4>& current,
                                const C& c) {
  std::array<double, 4> out = current;
  const auto n = section.child(key);
  if (!n) return out;
  if (n->is_sequence()) return section.get<std::array<double, 4>>(key, c);
  out.fill(section.get<double>(key, c));
  return out;
}

Payload read_payload(const config::Node& n, bool may_remove) {
  Payload p;
  p.mass_kg = may_remove ? n.get<double>("mass_kg", config::in_range(-20000.0, 20000.0))
                         : n.get<double>("mass_kg", config::in_range(0.0, 20000.0));
  const auto c = n.get_or<std::array<double, 2>>("cog_m", {0.0, 0.0}, config::in_range(-5.0, 5.0));
  p.cog_m = Eigen::Vector2d(c[0], c[1]);
  p.yaw_inertia_kgm2 = n.get_or<double>("yaw_inertia_kgm2", 0.0, config::in_range(may_remove ? -1e6 : 0.0, 1e6));
  return p;
}

std::array<double, 2> range_of(const config::Node& n, std::string_view key) {
  const auto r = n.get<std::array<double, 2>>(key, config::in_range(-1e6, 1e6));
  if (!(r[0] < r[1])) n.at(key).fail("expected [min, max] with min < max");
  return r;
}

template <class P>
void check(const P& params, const config::Node& at) {
  try {
    params.validate();
  } catch (const std::invalid_argument& e) {
    at.fail(e.what());
  }
}

}  // namespace

void read_disturbances(const config::Node& section, Disturbances& d, ChassisParams& chassis) {
  using config::in_range;
  if (auto n = section.child("payload")) d.payload = read_payload(*n, false);
  if (auto n = section.child("payload_step")) {
    d.payload_step.enabled = true;
    d.payload_step.at_s = n->get<double>("at_s", in_range(0.0, 1e6));
    d.payload_step.change = read_payload(*n, true);
  }
  d.wheel_radius_scale = per_wheel(section, "wheel_radius_scale", d.wheel_radius_scale, in_range(0.8, 1.2));
  if (auto n = section.child("roller_ripple")) {
    chassis.roller_ripple.rollers = n->get<int>("rollers", in_range(1, 100));
    chassis.roller_ripple.amplitude = n->get<double>("amplitude", in_range(0.0, 0.099));
    chassis.roller_ripple.phase_rad = per_wheel(*n, "phase_rad", chassis.roller_ripple.phase_rad, in_range(-10.0, 10.0));
  }
  if (auto n = section.child("drives")) {
    std::array<double, 4> gain{}, lag{}, limit{};
    for (std::size_t i = 0; i < 4; ++i) {
      gain[i] = d.drives[i].gain_scale;
      lag[i] = d.drives[i].torque_lag_s * 1e3;
      limit[i] = d.drives[i].torque_limit_scale;
    }
    gain = per_wheel(*n, "gain_scale", gain, in_range(0.01, 10.0));
    lag = per_wheel(*n, "torque_lag_ms", lag, in_range(0.0, 1000.0));
    limit = per_wheel(*n, "torque_limit_scale", limit, in_range(0.01, 2.0));
    for (std::size_t i = 0; i < 4; ++i) d.drives[i] = {gain[i], lag[i] * 1e-3, limit[i]};
  }
  if (auto n = section.child("torque_ripple")) {
    d.torque_ripple.amplitude = n->get<double>("amplitude", in_range(0.0, 0.99));
    d.torque_ripple.per_rev = n->get<int>("per_rev", in_range(1, 1000));
    d.torque_ripple.phase_rad = per_wheel(*n, "phase_rad", d.torque_ripple.phase_rad, in_range(-10.0, 10.0));
  }
  if (auto ground = section.child("ground")) {
    // The surface itself, for the whole ground (patches then override it).
    if (auto mu = ground->find<double>("friction_coefficient", in_range(0.01, 2.0))) {
      if (chassis.contact != ContactModel::Slip) ground->at("friction_coefficient").fail("needs contact: slip");
      chassis.friction_coefficient = *mu;
    }
    if (auto crr = ground->find<double>("rolling_resistance", in_range(0.0, 0.5))) chassis.rolling_resistance = *crr;
    if (auto c = ground->find<double>("slip_stiffness", in_range(0.1, 1000.0))) {
      if (chassis.contact != ContactModel::Slip) ground->at("slip_stiffness").fail("needs contact: slip");
      chassis.slip_stiffness = *c;
    }
    if (auto s = ground->child("slope")) {
      chassis.ground.slope.angle_rad = std::atan(s->get<double>("grade_pct", in_range(-50.0, 50.0)) / 100.0);
      chassis.ground.slope.downhill_heading_rad =
          s->get_or<double>("downhill_heading_deg", 0.0, in_range(-360.0, 360.0)) * kRadPerDeg;
    }
    if (auto patches = ground->child("patches")) {
      for (const auto& p : patches->items()) {
        GroundPatch g;
        g.name = p.get_or<std::string>("name", "patch " + std::to_string(chassis.ground.patches.size() + 1));
        const auto x = range_of(p, "x_m"), y = range_of(p, "y_m");
        g.x_min_m = x[0];
        g.x_max_m = x[1];
        g.y_min_m = y[0];
        g.y_max_m = y[1];
        g.friction_coefficient = p.get<double>("friction_coefficient", in_range(0.01, 2.0));
        g.rolling_resistance = p.get_or<double>("rolling_resistance", chassis.rolling_resistance, in_range(0.0, 0.5));
        chassis.ground.patches.push_back(std::move(g));
      }
    }
  }
  if (auto faults = section.child("encoders")) {
    for (const auto& f : faults->items()) {
      const auto wheel = static_cast<std::size_t>(f.get<int>("wheel", in_range(1, 4)) - 1);
      EncoderFault e;
      e.kind = f.get_enum<EncoderFaultKind>(
          "fault", {{"noise", EncoderFaultKind::Noise}, {"stuck", EncoderFaultKind::Stuck}, {"dropout", EncoderFaultKind::Dropout}});
      e.from_s = f.get_or<double>("from_s", 0.0, in_range(0.0, 1e6));
      e.until_s = f.get_or<double>("until_s", std::numeric_limits<double>::infinity(), in_range(0.0, 1e6));
      if (!(e.until_s > e.from_s)) f.at("until_s").fail("expected a time after from_s");
      if (e.kind == EncoderFaultKind::Noise) {
        e.speed_noise_radps = f.get<double>("speed_noise_radps", in_range(0.0, 100.0));
      }
      if (d.encoders[wheel].kind != EncoderFaultKind::None) f.at("wheel").fail("this wheel's encoder has a fault already");
      d.encoders[wheel] = e;
    }
  }
  check(d, section);
  check(chassis, section);
}

ImuParams read_imu(const config::Node& section) {
  using config::in_range;
  ImuParams p;
  p.enabled = section.get<bool>("enabled");
  p.rate_hz = section.get_or<double>("rate_hz", 200.0, in_range(1.0, 10000.0));
  const auto pos = section.get_or<std::array<double, 2>>("position_m", {0.0, 0.0}, in_range(-5.0, 5.0));
  p.position_m = Eigen::Vector2d(pos[0], pos[1]);
  if (auto g = section.child("gyro")) {
    p.gyro_noise_density_radps_per_rthz = g->get_or<double>("noise_density_dps_per_rthz", 0.0, in_range(0.0, 10.0)) * kRadPerDeg;
    p.gyro_bias_radps = g->get_or<double>("bias_dps", 0.0, in_range(-100.0, 100.0)) * kRadPerDeg;
    p.gyro_bias_random_walk_radps_per_rts =
        g->get_or<double>("bias_random_walk_dps_per_rts", 0.0, in_range(0.0, 10.0)) * kRadPerDeg;
    p.gyro_bias_drift_radps_per_s = g->get_or<double>("bias_drift_dps_per_s", 0.0, in_range(-10.0, 10.0)) * kRadPerDeg;
    p.gyro_scale_error = g->get_or<double>("scale_error", 0.0, in_range(-0.2, 0.2));
  }
  if (auto a = section.child("accel")) {
    p.accel_noise_density_mps2_per_rthz = a->get_or<double>("noise_density_mps2_per_rthz", 0.0, in_range(0.0, 10.0));
  }
  if (auto f = section.child("fault")) {
    if (f->has("silent_s")) {
      const auto s = range_of(*f, "silent_s");
      p.fault.silent_from_s = s[0];
      p.fault.silent_until_s = s[1];
    }
    if (auto r = f->child("bias_ramp")) {
      p.fault.bias_ramp_from_s = r->get<double>("from_s", in_range(0.0, 1e6));
      p.fault.bias_ramp_radps_per_s = r->get<double>("dps_per_s", in_range(-100.0, 100.0)) * kRadPerDeg;
    }
  }
  check(p, section);
  return p;
}

}  // namespace chassis::plant
