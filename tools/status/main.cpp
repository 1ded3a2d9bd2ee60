// chassis-status: which services are up across every host of a running
// stack, with their restarts, loop statistics, recent diagnostics, the
// e-stop and each host's clock offset — read from DDS. See status.hpp.
#include <signal.h>
#include <stdlib.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "chassis/cli/cli.hpp"
#include "chassis/config/config.hpp"
#include "chassis/core/clock.hpp"
#include "chassis/core/exit_code.hpp"
#include "chassis/core/units.hpp"
#include "chassis/dds/dds.hpp"
#include "chassis/service/service.hpp"
#include "dds_config.hpp"
#include "deployment.hpp"
#include "listener.hpp"
#include "status.hpp"
#include "supervisor.hpp"

#ifndef CHASSIS_BIN_DIR
#error "CHASSIS_BIN_DIR must be defined by the build"
#endif

namespace {

namespace cs = chassis;

constexpr const char* kSummary =
    "chassis-status — listens to the stack's health reports for a few seconds and prints, host\n"
    "by host, every service's state (from its launcher and from the process itself), pid,\n"
    "uptime, restarts, DDS vendor, RT loop statistics (latency p99, overruns = missed\n"
    "deadlines), the warnings and errors published meanwhile, the e-stop, and each host's\n"
    "clock offset from this one's (docs/deployment.md, \"Health\"); under DDS Security each\n"
    "host's state and each identity's expiry, and with a deployment any participant on the\n"
    "domain that is not the deployment's (docs/security.md).";

constexpr const char* kFooter =
    "DDS domain, partition and vendor: CHASSIS_DDS*, under the deployment's settings.\n"
    "Exit status: 0 every expected service up and no clock off, 1 otherwise,\n"
    "64 usage, 69 DDS unavailable, 78 bad deployment file.";

// The generated DDS configuration lives as long as the participant needs it.
struct TempDirGuard {
  std::filesystem::path path;
  ~TempDirGuard() {
    std::error_code ec;
    if (!path.empty()) std::filesystem::remove_all(path, ec);
  }
};

}  // namespace

int main(int argc, char** argv) {
  namespace exit_code = cs::exit_code;
  std::string file, host;
  cs::launcher::Overrides overrides;
  double listen_s = 3.0;
  double threshold_ms = -1;
  bool watch = false, no_color = false;
  cs::cli::App app("chassis-status", kSummary, kFooter);
  auto* deployment_opt =
      app.add_option("--deployment", file,
                     "what should run where: missing services count as problems; for several computers, also this "
                     "host's DDS configuration")
          ->type_name("FILE");
  app.add_option("--host", host, "the deployment host this runs on (default: hostname, or the only one)")
      ->type_name("NAME")
      ->needs(deployment_opt);
  app.add_option("--skip", overrides.skip, "a service the launcher was told to --skip: not expected (repeatable)")
      ->type_name("NAME")
      ->needs(deployment_opt);
  std::string keystore;
  app.add_option("--keystore", keystore,
                 "the stack runs DDS Security: listen as this host's status@<host> identity from DIR (default: the "
                 "deployment's security.keystore)")
      ->type_name("DIR")
      ->needs(deployment_opt);
  app.add_option("--for", listen_s, "how long to listen (default 3; reports come every second)")
      ->type_name("SECONDS")
      ->check(cs::cli::at_least(0.1));
  app.add_flag("--watch", watch, "print again every second until Ctrl-C");
  app.add_option("--clock-threshold-ms", threshold_ms,
                 "flag a host whose clock is further off (default: the deployment's clock.max_offset_ms, else 5)")
      ->type_name("MS")
      ->check(cs::cli::at_least(0));
  app.add_flag("--no-color", no_color, "plain output");
  if (auto code = app.parse_command_line(argc, argv)) return *code;
  overrides.keystore = keystore;
  const bool color = !no_color && isatty(STDOUT_FILENO) != 0;

  // Ctrl-C ends --watch between two reports; blocked before any DDS thread exists.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  std::optional<cs::launcher::Deployment> deployment;
  TempDirGuard dds_dir;
  try {
    cs::status::Settings settings;
    cs::dds::ParticipantOptions options = cs::dds::ParticipantOptions::from_environment("");
    if (!file.empty()) {
      deployment = cs::launcher::load_deployment(file, CHASSIS_BIN_DIR, overrides);
      const auto& h = cs::launcher::select_host(*deployment, host);
      settings.local_host = h.name;
      settings.max_clock_offset_ms = deployment->max_clock_offset_ms;
      if (deployment->multi_host()) {
        char tmpl[] = "/tmp/chassis-status-XXXXXX";
        if (mkdtemp(tmpl) == nullptr) throw std::runtime_error("cannot create a temporary directory");
        dds_dir.path = tmpl;
        cs::launcher::write_vendor_configs(*deployment, h, dds_dir.path);
      }
      options = cs::launcher::participant_options_for(*deployment, h, "chassis-status@" + h.name, dds_dir.path,
                                                      "status@" + h.name);
    } else {
      settings.local_host = cs::service::host_name();
      options.name = "chassis-status@" + settings.local_host;
    }
    if (threshold_ms >= 0) settings.max_clock_offset_ms = threshold_ms;

    cs::dds::Participant p(options);
    cs::status::Listener listener(p);

    const auto wait = [&](double s) {
      const timespec t = cs::clock::to_timespec(cs::units::s_to_ns(s));
      return sigtimedwait(&stop_signals, nullptr, &t) < 0;  // true: the time ran out, no signal
    };
    const cs::launcher::Deployment* dp = deployment ? &*deployment : nullptr;
    auto report = [&] { return listener.report(dp, settings); };
    int result = exit_code::kOk;
    if (!wait(listen_s)) return exit_code::kInterrupted;
    do {
      const auto r = report();
      if (watch && isatty(STDOUT_FILENO)) std::fputs("\033[H\033[2J", stdout);
      std::printf("chassis-status%s%s: %s %u%s%s, listening from %s\n", r.deployment.empty() ? "" : " ",
                  r.deployment.c_str(), "domain", options.domain_id, options.partition.empty() ? "" : ", partition ",
                  options.partition.c_str(), settings.local_host.c_str());
      std::fputs(cs::status::render(r, color).c_str(), stdout);
      std::fflush(stdout);
      result = r.problems.empty() ? exit_code::kOk : exit_code::kFailure;
    } while (watch && wait(1.0));
    return result;
  } catch (const cs::config::Error& e) {
    std::fprintf(stderr, "chassis-status: %s\n", e.what());
    return exit_code::kConfig;
  } catch (const cs::dds::Error& e) {
    std::fprintf(stderr, "chassis-status: DDS: %s\n", e.what());
    return exit_code::kUnavailable;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "chassis-status: %s\n", e.what());
    return exit_code::kConfig;
  }
}
