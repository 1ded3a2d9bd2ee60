// The vehicle body and its four wheels on the ground.
//
// Frame: the body twist q = (vx, vy, wz) and the pose are those of the
// reference point, the origin of the wheel positions: the point whose twist
// eq. (1) maps to wheel speeds, so a commanded twist and the simulated one
// compare directly. The centre of gravity sits at c = cog_offset_m from it
// (zero: the paper's implicit assumption).
//
// Two contact models:
//
// Rigid (no slip). The rollers never slip along their axes, so the body twist
// is q = A+ w and the wheel speeds are the only state (paper §1.2):
//
//     M dw/dt + D_w w = T + T_rr + A+^T p(q)                              (6)
//
// with M = A+^T M_b A+ + Iw I. For c = 0, M_b = diag(m, m, Iz): the derived
// M of libs/kinematics, and p = (m wz vy, -m wz vx, 0), the body-frame
// velocity product (centripetal force) the paper's Lagrange form leaves out:
// with wheel angles as coordinates it cannot appear, since the body pose is
// not a function of them (the constraint is nonholonomic). Kane's equations
// with the wheel speeds as generalised speeds give it; it does no work (it is
// orthogonal to q), vanishes whenever wz = 0 or the body does not translate,
// and so every closed-form check of eq. (6) holds as printed. Without it a
// turning chassis would need no centripetal force. For c != 0, Newton for the
// CoG and Euler about it, written at the reference point, give
//
//     M_b = [m 0 -m cy; 0 m m cx; -m cy m cx Iz + m |c|^2],
//     p   = (m wz vy + m wz^2 cx, -m wz vx + m wz^2 cy, -m wz (cx vx + cy vy)),
//
// still workless (q . p = 0).
//
// Slip. Body twist and wheel speeds are independent states. Each roller in
// contact transmits force only along its own axis a_i = (sin g_i, cos g_i)
// (it rolls freely across it: kinematics.hpp), so the slip that matters is
// the contact point's velocity minus the rim's, projected on a_i:
//
//     s_i = (vx - wz y_i, vy + wz x_i) . a_i - R_i w_i sin g_i  =  J_i u
//
// (s = 0 for all four is eq. (1)). The traction force along a_i is a smooth,
// saturating function of the slip ratio k_i = s_i / v_ref,i:
//
//     f_i = -mu N_i tanh(C_i k_i / mu),     v_ref,i = max(v_min, |v_contact,i|, R_i |w_i|),
//     C_i = C (N_i / N_nom)^(e - 1),        N_nom = m g / 4,
//
// linear at small slip and saturating at mu N_i. The force per unit slip
// ratio, C_i N_i ~ N_i^e, is load-sensitive: e = 1 makes it proportional to
// the load; e < 1 (degressive) is what elastic contacts do. For a roller
// pressed onto the road the contact semi-axes grow as N^(1/3) (Hertz) and
// Kalker's linear creep theory gives the creep force coefficient as
// G a b C11 ~ N^(2/3); a brush model on the same patch gives N^1; pneumatic
// tyres' cornering stiffness runs as N^0.7..0.9 near rated load. The force
// acts on the body at the contact point and on the wheel as the moment
// -R_i f_i sin g_i. N_i: the minimum-norm split of m g with the CoG at c,
// plus load transfer from the previous step's acceleration if a CoG height
// is given.
//
// Understeer (experiment 3.4). Drive a circle of radius R0 through the wheel
// speeds, w0 = A q0 with q0 = (v, 0, v / R0), and let the drives hold them.
// The centripetal force then has to come from roller slip: at steady state
// J^T f + p(q) = 0 with f = -k (J_body dq), k_i = C_i N_i / v_ref,i, so to
// first order
//
//     S dq = p(q0),    S = sum_i k_i J_i^T J_i   (body columns of J)       (U1)
//
// For the symmetric 45-degree layout J_i = sin45 (-+1, 1, +-l) with the
// Mecanum lever l = (L + W) / 2, so the (vy, wz) block of S is
// (1/2) [K, l D; l D, l^2 K], K = sum k_i, D = (k1 + k4) - (k2 + k3) (front
// minus rear), and p(q0) carries the lateral force m wz v at the CoG
// (p_y = -m wz v, p_wz = -m wz v cx). Solved, with cy = 0:
//
//     beta = dvy / v = -2 m wz / K              (slides outwards, ~ a_y)
//     R / R0 - 1 = -dwz / wz = |beta| (R0 / l^2) (cx - x_n),  x_n = l D / K  (U2)
//
// x_n is the neutral point, where a lateral force moves the body sideways
// without yawing it. With the CoG ahead of it the slip yaws the body less
// than commanded and the path widens in proportion to beta, i.e. to a_y:
// understeer. With equal front and rear stiffness (c = 0) x_n = cx = 0 and
// the radius changes only at second order in beta (1 - beta^2/2, slightly
// tighter). A CoG offset cx moves the static loads to N = m g / 4 (1 +- 2 cx
// / L) front/rear, so D / K = e 2 cx / L and
//
//     cx - x_n = cx (1 - e (L + W) / L).
//
// This is where a Mecanum chassis differs from a two-axle car: the loads
// split over the lever L/2, but a roller's force along its 45-degree axis
// acts on the yaw axis with the lever l = (L + W) / 2, so moving the CoG
// moves x_n (L + W) / L = 1.82 times as far (times e). For e above
// L / (L + W) = 0.55 a CoG behind the centre understeers and one ahead of it
// oversteers; below 0.55 the reverse. (A car is neutral with proportional
// stiffness and understeers with degressive stiffness and the CoG forward.)
//
// Hand check, shipped parameters (C = 10, e = 0.8, cx = -0.2 m, Table 1),
// v = 1.5 m/s on R0 = 3 m (a_y = 0.75 m/s^2): N_f = 3951 N, N_r = 5855 N;
// C_f = 10.44, C_r = 9.65; v_ref = 0.80 v inner, 1.62 v outer, so
// k = 34480, 47231, 23208, 16943 N s/m (wheels 1..4), K = 121863,
// D / K = -0.156, x_n = -0.292 m, cx - x_n = +0.092 m; beta = -2 * 2000 *
// 0.5 / 121863 = -0.94 deg; R / R0 - 1 = 0.0164 * 3 / 3.50 * 0.092 =
// +0.13 %. The simulation gives beta = -0.97 deg and +0.11 %; the rest is
// what (U2) leaves out: the inner wheels, rolling slower, are stiffer, which
// couples vx with wz, and the lateral load transfer. The effect is small
// because it rides on beta: R / R0 - 1 <= |beta| R0 |cx - x_n| / l^2, and
// beta is 1.7 deg at the paper's 2 m/s with C = 10.
//
// Both models: viscous wheel friction D_w (eq. 5) and rolling resistance as
// a moment c_rr N_i R_i opposing each wheel's rotation (smoothed through zero).
//
// Integration: linearly implicit (Rosenbrock-)Euler,
//     (Mass - dt K) du = dt F(u),   K = dF/du,
// on u = (vx, vy, wz, w1..w4) for slip, u = w for rigid. The contact is stiff:
// a wheel couples to the ground with a time constant Iw v_ref / (C N R^2 sin^2 g),
// 0.13 ms at v_ref = 0.1 m/s to 4 ms at 3 m/s for the Table 1 chassis with
// C = 10: at or below a 1 ms step for every speed the vehicle drives, where
// explicit Euler or RK4 would be unstable or need many substeps. The implicit
// step is stable for the linearised contact at any step and costs one 7x7 LU
// per step. The drive torques are held over the step (a drive samples once per
// control period). Pose: the exact arc of the new twist over the step.
#pragma once

