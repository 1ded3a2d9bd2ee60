// One cell of the fault-injection matrix (docs/fault_injection.md): the sim
// stack of deploy/sim.yaml under chassis-launch, driving a steady 0.8 m/s,
// then one fault — a signal to one service, or a second publisher on a motion
// topic — and what the vehicle does after it, judged on the simulator's true
// speed (sim/true_pose). Used by chassis-faults (the whole matrix) and by the
// ctest subset (tests/integration/fault_injection_test.cpp).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace chassis::faults {

// Who is hit.
enum class Target { Teleop, Planner, Distributor, FuzzyPid, Sim };
// What is done to it.
enum class Fault {
  Kill,      // SIGKILL; the launcher restarts it per the shipped policy (teleop: never)
  Stop,      // SIGSTOP, held until the re-drive phase, then SIGCONT
  StopCont,  // SIGSTOP, SIGCONT 3 s later
  Restart,   // SIGTERM with `restart: always`: the launcher starts a new one
};
// A second publisher on a motion topic.
enum class Topic { OperatorInput, BodySetpoint, WheelTargets, MotorCommands };
enum class Value { Valid, NaN, Inf, Huge, Opposite, Disable };
// Who may release a stop: the operator presses the e-stop, then a stranger
// tries to release it.
enum class Release {
  ForeignReset,     // a second participant's OperatorInput reset edge
  ForgedRelease,    // EStop{engaged = false} written under the planner's name
};

const char* to_string(Target t);
const char* to_string(Fault f);
const char* to_string(Topic t);
const char* to_string(Value v);
const char* to_string(Release r);
std::optional<Target> parse_target(const std::string& s);
std::optional<Fault> parse_fault(const std::string& s);
std::optional<Topic> parse_topic(const std::string& s);
std::optional<Value> parse_value(const std::string& s);
std::optional<Release> parse_release(const std::string& s);

struct Cell {
  std::string vendor = "cyclonedds";  // fastdds | cyclonedds
  enum class Kind { Signal, Rogue, Release, Shutdown } kind = Kind::Signal;
  Target target = Target::FuzzyPid;
  Fault fault = Fault::Kill;
  Topic topic = Topic::WheelTargets;
  Value value = Value::Inf;
  Release release = Release::ForeignReset;
  double rogue_s = 3.0;  // how long the second publisher publishes
  // Deployment-file lines added at the top level (e.g. `operators: [...]`).
  std::string deployment_extra;

  [[nodiscard]] std::string name() const;  // "fuzzy_pid/kill/cyclonedds"
};

// The bounds a cell is judged against, from the shipped configuration files.
struct Bounds {
  double speed_mps = 0.8;          // the steady speed the scenario drives
  double band_mps = 0.05;          // §3's speed band: no more above the setpoint after any episode
  double rest_mps = 0.05;          // "at rest": true speed below this
  double slack_s = 0.2;            // sampling, drive speed loop and chassis lag on top of each bound
  double operator_timeout_s = 0;   // planner input.timeout_ms
  double planner_decel_mps2 = 0;   // planner limits.vx.decel_mps2
  double targets_timeout_s = 0;    // fuzzy_pid timeouts.wheel_targets_ms
  double stale_decel_mps2 = 0;     // fuzzy_pid stale_decel_radps2 at the rim
  double command_timeout_s = 0;    // the drives' watchdog (sim drive controller.command_timeout_ms)
  double quick_stop_decel_mps2 = 0;  // the drives' quick-stop ramp at the rim

  // Read from deploy/ (config/planner.yaml, config/fuzzy_pid.yaml, sim/).
  static Bounds from_deploy(const std::filesystem::path& deploy_dir);
  // Time to rest allowed after a fault of `t` at speed v: its deadline plus
  // the braking time, plus slack; nullopt where none applies (the simulator
  // itself: the vehicle is that process).
  [[nodiscard]] std::optional<double> rest_bound_s(const Cell& c, double v) const;
};

struct Result {
  bool ran = false;              // the stack came up and reached the speed
  std::string error;             // why not
  double speed_at_fault = 0;     // m/s
  std::optional<double> rest_s;  // time from the fault to true speed < rest_mps (simulated time); none: never
  std::optional<double> rest_bound_s;
  double peak_after_mps = 0;     // highest true speed from the fault to the operator's reset
  bool motion_without_reset = false;  // moving again after rest, before any operator reset
  double moved_without_reset_m = 0;   // how far
  std::optional<double> redrive_peak_mps;  // highest speed after the operator's reset and drive-on
  bool redrive_reached = false;    // the re-drive reached the speed again (the stack recovered)
  bool vehicle_stopped_at_end = false;  // Shutdown cells: the vehicle was at rest when the simulator ended
  double last_speed_mps = -1;      // Shutdown cells: the simulator's last true speed
  std::vector<std::string> notes;  // refusals heard, restarts seen, ...
  std::filesystem::path dir;       // logs of the run

  // The cell's verdict against the bounds (docs/fault_injection.md).
  [[nodiscard]] bool pass(const Cell& c, const Bounds& b, std::string* why = nullptr) const;
};

struct RunOptions {
  std::filesystem::path bin_dir;     // chassis-launch and the services
  std::filesystem::path deploy_dir;  // the shipped deploy/
  std::filesystem::path out_dir;     // one directory per cell below it
  std::uint32_t domain = 0;
  std::string partition_prefix = "faults";
  bool record = false;               // run the recorder too (MCAP in the cell's directory)
  // Called every ~0.5 s while a cell runs: phase and the true speed.
  std::function<void(const std::string& phase, double t_s, double speed_mps)> progress;
};

// Runs one cell: starts the stack, injects the fault, measures, stops the
// stack (Ctrl-C to the launcher). Never throws for a stack that misbehaves:
// that is what Result says.
Result run_cell(const Cell& cell, const Bounds& bounds, const RunOptions& options);

}  // namespace chassis::faults
