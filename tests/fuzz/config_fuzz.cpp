// Fuzz target: YAML configuration. The input is parsed by chassis::config
// and handed, as it is, to every reader of the stack's configuration: the
// services' (planner and its paths, teleop's scenario, game controller and
// keyboard, fuzzy_pid, the distributor, the CAN gateway, the simulator and
// its CAN side, the logger's record and replay sections, the ROS 2 adapter),
// the vehicle file, the plant's drive and chassis, a control channel and a
// fuzzy engine in YAML (compiled and evaluated). Each must accept it or refuse it with a
// config::Error; any other exception, a crash, a hang or a sanitizer report is
// a finding. Files a reader names (a vehicle, a channel) resolve against
// deploy/config, as the shipped configuration's do.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "can_frontend.hpp"
#include "chassis/config/config.hpp"
#include "chassis/control/config.hpp"
#include "chassis/fuzzy/engine.hpp"
#include "chassis/fuzzy/io.hpp"
#include "chassis/plant/config.hpp"
#include "chassis/service/vehicle.hpp"
#include "adapter.hpp"
#include "options.hpp"
#include "controller_config.hpp"
#include "distributor.hpp"
#include "gamepad.hpp"
#include "gateway.hpp"
#include "keyboard.hpp"
#include "path.hpp"
#include "planner.hpp"
#include "scenario.hpp"
#include "sim_config.hpp"

namespace {

using namespace chassis;
namespace fs = std::filesystem;

const fs::path kConfigDir = fs::path(CHASSIS_SOURCE_DIR) / "deploy" / "config";

fs::path resolve(const std::string& p) {
  const fs::path path(p);
  return path.is_absolute() ? path : kConfigDir / path;
}

// A reader's refusal is a config::Error; everything else propagates.
void attempt(const std::function<void()>& read) {
  try {
    read();
  } catch (const config::Error&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::optional<config::Node> parsed;
  try {
    parsed = config::Node::parse(text, (kConfigDir / "fuzz.yaml").string());
  } catch (const config::Error&) {
    return 0;
  }
  const config::Node& root = *parsed;
  attempt([&] { (void)planner::read_config(root); });
  attempt([&] { (void)planner::load_paths(root); });
  attempt([&] { (void)teleop::Scenario::load(root, root.child("overrides")); });
  attempt([&] { (void)teleop::read_mapping(root); });
  attempt([&] { (void)teleop::read_keyboard_config(root); });
  attempt([&] { (void)fuzzy_pid::read_controller_config(root, resolve, 14.0); });
  attempt([&] { (void)distributor::read_limits(root, 14.0); });
  attempt([&] { (void)can_gateway::load_config(root, resolve); });
  attempt([&] {
    const auto s = sim::read_settings(root, resolve);
    if (auto can = root.child("can")) (void)sim::read_can_settings(*can, resolve, s.plant);
  });
  attempt([&] { (void)logger::read_record_options(root, resolve); });
  attempt([&] { (void)logger::read_replay_options(root, resolve); });
  attempt([&] { (void)ros_adapter::read_config(root); });
  attempt([&] { (void)service::load_vehicle(root); });
  attempt([&] { (void)plant::read_drive(root); });
  attempt([&] { (void)plant::read_chassis(root); });
  attempt([&] { (void)plant::read_encoder(root); });
  attempt([&] { (void)control::read_channel_config(root); });
  attempt([&] {
    const auto spec = fuzzy::read_yaml(root);
    try {
      fuzzy::Engine engine(spec);  // refuses an inconsistent engine with std::invalid_argument
      std::vector<double> in(engine.input_count(), 0.5), out(engine.output_count());
      (void)engine.evaluate(in, out);
    } catch (const std::invalid_argument&) {
    }
  });
  return 0;
}
