// What every process of the stack does the same way: its command line, its
// configuration file, its DDS participant, clean shutdown on SIGINT/SIGTERM,
// diagnostics, its health report (ServiceStatus, about once a second), the
// readiness a supervisor waits for, and the exit codes it can act on.
//
//   int main(int argc, char** argv) {
//     return chassis::service::run(argc, argv, "distributor", "BodySetpoint -> WheelTargets", [](Service& s) {
//       const auto& cfg = s.config();            // --config FILE (YAML)
//       ... read cfg, create readers/writers on s.participant() ...
//       s.finish_config();                        // unknown keys are errors
//       s.ready();
//       while (!s.wait_for_stop(100ms)) { ... }
//       return 0;
//     });
//   }
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "chassis/config/config.hpp"
#include "chassis/core/exit_code.hpp"
#include "chassis/dds/dds.hpp"
#include "chassis/msg/types.hpp"

namespace CLI {
class App;
}

namespace chassis::service {

// What every service takes on its command line: --config FILE, --name NAME.
struct CommandLine {
  std::string name;                           // empty: the service's default name
  std::optional<std::filesystem::path> config;
};

// Adds --config and --name to a program's command line (the logger's verbs
// that run as a service use it; Service(argc, argv, ...) does it for the rest).
void add_options(CLI::App& app, CommandLine& line);

// The help's footer about DDS settings, the same for every service.
extern const char* const kDdsHelp;

class Service {
 public:
  // Parses --config FILE, --name NAME, --help (chassis/cli/cli.hpp), then as
  // Service(line, ...). --help and a bad command line end the process through
  // run()'s exit code (0 and 64).
  Service(int argc, char** argv, std::string_view default_name, std::string_view summary);
  // Blocks SIGINT/SIGTERM in every thread and waits for them in one of its
  // own, so vendor threads never see them. Loads the configuration and
  // creates the participant (DDS settings from the environment, overridden by
  // the configuration's `dds:` section).
  Service(const CommandLine& line, std::string_view default_name);
  ~Service();
  Service(const Service&) = delete;
  Service& operator=(const Service&) = delete;

  // The configuration root: the file given with --config, or an empty mapping.
  [[nodiscard]] const config::Node& config() const { return config_; }
  [[nodiscard]] bool has_config_file() const { return config_path_.has_value(); }
  // A path in the configuration, resolved against the configuration file's
  // directory (so a deployment can be moved as a whole).
  [[nodiscard]] std::filesystem::path resolve_path(const std::string& path) const;
  // Throws config::Error for the first key nobody read.
  void finish_config() const { config_.check_all_used(); }

  [[nodiscard]] dds::Participant& participant() { return *participant_; }
  // "<service>@<host>", the `source` of everything this process publishes.
  [[nodiscard]] const std::string& name() const { return name_; }
  [[nodiscard]] const std::string& service_name() const { return service_; }

  // Publishes a Diagnostic and logs it. The same key is published at most
  // once per `repeat_interval` (default 1 s) so a persistent fault does not
  // flood the bus; the suppressed count is reported with the next one.
  void diagnose(msg::DiagnosticLevel level, std::string_view key, std::uint32_t code, const char* fmt, ...)
      __attribute__((format(printf, 5, 6)));
  void set_diagnostic_repeat_interval(std::chrono::milliseconds d) { repeat_interval_ = d; }

  // Tells a launcher or test that start-up finished: prints "<service> ready",
  // tells systemd (READY=1 on $NOTIFY_SOCKET, for Type=notify units) and
  // publishes ServiceStatus READY.
  void ready();

  // Why this process holds the vehicle stopped ("restarted, waiting for
  // reset"), "" when it does not: published in ServiceStatus.holding at once
  // and with every report; chassis-status shows it. Thread-safe.
  void set_holding(std::string_view why);
  // How many times a launcher has restarted this service (CHASSIS_RESTARTS), 0 if none.
  [[nodiscard]] int restarts() const { return restarts_; }

  [[nodiscard]] bool stop_requested() const { return stop_.load(); }
  void request_stop();
  // Sleeps up to `timeout`; true as soon as a stop was requested.
  bool wait_for_stop(std::chrono::milliseconds timeout);

 private:
  void start(const CommandLine& line, std::string_view default_name);

  std::string service_;
  std::string name_;
  std::optional<std::filesystem::path> config_path_;
  config::Node config_;
  std::unique_ptr<dds::Participant> participant_;
  dds::Writer<msg::Diagnostic> diagnostics_;
  std::mutex diag_mutex_;
  struct Repeat {
    std::chrono::steady_clock::time_point last{};
    int suppressed = 0;
  };
  std::map<std::string, Repeat, std::less<>> repeats_;
  std::chrono::milliseconds repeat_interval_{1000};

  int restarts_ = 0;
  std::atomic<bool> stop_{false};
  std::atomic<msg::ServiceState> state_{msg::ServiceState::Starting};
  std::mutex stop_mutex_;
  std::condition_variable stop_cv_;
  class SignalWaiter;
  std::unique_ptr<SignalWaiter> signals_;
  class StatusReporter;
  std::unique_ptr<StatusReporter> status_;  // after participant_: stopped before it goes
};

// Runs `body` with a Service, turning errors into a message and an exit code
// (chassis/core/exit_code.hpp): config::Error -> kConfig, dds::Error ->
// kUnavailable, other exceptions -> kSoftware; --help -> kOk, a bad command
// line -> kUsage.
int run(int argc, char** argv, std::string_view default_name, std::string_view summary,
        const std::function<int(Service&)>& body);
// The same for a command line its program parsed itself.
int run(const CommandLine& line, std::string_view default_name, const std::function<int(Service&)>& body);

// The host name, for "<service>@<host>" and ServiceStatus.host: CHASSIS_HOST
// (a launcher sets it to the deployment's host name, which need not be the
// machine's) if set, else the machine's hostname.
std::string host_name();

// Sends `state` ("READY=1", "STOPPING=1") to systemd's $NOTIFY_SOCKET, as
// sd_notify(3) does; false (and nothing sent) when the variable is unset.
bool notify_systemd(std::string_view state);

}  // namespace chassis::service
