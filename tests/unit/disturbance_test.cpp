// Each disturbance of the simulated vehicle (libs/plant/include/chassis/plant/
// disturbance.hpp, imu.hpp) against a hand calculation: the drive torque on
// a slope, the roller-passing and torque-ripple frequencies, the payload
// step through the derived mass matrix, an icy patch's traction limit, the
// drives' spread, the encoder faults and the gyro's error model; and the
// YAML that configures them.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include "chassis/config/config.hpp"
#include "chassis/kinematics/kinematics.hpp"
#include "chassis/plant/config.hpp"
#include "chassis/plant/plant.hpp"
#include "chassis/testing/process.hpp"

namespace chassis::plant {
namespace {

using kinematics::BodyTwist;

constexpr double kPi = std::numbers::pi;
constexpr double kG = 9.80665;

std::string deploy(const std::string& file) { return testing::source_path("deploy/sim/" + file); }

// The shipped simulator (deploy/sim/sim.yaml, the Table 1 chassis) with the
// CoG centred and no load transfer, so that the four wheels share alike and
// the hand calculations stay short.
PlantParams shipped_centred() {
  const auto sim = config::Node::load_file(deploy("sim.yaml"));
  const auto plant = sim.at("plant");
  PlantParams p;
  p.geometry = kinematics::ChassisGeometry::mecanum(2.060, 1.680, 0.225);
  p.inertia = {2000.0, 2020.0, 1.619};
  p.chassis = read_chassis(plant);
  p.chassis.cog_offset_m.setZero();
  p.chassis.cog_height_m = 0.0;
  p.drive = read_drive(config::Node::load_file(deploy("drive_curtis1236.yaml")));
  p.encoder = read_encoder(sim.at("encoder"));
  p.step_s = 1e-3;
  p.command_delay_s = 0.004;
  return p;
}

void command_twist(Plant& plant, const BodyTwist& q) {
  // The nominal kinematics, as the controller's side computes the commands.
  const kinematics::Kinematics nominal(plant.params().geometry);
  const auto w = nominal.wheel_speeds(q);
  for (int i = 0; i < 4; ++i) plant.command(i, {true, false, CommandMode::Speed, w.radps(i), 0.0});
}

// Drives at q for `seconds`, commanding at 100 Hz.
void drive_twist(Plant& plant, const BodyTwist& q, double seconds, const std::function<void()>& each_step = {}) {
  const auto steps = std::lround(seconds / plant.params().step_s);
  for (long k = 0; k < steps; ++k) {
    if (k % 10 == 0) command_twist(plant, q);
    plant.step();
    if (each_step) each_step();
  }
}

// The strongest frequency of x sampled every dt in [lo, hi] Hz: a direct
// DFT on a grid of a quarter of the record's resolution, then refined
// around the best bin (a few thousand samples, no FFT needed).
double dominant_frequency(const std::vector<double>& x, double dt, double lo, double hi) {
  double mean = 0.0;
  for (double v : x) mean += v;
  mean /= static_cast<double>(x.size());
  const auto power = [&](double f) {
    double re = 0.0, im = 0.0;
    for (std::size_t k = 0; k < x.size(); ++k) {
      const double phase = 2.0 * kPi * f * static_cast<double>(k) * dt;
      re += (x[k] - mean) * std::cos(phase);
      im += (x[k] - mean) * std::sin(phase);
    }
    return re * re + im * im;
  };
  const double step = 0.25 / (static_cast<double>(x.size()) * dt);
  double best_f = lo, best_p = -1.0;
  for (double f = lo; f <= hi; f += step) {
    if (const double p = power(f); p > best_p) {
      best_p = p;
      best_f = f;
    }
  }
  const double centre = best_f;
  for (double f = centre - step; f <= centre + step; f += step / 50.0) {
    if (const double p = power(f); p > best_p) {
      best_p = p;
      best_f = f;
    }
  }
  return best_f;
}

// ---- the ground -------------------------------------------------------------

class SlopeTorque : public ::testing::TestWithParam<ContactModel> {};

TEST_P(SlopeTorque, IsTheWeightsDownhillPartPlusRollingResistance) {
  // Driving straight up a 5 % grade at a steady 0.5 m/s, each of the four
  // wheels carries a quarter of the weight's downhill part, m g sin(theta),
  // at its radius, plus its rolling resistance c_rr (m g cos(theta) / 4) R
  // and its viscous drag D_w w:
  //   T = m g sin(theta) R / 4 + c_rr m g cos(theta) R / 4 + D_w w.
  auto p = shipped_centred();
  p.chassis.contact = GetParam();
  p.chassis.ground.slope.angle_rad = std::atan(0.05);
  p.chassis.ground.slope.downhill_heading_rad = kPi;  // downhill is -x: driving +x climbs
  Plant plant(p);
  drive_twist(plant, {0.5, 0.0, 0.0}, 8.0);
  const double m = 2000.0, r = 0.225, theta = std::atan(0.05);
  const double w = 0.5 / r;
  const double hand = m * kG * std::sin(theta) * r / 4.0 + p.chassis.rolling_resistance * m * kG * std::cos(theta) * r / 4.0 +
                      p.chassis.viscous_friction_nms_per_rad(0) * w;
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(plant.drive(i).status().wheel_torque_nm, hand, 0.01 * hand) << "wheel " << i + 1;
  }
  // (With roller slip the body runs ~1 % behind its wheels: the slip ratio
  // that carries the climbing force, f / (C N).)
  EXPECT_NEAR(plant.truth().twist.vx_mps, 0.5, 0.01);
  // On flat ground only the resistances remain.
  auto flat = p;
  flat.chassis.ground.slope = {};
  Plant level(flat);
  drive_twist(level, {0.5, 0.0, 0.0}, 8.0);
  const double resistance = flat.chassis.rolling_resistance * m * kG * r / 4.0 + flat.chassis.viscous_friction_nms_per_rad(0) * w;
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(level.drive(i).status().wheel_torque_nm, resistance, 0.01 * resistance);
}

INSTANTIATE_TEST_SUITE_P(Models, SlopeTorque, ::testing::Values(ContactModel::Rigid, ContactModel::Slip),
                         [](const auto& info) { return info.param == ContactModel::Rigid ? "Rigid" : "Slip"; });

TEST_P(SlopeTorque, DisabledDrivesHoldTheVehicleWithTheirBrakesOrItRollsAway) {
  // Stopped on a 5 % grade and then disabled, as the stack disables the
  // drives once the operator has stopped: the drives switch their bridges off
  // at rest and set their EM brakes, which hold the shaft against the
  // weight's downhill part; at rest the rolling resistance has faded (its
  // smoothing), so per wheel, at the motor,
  //   T = m g sin(theta) R / (4 N)
  // = 1.8 N m, well inside the shipped 16 N m. Without a brake the same
  // vehicle rolls away, the grade beating the rolling resistance.
  auto p = shipped_centred();
  p.chassis.contact = GetParam();
  const double theta = std::atan(0.05), m = 2000.0, r = 0.225;
  p.chassis.ground.slope.angle_rad = theta;
  p.chassis.ground.slope.downhill_heading_rad = 0.0;  // downhill is +x
  ASSERT_GT(std::sin(theta), p.chassis.rolling_resistance * std::cos(theta)) << "the grade must beat the resistance";
  // 1 s enabled at zero, then 10 s disabled; returns where the body was
  // 1 s after the disable (the brakes set and loaded).
  const auto park = [&](Plant& plant) {
    drive_twist(plant, {0.0, 0.0, 0.0}, 1.0);
    double x_set = 0.0;
    for (int k = 0; k < 10000; ++k) {
      if (k % 10 == 0) {
        for (int i = 0; i < 4; ++i) plant.command(i, {false, false, CommandMode::Speed, 0.0, 0.0});
      }
      plant.step();
      if (k == 1000) x_set = plant.truth().pose.x_m;
    }
    return x_set;
  };
  Plant braked(p);
  const double start_x = braked.truth().pose.x_m;
  const double set_x = park(braked);
  const double hold = m * kG * std::sin(theta) * r / 4.0 / p.drive.gear_ratio;
  ASSERT_GT(p.drive.brake_holding_torque_nm, hold);
  for (int i = 0; i < 4; ++i) {
    EXPECT_FALSE(braked.drive(i).status().bridge_enabled) << "wheel " << i + 1;
    EXPECT_TRUE(braked.drive(i).status().brake_set) << "wheel " << i + 1;
    // The brake carries the downhill load (at rest the gearbox passes it
    // whole: no power flows).
    EXPECT_NEAR(std::abs(braked.drive(i).status().brake_torque_nm), hold, 0.1 * hold) << "wheel " << i + 1;
  }
  // Held: the rigid contact stands still; the slip model's rollers creep
  // under a standing force by its slip law even on a locked wheel (about a
  // millimetre per second here), while the unbraked vehicle below rolls
  // metres.
  EXPECT_LT(std::hypot(braked.truth().twist.vx_mps, braked.truth().twist.vy_mps), 2e-3);
  EXPECT_LT(std::abs(set_x - start_x), 0.02) << "the sag of the drives' hold and of the brakes' setting";
  EXPECT_LT(std::abs(braked.truth().pose.x_m - set_x), 0.02) << "9 s on the brakes";

  auto free = p;
  free.drive.brake_holding_torque_nm = 0.0;
  Plant rolling(free);
  const double free_set_x = park(rolling);
  EXPECT_GT(rolling.truth().twist.vx_mps, 0.1) << "no brake: it rolls downhill";
  EXPECT_GT(rolling.truth().pose.x_m - free_set_x, 1.0);
}

TEST(Slope, AVehicleLeftStandingRollsDownhillAtTheGradesAcceleration) {
  // Drives off (no torque, no resistance): a = g sin(theta) along the fall
  // line, scaled by the wheels' inertia as for equal torques, whatever the
  // vehicle's heading (the fall line here is 30 deg left of +x).
  Chassis c(kinematics::Kinematics(kinematics::ChassisGeometry::mecanum(2.060, 1.680, 0.225)), {2000.0, 2020.0, 1.619},
            [] {
              ChassisParams p;
              p.contact = ContactModel::Rigid;
              p.ground.slope = {std::atan(0.1), kPi / 6.0};
              return p;
            }());
  for (int k = 0; k < 1000; ++k) c.step(Eigen::Vector4d::Zero(), 1e-3);
  // Rolling downhill along the fall line needs the wheels to turn; with
  // rigid rollers the body accelerates as m a = F - (wheel inertia).
  // Straight ahead: m_eff = m + 4 Iw / R^2; sideways the same for 45 deg
  // rollers; so in any direction a = m g sin(theta) / (m + 4 Iw / R^2).
  const double a = 2000.0 * kG * std::sin(std::atan(0.1)) / (2000.0 + 4.0 * 1.619 / (0.225 * 0.225));
  const auto& s = c.state();
  EXPECT_NEAR(std::hypot(s.twist.vx_mps, s.twist.vy_mps), a * 1.0, 0.005 * a);
  EXPECT_NEAR(std::atan2(s.twist.vy_mps, s.twist.vx_mps), kPi / 6.0, 1e-3);
  EXPECT_NEAR(s.twist.wz_radps, 0.0, 1e-9);
}

TEST(GroundPatch, AWheelOnIceTransmitsAtMostMuIceTimesItsLoad) {
  // Wheel 1 (front left, at (+L/2, +W/2)) stands on an icy patch (mu 0.05);
  // the others on the asphalt (0.8). A torque far above what ice can take:
  // the wheel on ice spins up, its traction saturating at mu_ice N (the
  // roller force along its axis, tanh-limited); the others grip.
  ChassisParams p;
  p.contact = ContactModel::Slip;
  p.friction_coefficient = 0.8;
  p.slip_stiffness = 10.0;
  p.slip_reference_min_speed_mps = 0.1;
  p.ground.patches.push_back({"ice", 0.5, 1.5, 0.5, 1.2, 0.05, 0.0});
  const kinematics::ChassisGeometry g = kinematics::ChassisGeometry::mecanum(2.060, 1.680, 0.225);
  Chassis c(kinematics::Kinematics(g), {2000.0, 2020.0, 1.619}, p);
  const Eigen::Vector4d torque(150.0, 0.0, 0.0, 0.0);
  for (int k = 0; k < 300; ++k) c.step(torque, 1e-3);
  const auto& ct = c.contact();
  EXPECT_DOUBLE_EQ(ct.friction_coefficient(0), 0.05);
  for (int i = 1; i < 4; ++i) EXPECT_DOUBLE_EQ(ct.friction_coefficient(i), 0.8);
  const double n = ct.normal_load_n(0);
  EXPECT_NEAR(n, 2000.0 * kG / 4.0, 1.0);
  EXPECT_LE(std::abs(ct.traction_n(0)), 0.05 * n * (1.0 + 1e-9));
  EXPECT_GT(std::abs(ct.traction_n(0)), 0.95 * 0.05 * n);  // saturated
  EXPECT_GT(std::abs(ct.slip_ratio(0)), 0.5);              // spinning: the rim runs
  EXPECT_GT(0.225 * std::abs(c.state().wheel_speeds.radps(0)), 5.0 * std::abs(c.state().twist.vx_mps));
  // The same torque on asphalt stays in the linear range: mu N = 15.7 kN
  // would be needed to saturate it, 150 N m / (0.225 m sin 45) = 943 N asked.
  Chassis dry(kinematics::Kinematics(g), {2000.0, 2020.0, 1.619}, [&] {
    auto q = p;
    q.ground.patches.clear();
    return q;
  }());
  for (int k = 0; k < 300; ++k) dry.step(torque, 1e-3);
  EXPECT_LT(std::abs(dry.contact().slip_ratio(0)), 0.05);
}

TEST(GroundPatch, TheRollingResistanceFollowsTheSurface) {
  // A strip of gravel (c_rr 0.05) under the left wheels, the right ones on
  // the asphalt (0.02). Each drive holds its wheel's speed against its own
  // c_rr N R + D_w w; once the speed loops' integrators have settled the
  // body needs no traction at a steady speed on flat ground. (They settle
  // with a time constant of ~2 s: the two sides first share the extra
  // torque through roller slip.)
  auto p = shipped_centred();
  p.chassis.ground.patches.push_back({"gravel", -100.0, 100.0, 0.0, 100.0, 0.6, 0.05});
  Plant plant(p);
  drive_twist(plant, {0.5, 0.0, 0.0}, 15.0);
  const double n = 2000.0 * kG / 4.0, r = 0.225, drag = p.chassis.viscous_friction_nms_per_rad(0) * 0.5 / r;
  for (int i : {0, 1}) {  // front left, rear left
    EXPECT_DOUBLE_EQ(plant.chassis().contact().rolling_resistance(i), 0.05);
    EXPECT_NEAR(plant.drive(i).status().wheel_torque_nm, 0.05 * n * r + drag, 0.01 * (0.05 * n * r + drag));
  }
  for (int i : {2, 3}) {  // rear right, front right
    EXPECT_DOUBLE_EQ(plant.chassis().contact().rolling_resistance(i), p.chassis.rolling_resistance);
    const double hand = p.chassis.rolling_resistance * n * r + drag;
    EXPECT_NEAR(plant.drive(i).status().wheel_torque_nm, hand, 0.01 * hand);
  }
}

TEST(GroundPatch, APatchLikeTheGroundChangesNothing) {
  // The patch look-up path itself must not move a bit: a patch with the
  // ground's own friction and resistance gives the same trajectory as none.
  auto p = shipped_centred();
  Plant plain(p);
  p.chassis.ground.patches.push_back({"same", -100.0, 100.0, -100.0, 100.0, p.chassis.friction_coefficient,
                                      p.chassis.rolling_resistance});
  Plant patched(p);
  drive_twist(plain, {0.4, 0.3, 0.2}, 3.0);
  drive_twist(patched, {0.4, 0.3, 0.2}, 3.0);
  EXPECT_EQ(plain.truth().pose.x_m, patched.truth().pose.x_m);
  EXPECT_EQ(plain.truth().pose.y_m, patched.truth().pose.y_m);
  EXPECT_EQ(plain.truth().pose.yaw_rad, patched.truth().pose.yaw_rad);
}

// ---- the wheels -------------------------------------------------------------

TEST(RollerRipple, VibratesAtRollerCountTimesWheelSpeedOverTwoPi) {
  // 12 rollers, 0.5 % radius ripple, driving straight at 0.5 m/s: the wheel
  // turns at w = v / R = 2.22 rad/s, so the rolling radius ripples at
  // 12 w / 2 pi = 4.24 Hz, and the body's speed with it.
  auto p = shipped_centred();
  p.chassis.roller_ripple.rollers = 12;
  p.chassis.roller_ripple.amplitude = 0.005;
  Plant plant(p);
  drive_twist(plant, {0.5, 0.0, 0.0}, 6.0);
  std::vector<double> vx, radius;
  drive_twist(plant, {0.5, 0.0, 0.0}, 5.0, [&] {
    vx.push_back(plant.truth().twist.vx_mps);
    radius.push_back(plant.chassis().contact().radius_m(0));
  });
  const double w = plant.truth().wheel_speeds.radps(0);
  const double hand = 12.0 * std::abs(w) / (2.0 * kPi);
  EXPECT_NEAR(hand, 4.24, 0.03);
  EXPECT_NEAR(dominant_frequency(radius, 1e-3, 1.0, 10.0), hand, 0.02 * hand);
  EXPECT_NEAR(dominant_frequency(vx, 1e-3, 1.0, 10.0), hand, 0.02 * hand);
  const auto [lo, hi] = std::minmax_element(radius.begin(), radius.end());
  EXPECT_NEAR(*hi, 0.225 * 1.005, 1e-5);
  EXPECT_NEAR(*lo, 0.225 * 0.995, 1e-5);
}

TEST(RollerRipple, IsRefusedWithRigidRollers) {
  ChassisParams p;
  p.contact = ContactModel::Rigid;
  p.roller_ripple.rollers = 12;
  p.roller_ripple.amplitude = 0.005;
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

TEST(WheelRadius, ALargerWheelCarriesTheVehicleFasterThanItsCommand) {
  // All four wheels 1 % larger than the vehicle file says: commanded through
  // the nominal kinematics, the body moves 1 % faster (rigid rollers).
  auto p = shipped_centred();
  p.chassis.contact = ContactModel::Rigid;
  p.disturbances.wheel_radius_scale = {1.01, 1.01, 1.01, 1.01};
  Plant plant(p);
  drive_twist(plant, {0.0, 0.8, 0.0}, 8.0);
  EXPECT_NEAR(plant.truth().twist.vy_mps, 0.8 * 1.01, 1e-4);
  // One larger wheel (front left): its rim runs 1 % ahead of the others, and
  // the rigid body moves with the twist that fits the four true rims best,
  // A_true+ w with A_true the kinematics of the true radii: it turns.
  auto one = shipped_centred();
  one.chassis.contact = ContactModel::Rigid;
  one.disturbances.wheel_radius_scale = {1.01, 1.0, 1.0, 1.0};
  Plant turning(one);
  drive_twist(turning, {0.5, 0.0, 0.0}, 8.0);
  auto true_geometry = one.geometry;
  true_geometry.wheels[0].radius_m *= 1.01;
  const kinematics::Kinematics nominal(one.geometry), actual(true_geometry);
  const auto expected = actual.body_twist(nominal.wheel_speeds({0.5, 0.0, 0.0}));
  EXPECT_NEAR(turning.truth().twist.wz_radps, expected.wz_radps, 1e-5);
  EXPECT_GT(std::abs(expected.wz_radps), 1e-4);
}

// ---- the drives -------------------------------------------------------------

TEST(DriveSpread, ScalesTheSpeedLoopAndTheTorqueLimit) {
  auto p = shipped_centred();
  p.disturbances.drives[2] = {1.3, 0.0, 0.8};
  Plant plant(p);
  EXPECT_DOUBLE_EQ(plant.drive(2).params().kp_nm_per_radps, 1.3 * p.drive.kp_nm_per_radps);
  EXPECT_DOUBLE_EQ(plant.drive(2).params().ki_nm_per_rad, 1.3 * p.drive.ki_nm_per_rad);
  EXPECT_DOUBLE_EQ(plant.drive(0).params().kp_nm_per_radps, p.drive.kp_nm_per_radps);
  const Drive nominal(p.drive);
  EXPECT_DOUBLE_EQ(plant.drive(2).torque_limit_nm(50.0), 0.8 * nominal.torque_limit_nm(50.0));
  EXPECT_DOUBLE_EQ(plant.drive(1).torque_limit_nm(50.0), nominal.torque_limit_nm(50.0));
}

DriveParams saturating(const DriveParams& base) {
  // A drive asked for far more speed than the wheel (held) has: its speed
  // loop saturates at the torque limit.
  DriveParams d = base;
  d.accel_time_s = 1e-3;
  return d;
}

TEST(DriveSpread, TheTorqueFollowsTheRequestWithItsLag) {
  // tau = 5 ms, backward Euler at dt = 1 ms: after n steps from zero the
  // torque is (1 - (tau / (tau + dt))^n) of the saturated request.
  auto d = saturating(shipped_centred().drive);
  d.torque_lag_s = 0.005;
  Drive drive(d);
  drive.command({true, false, CommandMode::Speed, 10.0, 0.0});
  const double held = 1.0;  // rad/s at the wheel
  drive.step(held, 1e-3);   // the bridge closes
  const double limit = drive.torque_limit_nm(held * d.gear_ratio);
  double motor = 0.0;
  for (int n = 2; n <= 10; ++n) {
    drive.step(held, 1e-3);
    motor = drive.status().motor_torque_nm;
    EXPECT_NEAR(motor, limit * (1.0 - std::pow(5.0 / 6.0, n)), 1e-9 * limit) << "step " << n;
  }
}

TEST(TorqueRipple, RipplesAtPerRevTimesMotorSpeedOverTwoPi) {
  // 6 periods per motor revolution, 3 %: at the torque limit the motor
  // torque swings between 0.97 and 1.03 of it at 6 w_m / 2 pi.
  auto d = saturating(shipped_centred().drive);
  d.torque_ripple = 0.03;
  d.torque_ripple_per_rev = 6;
  Drive drive(d);
  const double wheel = 0.5;  // rad/s, held by the test
  const double wm = wheel * d.gear_ratio;
  std::vector<double> torque;
  for (int k = 0; k < 20100; ++k) {
    if (k % 100 == 0) drive.command({true, false, CommandMode::Speed, 10.0, 0.0});  // 100 Hz, as the controller
    drive.step(wheel, 1e-4);
    if (k >= 100) torque.push_back(drive.status().motor_torque_nm);
  }
  const double limit = drive.torque_limit_nm(wm);
  const auto [lo, hi] = std::minmax_element(torque.begin(), torque.end());
  EXPECT_NEAR(*hi, 1.03 * limit, 0.001 * limit);
  EXPECT_NEAR(*lo, 0.97 * limit, 0.001 * limit);
  const double hand = 6.0 * wm / (2.0 * kPi);
  EXPECT_NEAR(dominant_frequency(torque, 1e-4, 0.5 * hand, 2.0 * hand), hand, 0.01 * hand);
}

// ---- the load -----------------------------------------------------------------

// The derived M of eq. (6) with the CoG at c: M = A+^T M_b A+ + Iw I,
// M_b = [m 0 -m cy; 0 m m cx; -m cy m cx Iz + m |c|^2] — written out here
// from the closed form, not taken from the chassis.
Eigen::Matrix4d derived_mass(const kinematics::Kinematics& k, const Payload& body, double iw) {
  const double m = body.mass_kg, cx = body.cog_m.x(), cy = body.cog_m.y();
  Eigen::Matrix3d mb;
  mb << m, 0.0, -m * cy, 0.0, m, m * cx, -m * cy, m * cx, body.yaw_inertia_kgm2 + m * (cx * cx + cy * cy);
  const auto& a = k.forward_kinematics_matrix();
  return a.transpose() * mb * a + iw * Eigen::Matrix4d::Identity();
}

TEST(PayloadStep, ChangesTheAccelerationAsTheDerivedMassMatrixSays) {
  // Rigid rollers, from rest, a fixed set of torques: dw/dt = M^-1 T (the
  // velocity product is zero at rest). Before: the empty chassis. Then a
  // 600 kg pallet (1.2 x 1.0 m: Iz = m (a^2 + b^2) / 12 = 122 kg m^2) is put
  // on 0.4 m ahead of and 0.1 m left of the centre: M changes as the closed
  // form with the combined mass, CoG and inertia (parallel axes) says.
  const kinematics::Kinematics k(kinematics::ChassisGeometry::mecanum(2.060, 1.680, 0.225));
  ChassisParams p;
  p.contact = ContactModel::Rigid;
  Chassis c(k, {2000.0, 2020.0, 1.619}, p);
  const Eigen::Vector4d torque(120.0, -40.0, 80.0, 60.0);
  const double dt = 1e-5;  // one tiny step from rest: the velocity product stays ~0
  const Payload empty{2000.0, Eigen::Vector2d::Zero(), 2020.0};
  c.step(torque, dt);
  const Eigen::Vector4d before = c.state().wheel_speeds.radps / dt;
  EXPECT_TRUE(before.isApprox(derived_mass(k, empty, 1.619).lu().solve(torque), 1e-6));

  const Payload pallet{600.0, Eigen::Vector2d(0.4, 0.1), 600.0 * (1.2 * 1.2 + 1.0 * 1.0) / 12.0};
  const Payload loaded = combined(empty, pallet);
  // The parallel-axis rule by hand: c = 600 (0.4, 0.1) / 2600,
  // Iz = 2020 + 2000 |c|^2 + 122 + 600 |(0.4, 0.1) - c|^2.
  const Eigen::Vector2d cog = 600.0 * Eigen::Vector2d(0.4, 0.1) / 2600.0;
  EXPECT_NEAR(loaded.mass_kg, 2600.0, 1e-12);
  EXPECT_TRUE(loaded.cog_m.isApprox(cog, 1e-12));
  EXPECT_NEAR(loaded.yaw_inertia_kgm2,
              2020.0 + 2000.0 * cog.squaredNorm() + 122.0 + 600.0 * (Eigen::Vector2d(0.4, 0.1) - cog).squaredNorm(), 1e-9);
  c.reset(ChassisState{});
  c.set_mass_properties(loaded);
  c.step(torque, dt);
  const Eigen::Vector4d after = c.state().wheel_speeds.radps / dt;
  EXPECT_TRUE(after.isApprox(derived_mass(k, loaded, 1.619).lu().solve(torque), 1e-6));
  // Straight ahead, equal torques, centred load: the scalar closed form
  // (sum T / R) = (m + m_p + 4 Iw / R^2) a.
  Chassis d(k, {2000.0, 2020.0, 1.619}, p);
  d.set_mass_properties(combined(empty, {500.0, Eigen::Vector2d::Zero(), 100.0}));
  d.step(Eigen::Vector4d::Constant(100.0), dt);
  const double a = 4.0 * 100.0 / 0.225 / (2500.0 + 4.0 * 1.619 / (0.225 * 0.225));
  EXPECT_NEAR(d.state().twist.vx_mps / dt, a, 1e-6 * a);
}

TEST(PayloadStep, HappensAtItsTimeInThePlant) {
  auto p = shipped_centred();
  p.disturbances.payload = {200.0, Eigen::Vector2d(-0.3, 0.0), 50.0};
  p.disturbances.payload_step = {true, 1.5, {500.0, Eigen::Vector2d(0.2, 0.0), 80.0}};
  Plant plant(p);
  EXPECT_NEAR(plant.chassis().mass_properties().mass_kg, 2200.0, 1e-9);
  drive_twist(plant, {0.5, 0.0, 0.0}, 1.4);
  EXPECT_NEAR(plant.chassis().mass_properties().mass_kg, 2200.0, 1e-9);
  drive_twist(plant, {0.5, 0.0, 0.0}, 0.2);
  EXPECT_NEAR(plant.chassis().mass_properties().mass_kg, 2700.0, 1e-9);
  EXPECT_NEAR(plant.chassis().mass_properties().cog_m.x(), (200.0 * -0.3 + 500.0 * 0.2) / 2700.0, 1e-12);
  // The static loads carry the new weight.
  EXPECT_NEAR(plant.chassis().static_load_n().sum(), 2700.0 * kG, 1e-6);
}

TEST(PayloadStep, RefusesALoadOutsideTheWheels) {
  ChassisParams p;
  p.contact = ContactModel::Rigid;
  Chassis c(kinematics::Kinematics(kinematics::ChassisGeometry::mecanum(2.060, 1.680, 0.225)), {2000.0, 2020.0, 1.619}, p);
  EXPECT_THROW(c.set_mass_properties(combined(c.mass_properties(), {3000.0, Eigen::Vector2d(2.5, 0.0), 0.0})),
               std::invalid_argument);
  EXPECT_DOUBLE_EQ(c.mass_properties().mass_kg, 2000.0);  // unchanged
}

// ---- the sensors ----------------------------------------------------------------

TEST(EncoderFault, StuckReadsNoMotionDropoutReadsNothingNoiseReadsScatter) {
  auto p = shipped_centred();
  p.disturbances.encoders[0] = {EncoderFaultKind::Stuck, 2.0, 3.0, 0.0};
  p.disturbances.encoders[1] = {EncoderFaultKind::Dropout, 2.0, 3.0, 0.0};
  p.disturbances.encoders[2] = {EncoderFaultKind::Noise, 2.0, 3.0, 0.5};
  Plant plant(p);
  std::vector<EncoderReading> r[4];
  const auto steps = std::lround(4.0 / p.step_s);
  for (long k = 0; k < steps; ++k) {
    if (k % 10 == 0) {
      command_twist(plant, {0.5, 0.0, 0.0});
      for (int i = 0; i < 4; ++i) r[i].push_back(plant.read_encoder(i));
    }
    plant.step();
  }
  const double w = 0.5 / 0.225;
  // Readings every 10 ms: index 250 is 2.5 s, in the window; 380 after it.
  EXPECT_EQ(r[0][250].speed_radps, 0.0);
  EXPECT_EQ(r[0][250].position_rad, r[0][210].position_rad);
  EXPECT_TRUE(r[0][250].fresh);
  EXPECT_NEAR(r[0][380].speed_radps, w, 0.1);
  EXPECT_FALSE(r[1][250].fresh);
  EXPECT_EQ(r[1][250].speed_radps, r[1][199].speed_radps);
  EXPECT_TRUE(r[1][380].fresh);
  EXPECT_NEAR(r[1][380].speed_radps, w, 0.1);
  double sum = 0.0, sq = 0.0;
  for (int k = 201; k < 300; ++k) {
    sum += r[2][k].speed_radps - w;
    sq += (r[2][k].speed_radps - w) * (r[2][k].speed_radps - w);
  }
  const double sd = std::sqrt(sq / 99.0 - (sum / 99.0) * (sum / 99.0));
  EXPECT_NEAR(sd, 0.5, 0.12);  // 99 samples: sd of the sd ~ 0.5 / sqrt(198) = 0.036
  EXPECT_NEAR(r[3][250].speed_radps, w, 0.1);  // untouched
}

TEST(Imu, ReadsTheYawRateWithItsBiasScaleAndNoiseDensity) {
  // Turning on the spot at 0.3 rad/s (rigid rollers: exactly), gyro at
  // 200 Hz with bias 0.5 deg/s, scale error +1 %, noise density
  // 0.01 deg/s/sqrt(Hz): mean reading (1.01) 0.3 + b; the scatter of a
  // reading sigma = density sqrt(200 Hz) = 0.141 deg/s.
  auto p = shipped_centred();
  p.chassis.contact = ContactModel::Rigid;
  p.imu.enabled = true;
  p.imu.rate_hz = 200.0;
  p.imu.gyro_bias_radps = 0.5 * kPi / 180.0;
  p.imu.gyro_scale_error = 0.01;
  p.imu.gyro_noise_density_radps_per_rthz = 0.01 * kPi / 180.0;
  Plant plant(p);
  drive_twist(plant, {0.0, 0.0, 0.3}, 6.0);
  ImuReading skip;
  plant.read_imu(skip);
  std::vector<double> g;
  for (int n = 0; n < 2000; ++n) {
    drive_twist(plant, {0.0, 0.0, 0.3}, 0.005);
    ImuReading r;
    ASSERT_TRUE(plant.read_imu(r));
    g.push_back(r.gyro_z_radps);
  }
  double mean = 0.0;
  for (double v : g) mean += v;
  mean /= static_cast<double>(g.size());
  double var = 0.0;
  for (double v : g) var += (v - mean) * (v - mean);
  const double sd = std::sqrt(var / static_cast<double>(g.size() - 1));
  const double sigma = 0.01 * kPi / 180.0 * std::sqrt(200.0);
  EXPECT_NEAR(mean, 1.01 * 0.3 + 0.5 * kPi / 180.0, 4.0 * sigma / std::sqrt(2000.0));
  EXPECT_NEAR(sd, sigma, 0.05 * sigma);
}

TEST(Imu, FallsSilentAndItsBiasRampsAsItsFaultSays) {
  auto p = shipped_centred();
  p.imu.enabled = true;
  p.imu.fault.silent_from_s = 1.0;
  p.imu.fault.silent_until_s = 1.5;
  p.imu.fault.bias_ramp_from_s = 2.0;
  p.imu.fault.bias_ramp_radps_per_s = 0.01;
  Plant plant(p);
  int silent = 0, spoke = 0;
  ImuReading last;
  for (int n = 0; n < 600; ++n) {  // 3 s at 200 Hz
    for (int k = 0; k < 5; ++k) plant.step();
    ImuReading r;
    if (plant.read_imu(r)) {
      ++spoke;
      last = r;
      EXPECT_FALSE(r.t_s >= 1.0 && r.t_s < 1.5);
    } else {
      ++silent;
    }
  }
  EXPECT_EQ(silent, 100);
  EXPECT_EQ(spoke, 500);
  EXPECT_NEAR(last.t_s, 3.0, 1e-9);
  EXPECT_NEAR(last.true_bias_radps, 0.01 * 1.0, 1e-12);
  EXPECT_NEAR(last.gyro_z_radps, 0.01, 1e-9);  // at rest, no noise: the bias alone
}

TEST(Imu, AnAccelerometerAtRestOnASlopeReadsTheGrade) {
  // Specific force = a - g: at rest the in-plane part is -g_s, pointing uphill.
  auto p = shipped_centred();
  p.imu.enabled = true;
  p.chassis.ground.slope = {std::atan(0.08), kPi};  // downhill -x
  Plant plant(p);
  drive_twist(plant, {0.0, 0.0, 0.0}, 3.0);  // the drives hold it
  ImuReading skip, r;
  plant.read_imu(skip);
  for (int k = 0; k < 5; ++k) plant.step();
  ASSERT_TRUE(plant.read_imu(r));
  EXPECT_NEAR(r.accel_x_mps2, kG * std::sin(std::atan(0.08)), 0.01);
  EXPECT_NEAR(r.accel_y_mps2, 0.0, 1e-6);
}

// ---- configuration ------------------------------------------------------------------

TEST(DisturbanceConfig, ReadsEverySectionInPhysicalUnits) {
  const auto doc = config::Node::parse(R"(
payload: {mass_kg: 400, cog_m: [0.2, -0.1], yaw_inertia_kgm2: 60}
payload_step: {at_s: 12, mass_kg: -400, cog_m: [0.2, -0.1], yaw_inertia_kgm2: -60}
wheel_radius_scale: [1.005, 0.995, 1.0, 1.002]
roller_ripple: {rollers: 12, amplitude: 0.004}
drives: {gain_scale: [1.1, 0.9, 1.0, 1.0], torque_lag_ms: 3, torque_limit_scale: [1, 1, 0.9, 1]}
torque_ripple: {amplitude: 0.02, per_rev: 12}
ground:
  slope: {grade_pct: 4, downhill_heading_deg: 90}
  patches:
    - {name: ice, x_m: [10, 14], y_m: [0.4, 1.4], friction_coefficient: 0.1}
encoders:
  - {wheel: 3, fault: stuck, from_s: 5, until_s: 6}
)",
                                       "disturbances.yaml");
  Disturbances d;
  ChassisParams c;
  c.contact = ContactModel::Slip;
  c.friction_coefficient = 0.8;
  c.slip_stiffness = 10;
  c.slip_reference_min_speed_mps = 0.1;
  c.rolling_resistance = 0.02;
  read_disturbances(doc, d, c);
  doc.check_all_used();
  EXPECT_DOUBLE_EQ(d.payload.mass_kg, 400.0);
  EXPECT_TRUE(d.payload_step.enabled);
  EXPECT_DOUBLE_EQ(d.payload_step.change.mass_kg, -400.0);
  EXPECT_DOUBLE_EQ(d.wheel_radius_scale[1], 0.995);
  EXPECT_EQ(c.roller_ripple.rollers, 12);
  EXPECT_DOUBLE_EQ(d.drives[0].gain_scale, 1.1);
  EXPECT_DOUBLE_EQ(d.drives[3].torque_lag_s, 0.003);
  EXPECT_DOUBLE_EQ(d.drives[2].torque_limit_scale, 0.9);
  EXPECT_NEAR(c.ground.slope.angle_rad, std::atan(0.04), 1e-15);
  EXPECT_NEAR(c.ground.slope.downhill_heading_rad, kPi / 2.0, 1e-15);
  ASSERT_EQ(c.ground.patches.size(), 1u);
  EXPECT_DOUBLE_EQ(c.ground.patches[0].rolling_resistance, 0.02);  // the ground's, when the patch does not say
  EXPECT_EQ(d.encoders[2].kind, EncoderFaultKind::Stuck);
  EXPECT_EQ(d.encoders[0].kind, EncoderFaultKind::None);
}

TEST(DisturbanceConfig, ErrorsNameTheFileLineAndKey) {
  const auto bad = [](const std::string& yaml) {
    const auto doc = config::Node::parse(yaml, "d.yaml");
    Disturbances d;
    ChassisParams c;
    c.contact = ContactModel::Rigid;
    try {
      read_disturbances(doc, d, c);
      doc.check_all_used();
    } catch (const config::Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(bad("payload: {mass_kg: -5}\n").find("d.yaml:1"), std::string::npos);
  EXPECT_NE(bad("wheel_radius_scale: [1, 1, 1.5, 1]\n").find("wheel_radius_scale"), std::string::npos);
  EXPECT_NE(bad("payload: {mass_kg: 5, colour: red}\n").find("colour"), std::string::npos);
  EXPECT_NE(bad("roller_ripple: {rollers: 12, amplitude: 0.01}\n").find("rigid"), std::string::npos);
  EXPECT_NE(bad("encoders:\n  - {wheel: 5, fault: stuck}\n").find("d.yaml:2"), std::string::npos);
  EXPECT_NE(bad("ground:\n  patches:\n    - {x_m: [3, 1], y_m: [0, 1], friction_coefficient: 0.1}\n").find("d.yaml:3"),
            std::string::npos);
}

TEST(DisturbanceConfig, ImuSectionInDataSheetUnits) {
  const auto doc = config::Node::parse(R"(
enabled: true
rate_hz: 400
gyro: {noise_density_dps_per_rthz: 0.008, bias_dps: 0.3, bias_random_walk_dps_per_rts: 0.0002, scale_error: 0.002}
fault: {silent_s: [20, 21], bias_ramp: {from_s: 30, dps_per_s: 0.05}}
)",
                                       "imu.yaml");
  const auto p = read_imu(doc);
  doc.check_all_used();
  EXPECT_TRUE(p.enabled);
  EXPECT_DOUBLE_EQ(p.rate_hz, 400.0);
  EXPECT_NEAR(p.gyro_noise_density_radps_per_rthz, 0.008 * kPi / 180.0, 1e-18);
  EXPECT_NEAR(p.gyro_bias_radps, 0.3 * kPi / 180.0, 1e-15);
  EXPECT_DOUBLE_EQ(p.fault.silent_from_s, 20.0);
  EXPECT_NEAR(p.fault.bias_ramp_radps_per_s, 0.05 * kPi / 180.0, 1e-15);
}

}  // namespace
}  // namespace chassis::plant
