// Deployment files over several computers (tools/launcher/deployment.hpp):
// hosts and their addresses, DDS settings deployment < host < service, the
// names that end up in headers and unit names, RT priorities, --skip.
#include <gtest/gtest.h>

#include "chassis/config/config.hpp"
#include "chassis/testing/process.hpp"
#include "deployment.hpp"

namespace chassis::launcher {
namespace {

// A deployment named t, of `hosts` and `services` (YAML mapping bodies).
Deployment load(const testing::TempDir& dir, const std::string& hosts, const std::string& services,
                const std::string& extra = "", const Overrides& o = {}) {
  const auto file = dir.write("d.yaml", "name: t\n" + extra + "hosts:\n" + hosts + "services:\n" + services);
  return load_deployment(file, testing::bin(""), o);
}

std::string error_of(const testing::TempDir& dir, const std::string& hosts, const std::string& services,
                     const std::string& extra = "", const Overrides& o = {}) {
  try {
    load(dir, hosts, services, extra, o);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

const std::string kTwo = "  a: {address: 10.0.0.1}\n  b: {address: 10.0.0.2, interface: eth1}\n";

TEST(Deployment, OneHostDefaultsToLoopbackAndIsNotMultiHost) {
  testing::TempDir dir;
  const auto d = load(dir, "  local: {}\n", "  distributor: {host: local}\n");
  EXPECT_EQ(d.hosts.at(0).address, "127.0.0.1");
  EXPECT_FALSE(d.multi_host());
  EXPECT_DOUBLE_EQ(d.max_clock_offset_ms, 5.0);
}

TEST(Deployment, SeveralComputersEachNeedTheirOwnReachableAddress) {
  testing::TempDir dir;
  const auto d = load(dir, kTwo, "  distributor: {host: a}\n", "clock: {max_offset_ms: 2.5}\n");
  EXPECT_TRUE(d.multi_host());
  EXPECT_EQ(d.host("b")->address, "10.0.0.2");
  EXPECT_EQ(d.host("b")->interface, "eth1");
  EXPECT_DOUBLE_EQ(d.max_clock_offset_ms, 2.5);

  struct Case {
    std::string hosts, expected;
  } cases[] = {
      {"  a: {address: 10.0.0.1}\n  b: {}\n", "d.yaml:4: hosts.b.address: missing required key"},
      {"  a: {address: 10.0.0.1}\n  b: {address: 10.0.0.300}\n",
       "d.yaml:4: hosts.b.address: expected an IPv4 address such as 192.168.10.2, got '10.0.0.300'"},
      {"  a: {address: 10.0.0.1}\n  b: {address: 127.0.0.1}\n",
       "d.yaml:4: hosts.b.address: loopback address 127.0.0.1 in a deployment over several computers"},
      {"  a: {address: 10.0.0.1}\n  b: {address: 10.0.0.1}\n",
       "d.yaml:4: hosts.b.address: address 10.0.0.1 is also host 'a's"},
      {"  a: {address: 10.0.0.1, interface: a-very-long-interface}\n  b: {address: 10.0.0.2}\n",
       "d.yaml:3: hosts.a.interface: expected a network interface name of 1 to 15 characters"},
      {"  a: {address: 10.0.0.1, adress: 1}\n  b: {address: 10.0.0.2}\n", "hosts.a.adress: unknown key"},
  };
  for (const auto& c : cases) {
    EXPECT_NE(error_of(dir, c.hosts, "  distributor: {host: a}\n").find(c.expected), std::string::npos)
        << c.expected << "\n" << error_of(dir, c.hosts, "  distributor: {host: a}\n");
  }
}

TEST(Deployment, DdsSettingsServiceOverHostOverDeployment) {
  testing::TempDir dir;
  const auto d = load(dir,
                      "  a: {address: 10.0.0.1, dds: {vendor: fastdds}}\n  b: {address: 10.0.0.2}\n",
                      "  one: {executable: distributor, host: a}\n"
                      "  two: {executable: distributor, host: a, dds: {vendor: cyclonedds, partition: p2}}\n"
                      "  three: {executable: distributor, host: b}\n",
                      "dds: {domain: 7, partition: p}\n");
  const auto one = d.dds_for(*d.service("one"));
  EXPECT_EQ(one.vendor, "fastdds");
  EXPECT_EQ(one.domain, 7u);
  EXPECT_EQ(one.partition, "p");
  const auto two = d.dds_for(*d.service("two"));
  EXPECT_EQ(two.vendor, "cyclonedds");
  EXPECT_EQ(two.partition, "p2");
  EXPECT_EQ(two.domain, 7u);
  EXPECT_FALSE(d.dds_for(*d.service("three")).vendor.has_value());
}

TEST(Deployment, NamesFitHeadersAndUnitNames) {
  testing::TempDir dir;
  // "<service>@<host>" is a string<31>: 16 + 1 + 14 fits, 15 does not.
  const std::string host = "h123456789abcdef";
  EXPECT_NO_THROW(load(dir, "  " + host + ": {}\n", "  s123456789abcd: {executable: distributor, host: " + host + "}\n"));
  EXPECT_NE(error_of(dir, "  " + host + ": {}\n", "  s123456789abcde: {executable: distributor, host: " + host + "}\n")
                .find("service name 's123456789abcde': expected 1 to 14 letters, digits, '-' or '_'"),
            std::string::npos);
  EXPECT_NE(error_of(dir, "  h123456789abcdefg: {}\n", "  d: {executable: distributor, host: h123456789abcdefg}\n")
                .find("host name 'h123456789abcdefg'"),
            std::string::npos);
  EXPECT_NE(error_of(dir, "  \"a b\": {}\n", "  d: {executable: distributor, host: a b}\n").find("host name 'a b'"),
            std::string::npos);
  const auto file = dir.write("n.yaml", "name: with space\nhosts:\n  a: {}\nservices: {}\n");
  EXPECT_THROW(load_deployment(file, testing::bin("")), config::Error);
}

TEST(Deployment, ProcessPriorityBelowTheLoopsAndOnlyForRtServices) {
  testing::TempDir dir;
  const auto d = load(dir, "  a: {}\n", "  distributor: {host: a, priority: 80}\n");
  EXPECT_EQ(d.service("distributor")->process_priority, 1);
  EXPECT_EQ(load(dir, "  a: {}\n", "  distributor: {host: a, priority: 80, process_priority: 20}\n")
                .service("distributor")
                ->process_priority,
            20);
  EXPECT_NE(error_of(dir, "  a: {}\n", "  distributor: {host: a, priority: 80, process_priority: 80}\n")
                .find("process_priority: must be below the loop's priority 80"),
            std::string::npos);
  // Not real-time: normal priority unless the file puts the whole process under SCHED_FIFO.
  EXPECT_EQ(load(dir, "  a: {}\n", "  distributor: {host: a}\n").service("distributor")->process_priority, 0);
  EXPECT_EQ(load(dir, "  a: {}\n", "  distributor: {host: a, process_priority: 60}\n")
                .service("distributor")
                ->process_priority,
            60);
  EXPECT_NE(error_of(dir, "  a: {}\n", "  distributor: {host: a, process_priority: 99}\n").find("process_priority"),
            std::string::npos);
}

TEST(Deployment, SkipLeavesAServiceOutUnlessAnotherDependsOnIt) {
  testing::TempDir dir;
  const std::string services =
      "  a: {executable: distributor, host: h}\n  b: {executable: distributor, host: h, depends_on: [a]}\n"
      "  c: {executable: distributor, host: h}\n";
  Overrides skip_c;
  skip_c.skip = {"c"};
  const auto d = load(dir, "  h: {}\n", services, "", skip_c);
  EXPECT_EQ(d.services.size(), 2u);
  EXPECT_EQ(d.service("c"), nullptr);

  Overrides skip_a;
  skip_a.skip = {"a"};
  EXPECT_NE(error_of(dir, "  h: {}\n", services, "", skip_a).find("--skip a: service 'b' depends on it"),
            std::string::npos);
  skip_a.skip = {"a", "b"};
  EXPECT_EQ(load(dir, "  h: {}\n", services, "", skip_a).services.size(), 1u);
  Overrides skip_x;
  skip_x.skip = {"x"};
  EXPECT_NE(error_of(dir, "  h: {}\n", services, "", skip_x).find("--skip x: no enabled service"), std::string::npos);
}

TEST(Deployment, CommandLineIsWhatTheLauncherAndSystemdRun) {
  testing::TempDir dir;
  dir.write("r.yaml", "{}\n");
  const auto d = load(dir, "  h: {}\n",
                      "  recorder: {executable: logger, command: [record], config: r.yaml, args: [--quiet], host: h}\n");
  const auto argv = command_line(*d.service("recorder"));
  ASSERT_EQ(argv.size(), 7u);
  EXPECT_EQ(argv[0], testing::bin("logger"));
  EXPECT_EQ(argv[1], "record");
  EXPECT_EQ(argv[2], "--config");
  EXPECT_EQ(argv[3], dir.path() + "/r.yaml");
  EXPECT_EQ(argv[4], "--name");
  EXPECT_EQ(argv[5], "recorder");
  EXPECT_EQ(argv[6], "--quiet");
}

// Issue 11 item 4: who drives and may release a stop is the deployment's.
TEST(Deployment, OperatorsAreEveryTeleopUnlessNamed) {
  testing::TempDir dir;
  const std::string services =
      "  planner: {host: a}\n  teleop: {host: a}\n  pad: {executable: teleop, host: b}\n";
  const auto d = load(dir, kTwo, services);
  EXPECT_EQ(d.operators, (std::vector<std::string>{"teleop@a", "pad@b"}));
  EXPECT_EQ(d.operators_env(), "teleop@a,pad@b");
  const auto named = load(dir, kTwo, services, "operators: [pad, bridge@tablet]\n");
  EXPECT_EQ(named.operators_env(), "pad@b,bridge@tablet");
  EXPECT_NE(error_of(dir, kTwo, services, "operators: [nobody]\n").find("operators: no service named 'nobody'"),
            std::string::npos);
  EXPECT_NE(error_of(dir, kTwo, services, "operators: []\n").find("name at least one operator"), std::string::npos);
}

// Issue 11 item 6: how the host is stopped, and what is stopped last.
TEST(Deployment, ShutdownSettingsAndTheVehicleInterface) {
  testing::TempDir dir;
  const auto d = load(dir, "  local: {}\n", "  sim: {host: local}\n  planner: {host: local}\n");
  EXPECT_TRUE(d.shutdown.estop);
  EXPECT_EQ(d.shutdown.rest_timeout_ms, 5000);
  EXPECT_TRUE(d.service("sim")->vehicle_interface);
  EXPECT_FALSE(d.service("planner")->vehicle_interface);
  const auto e = load(dir, "  local: {}\n", "  sim: {host: local, vehicle_interface: false}\n",
                      "shutdown: {estop: false, rest_timeout_ms: 800, rest_speed_radps: 0.05}\n");
  EXPECT_FALSE(e.shutdown.estop);
  EXPECT_EQ(e.shutdown.rest_timeout_ms, 800);
  EXPECT_DOUBLE_EQ(e.shutdown.rest_speed_radps, 0.05);
  EXPECT_FALSE(e.service("sim")->vehicle_interface);
  EXPECT_NE(error_of(dir, "  local: {}\n", "  sim: {host: local}\n", "shutdown: {rest_timeout_ms: 100000}\n")
                .find("shutdown.rest_timeout_ms"),
            std::string::npos);
}

}  // namespace
}  // namespace chassis::launcher