#include <Eigen/Core>

#include "chassis/kinematics/dynamics.hpp"
#include "chassis/kinematics/kinematics.hpp"
#include "chassis/kinematics/types.hpp"
#include "chassis/plant/disturbance.hpp"

namespace chassis::plant {

enum class ContactModel { Rigid, Slip };

struct ChassisParams {
  ContactModel contact = ContactModel::Slip;
  // Slip model.
  double friction_coefficient = 0.0;      // mu, peak traction along the roller axis / normal load
  double slip_stiffness = 0.0;            // C: traction per normal load per unit slip ratio at small slip
  double slip_reference_min_speed_mps = 0.0;  // v_min: floor of the slip ratio's reference speed, > 0
  // e: the force per unit slip ratio grows as N^e, so C is the stiffness at
  // the nominal load m g / 4; 1 = proportional to the load, < 1 = degressive.
  double slip_stiffness_load_exponent = 1.0;
  double cog_height_m = 0.0;              // 0: static loads only; > 0: load transfer
  // Both models. Centre of gravity from the reference point (the origin of
  // the wheel positions, whose twist eq. (1) maps), body frame, m.
  Eigen::Vector2d cog_offset_m = Eigen::Vector2d::Zero();
  double rolling_resistance = 0.0;        // c_rr, dimensionless
  double rolling_resistance_smoothing_radps = 0.05;  // tanh(w / this) stands in for sign(w)
  Eigen::Vector4d viscous_friction_nms_per_rad = Eigen::Vector4d::Zero();  // D_w, eq. (5)
  double gravity_mps2 = 9.80665;
  // Disturbances (disturbance.hpp); the defaults are flat, uniform ground
  // and round wheels. A patch's friction and rolling resistance replace the
  // two above for a wheel whose contact point lies on it.
  Ground ground;
  RollerRipple roller_ripple;  // slip model only

