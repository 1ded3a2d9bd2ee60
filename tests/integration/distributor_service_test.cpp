// The distributor process over DDS, and the service frame every process
// shares: configuration errors, start-up, diagnostics, clean shutdown.
#include <gtest/gtest.h>
#include <signal.h>

#include <mutex>
#include <thread>

#include "chassis/core/exit_code.hpp"
#include "chassis/dds/dds.hpp"
#include "chassis/service/service.hpp"
#include "chassis/service/topics.hpp"
#include "chassis/testing/process.hpp"

namespace chassis {
namespace {

using namespace std::chrono_literals;
using testing::Process;

std::string config_text(std::string_view max_speed = "3.0", std::string_view extra = "") {
  return "vehicle: " + testing::source_path("deploy/vehicles/table1.yaml") +
         "\n"
         "limits:\n"
         "  max_speed_mps: " +
         std::string(max_speed) +
         "\n"
         "  max_yaw_rate_radps: 1.5\n"
         "  max_accel_mps2: 3.0\n"
         "  max_yaw_accel_radps2: 3.0\n"
         "  max_wheel_speed_measured_radps: 30.0\n" +
         std::string(extra);
}

TEST(DistributorService, WrongTypeNamesFileLineAndKey) {
  testing::TempDir dir;
  const auto cfg = dir.write("distributor.yaml", config_text("fast"));
  Process p({testing::bin("distributor"), "--config", cfg}, testing::isolate_dds().env());
  EXPECT_EQ(p.wait(20s), exit_code::kConfig) << p.output();
  EXPECT_NE(p.output().find(cfg + ":3: limits.max_speed_mps: expected a number in [0.01, 5], got 'fast'"), std::string::npos)
      << p.output();
}

TEST(DistributorService, UnknownKeyIsAnError) {
  testing::TempDir dir;
  const auto cfg = dir.write("distributor.yaml", config_text("3.0", "setpoint_timeout_msec: 100\n"));
  Process p({testing::bin("distributor"), "--config", cfg}, testing::isolate_dds().env());
  EXPECT_EQ(p.wait(20s), exit_code::kConfig) << p.output();
  EXPECT_NE(p.output().find(":8: setpoint_timeout_msec: unknown key"), std::string::npos) << p.output();
  EXPECT_NE(p.output().find("setpoint_timeout_ms"), std::string::npos) << "no suggestion\n" << p.output();
}

TEST(DistributorService, MissingConfigFileIsAnError) {
  Process p({testing::bin("distributor"), "--config", "/nonexistent/d.yaml"}, testing::isolate_dds().env());
  EXPECT_EQ(p.wait(20s), exit_code::kConfig) << p.output();
  EXPECT_NE(p.output().find("/nonexistent/d.yaml"), std::string::npos) << p.output();
}

TEST(DistributorService, DistributesOverDdsRefusesNaNAndStopsOnSigterm) {
  const auto iso = testing::isolate_dds();
  testing::TempDir dir;
  Process svc({testing::bin("distributor"), "--config", dir.write("d.yaml", config_text())}, iso.env());
  ASSERT_TRUE(svc.wait_for_output("distributor ready", 20s)) << svc.output();

  dds::ParticipantOptions o;
  o.domain_id = iso.domain;
  o.partition = iso.partition;
  o.name = "test";
  dds::Participant p(o);
  std::mutex m;
  std::vector<msg::WheelTargets> targets;
  std::vector<msg::Odometry> odom;
  std::vector<msg::Diagnostic> diags;
  auto rt = topics::reader(p, topics::wheel_targets, [&](const msg::WheelTargets& t, const dds::SampleInfo&) {
    std::lock_guard l(m);
    targets.push_back(t);
  });
  auto ro = topics::reader(p, topics::odometry, [&](const msg::Odometry& t, const dds::SampleInfo&) {
    std::lock_guard l(m);
    odom.push_back(t);
  });
  auto rd = topics::reader(p, topics::diagnostics, [&](const msg::Diagnostic& t, const dds::SampleInfo&) {
    std::lock_guard l(m);
    diags.push_back(t);
  });
  auto wsp = topics::writer(p, topics::body_setpoint);
  auto wws = topics::writer(p, topics::wheel_state);
  auto count = [&](auto& v) {
    std::lock_guard l(m);
    return v.size();
  };
  auto until = [&](auto pred) {
    const auto end = std::chrono::steady_clock::now() + 20s;
    while (!pred() && std::chrono::steady_clock::now() < end) std::this_thread::sleep_for(20ms);
    return pred();
  };

  msg::BodySetpoint sp{};
  sp.enable = true;
  sp.vx_mps = 1.0;
  // Volatile topics: repeat until the distributor's reader has matched.
  ASSERT_TRUE(until([&] {
    wsp.write(sp);
    return count(targets) > 0;
  })) << svc.output();
  {
    std::lock_guard l(m);
    EXPECT_NEAR(targets.back().speed_radps[0], 1.0 / 0.225, 1e-9);
    EXPECT_EQ(targets.back().header.source, "distributor@" + service::host_name());
  }

  std::this_thread::sleep_for(300ms);  // let the retries still in flight arrive
  sp.vx_mps = std::numeric_limits<double>::quiet_NaN();
  const auto before = count(targets);
  wsp.write(sp);
  ASSERT_TRUE(until([&] {
    std::lock_guard l(m);
    for (auto& d : diags) {
      if (d.key == "body_setpoint.not_finite") return true;
    }
    return false;
  })) << svc.output();
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(count(targets), before) << "a NaN setpoint reached the wheels";

  msg::WheelState ws{};
  ws.speed_radps = {2, 2, 2, 2};
  ASSERT_TRUE(until([&] {
    wws.write(ws);
    return count(odom) > 0;
  }));
  {
    std::lock_guard l(m);
    EXPECT_NEAR(odom.back().vx_mps, 2 * 0.225, 1e-9);
  }

  const auto t0 = std::chrono::steady_clock::now();
  svc.signal(SIGTERM);
  EXPECT_EQ(svc.wait(5s), exit_code::kOk) << svc.output();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 3s);
}

}  // namespace
}  // namespace chassis
