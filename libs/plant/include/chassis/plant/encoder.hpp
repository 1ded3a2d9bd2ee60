// What a real incremental encoder gives: whole counts of its shaft's angle,
// and a speed only as a count difference over a sampling interval. At 100 Hz
// a 256-count motor encoder behind a 30:1 gearbox resolves 0.082 rad/s at the
// wheel; that quantisation is what a speed controller fed by it must live with.
#pragma once

#include <cstdint>
#include <random>

namespace chassis::plant {

enum class EncoderLocation { Motor, Wheel };

struct EncoderParams {
  std::int64_t counts_per_rev = 0;  // edges per revolution of the shaft it sits on (4 x lines for quadrature)
  EncoderLocation location = EncoderLocation::Motor;
  double speed_noise_radps = 0.0;   // 1-sigma Gaussian noise added to the measured wheel speed; 0 = none

  void validate() const;  // throws std::invalid_argument naming the field
};

struct EncoderReading {
  std::int64_t counts = 0;
  double position_rad = 0.0;  // wheel angle, counts converted through the gearbox
  double speed_radps = 0.0;   // wheel speed from the counts since the previous reading
  bool fresh = true;          // false: no reading (a dropped-out encoder); the values are the last ones
};

// Gaussian samples from a seeded 64-bit Mersenne Twister by Box-Muller, so a
// seed gives the same sequence on every standard library (std::normal_distribution's
// algorithm is unspecified).
class NormalNoise {
 public:
  explicit NormalNoise(std::uint64_t seed) : engine_(seed) {}
  double operator()();

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

class Encoder {
 public:
  // gear_ratio: motor turns per wheel turn (used when the encoder is on the motor).
  Encoder(const EncoderParams& params, double gear_ratio, std::uint64_t seed);

  // Reads the encoder at time t_s for the true wheel angle. The speed is the
  // count difference since the previous reading over the time between them
  // (0 for the first reading, or when no time has passed).
  EncoderReading read(double wheel_angle_rad, double t_s);
  // Starts counting from this wheel angle and time without a speed reading.
  void reset(double wheel_angle_rad, double t_s);

  // Wheel angle per count.
  [[nodiscard]] double resolution_rad() const { return rad_per_count_; }

 private:
  [[nodiscard]] std::int64_t counts_at(double wheel_angle_rad) const;

  EncoderParams params_;
  double counts_per_wheel_rad_;
  double rad_per_count_;
  NormalNoise noise_;
  std::int64_t last_counts_ = 0;
  double last_t_s_ = 0.0;
  bool has_last_ = false;
};

}  // namespace chassis::plant
