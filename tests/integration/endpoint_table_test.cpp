// The endpoint table (libs/service endpoints.hpp) against the code: the
// whole stack of deploy/sim.yaml (and of deploy/ros.yaml, the ROS 2 adapter
// in place of teleop) runs, with chassis-status listening, and
// every writer and reader seen through discovery must be in its program's
// row — or DDS Security's permissions, which are made from the table, would
// refuse it on a secured vehicle.
#include <gtest/gtest.h>

#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "chassis/dds/dds.hpp"
#include "chassis/service/endpoints.hpp"
#include "chassis/testing/process.hpp"

namespace chassis {
namespace {

using testing::Process;
using namespace std::chrono_literals;

struct Stack {
  const char* deployment;  // under deploy/
  const char* operator_role;  // the service that makes operator input
  const char* services_up;    // chassis-launch's line once all are up
  std::set<std::string> roles;  // besides the operator, launcher and status
};

class EndpointTable : public ::testing::TestWithParam<Stack> {
 protected:
  void TearDown() override { testing::clean_fastdds_shm(); }
};

TEST_P(EndpointTable, HoldsEveryEndpointTheStackCreates) {
  const auto iso = testing::isolate_dds();
  auto env = iso.env();
  env["CHASSIS_DDS"] = "cyclonedds";
  const std::string deployment = testing::source_path(std::string("deploy/") + GetParam().deployment);

  dds::ParticipantOptions o;
  o.vendor = dds::Vendor::CycloneDds;
  o.domain_id = iso.domain;
  o.partition = iso.partition;
  o.name = "endpoint_table_test";
  dds::Participant p(o);
  std::mutex m;
  std::map<std::string, std::string> names;  // participant GUID prefix -> name
  struct Seen {
    std::string prefix;
    dds::DiscoveredEndpoint::Kind kind;
    std::string topic;
  };
  std::vector<Seen> seen;
  p.watch_participants([&](const dds::DiscoveredParticipant& d) {
    std::lock_guard l(m);
    if (!d.name.empty()) names[d.guid] = d.name;
  });
  p.watch_discovery([&](const dds::DiscoveredEndpoint& e) {
    std::lock_guard l(m);
    if (e.alive) seen.push_back({e.guid.substr(0, 24), e.kind, e.topic});
  });

  testing::TempDir dir;
  const std::string teleop = dir.write(
      "teleop.yaml", "source: scenario\nrate_hz: 50\nscenario:\n  file: " +
                         testing::source_path("tests/data/experiments/3.1-short.yaml") +
                         "\n  wait_for_reader: true\n  wait_timeout_ms: 30000\n  at_end: hold\n");
  std::vector<std::string> args{testing::bin("chassis-launch"), deployment, "--quiet", "--no-color", "--log-dir",
                                dir.path() + "/logs", "--arg-for", "recorder=-o", "--arg-for",
                                "recorder=" + dir.path() + "/run.mcap"};
  if (std::string(GetParam().operator_role) == "teleop") args.insert(args.end(), {"--config-for", "teleop=" + teleop});
  Process launch(args, env);
  ASSERT_TRUE(launch.wait_for_output(GetParam().services_up, 60s)) << launch.output();
  Process status({testing::bin("chassis-status"), "--deployment", deployment, "--for", "3",
                  "--no-color"},
                 env);
  status.wait(30s);
  std::this_thread::sleep_for(2s);
  launch.stop(10s);

  std::lock_guard l(m);
  std::set<std::string> roles_seen;
  std::string unlisted;
  for (const auto& s : seen) {
    const auto it = names.find(s.prefix);
    if (it == names.end() || it->second == o.name) continue;
    const std::string service = it->second.substr(0, it->second.find('@'));
    const std::string role = service == "chassis-launch" ? "launcher" : service == "chassis-status" ? "status" : service;
    const auto* row = endpoints::find(role);
    ASSERT_NE(row, nullptr) << it->second << " has no row in the endpoint table";
    roles_seen.insert(role);
    const bool writer = s.kind == dds::DiscoveredEndpoint::Kind::Writer;
    const bool listed = writer ? endpoints::matches(row->writes, s.topic)
                               : (row->reads_everything || endpoints::matches(row->reads, s.topic));
    if (!listed) unlisted += "\n  " + it->second + (writer ? " writes " : " reads ") + s.topic;
  }
  EXPECT_EQ(unlisted, "") << "endpoints missing from libs/service/src/endpoints.cpp:" << unlisted;
  // Every program of the deployment was seen, so the check covered it.
  auto expected = GetParam().roles;
  expected.insert({GetParam().operator_role, "launcher", "status"});
  EXPECT_EQ(roles_seen, expected);
}

INSTANTIATE_TEST_SUITE_P(Deployments, EndpointTable,
                         ::testing::Values(Stack{"sim.yaml", "teleop", "all 7 services up",
                                                 {"sim", "distributor", "fuzzy_pid", "planner", "recorder", "bridge"}},
                                           Stack{"ros.yaml", "ros_adapter", "all 6 services up",
                                                 {"sim", "distributor", "fuzzy_pid", "planner", "recorder"}}),
                         [](const auto& i) { return std::string(i.param.operator_role); });

}  // namespace
}  // namespace chassis