  // Throws std::invalid_argument naming the field.
  void validate() const;
};

struct ChassisState {
  kinematics::BodyTwist twist;  // body frame, at the reference point (not the CoG unless cog_offset_m = 0)
  kinematics::Pose2d pose;      // world frame
  kinematics::WheelSpeeds wheel_speeds;
  Eigen::Vector4d wheel_angle_rad = Eigen::Vector4d::Zero();
};

// Per-wheel contact figures of the last step (zero slip in the rigid model).
struct ContactState {
  Eigen::Vector4d slip_mps = Eigen::Vector4d::Zero();       // s_i
  Eigen::Vector4d slip_ratio = Eigen::Vector4d::Zero();     // s_i / v_ref,i
  Eigen::Vector4d traction_n = Eigen::Vector4d::Zero();     // f_i, along the roller axis, on the body
  Eigen::Vector4d normal_load_n = Eigen::Vector4d::Zero();  // N_i
  Eigen::Vector4d friction_coefficient = Eigen::Vector4d::Zero();  // mu under each wheel (ground patches)
  Eigen::Vector4d rolling_resistance = Eigen::Vector4d::Zero();    // c_rr under each wheel
  Eigen::Vector4d radius_m = Eigen::Vector4d::Zero();              // rolling radius (roller ripple)
};

class Chassis {
 public:
  // Throws std::invalid_argument for invalid parameters (see ChassisParams,
  // kinematics::Dynamics).
  Chassis(const kinematics::Kinematics& kinematics, const kinematics::ChassisInertia& inertia,
          const ChassisParams& params);

  // Advances by dt_s with the wheel torques (N m, wheel side) held.
  void step(const Eigen::Vector4d& wheel_torque_nm, double dt_s);

  // Sets the state. In the rigid model the body twist follows from the wheel
  // speeds (A+ w) and the given twist is ignored.
  void reset(const ChassisState& state);

  [[nodiscard]] const ChassisState& state() const { return state_; }
  [[nodiscard]] const ContactState& contact() const { return contact_; }
  // Body-frame acceleration of the centre of gravity in the last step
  // (dv_c/dt + wz x v_c with v_c = v + wz x c), m/s^2, and yaw acceleration, rad/s^2.
  [[nodiscard]] const Eigen::Vector3d& acceleration() const { return acceleration_; }
  // Eq. (4): 1/2 m |v_c|^2 + 1/2 Iz wz^2 + 1/2 Iw sum w_i^2 (v_c: the CoG's velocity), J.
  [[nodiscard]] double kinetic_energy_j() const;

