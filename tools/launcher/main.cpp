// chassis-launch: starts the services of one host from a deployment file,
// supervises them and stops them all on Ctrl-C / SIGTERM; or installs them
// as systemd units.
#include <unistd.h>

#include <cstdio>
#include <ctime>
#include <string>

#include "chassis/config/config.hpp"
#include "chassis/dds/dds.hpp"
#include "dds_config.hpp"
#include "deployment.hpp"
#include "keystore.hpp"
#include "supervisor.hpp"
#include "systemd.hpp"

#ifndef CHASSIS_BIN_DIR
#error "CHASSIS_BIN_DIR must be defined by the build"
#endif

namespace {

constexpr const char* kUsage =
    "usage: chassis-launch DEPLOYMENT.yaml [options]\n"
    "\n"
    "Starts the services of one host of a deployment (deploy/*.yaml) in dependency\n"
    "order, waits for each to report ready, keeps their logs, restarts them per\n"
    "their policy, and stops them all on Ctrl-C or SIGTERM (SIGKILL after each\n"
    "service's stop_timeout_ms). For a deployment over several computers it writes\n"
    "the host's DDS configuration into the log directory (dds/) and runs every\n"
    "service on it. It publishes the host's LauncherStatus (see chassis-status).\n"
    "\n"
    "  --host NAME        the host to run (default: this machine's hostname, or the only host)\n"
    "  --log-dir DIR      where <service>.log files go (default: logs/<deployment>-<time>)\n"
    "  --exit-with NAME   stop the host when service NAME exits; its exit status decides ours\n"
    "  --config-for NAME=FILE  run service NAME with this configuration file instead\n"
    "  --arg-for NAME=ARG      append ARG to service NAME's arguments (repeatable)\n"
    "  --skip NAME        leave service NAME out (repeatable), e.g. to run it by hand\n"
    "  --bin-dir DIR      where service executables are (default: the build's bin/, then PATH)\n"
    "  --keystore DIR     DDS Security on, each process with its identity from DIR/<host>/\n"
    "                     (chassis-security provision; overrides the file's security.keystore)\n"
    "  --check            validate the file and print the plan (every host's without --host)\n"
    "  --write-dds-config DIR  write the host's cyclonedds.xml and fastdds.xml into DIR and exit\n"
    "  --install          install the host's services as systemd units and enable its target\n"
    "  --uninstall        stop and remove what --install installed\n"
    "  --root DIR         with --install/--uninstall: a prefix instead of / (images, tests)\n"
    "  --quiet            do not copy service output to the terminal (logs still kept)\n"
    "  --no-color         plain prefixes\n"
    "\n"
    "Exit status: 0 stopped cleanly, 1 a service failed, 64 usage, 69 DDS unavailable,\n"
    "78 bad deployment file.\n";

std::string default_log_dir(const std::string& name) {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  localtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", &tm);
  return "logs/" + name + "-" + buf;
}

void print_plan(const chassis::launcher::Deployment& d, const chassis::launcher::HostSpec& h) {
  using namespace chassis::launcher;
  std::printf("host '%s' (%s%s%s)%s, DDS Security %s%s\n", h.name.c_str(), h.address.c_str(),
              h.interface.empty() ? "" : ", ", h.interface.c_str(),
              d.multi_host() ? ", DDS configuration generated for it" : "", d.secured() ? "on: " : "off",
              d.secured() ? (d.keystore / h.name).c_str() : "");
  for (const auto* s : d.services_on(h.name)) {
    const DdsSettings dds = d.dds_for(*s);
    std::string cmd;
    for (const auto& a : command_line(*s)) cmd += (cmd.empty() ? "" : " ") + a;
    std::printf("  %-14s %s  restart=%s priority=%d dds=%s\n", s->name.c_str(), cmd.c_str(),
                to_string(s->restart).c_str(), s->priority, dds.vendor.value_or("default").c_str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  using namespace chassis::launcher;
  std::string file, host, log_dir, exit_with, dds_out, bin_dir = CHASSIS_BIN_DIR, root = "/";
  Overrides overrides;
  bool check = false, quiet = false, install = false, uninstall = false, color = isatty(STDOUT_FILENO) != 0;
  bool root_given = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "chassis-launch: %s needs a value\n%s", a.c_str(), kUsage);
        std::exit(64);
      }
      return argv[++i];
    };
    if (a == "--host") {
      host = value();
    } else if (a == "--log-dir") {
      log_dir = value();
    } else if (a == "--exit-with") {
      exit_with = value();
    } else if (a == "--config-for" || a == "--arg-for") {
      const std::string v = value();
      const auto eq = v.find('=');
      if (eq == std::string::npos || eq == 0) {
        std::fprintf(stderr, "chassis-launch: %s expects NAME=VALUE, got '%s'\n", a.c_str(), v.c_str());
        return 64;
      }
      if (a == "--config-for") {
        overrides.config[v.substr(0, eq)] = v.substr(eq + 1);
      } else {
        overrides.args[v.substr(0, eq)].push_back(v.substr(eq + 1));
      }
    } else if (a == "--skip") {
      overrides.skip.push_back(value());
    } else if (a == "--bin-dir") {
      bin_dir = value();
    } else if (a == "--keystore") {
      overrides.keystore = value();
    } else if (a == "--check") {
      check = true;
    } else if (a == "--write-dds-config") {
      dds_out = value();
    } else if (a == "--install") {
      install = true;
    } else if (a == "--uninstall") {
      uninstall = true;
    } else if (a == "--root") {
      root = value();
      root_given = true;
    } else if (a == "--quiet") {
      quiet = true;
    } else if (a == "--no-color") {
      color = false;
    } else if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "chassis-launch: unknown option %s\n%s", a.c_str(), kUsage);
      return 64;
    } else if (file.empty()) {
      file = a;
    } else {
      std::fprintf(stderr, "chassis-launch: one deployment file only\n%s", kUsage);
      return 64;
    }
  }
  if (file.empty()) {
    std::fputs(kUsage, stderr);
    return 64;
  }
  if (static_cast<int>(check) + static_cast<int>(install) + static_cast<int>(uninstall) + !dds_out.empty() > 1) {
    std::fprintf(stderr, "chassis-launch: --check, --write-dds-config, --install and --uninstall exclude each other\n");
    return 64;
  }
  if (root_given && !install && !uninstall) {
    std::fprintf(stderr, "chassis-launch: --root goes with --install or --uninstall\n");
    return 64;
  }
  try {
    const Deployment d = load_deployment(file, bin_dir, overrides);
    check_secured_vendors(d, default_vendor());
    if (check && host.empty() && d.hosts.size() > 1) {
      // No host chosen: the whole plan, host by host.
      std::printf("%s: deployment '%s', %zu hosts\n", d.file.c_str(), d.name.c_str(), d.hosts.size());
      for (const auto& h : d.hosts) print_plan(d, h);
      return 0;
    }
    const HostSpec& h = select_host(d, host);
    if (!exit_with.empty()) {
      bool found = false;
      for (const auto* s : d.services_on(h.name)) found = found || s->name == exit_with;
      if (!found) {
        std::fprintf(stderr, "chassis-launch: --exit-with %s: no such service on host %s\n", exit_with.c_str(),
                     h.name.c_str());
        return 64;
      }
    }
    if (check) {
      std::printf("%s: deployment '%s'\n", d.file.c_str(), d.name.c_str());
      print_plan(d, h);
      return 0;
    }
    if (!dds_out.empty()) {
      write_vendor_configs(d, h, dds_out);
      std::printf("wrote %s/cyclonedds.xml and %s/fastdds.xml for host %s; use: CHASSIS_DDS_CONFIG_DIR=%s\n",
                  dds_out.c_str(), dds_out.c_str(), h.name.c_str(), dds_out.c_str());
      return 0;
    }
    if (install) check_host_share(d, h);
    if (install || uninstall) {
      InstallOptions io;
      io.root = root;
      const auto r = install ? install_units(d, h, io) : uninstall_units(d, h, io);
      for (const auto& f : r.files) std::printf("%s %s\n", install ? "installed" : "removed", f.c_str());
      if (install) {
        std::printf("enabled %s; start it now with: systemctl start %s\n", r.target.c_str(), r.target.c_str());
      }
      return 0;
    }
    check_host_share(d, h);
    SupervisorOptions o;
    o.log_dir = log_dir.empty() ? default_log_dir(d.name) : log_dir;
    o.color = color;
    o.echo = !quiet;
    o.exit_with = exit_with;
    if (d.multi_host()) {
      o.dds_config_dir = std::filesystem::absolute(o.log_dir / "dds");
      write_vendor_configs(d, h, o.dds_config_dir);
    }
    Supervisor sup(d, h, o);
    return sup.run();
  } catch (const chassis::config::Error& e) {
    std::fprintf(stderr, "chassis-launch: %s\n", e.what());
    return 78;
  } catch (const chassis::dds::Error& e) {
    std::fprintf(stderr, "chassis-launch: DDS: %s\n", e.what());
    return 69;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "chassis-launch: %s\n", e.what());
    return 78;
  }
}
