// fuzzy_pid: the real-time control process. See README.md.
//
// Three kinds of thread, and what may cross between them:
//   DDS listener threads  --TripleBuffer-->  the RT loop (SCHED_FIFO)
//   the RT loop           --TripleBuffer + semaphore-->  the publisher thread
//   the RT loop           --SpscRing of condition changes-->  the publisher thread
// The RT loop never allocates, locks, blocks, logs or calls DDS.
#include <semaphore.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <optional>
#include <thread>

#include "chassis/config/config.hpp"
#include "chassis/core/clock.hpp"
#include "chassis/core/log.hpp"
#include "chassis/core/units.hpp"
#include "chassis/rt/periodic_loop.hpp"
#include "chassis/rt/spsc_ring.hpp"
#include "chassis/rt/triple_buffer.hpp"
#include "chassis/service/authority.hpp"
#include "chassis/service/estop.hpp"
#include "chassis/service/service.hpp"
#include "chassis/service/topics.hpp"
#include "chassis/service/vehicle.hpp"
#include "controller.hpp"
#include "controller_config.hpp"
#include "link_latch.hpp"

using namespace std::chrono_literals;
namespace cs = chassis;
using cs::fuzzy_pid::Condition;

namespace {

struct LoopConfig {
  double rate_hz;
  int priority;
  std::vector<int> cpus;
};

// A deployment's priority (the launcher sets CHASSIS_RT_PRIORITY) wins over
// the configuration file's.
int rt_priority(int configured) {
  if (const char* v = std::getenv("CHASSIS_RT_PRIORITY"); v != nullptr && *v != '\0') {
    char* end = nullptr;
    const long p = std::strtol(v, &end, 10);
    if (*end != '\0' || p < 0 || p > 99) {
      throw std::invalid_argument(std::string("CHASSIS_RT_PRIORITY: expected 0..99, got '") + v + "'");
    }
    return static_cast<int>(p);
  }
  return configured;
}

void describe(cs::service::Service& s, std::uint32_t before, std::uint32_t now) {
  using L = cs::msg::DiagnosticLevel;
  auto changed = [&](std::uint32_t bit) { return ((before ^ now) & bit) != 0; };
  auto on = [&](std::uint32_t bit) { return (now & bit) != 0; };
  if (changed(Condition::kEStop)) {
    if (on(Condition::kEStop)) {
      s.diagnose(L::Error, "estop", 0, "e-stop engaged: zero command and quick stop until released");
    } else {
      s.diagnose(L::Info, "estop", 0, "e-stop released");
    }
  }
  if (changed(Condition::kStateStale)) {
    if (on(Condition::kStateStale)) {
      s.diagnose(L::Error, "wheel_state.stale", 0, "no fresh WheelState: wheel speeds unknown, zero command");
    } else {
      s.diagnose(L::Info, "wheel_state.stale", 0, "WheelState fresh again");
    }
  }
  if (changed(Condition::kTargetsStale)) {
    if (on(Condition::kTargetsStale)) {
      s.diagnose(L::Warn, "wheel_targets.stale", 0, "no fresh WheelTargets: ramping the wheels to zero");
    } else {
      s.diagnose(L::Info, "wheel_targets.stale", 0, "WheelTargets fresh again");
    }
  }
  if (changed(Condition::kImuSilent)) {
    if (on(Condition::kImuSilent)) {
      s.diagnose(L::Warn, "imu.silent", 0, "no usable ImuState: the yaw-rate loop measures the odometry instead");
    } else {
      // A key of its own: Service::diagnose sends a key at most once a
      // second, and a silence shorter than that must still be seen to end.
      s.diagnose(L::Info, "imu.silent.cleared", 0, "ImuState fresh again: the yaw-rate loop measures the gyro");
    }
  }
  if (changed(Condition::kImuBias)) {
    if (on(Condition::kImuBias)) {
      s.diagnose(L::Error, "imu.bias", 0,
                 "the gyro's bias estimate is beyond its bound: the yaw-rate loop measures the odometry instead");
    } else {
      s.diagnose(L::Info, "imu.bias.cleared", 0, "the gyro's bias estimate is back within its bound");
    }
  }
  if (changed(Condition::kSaturated) && on(Condition::kSaturated)) {
    s.diagnose(L::Warn, "motor_commands.saturated", 0, "a wheel command reached the speed limit");
  }
  if (changed(Condition::kNotFollowing)) {
    if (on(Condition::kNotFollowing)) {
      s.diagnose(L::Warn, "wheels.not_following", 0,
                 "the wheels do not follow their commands (a drive disabled, faulted or commanded by someone "
                 "else?): integration held, the command follows the wheels until they respond");
    } else {
      s.diagnose(L::Info, "wheels.not_following", 0, "the wheels follow again: back to the targets, bumpless");
    }
  }
}

// The latch's conditions (link_latch.hpp) as diagnostics, as this process's
// status (what it holds) and as its e-stop, engaged once the ramp has
// stopped the wheels: engaged at once it would turn the controlled stop into
// every drive's quick stop.
void describe_latch(cs::service::Service& s, cs::service::EStopSwitch& estop, std::uint32_t before, std::uint32_t now) {
  using L = cs::msg::DiagnosticLevel;
  using namespace cs::fuzzy_pid;
  const std::uint32_t latch_bits = kTargetsLost | kStartLatched | kStateLost;
  const std::string started = s.restarts() > 0 ? "restarted" : "started";
  std::string holding;
  if ((now & kStartLatched) != 0) holding = started + ", waiting for reset";
  if ((now & kTargetsLost) != 0) holding = "wheel targets lost, waiting for reset";
  if ((now & kStateLost) != 0) holding = "wheel state lost, waiting for reset";
  s.set_holding(holding);
  if (((before ^ now) & latch_bits) != 0) {
    if ((now & kStartLatched) != 0) {
      s.diagnose(L::Warn, "latch.start", 0, "%s: zero command until an operator reset, whatever targets wait",
                 started.c_str());
    } else if ((now & kTargetsLost) != 0) {
      s.diagnose(L::Error, "wheel_targets.lost", 0,
                 "wheel targets lost while the drives were enabled: stopping, latched until an operator reset");
    } else if ((now & kStateLost) != 0) {
      s.diagnose(L::Error, "wheel_state.lost", 0,
                 "wheel state lost while the drives were enabled (vehicle interface gone?): stopped, latched until "
                 "an operator reset");
    } else if ((before & latch_bits) != 0) {
      s.diagnose(L::Info, "latch.released", 0, "operator reset: the latched stop is released");
    }
  }
  if (((before ^ now) & kLatchedAtRest) != 0) {
    if ((now & kLatchedAtRest) != 0) {
      const char* why = (now & kStartLatched) != 0 ? "fuzzy_pid %s: waiting for an operator reset"
                        : (now & kStateLost) != 0 ? "wheel state lost while enabled (vehicle interface or the link to it); press reset"
                                                  : "wheel targets lost while enabled (planner, distributor or the link to them); press reset";
      char reason[128];
      std::snprintf(reason, sizeof reason, why, started.c_str());
      estop.engage(reason);
    } else if (estop.engaged()) {
      estop.release();
    }
  }
}

cs::msg::LoopStats loop_stats(const cs::rt::LoopSnapshot& snap, double period_s) {
  cs::msg::LoopStats m{};
  m.loop_name = "fuzzy_pid";
  m.realtime = snap.realtime;
  m.priority = snap.priority;
  m.period_s = period_s;
  m.cycles = snap.cycles;
  m.overruns = snap.overruns;
  auto us = [](double ns) { return ns * 1e-3; };
  m.latency_min_us = us(static_cast<double>(snap.wake_latency.min_ns));
  m.latency_mean_us = us(snap.wake_latency.mean_ns());
  m.latency_p50_us = us(static_cast<double>(snap.wake_latency.p50_ns()));
  m.latency_p99_us = us(static_cast<double>(snap.wake_latency.p99_ns()));
  m.latency_max_us = us(static_cast<double>(snap.wake_latency.max_ns));
  m.compute_p50_us = us(static_cast<double>(snap.compute.p50_ns()));
  m.compute_p99_us = us(static_cast<double>(snap.compute.p99_ns()));
  m.compute_max_us = us(static_cast<double>(snap.compute.max_ns));
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  return cs::service::run(argc, argv, "fuzzy_pid", "fuzzy self-tuning PID, WheelTargets + WheelState -> MotorCommands",
                          [](cs::service::Service& s) {
    const auto& cfg = s.config();
    const auto vehicle =
        cs::service::load_vehicle(cs::config::Node::load_file(s.resolve_path(cfg.get<std::string>("vehicle"))));

    auto cc = cs::fuzzy_pid::read_controller_config(
        cfg, [&](const std::string& f) { return s.resolve_path(f); }, vehicle.max_wheel_speed_radps);
    const auto loop_cfg = cfg.at("loop");
    LoopConfig lc{loop_cfg.get<double>("rate_hz", cs::config::in_range(1.0, 5000.0)),
                  rt_priority(loop_cfg.get_or<int>("priority", 0, cs::config::in_range(0, 99))),
                  loop_cfg.get_or<std::vector<int>>("cpus", {}, cs::config::in_range(0, 1023))};
    const int state_every = cfg.get_or<int>("controller_state_every", 1, cs::config::in_range(1, 1000));
    cs::fuzzy_pid::TargetsLostLatch::Config latch_config;
    latch_config.enabled = cfg.get_or<bool>("latch_on_targets_lost", true);
    latch_config.at_start = cfg.get_or<bool>("latch_at_start", true);
    latch_config.on_state_lost = cfg.get_or<bool>("latch_on_state_lost", true);
    latch_config.targets_timeout_ns = cc.targets_timeout_ns;
    latch_config.state_timeout_ns = cc.state_timeout_ns;
    s.finish_config();
    // Every input is checked at the door (libs/service validate.hpp), with
    // the vehicle's ranges; who may reset is the deployment's (authority.hpp).
    const auto limits = cs::service::InputLimits::from_vehicle(vehicle);
    cs::service::ResetButton reset_button(cs::service::Operators::from_environment(s.participant().secure()));

    cc.period_s = 1.0 / lc.rate_hz;
    cs::fuzzy_pid::Controller controller(cc, cs::kinematics::Kinematics(vehicle.geometry));

    // Inputs: DDS listener threads write, the RT loop reads.
    cs::rt::TripleBuffer<cs::fuzzy_pid::Stamped<cs::msg::WheelTargets>> targets;
    cs::rt::TripleBuffer<cs::fuzzy_pid::Stamped<cs::msg::WheelState>> state;
    cs::rt::TripleBuffer<cs::fuzzy_pid::Stamped<cs::msg::ImuState>> imu;
    // Outputs: the RT loop writes, the publisher reads.
    cs::rt::TripleBuffer<cs::fuzzy_pid::Outputs> outputs;
    cs::rt::SpscRing<std::uint32_t, 64> condition_changes;
    sem_t output_ready;
    sem_init(&output_ready, 0, 0);

    auto& p = s.participant();
    cs::service::EStopMonitor estop(p);
    cs::service::EStopSwitch latch_estop(p);
    cs::fuzzy_pid::TargetsLostLatch latch(latch_config);
    auto refused = [&](const cs::service::Refusal& why) {
      s.diagnose(cs::msg::DiagnosticLevel::Error, why.key, 0, "%s", why.message.c_str());
    };
    auto operator_reader =
        cs::topics::reader(p, cs::topics::operator_input, [&](const cs::msg::OperatorInput& o, const cs::dds::SampleInfo& info) {
          std::string why;
          switch (reset_button.on_input(o, info, &why)) {
            case cs::service::ResetButton::Edge::Reset:
              latch.request_reset();
              break;
            case cs::service::ResetButton::Edge::Refused:
              s.diagnose(cs::msg::DiagnosticLevel::Warn, "reset.refused", 0, "reset refused: %s", why.c_str());
              break;
            case cs::service::ResetButton::Edge::None:
              break;
          }
        });
    auto targets_reader = cs::topics::checked_reader(
        p, cs::topics::wheel_targets, limits,
        [&](const cs::msg::WheelTargets& t, const cs::dds::SampleInfo&) { targets.write({t, cs::clock::monotonic_ns()}); },
        refused);
    auto state_reader = cs::topics::checked_reader(
        p, cs::topics::wheel_state, limits,
        [&](const cs::msg::WheelState& w, const cs::dds::SampleInfo&) { state.write({w, cs::clock::monotonic_ns()}); },
        refused);
    // The gyro, only for a yaw-rate channel that measures it.
    std::optional<cs::dds::Reader<cs::msg::ImuState>> imu_reader;
    if (cc.outer_loop && cc.yaw_rate.source == cs::fuzzy_pid::YawRateSource::Imu) {
      imu_reader.emplace(
          cs::topics::reader(p, cs::topics::imu, [&](const cs::msg::ImuState& m, const cs::dds::SampleInfo&) {
            imu.write({m, cs::clock::monotonic_ns()});
          }));
    }
    auto commands_writer = cs::topics::writer(p, cs::topics::motor_commands);
    auto state_writer = cs::topics::writer(p, cs::topics::controller_state);
    auto stats_writer = cs::topics::writer(p, cs::topics::loop_stats);

    const auto period_ns = static_cast<std::int64_t>(1e9 / lc.rate_hz);
    cs::rt::LoopOptions lo;
    lo.name = "fuzzy_pid";
    lo.period_ns = period_ns;
    lo.priority = lc.priority;
    lo.cpus = lc.cpus;
    lo.lock_memory = lc.priority > 0;
    lo.stack_prefault_bytes = 256 * 1024;
    lo.heap_reserve_bytes = 8 * 1024 * 1024;
    cs::rt::PeriodicLoop loop(lo);

    std::uint32_t last_conditions = ~0u;
    loop.start([&](const cs::rt::CycleContext& ctx) {
      cs::fuzzy_pid::Inputs in;
      in.targets = targets.read();
      in.state = state.read();
      in.imu = imu.read();
      in.estop = estop.engaged();
      latch.before_cycle(in, ctx.wake_ns, controller.reference());
      auto& out = outputs.write_buffer();
      controller.cycle(in, ctx.wake_ns, out);
      latch.after_cycle(in, out, controller.reference());
      const std::uint32_t conditions = out.conditions;
      outputs.publish();
      sem_post(&output_ready);
      if (conditions != last_conditions && condition_changes.try_push(conditions)) last_conditions = conditions;
    });
    const auto snap0 = loop.snapshot();
    cs::log::info("control loop at %.0f Hz, %s", lc.rate_hz,
                  snap0.realtime ? ("SCHED_FIFO " + std::to_string(snap0.priority)).c_str()
                                 : "normal priority (no real-time scheduling)");
    s.ready();

    // The publisher: MotorCommands as soon as the loop has them.
    std::uint32_t reported = 0;
    int updates = 0;
    auto next_stats = std::chrono::steady_clock::now() + 1s;
    while (!s.stop_requested()) {
      // sem_timedwait's deadline is on CLOCK_REALTIME.
      const timespec until = cs::clock::to_timespec(cs::clock::wall_ns() + 100 * cs::units::kNsPerMs);
      if (sem_timedwait(&output_ready, &until) == 0 && outputs.update()) {
        auto out = outputs.front();
        commands_writer.write(out.commands);
        if (out.updated && ++updates % state_every == 0) state_writer.write(out.state);
      }
      std::uint32_t c;
      while (condition_changes.try_pop(c)) {
        describe(s, reported, c);
        describe_latch(s, latch_estop, reported, c);
        reported = c;
      }
      switch (latch.take_reset_outcome()) {
        case cs::fuzzy_pid::TargetsLostLatch::Outcome::RefusedTargets:
          s.diagnose(cs::msg::DiagnosticLevel::Warn, "wheel_targets.reset_refused", 0,
                     "reset refused: the wheel targets are not fresh and at zero yet (link back? controls let go?)");
          break;
        case cs::fuzzy_pid::TargetsLostLatch::Outcome::RefusedMoving:
          s.diagnose(cs::msg::DiagnosticLevel::Warn, "wheel_targets.reset_refused", 0,
                     "reset refused: the wheels are still ramping to zero");
          break;
        case cs::fuzzy_pid::TargetsLostLatch::Outcome::RefusedState:
          s.diagnose(cs::msg::DiagnosticLevel::Warn, "wheel_targets.reset_refused", 0,
                     "reset refused: no fresh WheelState (is the vehicle interface up?)");
          break;
        default:
          break;
      }
      if (std::chrono::steady_clock::now() >= next_stats) {
        next_stats += 1s;
        auto m = loop_stats(loop.snapshot(), static_cast<double>(period_ns) * 1e-9);
        stats_writer.write(m);
      }
      if (!loop.running()) {
        cs::log::error("control loop ended unexpectedly");
        break;
      }
    }
    loop.stop();
    // Leave the drives at zero now rather than after their command timeout.
    cs::msg::MotorCommands stop{};
    stop.enable = false;
    stop.mode = cc.command_mode;
    commands_writer.write(stop);
    sem_destroy(&output_ready);
    return cs::exit_code::kOk;
  });
}
