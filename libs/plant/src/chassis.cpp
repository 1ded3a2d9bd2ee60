#include "chassis/plant/chassis.hpp"

#include <Eigen/LU>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include "chassis/kinematics/pose.hpp"

namespace chassis::plant {
namespace {

void require(bool ok, std::string_view field, double value, std::string_view rule) {
  if (ok) return;
  std::ostringstream msg;
  msg << "ChassisParams: " << field << " must be " << rule << ", got " << value;
  throw std::invalid_argument(msg.str());
}

bool finite_non_negative(double v) { return std::isfinite(v) && v >= 0.0; }

// Velocity of the centre of gravity c from the reference point's twist q.
Eigen::Vector2d cog_velocity(const Eigen::Vector3d& q, const Eigen::Vector2d& c) {
  return {q.x() - q.z() * c.y(), q.y() + q.z() * c.x()};
}

// Newton-Euler about the reference point O with the centre of gravity at c
// (body frame): Newton for the CoG, m (dv_c/dt + wz x v_c) = F with
// v_c = v + wz x c, and Euler about the CoG, Iz dwz/dt = M_O - (c x F)_z.
// Gathering the accelerations on the left gives M_b du/dt = Q + p(q) with
//     M_b = [m 0 -m cy; 0 m m cx; -m cy m cx Iz + m |c|^2]
// and the velocity product
//     p = (m wz vy + m wz^2 cx,  -m wz vx + m wz^2 cy,  -m wz (cx vx + cy vy)).
// q . p = 0: it does no work. c = 0 gives (m wz vy, -m wz vx, 0).
Eigen::Vector3d velocity_product(const Eigen::Vector3d& q, double m, const Eigen::Vector2d& c) {
  const double w = q.z();
  return {m * w * q.y() + m * w * w * c.x(), -m * w * q.x() + m * w * w * c.y(),
          -m * w * (c.x() * q.x() + c.y() * q.y())};
}

Eigen::Matrix3d velocity_product_jacobian(const Eigen::Vector3d& q, double m, const Eigen::Vector2d& c) {
  const double w = q.z();
  Eigen::Matrix3d j;
  j << 0.0, m * w, m * q.y() + 2.0 * m * w * c.x(),  //
      -m * w, 0.0, -m * q.x() + 2.0 * m * w * c.y(),  //
      -m * w * c.x(), -m * w * c.y(), -m * (c.x() * q.x() + c.y() * q.y());
  return j;
}

Eigen::Matrix3d body_mass_matrix(double m, double iz, const Eigen::Vector2d& c) {
  Eigen::Matrix3d mb;
  mb << m, 0.0, -m * c.y(),  //
      0.0, m, m * c.x(),     //
      -m * c.y(), m * c.x(), iz + m * c.squaredNorm();
  return mb;
}

}  // namespace

void ChassisParams::validate() const {
  if (contact == ContactModel::Slip) {
    require(std::isfinite(friction_coefficient) && friction_coefficient > 0.0, "friction_coefficient",
            friction_coefficient, "> 0");
    require(std::isfinite(slip_stiffness) && slip_stiffness > 0.0, "slip_stiffness", slip_stiffness, "> 0");
    require(std::isfinite(slip_reference_min_speed_mps) && slip_reference_min_speed_mps > 0.0,
            "slip_reference_min_speed_mps", slip_reference_min_speed_mps,
            "> 0 m/s (the slip ratio divides by it at standstill)");
    require(std::isfinite(slip_stiffness_load_exponent) && slip_stiffness_load_exponent > 0.0 &&
                slip_stiffness_load_exponent <= 1.0,
            "slip_stiffness_load_exponent", slip_stiffness_load_exponent,
            "in (0, 1] (1: force per unit slip proportional to the load; below 1: degressive)");
  }
  require(finite_non_negative(cog_height_m), "cog_height_m", cog_height_m, ">= 0 m");
  require(std::isfinite(cog_offset_m.x()), "cog_offset_m[0]", cog_offset_m.x(), "finite");
  require(std::isfinite(cog_offset_m.y()), "cog_offset_m[1]", cog_offset_m.y(), "finite");
  require(finite_non_negative(rolling_resistance), "rolling_resistance", rolling_resistance, ">= 0");
  require(std::isfinite(rolling_resistance_smoothing_radps) && rolling_resistance_smoothing_radps > 0.0,
          "rolling_resistance_smoothing_radps", rolling_resistance_smoothing_radps, "> 0 rad/s");
  require(std::isfinite(gravity_mps2) && gravity_mps2 > 0.0, "gravity_mps2", gravity_mps2, "> 0 m/s^2");
  // D_w is checked by kinematics::Dynamics.
  require(std::isfinite(ground.slope.angle_rad) && std::abs(ground.slope.angle_rad) < 0.5, "ground.slope.angle_rad",
          ground.slope.angle_rad, "in (-0.5, 0.5) rad (a grade below 55 %)");
  require(std::isfinite(ground.slope.downhill_heading_rad), "ground.slope.downhill_heading_rad",
          ground.slope.downhill_heading_rad, "finite");
  for (const auto& patch : ground.patches) {
    const std::string field = "ground patch '" + patch.name + "'";
    require(std::isfinite(patch.x_min_m) && std::isfinite(patch.x_max_m) && patch.x_min_m < patch.x_max_m,
            field + " x range", patch.x_max_m - patch.x_min_m, "finite with x_min < x_max");
    require(std::isfinite(patch.y_min_m) && std::isfinite(patch.y_max_m) && patch.y_min_m < patch.y_max_m,
            field + " y range", patch.y_max_m - patch.y_min_m, "finite with y_min < y_max");
    require(std::isfinite(patch.friction_coefficient) && patch.friction_coefficient > 0.0,
            field + " friction_coefficient", patch.friction_coefficient, "> 0");
    require(finite_non_negative(patch.rolling_resistance), field + " rolling_resistance", patch.rolling_resistance,
            ">= 0");
  }
  require(roller_ripple.rollers >= 0 && roller_ripple.rollers <= 100, "roller_ripple.rollers", roller_ripple.rollers,
          "in [0, 100]");
  require(std::isfinite(roller_ripple.amplitude) && roller_ripple.amplitude >= 0.0 && roller_ripple.amplitude < 0.1,
          "roller_ripple.amplitude", roller_ripple.amplitude, "in [0, 0.1) of the radius");
  for (double phase : roller_ripple.phase_rad) require(std::isfinite(phase), "roller_ripple.phase_rad", phase, "finite");
  if (roller_ripple.rollers > 0 && roller_ripple.amplitude > 0.0) {
    require(contact == ContactModel::Slip, "roller_ripple.amplitude", roller_ripple.amplitude,
            "0 with the rigid contact model (its kinematics are fixed; use contact: slip)");
  }
}

Chassis::Chassis(const kinematics::Kinematics& kinematics, const kinematics::ChassisInertia& inertia,
                 const ChassisParams& params)
    : kinematics_(kinematics),
      dynamics_(kinematics, inertia, params.viscous_friction_nms_per_rad),
      params_(params),
      mass_(inertia.mass_kg),
      yaw_inertia_(inertia.yaw_inertia_kgm2),
      wheel_inertia_(inertia.wheel_inertia_kgm2),
      cog_(params.cog_offset_m) {
  params_.validate();
  slip_jacobian_.setZero();
  Eigen::Matrix<double, 3, 4> b;
  for (int i = 0; i < kinematics::kWheelCount; ++i) {
    const auto& w = kinematics_.geometry().wheels[static_cast<std::size_t>(i)];
    const double x = w.position_m.x();
    const double y = w.position_m.y();
    // The contact roller's axis (the top roller's mirror image), kinematics.hpp.
    const Eigen::Vector2d axis(std::sin(w.roller_angle_rad), std::cos(w.roller_angle_rad));
    radius_(i) = w.radius_m;
    sin_roller_(i) = axis.x();
    positions_.col(i) = w.position_m;
    slip_jacobian_(i, 0) = axis.x();
    slip_jacobian_(i, 1) = axis.y();
    slip_jacobian_(i, 2) = x * axis.y() - y * axis.x();
    slip_jacobian_(i, 3 + i) = -w.radius_m * axis.x();
    b.col(i) << 1.0, x, y;
  }
  const Eigen::Matrix3d bbt = b * b.transpose();
  if (std::abs(bbt.determinant()) < 1e-9) {
    throw std::invalid_argument("Chassis: the wheel contact points are collinear; the normal loads are undefined");
  }
  load_distribution_ = b.transpose() * bbt.inverse();
  // The slip stiffness holds at the empty vehicle's nominal load: a roller's
  // property, which a payload does not change.
  nominal_load_ = mass_ * params_.gravity_mps2 / kinematics::kWheelCount;
  built_ = {mass_, cog_, yaw_inertia_};
  uniform_ground_ = params_.ground.patches.empty() &&
                    !(params_.roller_ripple.rollers > 0 && params_.roller_ripple.amplitude > 0.0);
  contact_.friction_coefficient.setConstant(params_.friction_coefficient);
  contact_.rolling_resistance.setConstant(params_.rolling_resistance);
  contact_.radius_m = radius_;
  set_mass_properties(built_);
  reset(ChassisState{});
}

void Chassis::set_mass_properties(const Payload& body) {
  const double weight = body.mass_kg * params_.gravity_mps2 * std::cos(params_.ground.slope.angle_rad);
  const Eigen::Vector4d loads = load_distribution_ * Eigen::Vector3d(weight, weight * body.cog_m.x(), weight * body.cog_m.y());
  for (int i = 0; i < kinematics::kWheelCount; ++i) {
    if (!(loads(i) > 0.0)) {
      std::ostringstream msg;
      msg << "Chassis: wheel " << i + 1 << " carries no static load (" << loads(i)
          << " N): the centre of gravity (cog_offset_m = " << body.cog_m.x() << ", " << body.cog_m.y()
          << " m from the wheels' reference point) must lie well inside the wheels' support polygon";
      throw std::invalid_argument(msg.str());
    }
  }
  body_ = body;
  mass_ = body.mass_kg;
  yaw_inertia_ = body.yaw_inertia_kgm2;
  cog_ = body.cog_m;
  static_load_ = loads;
  if (params_.cog_height_m == 0.0) contact_.normal_load_n = static_load_;

  // Rigid: M = A+^T M_b A+ + Iw I. With c = 0 and the construction's mass
  // the correction is exactly zero and M is the derived M of eq. (6)
  // (kinematics::Dynamics).
  const auto& a_pinv = kinematics_.forward_kinematics_matrix();
  const Eigen::Matrix3d mb = body_mass_matrix(mass_, yaw_inertia_, cog_);
  Eigen::Matrix3d centred = Eigen::Matrix3d::Zero();
  centred.diagonal() << built_.mass_kg, built_.mass_kg, built_.yaw_inertia_kgm2;
  rigid_mass_ = dynamics_.mass_matrix() + a_pinv.transpose() * (mb - centred) * a_pinv;
  // Slip: the body block and the wheels' own inertia.
  slip_mass_.setZero();
  slip_mass_.topLeftCorner<3, 3>() = mb;
  slip_mass_.diagonal().tail<4>().setConstant(wheel_inertia_);
}

Eigen::Vector3d Chassis::slope_force() const {
  // The weight's downhill part m g_s acts at the CoG: on (vx, vy, wz) about
  // the reference point that is (F, c x F).
  if (params_.ground.slope.angle_rad == 0.0) return Eigen::Vector3d::Zero();
  const Eigen::Vector2d f = mass_ * gravity_in_plane();
  return {f.x(), f.y(), cog_.x() * f.y() - cog_.y() * f.x()};
}

Eigen::Vector2d Chassis::gravity_in_plane() const {
  const auto& slope = params_.ground.slope;
  if (slope.angle_rad == 0.0) return Eigen::Vector2d::Zero();
  const double g = params_.gravity_mps2 * std::sin(slope.angle_rad);
  const double heading = slope.downhill_heading_rad - state_.pose.yaw_rad;  // downhill, seen from the body
  return {g * std::cos(heading), g * std::sin(heading)};
}

void Chassis::update_ground() {
  if (uniform_ground_) return;
  const auto& pose = state_.pose;
  const double c = std::cos(pose.yaw_rad), sn = std::sin(pose.yaw_rad);
  const auto& ripple = params_.roller_ripple;
  const bool rippling = ripple.rollers > 0 && ripple.amplitude > 0.0;
  for (int i = 0; i < kinematics::kWheelCount; ++i) {
    double mu = params_.friction_coefficient;
    double crr = params_.rolling_resistance;
    const Eigen::Vector2d p = positions_.col(i);
    const double x = pose.x_m + c * p.x() - sn * p.y();
    const double y = pose.y_m + sn * p.x() + c * p.y();
    for (const auto& patch : params_.ground.patches) {
      if (x >= patch.x_min_m && x <= patch.x_max_m && y >= patch.y_min_m && y <= patch.y_max_m) {
        mu = patch.friction_coefficient;
        crr = patch.rolling_resistance;
      }
    }
    contact_.friction_coefficient(i) = mu;
    contact_.rolling_resistance(i) = crr;
    double r = radius_(i);
    if (rippling) {
      const auto k = static_cast<std::size_t>(i);
      r *= 1.0 + ripple.amplitude * std::cos(ripple.rollers * state_.wheel_angle_rad(i) + ripple.phase_rad[k]);
    }
    contact_.radius_m(i) = r;
    slip_jacobian_(i, 3 + i) = -r * sin_roller_(i);
  }
}

void Chassis::reset(const ChassisState& state) {
  state_ = state;
  if (params_.contact == ContactModel::Rigid) state_.twist = kinematics_.body_twist(state_.wheel_speeds);
  contact_ = ContactState{};
  contact_.normal_load_n = static_load_;
  contact_.friction_coefficient.setConstant(params_.friction_coefficient);
  contact_.rolling_resistance.setConstant(params_.rolling_resistance);
  contact_.radius_m = radius_;
  update_ground();
  acceleration_.setZero();
}

double Chassis::kinetic_energy_j() const {
  const Eigen::Vector3d q = state_.twist.vector();
  return 0.5 * mass_ * cog_velocity(q, cog_).squaredNorm() + 0.5 * yaw_inertia_ * q.z() * q.z() +
         0.5 * wheel_inertia_ * state_.wheel_speeds.radps.squaredNorm();
}

void Chassis::rolling_resistance(const Eigen::Vector4d& w, Eigen::Vector4d& moment, Eigen::Vector4d& slope) const {
  const double smooth = params_.rolling_resistance_smoothing_radps;
  for (int i = 0; i < kinematics::kWheelCount; ++i) {
    const double scale = contact_.rolling_resistance(i) * contact_.normal_load_n(i) * contact_.radius_m(i);
    const double t = std::tanh(w(i) / smooth);
    moment(i) = -scale * t;
    slope(i) = -scale * (1.0 - t * t) / smooth;
  }
}

void Chassis::step(const Eigen::Vector4d& wheel_torque_nm, double dt_s) {
  const Eigen::Vector3d before = state_.twist.vector();
  const Eigen::Vector2d cog_before = cog_velocity(before, cog_);
  update_ground();
  if (params_.contact == ContactModel::Rigid) {
    step_rigid(wheel_torque_nm, dt_s);
  } else {
    step_slip(wheel_torque_nm, dt_s);
  }
  const Eigen::Vector3d q = state_.twist.vector();
  const Eigen::Vector2d v_c = cog_velocity(q, cog_);
  acceleration_.head<2>() = (v_c - cog_before) / dt_s;
  acceleration_.z() = (q.z() - before.z()) / dt_s;
  acceleration_.x() -= q.z() * v_c.y();
  acceleration_.y() += q.z() * v_c.x();
  state_.pose = kinematics::integrate_pose(state_.pose, state_.twist, dt_s);
  state_.wheel_angle_rad += dt_s * state_.wheel_speeds.radps;
  update_normal_loads();
}

void Chassis::update_normal_loads() {
  if (params_.cog_height_m == 0.0) return;  // stays static_load_
  const double mh = mass_ * params_.cog_height_m;
  const double weight = mass_ * params_.gravity_mps2 * std::cos(params_.ground.slope.angle_rad);
  // The ground's in-plane forces at height h below the CoG carry m (a - g_s):
  // the inertial force and, on a slope, the weight's downhill part.
  const Eigen::Vector2d a = acceleration_.head<2>() - gravity_in_plane();
  const Eigen::Vector3d rhs(weight, weight * cog_.x() - mh * a.x(), weight * cog_.y() - mh * a.y());
  // A wheel cannot pull the ground: a lifted wheel carries nothing.
  contact_.normal_load_n = (load_distribution_ * rhs).cwiseMax(0.0);
}

void Chassis::step_rigid(const Eigen::Vector4d& torque, double dt) {
  const Eigen::Vector4d& w = state_.wheel_speeds.radps;
  const auto& a_pinv = kinematics_.forward_kinematics_matrix();
  const Eigen::Vector3d q = a_pinv * w;
  Eigen::Vector4d rr_moment, rr_slope;
  rolling_resistance(w, rr_moment, rr_slope);
  const Eigen::Vector4d& d = params_.viscous_friction_nms_per_rad;

  // Eq. (6) with the velocity product (see the header):
  //   M dw/dt = T - D_w w + T_rr + A+^T p(A+ w).
  const Eigen::Vector4d f =
      torque - d.cwiseProduct(w) + rr_moment + a_pinv.transpose() * (velocity_product(q, mass_, cog_) + slope_force());
  Eigen::Matrix4d k = a_pinv.transpose() * velocity_product_jacobian(q, mass_, cog_) * a_pinv;
  k.diagonal() += rr_slope - d;
  const Eigen::Matrix4d lhs = rigid_mass_ - dt * k;
  state_.wheel_speeds.radps += Eigen::PartialPivLU<Eigen::Matrix4d>(lhs).solve(dt * f);
  state_.twist = kinematics_.body_twist(state_.wheel_speeds);
  contact_.slip_mps.setZero();
  contact_.slip_ratio.setZero();
  contact_.traction_n.setZero();
}

void Chassis::step_slip(const Eigen::Vector4d& torque, double dt) {
  Vector7d u;
  u << state_.twist.vector(), state_.wheel_speeds.radps;
  const Eigen::Vector3d q = u.head<3>();
  const Eigen::Vector4d w = u.tail<4>();
  const double exponent = params_.slip_stiffness_load_exponent;

  const Eigen::Vector4d s = slip_jacobian_ * u;
  Eigen::Vector4d f, df_ds;
  for (int i = 0; i < kinematics::kWheelCount; ++i) {
    const Eigen::Vector2d pos = positions_.col(i);
    const Eigen::Vector2d v_contact(q.x() - q.z() * pos.y(), q.y() + q.z() * pos.x());
    // Frozen over the step; it varies with the speed, not with the slip's
    // fast dynamics.
    const double v_ref =
        std::max({params_.slip_reference_min_speed_mps, v_contact.norm(), contact_.radius_m(i) * std::abs(w(i))});
    const double mu = contact_.friction_coefficient(i);
    const double n = contact_.normal_load_n(i);
    // Slip stiffness per unit load at this load, C (N / N_nom)^(e - 1): the
    // force per unit slip ratio grows as N^e (see the header). A lifted
    // wheel transmits nothing; e = 1 is the proportional law, exactly.
    const double c = exponent == 1.0 ? params_.slip_stiffness
                     : n > 0.0       ? params_.slip_stiffness * std::pow(n / nominal_load_, exponent - 1.0)
                                     : 0.0;
    const double t = std::tanh(c * s(i) / (mu * v_ref));
    f(i) = -mu * n * t;
    df_ds(i) = -(c * n / v_ref) * (1.0 - t * t);
    contact_.slip_mps(i) = s(i);
    contact_.slip_ratio(i) = s(i) / v_ref;
  }
  contact_.traction_n = f;

  Eigen::Vector4d rr_moment, rr_slope;
  rolling_resistance(w, rr_moment, rr_slope);
  const Eigen::Vector4d& d = params_.viscous_friction_nms_per_rad;

  // Generalised forces on u: the contact forces through J^T (on the body at
  // the contact point, on each wheel as -R f sin g), the velocity product,
  // and the wheel's own torques.
  Vector7d rhs = slip_jacobian_.transpose() * f;
  rhs.head<3>() += velocity_product(q, mass_, cog_) + slope_force();
  rhs.tail<4>() += torque - d.cwiseProduct(w) + rr_moment;

  Matrix7d k = slip_jacobian_.transpose() * df_ds.asDiagonal() * slip_jacobian_;
  k.topLeftCorner<3, 3>() += velocity_product_jacobian(q, mass_, cog_);
  k.diagonal().tail<4>() += rr_slope - d;

  const Matrix7d lhs = slip_mass_ - dt * k;
  u += Eigen::PartialPivLU<Matrix7d>(lhs).solve(dt * rhs);
  state_.twist = kinematics::BodyTwist::from_vector(u.head<3>());
  state_.wheel_speeds.radps = u.tail<4>();
}

}  // namespace chassis::plant
