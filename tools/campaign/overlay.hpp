// Configuration files written from shipped ones with a few keys changed: the
// replay of one campaign run through the whole stack (its vehicle's sim.yaml,
// its controller's fuzzy_pid.yaml) and the tuner's results (a channel file
// with the tuned gains and scaling). Through yaml-cpp: the base file is read
// as a tree, its paths re-pointed so that they resolve from where the new
// file is written, the keys set, the tree written out under a header that
// says what made it.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

namespace chassis::campaign {

struct ChannelValues {
  double kp, ki, kd;                              // base gains
  std::optional<double> ke, kec, kup, kui, kud;   // fuzzy scaling (fuzzy channels)
};

// `base`: a channel file (deploy/control/wheel_speed_pid.yaml). Writes `out`
// with gains and scale replaced; fuzzy.rule_base re-pointed.
void write_channel(const std::filesystem::path& base, const std::filesystem::path& out, const ChannelValues& v,
                   const std::string& header);

// `base`: a fuzzy_pid file. Writes `out` re-pointed; `wheel` replaces its
// wheel channel file when given; `imu_channel` (when given) turns the
// outer loop into the gyro yaw-rate loop (channels [wz], yaw_rate: imu).
void write_fuzzy_pid(const std::filesystem::path& base, const std::filesystem::path& out,
                     const std::optional<std::filesystem::path>& wheel,
                     const std::optional<std::filesystem::path>& imu_channel, double imu_timeout_ms,
                     const std::string& header);

// `base`: a sim file (deploy/sim/sim.yaml). Writes `out` re-pointed, with
// plant.seed, the vehicle's disturbances and imu, and the scenario's
// disturbances (a file, applied after the vehicle's).
void write_sim(const std::filesystem::path& base, const std::filesystem::path& out, const std::string& vehicle_yaml,
               const std::optional<std::filesystem::path>& scenario_disturbances, std::uint64_t seed,
               const std::string& header);

}  // namespace chassis::campaign
