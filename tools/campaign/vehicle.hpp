// A randomised vehicle: drawn from the ranges of deploy/campaign/vehicles.yaml
// by a seed, written as the YAML a simulator configuration takes (its
// `disturbances:` and `imu:` sections), and applied to a lockstep Setup
// through the very readers the sim service uses. The campaign runs it, the
// replay hands the same text to the whole stack: the same vehicle both ways.
#pragma once

#include <cstdint>
#include <string>

#include "chassis/config/config.hpp"
#include "chassis/plant/plant.hpp"
#include "sim_loop.hpp"

namespace chassis::campaign {

// The YAML of one vehicle: a mapping with `disturbances` and `imu`. The same
// ranges and seed give the same text on every machine (a 64-bit Mersenne
// Twister and our own uniform mapping: no implementation-defined distribution).
std::string draw_vehicle(const config::Node& ranges, std::uint64_t seed);

// Applies YAML sections to a plant's parameters through plant::read_disturbances
// and read_imu, as sim::read_settings does: a vehicle's text (disturbances and
// imu), then a scenario's own disturbances (a payload step, an icy patch) on top.
// `timing` gets the IMU's step multiple. Errors name `name` and the line.
void apply_vehicle(const std::string& vehicle_yaml, const std::string& name, plant::PlantParams& plant,
                   sim::LoopTiming& timing);
void apply_disturbances(const config::Node& section, plant::PlantParams& plant);

}  // namespace chassis::campaign
