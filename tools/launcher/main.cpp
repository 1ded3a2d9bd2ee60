// chassis-launch: starts the services of one host from a deployment file,
// supervises them and stops them all on Ctrl-C / SIGTERM; or installs them
// as systemd units.
#include <unistd.h>

#include <cstdio>
#include <ctime>
#include <string>

#include "chassis/cli/cli.hpp"
#include "chassis/config/config.hpp"
#include "chassis/core/exit_code.hpp"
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

constexpr const char* kSummary =
    "chassis-launch — starts the services of one host of a deployment (deploy/*.yaml) in\n"
    "dependency order, waits for each to report ready, keeps their logs, restarts them per\n"
    "their policy, and stops them all on Ctrl-C or SIGTERM (SIGKILL after each service's\n"
    "stop_timeout_ms). For a deployment over several computers it writes the host's DDS\n"
    "configuration into the log directory (dds/) and runs every service on it. It publishes\n"
    "the host's LauncherStatus (see chassis-status).";

constexpr const char* kFooter =
    "Exit status: 0 stopped cleanly, 1 a service failed, 64 usage, 69 DDS unavailable,\n"
    "78 bad deployment file.";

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
  namespace exit_code = chassis::exit_code;
  std::string file, host, log_dir, exit_with, dds_out, bin_dir = CHASSIS_BIN_DIR, root = "/";
  std::vector<std::string> config_for, arg_for;
  Overrides overrides;
  bool check = false, quiet = false, install = false, uninstall = false, no_color = false;
  chassis::cli::App app("chassis-launch", kSummary, kFooter);
  app.add_option("deployment", file, "the deployment file")->type_name("DEPLOYMENT.yaml")->required();
  app.add_option("--host", host, "the host to run (default: this machine's hostname, or the only host)")->type_name("NAME");
  app.add_option("--log-dir", log_dir, "where <service>.log files go (default: logs/<deployment>-<time>)")->type_name("DIR");
  app.add_option("--exit-with", exit_with, "stop the host when service NAME exits; its exit status decides ours")
      ->type_name("NAME");
  app.add_option("--config-for", config_for, "run service NAME with this configuration file instead")
      ->type_name("NAME=FILE")
      ->check(chassis::cli::key_value());
  app.add_option("--arg-for", arg_for, "append ARG to service NAME's arguments (repeatable)")
      ->type_name("NAME=ARG")
      ->check(chassis::cli::key_value());
  app.add_option("--skip", overrides.skip, "leave service NAME out (repeatable), e.g. to run it by hand")->type_name("NAME");
  app.add_option("--bin-dir", bin_dir, "where service executables are (default: the build's bin/, then PATH)")
      ->type_name("DIR");
  std::string keystore;
  app.add_option("--keystore", keystore,
                 "DDS Security on, each process with its identity from DIR/<host>/ (chassis-security provision; "
                 "overrides the file's security.keystore)")
      ->type_name("DIR");
  auto* check_opt = app.add_flag("--check", check, "validate the file and print the plan (every host's without --host)");
  auto* dds_opt = app.add_option("--write-dds-config", dds_out, "write the host's cyclonedds.xml and fastdds.xml into DIR and exit")
                      ->type_name("DIR");
  auto* install_opt = app.add_flag("--install", install, "install the host's services as systemd units and enable its target");
  auto* uninstall_opt = app.add_flag("--uninstall", uninstall, "stop and remove what --install installed");
  auto* root_opt =
      app.add_option("--root", root, "with --install/--uninstall: a prefix instead of / (images, tests)")->type_name("DIR");
  app.add_flag("--quiet", quiet, "do not copy service output to the terminal (logs still kept)");
  app.add_flag("--no-color", no_color, "plain prefixes");
  check_opt->excludes(dds_opt)->excludes(install_opt)->excludes(uninstall_opt);
  dds_opt->excludes(install_opt)->excludes(uninstall_opt);
  install_opt->excludes(uninstall_opt);
  if (auto code = app.parse_command_line(argc, argv)) return *code;
  overrides.keystore = keystore;
  if (root_opt->count() > 0 && !install && !uninstall) return app.usage_error("--root goes with --install or --uninstall");
  for (const auto& kv : config_for) {
    auto [name, value] = chassis::cli::split_key_value(kv);
    overrides.config[name] = value;
  }
  for (const auto& kv : arg_for) {
    auto [name, value] = chassis::cli::split_key_value(kv);
    overrides.args[name].push_back(value);
  }
  const bool color = !no_color && isatty(STDOUT_FILENO) != 0;
  try {
    const Deployment d = load_deployment(file, bin_dir, overrides);
    check_secured_vendors(d, default_vendor());
    if (check && host.empty() && d.hosts.size() > 1) {
      // No host chosen: the whole plan, host by host.
      std::printf("%s: deployment '%s', %zu hosts\n", d.file.c_str(), d.name.c_str(), d.hosts.size());
      for (const auto& h : d.hosts) print_plan(d, h);
      return exit_code::kOk;
    }
    const HostSpec& h = select_host(d, host);
    if (!exit_with.empty()) {
      bool found = false;
      for (const auto* s : d.services_on(h.name)) found = found || s->name == exit_with;
      if (!found) {
        return app.usage_error("--exit-with " + exit_with + ": no such service on host " + h.name);
      }
    }
    if (check) {
      std::printf("%s: deployment '%s'\n", d.file.c_str(), d.name.c_str());
      print_plan(d, h);
      return exit_code::kOk;
    }
    if (!dds_out.empty()) {
      write_vendor_configs(d, h, dds_out);
      std::printf("wrote %s/cyclonedds.xml and %s/fastdds.xml for host %s; use: CHASSIS_DDS_CONFIG_DIR=%s\n",
                  dds_out.c_str(), dds_out.c_str(), h.name.c_str(), dds_out.c_str());
      return exit_code::kOk;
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
      return exit_code::kOk;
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
    return exit_code::kConfig;
  } catch (const chassis::dds::Error& e) {
    std::fprintf(stderr, "chassis-launch: DDS: %s\n", e.what());
    return exit_code::kUnavailable;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "chassis-launch: %s\n", e.what());
    return exit_code::kConfig;
  }
}
