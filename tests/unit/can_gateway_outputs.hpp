// What the can_gateway tests share: an Outputs that keeps everything the
// gateway reports, and the gateway configuration of a file in the tree.
#pragma once

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "chassis/config/config.hpp"
#include "chassis/testing/process.hpp"
#include "config.hpp"
#include "gateway.hpp"

namespace chassis::can_gateway::testing_support {

struct Recorder final : Outputs {
  std::vector<msg::WheelState> states;
  std::vector<std::int64_t> state_ns;  // `now` when each arrived
  std::vector<std::pair<std::string, std::string>> diags;  // key, message
  std::vector<std::pair<bool, std::string>> estops;
  bool started_called = false;
  std::int64_t now = 0;
  bool estop_engaged = false;

  void wheel_state(msg::WheelState& s) override {
    states.push_back(s);
    state_ns.push_back(now);
  }
  void diagnostic(msg::DiagnosticLevel, const std::string& key, std::uint32_t, const std::string& m) override {
    diags.emplace_back(key, m);
  }
  void estop(bool engage, const std::string& reason) override {
    estops.emplace_back(engage, reason);
    estop_engaged = engage;
  }
  void started() override { started_called = true; }
  [[nodiscard]] bool has(const std::string& key) const {
    return std::any_of(diags.begin(), diags.end(), [&](const auto& d) { return d.first == key; });
  }
  // The newest message under `key`, "" when there is none.
  [[nodiscard]] std::string message(const std::string& key) const {
    for (auto it = diags.rbegin(); it != diags.rend(); ++it) {
      if (it->first == key) return it->second;
    }
    return "";
  }
};

// `file` relative to the source tree; its drive profiles relative to it.
inline GatewayConfig config_for(const std::string& file) {
  const auto path = chassis::testing::source_path(file);
  return load_config(config::Node::load_file(path),
                     [&](const std::string& p) { return std::filesystem::path(path).parent_path() / p; });
}

}  // namespace chassis::can_gateway::testing_support
