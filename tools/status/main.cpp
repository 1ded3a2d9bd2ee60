// chassis-status: which services are up across every host of a running
// stack, with their restarts, loop statistics, recent diagnostics, the
// e-stop and each host's clock offset — read from DDS. See status.hpp.
#include <signal.h>
#include <stdlib.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <mutex>
#include <string>

#include "chassis/config/config.hpp"
#include "chassis/core/clock.hpp"
#include "chassis/dds/dds.hpp"
#include "chassis/service/service.hpp"
#include "chassis/service/topics.hpp"
#include "dds_config.hpp"
#include "deployment.hpp"
#include "status.hpp"
#include "supervisor.hpp"

#ifndef CHASSIS_BIN_DIR
#error "CHASSIS_BIN_DIR must be defined by the build"
#endif

namespace {

namespace cs = chassis;

constexpr const char* kUsage =
    "usage: chassis-status [--deployment FILE [--host NAME]] [options]\n"
    "\n"
    "Listens to the stack's health reports for a few seconds and prints, host by\n"
    "host, every service's state (from its launcher and from the process itself),\n"
    "pid, uptime, restarts, DDS vendor, RT loop statistics (latency p99, overruns =\n"
    "missed deadlines), the warnings and errors published meanwhile, the e-stop, and\n"
    "each host's clock offset from this one's (docs/deployment.md, \"Health\"); under DDS\n"
    "Security each host's state and each identity's expiry, and with a deployment any\n"
    "participant on the domain that is not the deployment's (docs/security.md).\n"
    "\n"
    "  --deployment FILE    what should run where: missing services count as problems;\n"
    "                       for several computers, also this host's DDS configuration\n"
    "  --host NAME          the deployment host this runs on (default: hostname, or the only one)\n"
    "  --skip NAME          a service the launcher was told to --skip: not expected (repeatable)\n"
    "  --keystore DIR       the stack runs DDS Security: listen as this host's status@<host>\n"
    "                       identity from DIR (default: the deployment's security.keystore)\n"
    "  --for SECONDS        how long to listen (default 3; reports come every second)\n"
    "  --watch              print again every second until Ctrl-C\n"
    "  --clock-threshold-ms MS  flag a host whose clock is further off (default: the\n"
    "                       deployment's clock.max_offset_ms, else 5)\n"
    "  --no-color           plain output\n"
    "\n"
    "DDS domain, partition and vendor: CHASSIS_DDS*, under the deployment's settings.\n"
    "Exit status: 0 every expected service up and no clock off, 1 otherwise,\n"
    "64 usage, 69 DDS unavailable, 78 bad deployment file.\n";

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
  std::string file, host;
  cs::launcher::Overrides overrides;
  double listen_s = 3.0;
  double threshold_ms = -1;
  bool watch = false, color = isatty(STDOUT_FILENO) != 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "chassis-status: %s needs a value\n%s", a.c_str(), kUsage);
        std::exit(64);
      }
      return argv[++i];
    };
    auto number = [&](double min) {
      const std::string v = value();
      char* end = nullptr;
      const double d = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end != '\0' || !(d >= min)) {
        std::fprintf(stderr, "chassis-status: %s: expected a number >= %g, got '%s'\n", a.c_str(), min, v.c_str());
        std::exit(64);
      }
      return d;
    };
    if (a == "--deployment") {
      file = value();
    } else if (a == "--host") {
      host = value();
    } else if (a == "--skip") {
      overrides.skip.push_back(value());
    } else if (a == "--keystore") {
      overrides.keystore = value();
    } else if (a == "--for") {
      listen_s = number(0.1);
    } else if (a == "--watch") {
      watch = true;
    } else if (a == "--clock-threshold-ms") {
      threshold_ms = number(0.0);
    } else if (a == "--no-color") {
      color = false;
    } else if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else {
      std::fprintf(stderr, "chassis-status: unknown argument %s\n%s", a.c_str(), kUsage);
      return 64;
    }
  }
  if ((!host.empty() || !overrides.skip.empty() || !overrides.keystore.empty()) && file.empty()) {
    std::fprintf(stderr, "chassis-status: --host, --skip and --keystore go with --deployment\n");
    return 64;
  }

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

    cs::status::Observed heard;
    std::mutex m;
    cs::dds::Participant p(options);
    auto now = [] { return cs::clock::monotonic_ns(); };
    // Many writers' latched reports arrive at once when we join: a deep history.
    const auto health = cs::dds::Qos::latched().with_depth(64);
    cs::dds::Reader<cs::msg::ServiceStatus> services(
        p, cs::topics::service_status.name, health, [&](const cs::msg::ServiceStatus& s, const cs::dds::SampleInfo& i) {
          std::lock_guard l(m);
          heard.services[s.header.source.str()] = {s, now()};
          heard.stamp(s.header, i.receive_stamp_ns, now());
        });
    cs::dds::Reader<cs::msg::LauncherStatus> launchers(
        p, cs::topics::launcher_status.name, health, [&](const cs::msg::LauncherStatus& s, const cs::dds::SampleInfo& i) {
          std::lock_guard l(m);
          heard.launchers[s.host.str()] = {s, now()};
          heard.stamp(s.header, i.receive_stamp_ns, now());
        });
    auto loops = cs::topics::reader(p, cs::topics::loop_stats, [&](const cs::msg::LoopStats& s, const cs::dds::SampleInfo& i) {
      std::lock_guard l(m);
      heard.loops[s.header.source.str()] = {s, now()};
      heard.stamp(s.header, i.receive_stamp_ns, now());
    });
    auto diagnostics =
        cs::topics::reader(p, cs::topics::diagnostics, [&](const cs::msg::Diagnostic& d, const cs::dds::SampleInfo& i) {
          std::lock_guard l(m);
          heard.diagnostics.push_back({d, now()});
          if (heard.diagnostics.size() > 1000) heard.diagnostics.erase(heard.diagnostics.begin());
          heard.stamp(d.header, i.receive_stamp_ns, now());
        });
    auto estops = cs::topics::reader(p, cs::topics::estop, [&](const cs::msg::EStop& e, const cs::dds::SampleInfo&) {
      std::lock_guard l(m);
      heard.estops[e.header.source.str()] = e;
    });
    heard.self = options.name;
    // Who else is on the domain (strangers: participants not of the deployment).
    p.watch_participants([&](const cs::dds::DiscoveredParticipant& d) {
      std::lock_guard l(m);
      if (d.alive || d.refused) {
        heard.participants[d.guid] = {d.name, d.identity, d.refused};
      } else {
        heard.participants.erase(d.guid);
      }
    });
    heard.listen_start_ns = now();

    const auto wait = [&](double s) {
      timespec t{};
      t.tv_sec = static_cast<time_t>(s);
      t.tv_nsec = static_cast<long>((s - static_cast<double>(t.tv_sec)) * 1e9);
      return sigtimedwait(&stop_signals, nullptr, &t) < 0;  // true: the time ran out, no signal
    };
    const cs::launcher::Deployment* dp = deployment ? &*deployment : nullptr;
    auto report = [&] {
      std::lock_guard l(m);
      return cs::status::evaluate(heard, dp, settings, now(), cs::clock::wall_ns());
    };
    int result = 0;
    if (!wait(listen_s)) return 130;
    do {
      const auto r = report();
      if (watch && isatty(STDOUT_FILENO)) std::fputs("\033[H\033[2J", stdout);
      std::printf("chassis-status%s%s: %s %u%s%s, listening from %s\n", r.deployment.empty() ? "" : " ",
                  r.deployment.c_str(), "domain", options.domain_id, options.partition.empty() ? "" : ", partition ",
                  options.partition.c_str(), settings.local_host.c_str());
      std::fputs(cs::status::render(r, color).c_str(), stdout);
      std::fflush(stdout);
      result = r.problems.empty() ? 0 : 1;
    } while (watch && wait(1.0));
    return result;
  } catch (const cs::config::Error& e) {
    std::fprintf(stderr, "chassis-status: %s\n", e.what());
    return 78;
  } catch (const cs::dds::Error& e) {
    std::fprintf(stderr, "chassis-status: DDS: %s\n", e.what());
    return 69;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "chassis-status: %s\n", e.what());
    return 78;
  }
}
