// What makes the simulated vehicle not the nominal one: the load it carries,
// the spread between its wheels and drives, the ground under it, its sensors'
// faults. Every field's default is "none": a PlantParams with default
// Disturbances (and ChassisParams' default ground) is the nominal vehicle of
// the paper's §3, bit for bit.
//
// Units are physical (kg, m, s, rad), as the YAML keys spell them
// (config.hpp, read_disturbances); the ranges a campaign draws from, and
// where each comes from, are in deploy/campaign/vehicles.yaml;
// libs/plant/README.md ("Disturbances") describes each model and its check.
#pragma once

#include <Eigen/Core>
#include <array>
#include <limits>
#include <string>
#include <vector>

namespace chassis::plant {

// A carried load, rigidly attached to the chassis: its mass, where its centre
// sits (body frame, from the wheels' centre) and its yaw inertia about that
// centre. It adds to the chassis' own mass properties (Chassis::set_mass).
struct Payload {
  double mass_kg = 0.0;
  Eigen::Vector2d cog_m = Eigen::Vector2d::Zero();
  double yaw_inertia_kgm2 = 0.0;
};
// Two rigid bodies as one: masses add, the centre is the mass-weighted mean,
// and each yaw inertia moves to the common centre by the parallel-axis rule,
// Iz = Σ (Iz_k + m_k |c_k − c|²). A negative mass takes a body away again.
// Throws std::invalid_argument if the sum has no positive mass or inertia.
Payload combined(const Payload& a, const Payload& b);

// A load put on (mass > 0) or taken off (mass < 0, at the same place) at
// at_s of simulated time, at once: a pallet dropped by a forklift.
struct PayloadStep {
  bool enabled = false;
  double at_s = 0.0;
  Payload change;
};

// Mecanum roller passing: the rolling radius of a wheel dips each time the
// contact passes from one roller to the next, so it ripples at rollers ×
// wheel angle: R_i(θ) = R_i (1 + amplitude · cos(rollers · θ + phase_i)).
// At a wheel speed ω it vibrates at rollers · ω / 2π Hz. Slip model only (the
// rigid model's kinematics are fixed at construction).
struct RollerRipple {
  int rollers = 0;         // per wheel; 0 = no ripple
  double amplitude = 0.0;  // fraction of R
  std::array<double, 4> phase_rad{};
};

// One drive's deviation from the drive file: a spread between nominally
// equal Curtis controllers and motors.
struct DriveVariation {
  double gain_scale = 1.0;          // speed-loop Kp and Ki × this
  double torque_lag_s = 0.0;        // first-order lag of the torque behind the speed loop's request
  double torque_limit_scale = 1.0;  // the torque limit (all of T_max, P_max/ω, current) × this
};

// Torque ripple of the motor: the delivered torque × (1 + amplitude ·
// sin(per_rev · θ_motor + phase_i)), at per_rev × motor speed / 2π Hz.
struct TorqueRipple {
  double amplitude = 0.0;  // fraction of the torque
  int per_rev = 0;         // ripple periods per motor revolution
  std::array<double, 4> phase_rad{};
};

// A rectangle of other ground, world frame (the frame the vehicle starts in:
// x ahead, y left of its start pose): a wet or icy patch, a strip of gravel.
// A wheel whose contact point lies inside takes the patch's friction and
// rolling resistance; where patches overlap, the last one listed wins.
struct GroundPatch {
  std::string name;
  double x_min_m = 0.0, x_max_m = 0.0;
  double y_min_m = 0.0, y_max_m = 0.0;
  double friction_coefficient = 0.0;  // μ on the patch
  double rolling_resistance = 0.0;    // c_rr on the patch
};

// A uniform plane at grade angle θ, falling towards the world heading ψ: the
// weight's component m g sin θ pulls the CoG downhill, m g cos θ presses on
// the wheels.
struct Slope {
  double angle_rad = 0.0;
  double downhill_heading_rad = 0.0;
};

struct Ground {
  Slope slope;
  std::vector<GroundPatch> patches;
};

// An encoder that goes wrong during [from_s, until_s).
enum class EncoderFaultKind {
  None,
  Noise,    // extra Gaussian noise on its speed, speed_noise_radps (1 σ)
  Stuck,    // the counts freeze: speed 0, position held; the drive does not notice
  Dropout,  // no readings: the front end holds the last one and flags it stale
};
struct EncoderFault {
  EncoderFaultKind kind = EncoderFaultKind::None;
  double from_s = 0.0;
  double until_s = std::numeric_limits<double>::infinity();
  double speed_noise_radps = 0.0;
};

struct Disturbances {
  Payload payload;
  PayloadStep payload_step;
  std::array<double, 4> wheel_radius_scale{1.0, 1.0, 1.0, 1.0};  // true rolling radius / the vehicle file's
  std::array<DriveVariation, 4> drives{};
  TorqueRipple torque_ripple;
  std::array<EncoderFault, 4> encoders{};
  // The ground (Ground) and the roller ripple (RollerRipple) are the
  // chassis' own: ChassisParams::ground, ChassisParams::roller_ripple.

  // Throws std::invalid_argument naming the field.
  void validate() const;
};

}  // namespace chassis::plant
