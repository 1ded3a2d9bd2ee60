// The simulated vehicle: four drives (drive.hpp), the chassis on the ground
// (chassis.hpp), four wheel encoders (encoder.hpp) and the command transport
// delay, advanced together in fixed steps of simulated time.
//
// This is the seam between the physics and whatever stands in front of it.
// A front end hands each drive its commands (command()), wires the e-stop
// (set_emergency_stop()), calls step() at the plant rate, and reads back what
// a drive would report (drive(i).status(), read_encoder(i)). The DDS
// simulator (services/sim) maps MotorCommands and WheelState onto these; a
// CANopen front end would map RPDOs and TPDOs onto the same calls.
//
// Deterministic: the same parameters, seed and call sequence give the same
// numbers. Nothing allocates after construction.
#pragma once

#include <array>
#include <cstdint>

#include "chassis/kinematics/dynamics.hpp"
#include "chassis/kinematics/geometry.hpp"
#include "chassis/kinematics/kinematics.hpp"
#include "chassis/plant/chassis.hpp"
#include "chassis/plant/delay_line.hpp"
#include "chassis/plant/disturbance.hpp"
#include "chassis/plant/drive.hpp"
#include "chassis/plant/encoder.hpp"
#include "chassis/plant/imu.hpp"

namespace chassis::plant {

struct PlantParams {
  kinematics::ChassisGeometry geometry;
  kinematics::ChassisInertia inertia;
  ChassisParams chassis;
  DriveParams drive;  // the same drive on every wheel
  EncoderParams encoder;
  double step_s = 0.001;          // integration step (and the drives' control period)
  double command_delay_s = 0.0;   // command transport delay, rounded to whole steps
  std::uint64_t seed = 1;         // encoder, encoder-fault and IMU noise
  // What makes this vehicle not the nominal one (disturbance.hpp); the
  // default is none. The geometry, inertia and drive above stay the
  // nominal values (what the controller's side also reads); the plant
  // applies the deviations to its own copies.
  Disturbances disturbances;
  ImuParams imu;                  // a gyro on the chassis; off by default

  void validate() const;  // throws std::invalid_argument naming the field
};

class Plant {
 public:
  explicit Plant(const PlantParams& params);

  // A command for drive `wheel` (0..3) leaves the front end now; it reaches
  // the drive after the transport delay. False if the drive would refuse it
  // (non-finite values); nothing is queued then.
  bool command(int wheel, const DriveCommand& command);
  // The hardwired e-stop chain: every drive quick-stops, without delay.
  void set_emergency_stop(bool engaged);

  // One step of params().step_s.
  void step();
  [[nodiscard]] double time_s() const { return static_cast<double>(steps_) * params_.step_s; }
  [[nodiscard]] std::uint64_t steps() const { return steps_; }

  // What a drive reports about itself.
  [[nodiscard]] const Drive& drive(int wheel) const { return drives_[static_cast<std::size_t>(wheel)]; }
  // Reads wheel `wheel`'s encoder now: counts, and a speed from the count
  // difference since this encoder's previous reading.
  // With an encoder fault (disturbance.hpp) the reading is what the faulty
  // encoder gives; during a dropout nothing is read and `fresh` is false.
  EncoderReading read_encoder(int wheel);
  // A gyro/accelerometer reading now, from what accumulated since the
  // previous one; false while the IMU is off or silent (its fault).
  bool read_imu(ImuReading& out);

  // Ground truth, for evaluation only.
  [[nodiscard]] const Chassis& chassis() const { return chassis_; }
  [[nodiscard]] const ChassisState& truth() const { return chassis_.state(); }
  // Starts from another state (tests, scenario set-up); encoders restart
  // counting from the new wheel angles.
  void reset(const ChassisState& state);

  [[nodiscard]] const PlantParams& params() const { return params_; }
  [[nodiscard]] const kinematics::Kinematics& kinematics() const { return chassis_.kinematics(); }

 private:
  PlantParams params_;
  Chassis chassis_;
  std::array<Drive, kinematics::kWheelCount> drives_;
  std::array<Encoder, kinematics::kWheelCount> encoders_;
  std::array<DelayLine<DriveCommand>, kinematics::kWheelCount> delays_;
  Imu imu_;
  std::array<NormalNoise, kinematics::kWheelCount> fault_noise_;
  std::array<EncoderReading, kinematics::kWheelCount> last_reading_{};
  std::array<double, kinematics::kWheelCount> stuck_angle_{};
  std::array<bool, kinematics::kWheelCount> stuck_{};
  bool payload_stepped_ = false;
  std::uint64_t steps_ = 0;
};

}  // namespace chassis::plant
