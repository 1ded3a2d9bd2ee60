// The CI subset of the fault-injection matrix (tools/faults, docs/fault_injection.md):
// one cell per finding of issue 11 that needs the whole stack, each on the
// sim stack of deploy/sim.yaml under chassis-launch driving 0.8 m/s, judged
// on the simulator's true speed against the bounds the shipped configuration
// implies. The full matrix (every service × every signal × both vendors, every
// motion topic × every value) is `chassis-faults`, a tool a person runs.
#include <gtest/gtest.h>

#include "cell.hpp"
#include "chassis/testing/process.hpp"

namespace chassis::faults {
namespace {

class FaultInjection : public ::testing::Test {
 protected:
  Result run(const Cell& c) {
    const auto iso = testing::isolate_dds();
    RunOptions o;
    o.bin_dir = testing::bin("chassis-launch");
    o.bin_dir = o.bin_dir.parent_path();
    o.deploy_dir = testing::source_path("deploy");
    o.out_dir = dir_.path();
    o.domain = iso.domain;
    o.partition_prefix = iso.partition;
    bounds_ = Bounds::from_deploy(o.deploy_dir);
    auto r = run_cell(c, bounds_, o);
    RecordProperty("speed_at_fault_mps", std::to_string(r.speed_at_fault));
    if (r.rest_s) RecordProperty("rest_s", std::to_string(*r.rest_s));
    if (r.rest_bound_s) RecordProperty("rest_bound_s", std::to_string(*r.rest_bound_s));
    RecordProperty("peak_after_mps", std::to_string(r.peak_after_mps));
    if (r.redrive_peak_mps) RecordProperty("redrive_peak_mps", std::to_string(*r.redrive_peak_mps));
    testing::clean_fastdds_shm();
    return r;
  }
  std::string notes(const Result& r) {
    std::string s = "logs: " + r.dir.string();
    for (const auto& n : r.notes) s += "\n  " + n;
    return s;
  }
  testing::TempDir dir_;
  Bounds bounds_;
};

// Finding 1: a killed fuzzy_pid stops the vehicle within the drives'
// watchdog and quick stop; the launcher restarts it and the vehicle does not
// drive off by itself; after the operator's reset it drives on without
// overshoot.
TEST_F(FaultInjection, ARestartedControllerDoesNotDriveOffByItself) {
  Cell c;
  c.vendor = "cyclonedds";
  c.kind = Cell::Kind::Signal;
  c.target = Target::FuzzyPid;
  c.fault = Fault::Kill;
  const auto r = run(c);
  std::string why;
  EXPECT_TRUE(r.pass(c, bounds_, &why)) << why << "\n" << notes(r);
  EXPECT_FALSE(r.motion_without_reset) << notes(r);
  ASSERT_TRUE(r.redrive_peak_mps) << notes(r);
  EXPECT_TRUE(r.redrive_reached) << "the stack did not drive again after the reset\n" << notes(r);
}

// Finding 2: huge wheel targets from a second publisher are refused at
// fuzzy_pid's door: the vehicle never goes faster than its setpoint.
TEST_F(FaultInjection, HugeWheelTargetsFromASecondPublisherAreRefused) {
  Cell c;
  c.vendor = "fastdds";
  c.kind = Cell::Kind::Rogue;
  c.topic = Topic::WheelTargets;
  c.value = Value::Huge;
  const auto r = run(c);
  std::string why;
  EXPECT_TRUE(r.pass(c, bounds_, &why)) << why << "\n" << notes(r);
  EXPECT_LE(r.peak_after_mps, bounds_.speed_mps + bounds_.band_mps) << notes(r);
}

// Finding 3: a second publisher disabling the drives makes the controller's
// command saturate while nothing follows; when it stops, no surge.
TEST_F(FaultInjection, DisabledDrivesLeaveNoSurgeBehind) {
  Cell c;
  c.vendor = "cyclonedds";
  c.kind = Cell::Kind::Rogue;
  c.topic = Topic::MotorCommands;
  c.value = Value::Disable;
  const auto r = run(c);
  std::string why;
  EXPECT_TRUE(r.pass(c, bounds_, &why)) << why << "\n" << notes(r);
}

// Finding 4: after the operator's e-stop, a second participant's reset edge
// and drive commands release nothing and move nothing.
TEST_F(FaultInjection, AStrangersResetDoesNotReleaseTheOperatorsEStop) {
  Cell c;
  c.vendor = "fastdds";
  c.kind = Cell::Kind::Release;
  c.release = Release::ForeignReset;
  const auto r = run(c);
  std::string why;
  EXPECT_TRUE(r.pass(c, bounds_, &why)) << why << "\n" << notes(r);
  EXPECT_FALSE(r.motion_without_reset) << notes(r);
}

// Finding 5: teleop frozen past the operator timeout and thawed does not
// resume motion: the planner waits for neutral.
TEST_F(FaultInjection, AThawedOperatorDoesNotResume) {
  Cell c;
  c.vendor = "cyclonedds";
  c.kind = Cell::Kind::Signal;
  c.target = Target::Teleop;
  c.fault = Fault::StopCont;
  const auto r = run(c);
  std::string why;
  EXPECT_TRUE(r.pass(c, bounds_, &why)) << why << "\n" << notes(r);
  EXPECT_FALSE(r.motion_without_reset) << notes(r);
}

// Finding 6: teleop (restart: never) dying mid-motion stops the host in
// order: e-stop, rest, then the vehicle interface last — the simulator is
// still there when the vehicle is at rest.
TEST_F(FaultInjection, TeleopDyingStopsTheHostWithTheVehicleAtRestFirst) {
  Cell c;
  c.vendor = "fastdds";
  c.kind = Cell::Kind::Signal;
  c.target = Target::Teleop;
  c.fault = Fault::Kill;
  const auto r = run(c);
  std::string why;
  EXPECT_TRUE(r.pass(c, bounds_, &why)) << why << "\n" << notes(r);
  EXPECT_TRUE(r.vehicle_stopped_at_end) << "the simulator's last true speed " << r.last_speed_mps << " m/s\n"
                                        << notes(r);
}

}  // namespace
}  // namespace chassis::faults
