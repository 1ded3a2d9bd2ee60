// sim's configuration file (README.md, "Parameters") into the plant's
// parameters and the loop's timing, through the one configuration loader.
// Shared by the service and by chassis-lockstep.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

#include "chassis/config/config.hpp"
#include "chassis/plant/plant.hpp"
#include "chassis/service/validate.hpp"
#include "sim_loop.hpp"

namespace chassis::sim {

struct Settings {
  plant::PlantParams plant;
  LoopTiming timing;
  double vehicle_max_wheel_speed_radps = 0.0;
  service::InputLimits limits;  // the vehicle's ranges for the door rule on MotorCommands
  std::string vehicle_name;
};

// Turns a path written in the file into one to open (relative to the file).
using Resolve = std::function<std::filesystem::path(const std::string&)>;

// Everything but `dds`, which is the service frame's.
Settings read_settings(const config::Node& cfg, const Resolve& resolve);

}  // namespace chassis::sim
