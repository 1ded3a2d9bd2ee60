// can_gateway: MotorCommands -> the drives on CAN, the drives -> WheelState.
// See README.md. One I/O thread owns the bus and the gateway core; the DDS
// listener threads only hand it the newest command, the reset request and
// the e-stop state, and wake it. What the core produces goes through a
// lock-free hand-off (handoff.hpp) to a publisher thread at normal priority,
// which makes the diagnostics' text and every DDS write.
#include <atomic>
#include <chrono>
#include <thread>

#include "chassis/can/bus.hpp"
#include "chassis/core/clock.hpp"
#include "chassis/core/log.hpp"
#include "chassis/rt/thread_priority.hpp"
#include "chassis/config/config.hpp"
#include "chassis/service/authority.hpp"
#include "chassis/service/estop.hpp"
#include "chassis/service/service.hpp"
#include "chassis/service/topics.hpp"
#include "chassis/service/vehicle.hpp"
#include "gateway.hpp"
#include "handoff.hpp"
#include "io_loop.hpp"

namespace cs = chassis;

namespace {

class DdsOutputs final : public cs::can_gateway::Outputs {
 public:
  explicit DdsOutputs(cs::service::Service& s)
      : s_(s), wheel_state_(cs::topics::writer(s.participant(), cs::topics::wheel_state)), estop_(s.participant()) {}

  void wheel_state(cs::msg::WheelState& w) override { wheel_state_.write(w); }
  void diagnostic(cs::msg::DiagnosticLevel level, const std::string& key, std::uint32_t code,
                  const std::string& message) override {
    s_.diagnose(level, key, code, "%s", message.c_str());
  }
  void estop(bool engage, const std::string& reason) override {
    if (engage) {
      estop_.engage(reason);
    } else if (estop_.engaged()) {
      estop_.release();
    }
  }
  void started() override { s_.ready(); }
  void start_latch(bool latched) override {
    s_.set_holding(latched ? (s_.restarts() > 0 ? "restarted, waiting for reset" : "started, waiting for reset") : "");
  }

 private:
  cs::service::Service& s_;
  cs::dds::Writer<cs::msg::WheelState> wheel_state_;
  cs::service::EStopSwitch estop_;
};

}  // namespace

int main(int argc, char** argv) {
  return cs::service::run(argc, argv, "can_gateway", "MotorCommands -> CANopen / VCL drives -> WheelState",
                          [](cs::service::Service& s) {
    const auto config = cs::can_gateway::load_config(s.config(), [&](const std::string& p) { return s.resolve_path(p); });
    // The door rule on MotorCommands (libs/service validate.hpp), with the
    // vehicle file's ranges when the configuration names one; the gateway's
    // own checks of mode and throttle follow either way.
    cs::service::InputLimits limits;
    if (!config.vehicle_file.empty()) {
      limits = cs::service::InputLimits::from_vehicle(
          cs::service::load_vehicle(cs::config::Node::load_file(config.vehicle_file)));
    }
    cs::service::ResetButton reset_button(cs::service::Operators::from_environment(s.participant().secure()));
    s.finish_config();
    cs::log::info("%s", cs::can_gateway::bus_load(config).describe(4).c_str());

    std::unique_ptr<cs::can::Bus> bus;
    try {
      bus = cs::can::open_bus(config.bus);
    } catch (const cs::can::BusError& e) {
      cs::log::error("%s", e.what());
      return cs::exit_code::kUnavailable;
    }

    DdsOutputs outputs(s);
    cs::can_gateway::Handoff handoff;
    cs::can_gateway::Gateway gateway(config, *bus, handoff);
    cs::can_gateway::Narrator narrator(config, gateway.links(), bus->name());
    cs::can_gateway::IoLoop loop(gateway, *bus);

    auto& p = s.participant();
    auto command_reader = cs::topics::checked_reader(
        p, cs::topics::motor_commands, limits,
        [&](const cs::msg::MotorCommands& c, const cs::dds::SampleInfo&) { loop.post_command(c, cs::clock::monotonic_ns()); },
        [&](const cs::service::Refusal& why) {
          s.diagnose(cs::msg::DiagnosticLevel::Error, why.key, 0, "%s", why.message.c_str());
        });
    // OperatorInput.reset: a rising edge from an operator console is the
    // explicit reset (per writer, so a held button is one reset); anyone
    // else's is refused (docs/safety.md).
    auto operator_reader = cs::topics::reader(p, cs::topics::operator_input,
                                              [&](const cs::msg::OperatorInput& o, const cs::dds::SampleInfo& info) {
      std::string why;
      switch (reset_button.on_input(o, info, &why)) {
        case cs::service::ResetButton::Edge::Reset: loop.post_reset(); break;
        case cs::service::ResetButton::Edge::Refused:
          s.diagnose(cs::msg::DiagnosticLevel::Warn, "reset.refused", 0, "reset refused: %s", why.c_str());
          break;
        case cs::service::ResetButton::Edge::None: break;
      }
    });
    cs::service::EStopMonitor others(
        p, [&](bool engaged, const std::string& why) { loop.post_external_stop(engaged, why); }, s.name());

    std::atomic<bool> stop{false};
    cs::can_gateway::Publisher publisher(handoff, narrator, outputs);  // before the I/O thread's priority
    std::thread watcher([&] {
      while (!s.wait_for_stop(std::chrono::milliseconds(100))) {
      }
      stop = true;
      bus->wake();
    });
    // This thread is the I/O thread. The DDS threads, the publisher and the
    // watcher were created before this and keep their normal priority.
    if (std::string why; !cs::rt::set_thread_fifo(config.priority, &why)) cs::log::warn("I/O thread: %s", why.c_str());
    gateway.start(cs::clock::monotonic_ns());
    loop.run(stop);
    watcher.join();
    return cs::exit_code::kOk;
  });
}
