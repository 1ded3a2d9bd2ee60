// A deployment file (deploy/*.yaml): which services run on which onboard
// computer, with their configuration, DDS settings, scheduling and restart
// policy. Parsed and validated here; launched by supervisor.hpp.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "chassis/config/config.hpp"

namespace chassis::launcher {

enum class Restart { Never, OnFailure, Always };

struct DdsSettings {
  std::optional<std::string> vendor;  // fastdds | cyclonedds
  std::optional<std::uint32_t> domain;
  std::optional<std::string> partition;
};

// Deployment < host < service: the most specific setting wins.
DdsSettings merge(const DdsSettings& base, const DdsSettings& over);

struct ServiceSpec {
  std::string name;
  std::string host;
  std::filesystem::path executable;  // resolved to an absolute path
  std::optional<std::filesystem::path> config;  // resolved against the deployment file
  std::vector<std::string> command;  // right after the executable (a subcommand: `logger record`)
  std::vector<std::string> args;     // after --config and --name
  DdsSettings dds;                   // over the deployment's defaults
  int priority = 0;                  // SCHED_FIFO priority for the service's RT loop, 0 = none
  // SCHED_FIFO priority of the whole process, set by the launcher before
  // exec (systemd: CPUSchedulingPriority), so that every thread it makes,
  // DDS's included, inherits it. An RT service (priority > 0) has it at 1 by
  // default and below its loop's; any other service at 0 (normal) unless set.
  int process_priority = 0;
  std::vector<int> cpus;             // CPU affinity of the whole process, empty = any
  Restart restart = Restart::OnFailure;
  int max_restarts = 3;
  int restart_delay_ms = 500;
  std::string ready_line;            // printed by the service when up; empty = none awaited
  int ready_timeout_ms = 15000;
  int stop_timeout_ms = 3000;        // SIGTERM, then SIGKILL after this
  bool required = true;              // giving up on it stops the whole host
  // The vehicle interface (sim, can_gateway): stopped last, after the
  // vehicle has come to rest and the operator side is down. Default: by
  // its executable.
  bool vehicle_interface = false;
  std::vector<std::string> depends_on;
  std::map<std::string, std::string> env;
  std::string config_line;           // "file:line" of its entry, for messages
};

struct HostSpec {
  std::string name;
  std::string address = "127.0.0.1";  // IPv4 address the host's DDS traffic uses
  std::string interface;              // optional: its network interface, pinned by name in Cyclone
  DdsSettings dds;                    // over the deployment's, under each service's
};

// How a launcher stops its host (docs/safety.md, "Controlled shutdown"):
// e-stop, wait for rest (bounded), the operator side, the vehicle interface.
struct ShutdownSpec {
  bool estop = true;
  int rest_timeout_ms = 5000;       // longest wait for rest before stopping anyway
  double rest_speed_radps = 0.1;    // every measured wheel slower than this: at rest (2 cm/s at the rim)
};

struct Deployment {
  std::string name;
  std::filesystem::path file;
  DdsSettings dds;
  double max_clock_offset_ms = 5.0;   // clock.max_offset_ms: beyond it a launcher warns (docs/deployment.md)
  // security.keystore, resolved against the file (or given on the command
  // line): DDS Security on, every process with its own identity from there
  // (keystore.hpp, docs/security.md). Empty: security off.
  std::filesystem::path keystore;
  std::vector<HostSpec> hosts;
  std::vector<ServiceSpec> services;  // in start order (dependencies first)
  // The operator consoles: who drives and who may release a stop
  // (`operators:`, default every teleop service), as "<service>@<host>".
  std::vector<std::string> operators;
  ShutdownSpec shutdown;

  // CHASSIS_OPERATORS for every service: the operators, comma-separated.
  [[nodiscard]] std::string operators_env() const;

  [[nodiscard]] std::vector<const ServiceSpec*> services_on(const std::string& host) const;
  [[nodiscard]] const HostSpec* host(const std::string& name) const;
  [[nodiscard]] const ServiceSpec* service(const std::string& name) const;
  // True when the hosts are separate computers (any address outside
  // 127.0.0.0/8): each then needs DDS configuration generated for it.
  [[nodiscard]] bool multi_host() const;
  // The DDS settings a service runs with: deployment < host < service.
  [[nodiscard]] DdsSettings dds_for(const ServiceSpec& s) const;
  [[nodiscard]] DdsSettings dds_for_host(const std::string& host) const;
  [[nodiscard]] bool secured() const { return !keystore.empty(); }
};

// Per-run changes on top of a deployment file, from the command line
// (`--config-for NAME=FILE`, `--arg-for NAME=ARG`): what an experiment runner
// needs to run the same stack on another scenario or controller.
struct Overrides {
  std::map<std::string, std::filesystem::path> config;     // replaces a service's config file
  std::map<std::string, std::vector<std::string>> args;    // appended to a service's args
  std::vector<std::string> skip;                           // services left out (`--skip NAME`)
  std::filesystem::path keystore;                          // turns security on (`--keystore DIR`)
};

// Loads and validates a deployment file. `bin_dir` is where service
// executables are found when the file names them without a path.
// Throws config::Error naming file, line and key; std::runtime_error for an
// override naming no service or a missing file.
Deployment load_deployment(const std::filesystem::path& file, const std::filesystem::path& bin_dir,
                           const Overrides& overrides = {});

// The host this launcher runs: `requested` if given, else the one whose name
// is this machine's hostname, else the only host. Throws std::runtime_error
// listing the hosts when none fits.
const HostSpec& select_host(const Deployment& d, const std::string& requested);

std::string to_string(Restart r);

// The service's command line: executable, command, --config, --name (when it
// differs from the executable's), args — as the launcher and systemd run it.
std::vector<std::string> command_line(const ServiceSpec& s);

// The variables the deployment gives a service, on top of the environment it
// inherits: its DDS vendor, domain and partition (deployment < host <
// service), the host's generated DDS configuration (`dds_config_dir`, empty
// for none), CHASSIS_HOST, CHASSIS_RT_PRIORITY, CHASSIS_OPERATORS (the
// operator consoles) and the service's own `env:`.
// The one builder for both ways of running a service: the launcher
// (supervisor.cpp) and the systemd units (systemd.cpp).
std::map<std::string, std::string> service_environment(const Deployment& d, const HostSpec& host,
                                                       const ServiceSpec& s,
                                                       const std::filesystem::path& dds_config_dir);

}  // namespace chassis::launcher
