#include "chassis/plant/config.hpp"

#include <array>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace chassis::plant {
namespace {

constexpr double kRadpsPerRpm = 2.0 * std::numbers::pi / 60.0;

// The component's own cross-field checks (validate()) report at the section.
template <class P>
void check(const P& params, const config::Node& at) {
  try {
    params.validate();
  } catch (const std::invalid_argument& e) {
    at.fail(e.what());
  }
}

}  // namespace

// Plausible ranges: services/sim/README.md argues each.
DriveParams read_drive(const config::Node& root) {
  using config::in_range;
  DriveParams p;
  const auto gearbox = root.at("gearbox");
  p.gear_ratio = gearbox.get<double>("ratio", in_range(0.1, 500.0));
  p.gear_efficiency = gearbox.get<double>("efficiency", in_range(0.01, 1.0));

  const auto motor = root.at("motor");
  p.max_speed_motor_radps = motor.get<double>("max_speed_rpm", in_range(1.0, 100000.0)) * kRadpsPerRpm;
  p.max_torque_nm = motor.get<double>("max_torque_nm", in_range(0.01, 10000.0));
  p.max_power_w = motor.get<double>("max_power_w", in_range(1.0, 1e6));
  p.torque_constant_nm_per_a = motor.get<double>("torque_constant_nm_per_a", in_range(0.001, 100.0));
  p.magnetizing_current_a = motor.get<double>("magnetizing_current_a", in_range(0.0, 2000.0));

  const auto controller = root.at("controller");
  p.current_limit_a = controller.get<double>("current_limit_a", in_range(0.1, 2000.0));
  p.kp_nm_per_radps = controller.get<double>("speed_kp_nm_per_radps", in_range(0.0, 1000.0));
  p.ki_nm_per_rad = controller.get<double>("speed_ki_nm_per_rad", in_range(0.0, 10000.0));
  p.accel_time_s = controller.get<double>("accel_time_s", in_range(0.01, 100.0));
  p.decel_time_s = controller.get<double>("decel_time_s", in_range(0.01, 100.0));
  p.quick_stop_time_s = controller.get<double>("quick_stop_time_s", in_range(0.01, 100.0));
  p.stop_speed_motor_radps = controller.get<double>("stop_speed_rpm", in_range(0.0, 1000.0)) * kRadpsPerRpm;
  p.throttle_deadband_pct = controller.get<double>("throttle_deadband_pct", in_range(0.0, 99.0));
  p.brake_holding_torque_nm = controller.get_or<double>("brake_holding_torque_nm", 0.0, in_range(0.0, 10000.0));
  p.command_timeout_s = controller.get<double>("command_timeout_ms", in_range(0.0, 65535.0)) * 1e-3;

  const auto thermal = root.at("thermal");
  p.ambient_c = thermal.get<double>("ambient_c", in_range(-40.0, 60.0));
  p.thermal_capacity_j_per_k = thermal.get<double>("capacity_j_per_k", in_range(1.0, 1e7));
  p.thermal_resistance_k_per_w = thermal.get<double>("resistance_k_per_w", in_range(0.0001, 100.0));
  p.loss_w_per_a2 = thermal.get<double>("loss_w_per_a2", in_range(0.0, 10.0));
  p.cutback_start_c = thermal.get<double>("cutback_start_c", in_range(0.0, 250.0));
  p.cutback_end_c = thermal.get<double>("cutback_end_c", in_range(0.0, 250.0));
  check(p, root);
  return p;
}

ChassisParams read_chassis(const config::Node& section) {
  using config::in_range;
  ChassisParams p;
  p.contact = section.get_enum<ContactModel>("contact", {{"slip", ContactModel::Slip}, {"rigid", ContactModel::Rigid}});
  if (p.contact == ContactModel::Slip) {
    p.friction_coefficient = section.get<double>("friction_coefficient", in_range(0.01, 2.0));
    p.slip_stiffness = section.get<double>("slip_stiffness", in_range(0.1, 1000.0));
    p.slip_reference_min_speed_mps = section.get<double>("slip_reference_min_speed_mps", in_range(0.001, 10.0));
    // A contact's slip stiffness grows no faster than its load.
    p.slip_stiffness_load_exponent = section.get<double>("slip_stiffness_load_exponent", in_range(0.01, 1.0));
    p.cog_height_m = section.get<double>("cog_height_m", in_range(0.0, 5.0));
  } else {
    // The slip parameters mean nothing to the rigid model; reading them as
    // unused would make switching models a two-line edit for no reason.
    for (const char* key : {"friction_coefficient", "slip_stiffness", "slip_reference_min_speed_mps",
                            "slip_stiffness_load_exponent", "cog_height_m"}) {
      if (auto n = section.child(key)) n->mark_used();
    }
  }
  // A mass property: the rigid model's M and both models' static loads use it.
  const auto cog = section.get<std::array<double, 2>>("cog_offset_m", in_range(-5.0, 5.0));
  p.cog_offset_m = Eigen::Vector2d(cog[0], cog[1]);
  p.rolling_resistance = section.get<double>("rolling_resistance", in_range(0.0, 0.5));
  const auto d = section.at("wheel_viscous_friction_nms_per_rad");
  if (d.is_sequence()) {
    const auto four = section.get<std::array<double, 4>>("wheel_viscous_friction_nms_per_rad", in_range(0.0, 100.0));
    p.viscous_friction_nms_per_rad = Eigen::Vector4d(four[0], four[1], four[2], four[3]);
  } else {
    p.viscous_friction_nms_per_rad.setConstant(section.get<double>("wheel_viscous_friction_nms_per_rad", in_range(0.0, 100.0)));
  }
  check(p, section);
  return p;
}

EncoderParams read_encoder(const config::Node& section) {
  EncoderParams p;
  p.counts_per_rev = section.get<std::int64_t>("counts_per_rev", config::in_range<std::int64_t>(1, 1'000'000'000));
  p.location = section.get_enum<EncoderLocation>("location",
                                                 {{"motor", EncoderLocation::Motor}, {"wheel", EncoderLocation::Wheel}});
  p.speed_noise_radps = section.get_or<double>("speed_noise_radps", 0.0, config::in_range(0.0, 10.0));
  check(p, section);
  return p;
}

}  // namespace chassis::plant
