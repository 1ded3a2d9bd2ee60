// systemd units from a deployment (tools/launcher/systemd.hpp): what each
// unit says, its quoting, and that `systemd-analyze verify` accepts every
// generated unit without a single warning; install and uninstall under a
// root prefix leave nothing behind.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "chassis/testing/process.hpp"
#include "deployment.hpp"
#include "systemd.hpp"

namespace chassis::launcher {
namespace {

namespace fs = std::filesystem;

Deployment load(const std::string& relative) {
  return load_deployment(testing::source_path(relative), testing::bin(""));
}

const UnitFile& unit(const std::vector<UnitFile>& units, const std::string& name) {
  for (const auto& u : units) {
    if (u.name == name) return u;
  }
  throw std::runtime_error("no unit " + name);
}

bool has_line(const UnitFile& u, const std::string& line) {
  std::istringstream in(u.text);
  std::string l;
  while (std::getline(in, l)) {
    if (l == line) return true;
  }
  return false;
}

std::string systemd_analyze() {
  for (const char* p : {"/usr/bin/systemd-analyze", "/bin/systemd-analyze"}) {
    if (access(p, X_OK) == 0) return p;
  }
  return "";
}

// Under DDS Security each unit runs its service with its own identity.
TEST(SystemdUnits, EachServiceGetsItsOwnIdentityWhenSecured) {
  Overrides o;
  o.keystore = "/etc/chassis/keys/three-hosts";
  const auto d = load_deployment(testing::source_path("deploy/three_hosts.yaml"), testing::bin(""), o);
  const auto units = systemd_units(d, *d.host("controller"), {"/etc/chassis/three-hosts/dds/controller"});
  for (const char* s : {"sim", "distributor", "fuzzy_pid"}) {
    const auto& u = unit(units, std::string("chassis-three-hosts-") + s + ".service");
    const std::string line = std::string("Environment=CHASSIS_DDS_SECURITY=/etc/chassis/keys/three-hosts/controller/") +
                             s + "@controller";
    EXPECT_TRUE(has_line(u, line)) << line << "\n" << u.text;
  }
  const auto plain = load("deploy/three_hosts.yaml");
  for (const auto& u : systemd_units(plain, *plain.host("controller"), {"/etc/chassis/three-hosts/dds/controller"})) {
    EXPECT_EQ(u.text.find("CHASSIS_DDS_SECURITY"), std::string::npos) << u.name;
  }
}

TEST(SystemdUnits, TheRtServiceRunsFifoWithItsLimitsAndTheLoopPriorityInItsEnvironment) {
  const auto d = load("deploy/three_hosts.yaml");
  const auto units = systemd_units(d, *d.host("controller"), {"/etc/chassis/three-hosts/dds/controller"});
  ASSERT_EQ(units.front().name, "chassis-three-hosts-controller.target");
  const auto& pid = unit(units, "chassis-three-hosts-fuzzy_pid.service");
  for (const char* line :
       {"Type=notify", "CPUSchedulingPolicy=fifo", "CPUSchedulingPriority=1", "LimitRTPRIO=80", "LimitMEMLOCK=infinity",
        "Environment=CHASSIS_RT_PRIORITY=80", "Environment=CHASSIS_HOST=controller",
        "Environment=CHASSIS_DDS_CONFIG_DIR=/etc/chassis/three-hosts/dds/controller",
        "Environment=CHASSIS_OPERATORS=teleop@planning", "Restart=on-failure",
        "RestartSec=500ms", "StartLimitBurst=4", "PartOf=chassis-three-hosts-controller.target",
        "WantedBy=chassis-three-hosts-controller.target", "OnFailure=chassis-three-hosts-controller-stop.service"}) {
    EXPECT_TRUE(has_line(pid, line)) << line << "\n" << pid.text;
  }
  EXPECT_TRUE(has_line(pid, "ExecStart=" + testing::bin("fuzzy_pid") + " --config " +
                                testing::source_path("deploy/config/fuzzy_pid.yaml")))
      << pid.text;
  // Not real-time: no scheduling lines at all.
  const auto& sim = unit(units, "chassis-three-hosts-sim.service");
  EXPECT_EQ(sim.text.find("CPUScheduling"), std::string::npos) << sim.text;
  EXPECT_EQ(sim.text.find("CHASSIS_RT_PRIORITY"), std::string::npos) << sim.text;
  // The target wants every service of the host and nothing of another host's.
  EXPECT_TRUE(has_line(units.front(),
                       "Wants=chassis-three-hosts-sim.service chassis-three-hosts-distributor.service "
                       "chassis-three-hosts-fuzzy_pid.service"))
      << units.front().text;
  EXPECT_THROW(unit(units, "chassis-three-hosts-planner.service"), std::runtime_error);
}

TEST(SystemdUnits, DependenciesRestartPoliciesVendorsAndAffinity) {
  testing::TempDir dir;
  const auto file = dir.write("d.yaml",
                              "name: u\nhosts:\n  h: {}\nservices:\n"
                              "  planner: {host: h, executable: distributor, restart: always, cpus: [0, 1],\n"
                              "            dds: {vendor: fastdds, domain: 3, partition: \"car 7\"}}\n"
                              "  teleop: {host: h, executable: distributor, restart: never, depends_on: [planner],\n"
                              "           required: false, ready: none, env: {RATE: \"50%\"}}\n");
  const auto d = load_deployment(file, testing::bin(""));
  const auto units = systemd_units(d, *d.host("h"), {});
  const auto& planner = unit(units, "chassis-u-planner.service");
  for (const char* line : {"Restart=always", "CPUAffinity=0 1", "Environment=CHASSIS_DDS=fastdds",
                           "Environment=CHASSIS_DDS_DOMAIN=3", "Environment=\"CHASSIS_DDS_PARTITION=car 7\""}) {
    EXPECT_TRUE(has_line(planner, line)) << line << "\n" << planner.text;
  }
  EXPECT_EQ(planner.text.find("CHASSIS_DDS_CONFIG_DIR"), std::string::npos) << "one host: the shipped files";
  const auto& teleop = unit(units, "chassis-u-teleop.service");
  for (const char* line : {"Restart=no", "Requires=chassis-u-planner.service", "After=chassis-u-planner.service",
                           "Type=simple", "Environment=RATE=50%%"}) {
    EXPECT_TRUE(has_line(teleop, line)) << line << "\n" << teleop.text;
  }
  EXPECT_EQ(teleop.text.find("OnFailure="), std::string::npos) << "not required: its failure stops nothing";
  EXPECT_TRUE(has_line(teleop, "ExecStart=" + testing::bin("distributor") + " --name teleop"));
}

// A unit sets exactly the variables the launcher gives the same service: one
// builder (service_environment) for both ways of running it.
TEST(SystemdUnits, EachUnitsEnvironmentIsTheOneTheLauncherBuilds) {
  for (const char* file : {"deploy/three_hosts_mixed_dds.yaml", "deploy/sim.yaml"}) {
    const auto d = load(file);
    for (const auto& h : d.hosts) {
      const fs::path dds_dir = d.multi_host() ? fs::path("/etc/chassis/dds") / h.name : fs::path();
      const auto units = systemd_units(d, h, {dds_dir});
      for (const auto* s : d.services_on(h.name)) {
        std::vector<std::string> expected, got;
        for (const auto& [k, v] : service_environment(d, h, *s, dds_dir)) {
          expected.push_back("Environment=" + systemd_quote(k + "=" + v));
        }
        const auto& u = unit(units, service_unit_name(d, *s));
        std::istringstream in(u.text);
        for (std::string l; std::getline(in, l);) {
          if (l.starts_with("Environment=")) got.push_back(l);
        }
        EXPECT_EQ(got, expected) << file << " " << s->name << "\n" << u.text;
        EXPECT_EQ(service_environment(d, h, *s, dds_dir).at("CHASSIS_HOST"), h.name);
      }
    }
  }
}

TEST(SystemdUnits, QuotingKeepsWordsSpecifiersAndVariablesLiteral) {
  EXPECT_EQ(systemd_quote("/usr/bin/x"), "/usr/bin/x");
  EXPECT_EQ(systemd_quote("a b"), "\"a b\"");
  EXPECT_EQ(systemd_quote(""), "\"\"");
  EXPECT_EQ(systemd_quote("50%"), "50%%");
  EXPECT_EQ(systemd_quote("$HOME"), "$$HOME");
  EXPECT_EQ(systemd_quote("say \"hi\""), "\"say \\\"hi\\\"\"");
  EXPECT_EQ(systemd_quote("a\\b"), "\"a\\\\b\"");
  EXPECT_EQ(systemd_quote(";"), "\";\"");
}

TEST(SystemdUnits, InstalledUnitsPassSystemdAnalyzeVerifyAndUninstallLeavesNothing) {
  const std::string analyze = systemd_analyze();
  if (analyze.empty()) GTEST_SKIP() << "systemd-analyze not found (Debian package systemd)";
  testing::TempDir root;
  for (const char* file : {"deploy/three_hosts.yaml", "deploy/sim.yaml", "deploy/three_hosts_mixed_dds.yaml"}) {
    const auto d = load(file);
    for (const auto& h : d.hosts) {
      InstallOptions o;
      o.root = root.path();
      const auto r = install_units(d, h, o);
      const fs::path units = fs::path(root.path()) / "etc/systemd/system";
      // Enabled as systemctl enable would: the target from multi-user, each service from the target.
      EXPECT_TRUE(fs::is_symlink(units / "multi-user.target.wants" / r.target)) << r.target;
      std::string cmd = analyze + " verify --man=no";
      for (const auto& u : systemd_units(d, h, {})) {
        cmd += " " + (units / u.name).string();
        EXPECT_TRUE(fs::exists(units / u.name)) << u.name;
      }
      for (const auto* s : d.services_on(h.name)) {
        EXPECT_TRUE(fs::is_symlink(units / (r.target + ".wants") / service_unit_name(d, *s))) << s->name;
      }
      if (d.multi_host()) {
        EXPECT_TRUE(fs::exists(fs::path(root.path()) / "etc/chassis" / d.name / "dds" / h.name / "cyclonedds.xml"));
      }
      // Every warning counts: systemd-analyze exits 0 on "ignoring" ones.
      std::FILE* p = popen((cmd + " 2>&1").c_str(), "r");
      ASSERT_NE(p, nullptr);
      std::string out;
      char buf[512];
      while (std::fgets(buf, sizeof buf, p) != nullptr) out += buf;
      const int status = pclose(p);
      EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << cmd << "\n" << out;
      EXPECT_EQ(out, "") << file << " host " << h.name << "\n" << cmd;

      uninstall_units(d, h, o);
      EXPECT_THROW(uninstall_units(d, h, o), std::runtime_error) << "uninstalled twice";
    }
  }
  // Nothing left but the empty standard directories.
  std::vector<std::string> left;
  for (const auto& e : fs::recursive_directory_iterator(root.path())) {
    if (!e.is_directory()) left.push_back(e.path().string());
  }
  EXPECT_TRUE(left.empty()) << left.front();
}

}  // namespace
}  // namespace chassis::launcher
