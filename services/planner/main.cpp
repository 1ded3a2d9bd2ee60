// planner: OperatorInput + Odometry -> BodySetpoint. See README.md.
#include <chrono>
#include <mutex>
#include <thread>

#include "chassis/config/config.hpp"
#include "chassis/core/clock.hpp"
#include "chassis/core/log.hpp"
#include "chassis/service/authority.hpp"
#include "chassis/core/units.hpp"
#include "chassis/service/estop.hpp"
#include "chassis/service/service.hpp"
#include "chassis/service/topics.hpp"
#include "chassis/service/vehicle.hpp"
#include "planner.hpp"

using namespace std::chrono_literals;
namespace cs = chassis;

int main(int argc, char** argv) {
  return cs::service::run(argc, argv, "planner", "OperatorInput + Odometry -> BodySetpoint (modes, limits, paths)",
                          [](cs::service::Service& s) {
    const auto& cfg = s.config();
    auto config = cs::planner::read_config(cfg);
    std::map<std::string, cs::planner::PathSpec> paths;
    if (auto p = cfg.child("path")) {
      if (auto file = p->find<std::string>("file")) {
        paths = cs::planner::load_paths(cs::config::Node::load_file(s.resolve_path(*file)));
        // The path file is the planner's own: every key in it must mean something.
      }
    }
    // The vehicle's ranges for the door rule on OperatorInput; without a
    // vehicle file, the planner's own limits alone.
    if (auto v = cfg.find<std::string>("vehicle")) {
      config.vehicle_limits = cs::service::InputLimits::from_vehicle(
          cs::service::load_vehicle(cs::config::Node::load_file(s.resolve_path(*v))));
    }
    const auto operators = cs::service::Operators::from_environment(s.participant().secure());
    s.finish_config();
    const auto period_ns = static_cast<std::int64_t>(1e9 / config.rate_hz);
    cs::log::info("%zu paths; input timeout %.0f ms, deadman %s; %.0f Hz; operators: %s", paths.size(),
                  cs::units::ns_to_ms(config.input_timeout_ns), config.require_deadman ? "required" : "not required",
                  config.rate_hz, operators.describe().c_str());

    cs::planner::Planner planner(config, std::move(paths));
    std::mutex mutex;  // the planner, the e-stop switch and the notices
    auto& p = s.participant();
    cs::service::EStopSwitch estop(p);
    cs::service::EStopMonitor monitor(
        p,
        [](bool engaged, const std::string& why) {
          if (engaged) {
            cs::log::warn("e-stop engaged: %s", why.c_str());
          } else {
            cs::log::info("e-stop released");
          }
        },
        {}, [&](const std::string& refused) { s.diagnose(cs::msg::DiagnosticLevel::Warn, "estop.release_refused", 0, "%s", refused.c_str()); },
        operators);
    auto setpoints = cs::topics::writer(p, cs::topics::body_setpoint);

    // Under the mutex: publish what the planner has to say.
    auto drain = [&] {
      switch (planner.take_estop_request()) {
        case cs::planner::EStopRequest::Engage:
          estop.engage(planner.estop_reason());
          break;
        case cs::planner::EStopRequest::Release:
          estop.release();
          break;
        case cs::planner::EStopRequest::None:
          break;
      }
      for (const auto& n : planner.take_notices()) s.diagnose(n.level, n.key, 0, "%s", n.message.c_str());
    };

    auto inputs = cs::topics::reader(p, cs::topics::operator_input,
                                     [&](const cs::msg::OperatorInput& in, const cs::dds::SampleInfo& info) {
      std::string why;
      const bool from_operator = operators.admits(in.header, info, &why);
      std::lock_guard lock(mutex);
      planner.on_input(in, cs::clock::monotonic_ns(), from_operator, why);
      drain();  // an e-stop press is published now, not at the next cycle
    });
    auto odometry = cs::topics::reader(p, cs::topics::odometry, [&](const cs::msg::Odometry& o, const cs::dds::SampleInfo&) {
      std::lock_guard lock(mutex);
      planner.on_odometry(o, cs::clock::monotonic_ns());
      drain();
    });

    s.ready();
    // Absolute deadlines on CLOCK_MONOTONIC; dt is what really elapsed,
    // bounded so one late wake-up cannot turn into a jump.
    std::int64_t last = cs::clock::monotonic_ns();
    std::int64_t next = last + period_ns;
    while (!s.stop_requested()) {
      const auto wait = next - cs::clock::monotonic_ns();
      if (wait > 0 && s.wait_for_stop(std::chrono::milliseconds(cs::units::ns_to_ms_ceil(wait)))) break;
      while (cs::clock::monotonic_ns() < next) std::this_thread::sleep_for(100us);
      const std::int64_t now = cs::clock::monotonic_ns();
      const double dt = std::clamp(cs::clock::ns_to_s(now - last), 0.25 * cs::clock::ns_to_s(period_ns),
                                   4.0 * cs::clock::ns_to_s(period_ns));
      last = now;
      next += period_ns;
      if (next < now) next = now + period_ns;  // overrun: resume on the period, do not catch up
      cs::msg::BodySetpoint sp;
      {
        std::lock_guard lock(mutex);
        sp = planner.step(now, dt, monitor.engaged());
        drain();
      }
      setpoints.write(sp);
    }
    return cs::exit_code::kOk;
  });
}
