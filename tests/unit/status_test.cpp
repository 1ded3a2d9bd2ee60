// chassis-status's judging (tools/status/status.hpp) and the clock offset
// estimate it and the launcher share (tools/launcher/clock_offset.hpp),
// without DDS: what was heard in, verdicts and problems out.
#include <gtest/gtest.h>

#include <algorithm>

#include "chassis/testing/process.hpp"
#include "clock_offset.hpp"
#include "deployment.hpp"
#include "status.hpp"

namespace chassis::status {
namespace {

constexpr std::int64_t kS = 1'000'000'000;
constexpr std::int64_t kMs = 1'000'000;

TEST(ClockOffset, TheLeastDelayedSampleInTheWindowGivesTheOffset) {
  launcher::ClockOffsetEstimator e(std::chrono::seconds(10));
  // A host 12 ms ahead; one-way latencies 0.3, 4 and 0.1 ms.
  const std::int64_t offset = 12 * kMs;
  std::int64_t now = 100 * kS;
  for (const std::int64_t latency : {std::int64_t{300'000}, 4 * kMs, std::int64_t{100'000}}) {
    const std::int64_t receive = now;
    const std::int64_t stamp = receive - latency + offset;
    e.add("far", stamp, receive, now);
    now += kS;
  }
  const auto est = e.estimate("far", now);
  ASSERT_TRUE(est);
  EXPECT_NEAR(est->offset_ms, 12.0 - 0.1, 1e-9) << "the offset less the smallest latency";
  EXPECT_EQ(est->samples, 3);
  EXPECT_TRUE(est->conclusive());
  // Older than the window: forgotten.
  EXPECT_FALSE(e.estimate("far", now + 11 * kS));
  EXPECT_FALSE(e.estimate("nowhere", now));
}

TEST(ClockOffset, ALateJoinersLatchedSampleDoesNotMakeAClockLookBehind) {
  launcher::ClockOffsetEstimator e;
  // The first sample was written 80 ms before discovery delivered it; the rest are live.
  e.add("far", 0, 80 * kMs, kS);
  EXPECT_FALSE(e.estimate("far", kS)->conclusive());
  e.add("far", 1000 * kMs, 1000 * kMs + 200'000, 2 * kS);
  e.add("far", 2000 * kMs, 2000 * kMs + 150'000, 3 * kS);
  EXPECT_NEAR(e.estimate("far", 3 * kS)->offset_ms, -0.15, 1e-9);
}

TEST(ClockOffset, HostOfSource) {
  EXPECT_EQ(launcher::host_of_source("fuzzy_pid@controller"), "controller");
  EXPECT_EQ(launcher::host_of_source("a@b@c"), "c");
  EXPECT_EQ(launcher::host_of_source("nohost"), "");
}

msg::ChildStatus child(const char* name, msg::ChildState state, int restarts = 0, int code = -1, int signal = 0) {
  msg::ChildStatus c{};
  c.service = name;
  c.state = state;
  c.pid = state == msg::ChildState::Running ? 100 : 0;
  c.restarts = static_cast<std::uint32_t>(restarts);
  c.last_exit_code = code;
  c.last_signal = signal;
  c.required = true;
  return c;
}

void report(Observed& o, const char* service, const char* host, msg::ServiceState state, std::int64_t at) {
  msg::ServiceStatus s{};
  s.header.source = std::string(service) + "@" + host;
  s.service = service;
  s.host = host;
  s.pid = 4242;
  s.vendor = "cyclonedds";
  s.state = state;
  s.start_stamp_ns = 1;
  o.services[s.header.source.str()] = {s, at};
}

const ServiceRow& row(const Report& r, const std::string& host, const std::string& service) {
  for (const auto& h : r.hosts) {
    if (h.name != host) continue;
    for (const auto& s : h.services) {
      if (s.name == service) return s;
    }
  }
  throw std::runtime_error("no row " + host + "/" + service);
}

TEST(Status, VerdictsFromTheLauncherAndTheProcessesOwnReports) {
  testing::TempDir dir;
  const auto file = dir.write("d.yaml",
                              "name: t\nhosts:\n  ctl: {address: 10.0.0.1}\n  ops: {address: 10.0.0.2}\n"
                              "services:\n"
                              "  sim: {host: ctl, executable: distributor}\n"
                              "  distributor: {host: ctl}\n"
                              "  fuzzy_pid: {host: ctl, executable: distributor}\n"
                              "  teleop: {host: ctl, executable: distributor, restart: never}\n"
                              "  gone: {host: ctl, executable: distributor}\n"
                              "  planner: {host: ops, executable: distributor}\n"
                              "  silent: {host: ops, executable: distributor}\n"
                              "  absent: {host: ops, executable: distributor}\n");
  const auto d = launcher::load_deployment(file, testing::bin(""));
  const std::int64_t now = 1000 * kS;
  Observed o;
  msg::LauncherStatus l{};
  l.host = "ctl";
  l.pid = 7;
  const msg::ChildStatus children[] = {
      child("sim", msg::ChildState::Running),
      child("distributor", msg::ChildState::Restarting, 1, -1, 9),
      child("fuzzy_pid", msg::ChildState::Starting),
      child("teleop", msg::ChildState::Exited, 0, 0),
      child("gone", msg::ChildState::GaveUp, 3, 70),
  };
  l.count = std::size(children);
  for (std::size_t i = 0; i < std::size(children); ++i) l.children[i] = children[i];
  o.launchers["ctl"] = {l, now - 500 * kMs};
  report(o, "sim", "ctl", msg::ServiceState::Ready, now - 200 * kMs);
  // No launcher on ops (systemd, or by hand): the processes' word only.
  report(o, "planner", "ops", msg::ServiceState::Ready, now - 900 * kMs);
  report(o, "silent", "ops", msg::ServiceState::Ready, now - 5 * kS);
  // Something nobody expected.
  report(o, "extra", "ops", msg::ServiceState::Ready, now);

  Settings settings;
  settings.local_host = "ops";
  const auto r = evaluate(o, &d, settings, now, 2000 * kS);
  EXPECT_EQ(row(r, "ctl", "sim").verdict, Verdict::Up);
  EXPECT_EQ(row(r, "ctl", "distributor").verdict, Verdict::Down);
  EXPECT_EQ(row(r, "ctl", "distributor").state, "restarting (killed by KILL, restart 1)");
  EXPECT_EQ(row(r, "ctl", "distributor").restarts, 1);
  EXPECT_EQ(row(r, "ctl", "fuzzy_pid").verdict, Verdict::Starting);
  EXPECT_EQ(row(r, "ctl", "teleop").verdict, Verdict::Finished);
  EXPECT_EQ(row(r, "ctl", "gone").verdict, Verdict::Down);
  EXPECT_EQ(row(r, "ctl", "gone").state, "gave up after 3 restarts (exit 70)");
  EXPECT_EQ(row(r, "ops", "planner").verdict, Verdict::Up);
  EXPECT_EQ(row(r, "ops", "planner").restarts, -1) << "unknown without a launcher";
  EXPECT_EQ(row(r, "ops", "silent").verdict, Verdict::Down);
  EXPECT_EQ(row(r, "ops", "silent").state, "silent 5.0 s");
  EXPECT_EQ(row(r, "ops", "absent").verdict, Verdict::Missing);
  EXPECT_FALSE(row(r, "ops", "extra").expected);
  // distributor, gone, silent, absent.
  EXPECT_EQ(r.problems.size(), 4u) << render(r, false);
  const std::string text = render(r, false);
  EXPECT_NE(text.find("host ops 10.0.0.2 (this host)  launcher not heard"), std::string::npos) << text;
  EXPECT_NE(text.find("4 problems:"), std::string::npos) << text;
}

TEST(Status, ASilentLauncherIsNotBelievedAndEverythingFineIsNoProblem) {
  const std::int64_t now = 1000 * kS;
  Observed o;
  msg::LauncherStatus l{};
  l.host = "h";
  l.count = 1;
  l.children[0] = child("a", msg::ChildState::Running);
  o.launchers["h"] = {l, now - 10 * kS};  // its host went away
  Settings settings;
  auto r = evaluate(o, nullptr, settings, now, now);
  ASSERT_EQ(r.hosts.size(), 1u);
  EXPECT_EQ(r.hosts[0].launcher, "silent 10.0 s");
  EXPECT_TRUE(r.problems.empty()) << "without a deployment, a silent launcher's children are not known";

  o.launchers["h"].received_ns = now;
  report(o, "a", "h", msg::ServiceState::Ready, now);
  r = evaluate(o, nullptr, settings, now, now);
  EXPECT_EQ(row(r, "h", "a").verdict, Verdict::Up);
  EXPECT_TRUE(r.problems.empty());
  EXPECT_NE(render(r, false).find("all expected services up"), std::string::npos);
}

// Issue 11 item 1: a restarted controller's "waiting for reset" is shown
// beside it, whether a launcher reports it or not.
TEST(Status, WhatAServiceHoldsTheVehicleForIsShown) {
  const std::int64_t now = 1000 * kS;
  Observed o;
  report(o, "fuzzy_pid", "h", msg::ServiceState::Ready, now);
  o.services["fuzzy_pid@h"].msg.holding = "restarted, waiting for reset";
  Settings settings;
  auto r = evaluate(o, nullptr, settings, now, now);
  EXPECT_EQ(row(r, "h", "fuzzy_pid").verdict, Verdict::Up);
  EXPECT_EQ(row(r, "h", "fuzzy_pid").holding, "restarted, waiting for reset");
  EXPECT_NE(render(r, false).find("    holds the vehicle: restarted, waiting for reset"), std::string::npos)
      << render(r, false);
  msg::LauncherStatus l{};
  l.host = "h";
  l.count = 1;
  l.children[0] = child("fuzzy_pid", msg::ChildState::Running);
  o.launchers["h"] = {l, now};
  r = evaluate(o, nullptr, settings, now, now);
  EXPECT_EQ(row(r, "h", "fuzzy_pid").holding, "restarted, waiting for reset");
  o.services["fuzzy_pid@h"].msg.holding = "";
  r = evaluate(o, nullptr, settings, now, now);
  EXPECT_EQ(row(r, "h", "fuzzy_pid").holding, "");
}

TEST(Status, AClockOffBeyondTheThresholdIsAProblemAndTheEStopIsShown) {
  const std::int64_t now = 1000 * kS;
  Observed o;
  report(o, "a", "far", msg::ServiceState::Ready, now);
  for (int i = 0; i < 3; ++i) {
    msg::MessageHeader h{};
    h.source = "a@far";
    h.stamp_ns = now + 20 * kMs + i * kS;  // 20 ms ahead
    o.stamp(h, now + i * kS, now + i * kS);
  }
  msg::EStop e{};
  e.engaged = true;
  e.reason = "wheel targets lost";
  o.estops["fuzzy_pid@far"] = e;
  Settings settings;
  const auto r = evaluate(o, nullptr, settings, now + 2 * kS, now + 2 * kS);
  ASSERT_EQ(r.problems.size(), 1u);
  EXPECT_EQ(r.problems[0], "far: clock +20.0 ms from this host's (limit 5.0 ms)");
  ASSERT_EQ(r.estops.size(), 1u);
  EXPECT_EQ(r.estops[0], "fuzzy_pid@far: wheel targets lost");
  EXPECT_NE(render(r, false).find("e-stop: ENGAGED by fuzzy_pid@far: wheel targets lost"), std::string::npos);
}

}  // namespace
}  // namespace chassis::status

namespace chassis::status {
namespace {

// DDS Security per host from the processes' reports, each identity's end,
// and the participants on the domain that are not the deployment's.
TEST(Status, SecurityPerHostIdentityExpiryAndStrangers) {
  testing::TempDir dir;
  const auto file = dir.write("d.yaml",
                              "name: t\nhosts:\n  ctl: {address: 10.0.0.1}\n  ops: {address: 10.0.0.2}\n"
                              "services:\n"
                              "  sim: {host: ctl, executable: distributor}\n"
                              "  distributor: {host: ctl}\n"
                              "  planner: {host: ops, executable: distributor}\n"
                              "  teleop: {host: ops, executable: distributor}\n");
  const auto d = launcher::load_deployment(file, testing::bin(""));
  const std::int64_t now = 1000 * kS, wall = 2'000'000'000LL * kS;
  const std::int64_t day = 86400 * kS;
  Observed o;
  o.self = "chassis-status@ops";
  for (const char* s : {"sim", "distributor"}) report(o, s, "ctl", msg::ServiceState::Ready, now - 100 * kMs);
  for (const char* s : {"planner", "teleop"}) report(o, s, "ops", msg::ServiceState::Ready, now - 100 * kMs);
  // ctl secured, one identity ending in 10 days; ops: one process without.
  o.services["sim@ctl"].msg.identity_not_after_ns = wall + 300 * day;
  o.services["distributor@ctl"].msg.identity_not_after_ns = wall + 10 * day;
  o.services["planner@ops"].msg.identity_not_after_ns = wall + 300 * day;
  o.participants["01"] = {"sim@ctl", "sim@ctl", false};
  o.participants["02"] = {"recorder-less@ctl", "", false};                  // not the deployment's
  o.participants["03"] = {"planner@ops/recording", "planner@ops", false};   // a second participant of planner
  o.participants["04"] = {"", "", true};                                    // refused by authentication
  o.participants["05"] = {"chassis-status@ops", "status@ops", false};       // this tool
  Settings s;
  s.local_host = "ops";
  const auto r = evaluate(o, &d, s, now, wall);
  EXPECT_EQ(r.hosts[0].security, "on");
  EXPECT_EQ(r.hosts[1].security, "mixed");
  const auto has = [&](const std::string& needle) {
    return std::any_of(r.problems.begin(), r.problems.end(), [&](const auto& p) { return p.find(needle) != std::string::npos; });
  };
  EXPECT_TRUE(has("ops: DDS Security on for some processes and off for others"));
  EXPECT_TRUE(has("distributor@ctl: its identity expires in 10.0 days"));
  EXPECT_FALSE(has("sim@ctl: its identity"));
  ASSERT_EQ(r.strangers.size(), 2u);
  EXPECT_EQ(r.strangers[0], "recorder-less@ctl (GUID 02)");
  EXPECT_EQ(r.strangers[1], "GUID 04: refused by authentication (no valid identity)");
  const std::string text = render(r, false);
  EXPECT_NE(text.find("DDS Security on"), std::string::npos) << text;
  EXPECT_NE(text.find("identity sim@ctl until "), std::string::npos) << text;
  EXPECT_NE(text.find("2 participants not of the deployment:"), std::string::npos) << text;
}

}  // namespace
}  // namespace chassis::status