  [[nodiscard]] const ChassisParams& params() const { return params_; }
  [[nodiscard]] const kinematics::Kinematics& kinematics() const { return kinematics_; }
  [[nodiscard]] const kinematics::Dynamics& dynamics() const { return dynamics_; }
  // Static normal loads N_i (m g cos(slope) split with the centre of gravity at cog_offset_m), N.
  [[nodiscard]] const Eigen::Vector4d& static_load_n() const { return static_load_; }

  // The body as it is now: the construction's inertia and cog_offset_m, plus
  // any payload set since (mass, CoG, yaw inertia about the CoG).
  [[nodiscard]] const Payload& mass_properties() const { return body_; }
  // Loads or unloads the chassis at once (a payload, disturbance.hpp): the
  // mass matrices, the CoG and the static loads follow; the velocities are
  // kept (the load is put on moving with the chassis). Throws
  // std::invalid_argument, changing nothing, if a wheel would carry no load.
  void set_mass_properties(const Payload& body);
  // Gravity's component in the ground plane, body frame, m/s^2: what pulls
  // the CoG downhill on a slope (zero on flat ground).
  [[nodiscard]] Eigen::Vector2d gravity_in_plane() const;

 private:
  using Vector7d = Eigen::Matrix<double, 7, 1>;
  using Matrix7d = Eigen::Matrix<double, 7, 7>;

  void step_rigid(const Eigen::Vector4d& torque, double dt);
  void step_slip(const Eigen::Vector4d& torque, double dt);
  void update_normal_loads();
  // mu, c_rr and (with roller ripple) the rolling radius under each wheel now.
  void update_ground();
  // The weight's downhill part as a generalised force on (vx, vy, wz).
  [[nodiscard]] Eigen::Vector3d slope_force() const;
  // Rolling resistance moment on each wheel and its derivative by w_i.
  void rolling_resistance(const Eigen::Vector4d& w, Eigen::Vector4d& moment, Eigen::Vector4d& slope) const;

  kinematics::Kinematics kinematics_;
  kinematics::Dynamics dynamics_;
  ChassisParams params_;
  double mass_;
  double yaw_inertia_;
  double wheel_inertia_;
  Eigen::Vector2d cog_;
  Payload body_;       // mass_, cog_, yaw_inertia_ as one
  Payload built_;      // the construction's, against which dynamics_ was derived
  bool uniform_ground_ = true;  // no patches, no ripple: mu, c_rr and R as the parameters say
  double nominal_load_ = 0.0;  // m g / 4
  Eigen::Matrix4d rigid_mass_;  // M of eq. (6), about the reference point
  Matrix7d slip_mass_;          // diag(M_b, Iw I4)
  Eigen::Vector4d radius_;       // the wheels' own (the geometry's)
  Eigen::Vector4d sin_roller_;
  // s = J u: one row per wheel over (vx, vy, wz, w1..w4).
  Eigen::Matrix<double, 4, 7> slip_jacobian_;
  // Contact point offsets for |v_contact|.
  Eigen::Matrix<double, 2, 4> positions_;
  Eigen::Vector4d static_load_;
  // N = B+ (m g, m g cx - m h ax, m g cy - m h ay), B = [1; x_i; y_i]: the
  // minimum-norm loads with sum N = m g and the pitch and roll moments of
  // the weight at the CoG and of the inertial force at height h balanced (a
  // rectangle's four loads are otherwise statically indeterminate).
  Eigen::Matrix<double, 4, 3> load_distribution_;

  ChassisState state_;
  ContactState contact_;
  Eigen::Vector3d acceleration_ = Eigen::Vector3d::Zero();
};

}  // namespace chassis::plant
