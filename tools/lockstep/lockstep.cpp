#include "lockstep.hpp"

#include <cmath>
#include <cstdint>
#include <vector>

#include "analysis.hpp"
#include "chassis/config/config.hpp"
#include "chassis/core/units.hpp"
#include "chassis/plant/plant.hpp"
#include "controller_config.hpp"
#include "frontend.hpp"

namespace chassis::lockstep {
namespace {

namespace fs = std::filesystem;
namespace cs = chassis;
using config::Node;

// Paths in a configuration file are relative to it.
auto relative_to(const fs::path& file) {
  return [dir = file.parent_path()](const std::string& p) { return fs::path(p).is_absolute() ? fs::path(p) : dir / p; };
}

}  // namespace

std::optional<Experiment> find_experiment(std::string_view id) {
  using experiment::Kind;
  static const Experiment catalogue[] = {{"3.1", Kind::Step, "3.1-lateral-0p8.yaml"},
                                         {"3.2", Kind::Sine, "3.2-sine-yaw.yaml"},
                                         {"3.3", Kind::Line, "3.3-line-1p0.yaml"},
                                         {"3.4", Kind::Circle, "3.4-circle-r3.yaml"},
                                         {"3.5", Kind::Snake, "3.5-snake.yaml"}};
  for (const auto& e : catalogue) {
    if (e.id == id) return e;
  }
  return std::nullopt;
}

Setup load(const Files& files, const Timing& timing) {
  const auto e = find_experiment(files.experiment);
  if (!e) throw std::invalid_argument("no experiment " + files.experiment);
  const fs::path& deploy = files.deploy;
  Setup s{};
  s.spec.id = e->id;
  s.spec.kind = e->kind;
  const fs::path scenario = files.scenario.empty() ? deploy / "scenarios" / e->scenario : files.scenario;
  s.scenario_name = scenario.filename().string();
  s.paths_file = (deploy / "scenarios" / "paths.yaml").string();
  s.timing = timing;
  s.vehicle = service::load_vehicle(Node::load_file(deploy / "vehicles" / "table1.yaml"));
  s.scenario = teleop::Scenario::load(Node::load_file(scenario));
  s.planner = planner::read_config(Node::load_file(deploy / "config" / "planner.yaml"));
  s.paths = planner::load_paths(Node::load_file(s.paths_file));
  s.limits = distributor::read_limits(Node::load_file(deploy / "config" / "distributor.yaml"), s.vehicle.max_wheel_speed_radps);
  const fs::path ffile = files.fuzzy_pid.empty() ? deploy / "config" / "fuzzy_pid.yaml" : files.fuzzy_pid;
  const auto fcfg = Node::load_file(ffile);
  s.controller = fuzzy_pid::read_controller_config(fcfg, relative_to(ffile), s.vehicle.max_wheel_speed_radps);
  s.controller.period_s = 1.0 / fcfg.at("loop").get<double>("rate_hz", config::in_range(1.0, 5000.0));
  s.tuning = ffile.stem().string();
  const fs::path sfile = files.sim.empty() ? deploy / "sim" / "sim.yaml" : files.sim;
  s.sim = sim::read_settings(Node::load_file(sfile), relative_to(sfile));
  return s;
}

experiment::Run run(const Setup& setup) {
  const cs::kinematics::Kinematics kin(setup.vehicle.geometry);
  const auto& sc = setup.scenario;
  cs::planner::Planner planner(setup.planner, setup.paths);
  cs::distributor::Distributor distributor(kin, setup.limits);
  cs::fuzzy_pid::Controller controller(setup.controller, kin);
  cs::plant::Plant plant(setup.sim.plant);

  // Time in 100 us ticks.
  constexpr std::int64_t tick_ns = 100'000;
  const std::int64_t t_origin = 1'000'000'000;  // stamps start here (0 means "never")
  const std::int64_t hop = cs::units::ms_to_ns(setup.timing.hop_ms);
  const std::int64_t planner_period = 20'000'000, fuzzy_period = 10'000'000, sim_period = 10'000'000;
  const std::int64_t step_ns = static_cast<std::int64_t>(std::llround(plant.params().step_s * 1e9));
  const auto pp = cs::units::ms_to_ns(setup.timing.planner_phase_ms), fp = cs::units::ms_to_ns(setup.timing.fuzzy_phase_ms);

  cs::experiment::Recording rec;
  rec.origin_ns = t_origin;
  auto ts = [&](std::int64_t t) { return cs::units::ns_to_s(t - t_origin); };

  // Pending hand-overs: (arrival time, message).
  struct Pending { std::int64_t at; int kind; cs::msg::OperatorInput in; cs::msg::WheelTargets wt; cs::msg::WheelState ws; cs::msg::Odometry od; cs::msg::MotorCommands mc; cs::msg::ImuState imu; };
  std::vector<Pending> queue;
  cs::fuzzy_pid::Inputs fin;
  std::uint64_t seq = 0, imu_seq = 0;
  const auto imu_every = static_cast<std::uint64_t>(setup.sim.timing.steps_per_imu);
  const std::int64_t end = t_origin + static_cast<std::int64_t>(sc.end_s() * 1e9);
  cs::fuzzy_pid::Outputs fout;
  for (std::int64_t t = t_origin; t < end; t += tick_ns) {
    // Deliver what has arrived.
    for (std::size_t k = 0; k < queue.size();) {
      if (queue[k].at > t) { ++k; continue; }
      auto& q = queue[k];
      switch (q.kind) {
        case 0: planner.on_input(q.in, t); break;
        case 1: fin.targets = {q.wt, t}; break;
        case 2: fin.state = {q.ws, t}; break;
        case 3: planner.on_odometry(q.od, t); break;
        case 4: {
          const auto dc = cs::sim::drive_commands(q.mc);
          for (int i = 0; i < 4; ++i) plant.command(i, dc[static_cast<std::size_t>(i)]);
          break;
        }
        case 5: fin.imu = {q.imu, t}; break;
      }
      queue.erase(queue.begin() + static_cast<std::ptrdiff_t>(k));
    }
    const std::int64_t rel = t - t_origin;
    // The plant: one step per step_ns (its state at t is after the steps before t).
    if (rel % step_ns == 0 && rel > 0) {
      plant.step();
      // The IMU's samples at its own rate, one hop to fuzzy_pid.
      cs::plant::ImuReading reading;
      if (imu_every > 0 && plant.steps() % imu_every == 0 && plant.read_imu(reading)) {
        Pending p{}; p.at = t + hop; p.kind = 5; p.imu = cs::sim::imu_state(reading);
        p.imu.header.stamp_ns = t;
        p.imu.header.seq = ++imu_seq;
        queue.push_back(p);
      }
    }
    if (rel % sim_period == 0) {
      auto ws = cs::sim::wheel_state(plant);
      ws.header.stamp_ns = t;
      ws.header.seq = ++seq;
      auto tp = cs::sim::true_pose(plant);
      tp.header.stamp_ns = t;
      rec.truth.push_back({ts(t), tp});
      Pending p{}; p.at = t + hop; p.kind = 2; p.ws = ws; queue.push_back(p);
      cs::distributor::Rejection why;
      if (auto o = distributor.odometry(ws, &why)) {
        o->header.stamp_ns = t + hop;
        rec.odometry.push_back({ts(t + hop), *o});
        Pending q{}; q.at = t + 2 * hop; q.kind = 3; q.od = *o; queue.push_back(q);
      }
    }
    if (rel % planner_period == 0) {
      if (auto in = sc.at(ts(t))) {
        in->header.stamp_ns = t;
        rec.input.push_back({ts(t), *in});
        Pending p{}; p.at = t + hop; p.kind = 0; p.in = *in; queue.push_back(p);
      }
    }
    if ((rel - pp) % planner_period == 0 && rel >= pp) {
      auto sp = planner.step(t, 0.02, false);
      (void)planner.take_notices();
      sp.header.stamp_ns = t;
      rec.setpoint.push_back({ts(t), sp});
      cs::distributor::Rejection why;
      if (auto wt = distributor.distribute(sp, &why)) {
        Pending p{}; p.at = t + 2 * hop; p.kind = 1; p.wt = *wt; queue.push_back(p);
      }
    }
    if ((rel - fp) % fuzzy_period == 0 && rel >= fp) {
      controller.cycle(fin, t, fout);
      if (fout.updated) {
        auto st = fout.state;
        st.header.stamp_ns = t;
        rec.controller.push_back({ts(t), st});
      }
      Pending p{}; p.at = t + hop; p.kind = 4; p.mc = fout.commands; queue.push_back(p);
    }
  }

  experiment::Run run;
  run.scenario = setup.scenario_name;
  run.tuning = setup.tuning;
  run.recording = std::move(rec);
  experiment::analyse(setup.spec, run, setup.paths_file);
  return run;
}

}  // namespace chassis::lockstep
