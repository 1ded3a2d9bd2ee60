// distributor: the parameter distributor process. See README.md.
#include <atomic>
#include <chrono>

#include "chassis/config/config.hpp"
#include "chassis/core/clock.hpp"
#include "chassis/core/units.hpp"
#include "chassis/service/service.hpp"
#include "chassis/service/topics.hpp"
#include "chassis/service/vehicle.hpp"
#include "distributor.hpp"

using namespace std::chrono_literals;
namespace cs = chassis;

int main(int argc, char** argv) {
  return cs::service::run(argc, argv, "distributor", "BodySetpoint -> WheelTargets (eq. 1), WheelState -> Odometry",
                          [](cs::service::Service& s) {
    const auto& cfg = s.config();
    const auto vehicle = cs::service::load_vehicle(
        cs::config::Node::load_file(s.resolve_path(cfg.get<std::string>("vehicle"))));
    const auto limits = cs::distributor::read_limits(cfg, vehicle.max_wheel_speed_radps);
    const auto setpoint_timeout_ns =
        cs::units::ms_to_ns(cfg.get_or<double>("setpoint_timeout_ms", 250.0, cs::config::in_range(10.0, 2000.0)));
    s.finish_config();

    cs::distributor::Distributor d(cs::kinematics::Kinematics(vehicle.geometry), limits,
                                   cs::service::InputLimits::from_vehicle(vehicle));
    auto& p = s.participant();
    // Each writer is used from one reader's callback only.
    auto targets = cs::topics::writer(p, cs::topics::wheel_targets);
    auto odometry = cs::topics::writer(p, cs::topics::odometry);
    std::atomic<std::int64_t> last_setpoint_ns{0};
    std::atomic<bool> moving{false};

    auto setpoints = cs::topics::reader(p, cs::topics::body_setpoint,
                                        [&](const cs::msg::BodySetpoint& sp, const cs::dds::SampleInfo&) {
      cs::distributor::Rejection why;
      auto t = d.distribute(sp, &why);
      if (!t) {
        s.diagnose(cs::msg::DiagnosticLevel::Error, why.key, 0, "%s", why.message.c_str());
        return;
      }
      last_setpoint_ns = cs::clock::monotonic_ns();
      moving = sp.enable && (sp.vx_mps != 0 || sp.vy_mps != 0 || sp.wz_radps != 0);
      if (t->scale < 1.0) {
        s.diagnose(cs::msg::DiagnosticLevel::Info, "wheel_targets.desaturated", 0,
                   "setpoint beyond the wheel limit: all wheels scaled by %.3f", t->scale);
      }
      targets.write(*t);
    });
    auto wheel_state = cs::topics::reader(p, cs::topics::wheel_state,
                                          [&](const cs::msg::WheelState& ws, const cs::dds::SampleInfo&) {
      cs::distributor::Rejection why;
      auto o = d.odometry(ws, &why);
      if (!why.key.empty()) {
        s.diagnose(o ? cs::msg::DiagnosticLevel::Warn : cs::msg::DiagnosticLevel::Error, why.key, 0, "%s",
                   why.message.c_str());
      }
      if (o) odometry.write(*o);
    });

    s.ready();
    while (!s.wait_for_stop(50ms)) {
      // fuzzy_pid ramps the wheels down on stale targets; say why here.
      const auto last = last_setpoint_ns.load();
      if (moving && last != 0 && cs::clock::monotonic_ns() - last > setpoint_timeout_ns) {
        s.diagnose(cs::msg::DiagnosticLevel::Warn, "body_setpoint.stale", 0,
                   "no BodySetpoint for %.0f ms while moving; the controller stops the wheels",
                   cs::units::ns_to_ms(cs::clock::monotonic_ns() - last));
      }
    }
    return cs::exit_code::kOk;
  });
}
