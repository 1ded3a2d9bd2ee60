// Who may release an e-stop (libs/service EStopMonitor, docs/safety.md),
// over real DDS participants in this process: a release written under
// another service's name is refused (issue 11, finding 4); the engaging
// writer's own release, and a restarted process's release after an
// operator's reset, are applied; a late joiner reads a released e-stop as
// released.
#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <thread>

#include "chassis/dds/dds.hpp"
#include "chassis/service/authority.hpp"
#include "chassis/service/estop.hpp"
#include "chassis/service/topics.hpp"
#include "chassis/testing/process.hpp"

namespace chassis::service {
namespace {

using namespace std::chrono_literals;

class EStopAuthority : public ::testing::TestWithParam<dds::Vendor> {
 protected:
  std::unique_ptr<dds::Participant> participant(const std::string& name) {
    dds::ParticipantOptions o;
    o.vendor = GetParam();
    o.domain_id = iso_.domain;
    o.partition = iso_.partition;
    o.name = name;
    return std::make_unique<dds::Participant>(o);
  }
  std::unique_ptr<EStopMonitor> monitor(dds::Participant& p) {
    return std::make_unique<EStopMonitor>(
        p, nullptr, std::string{},
        [this](const std::string& why) {
          std::lock_guard l(m_);
          refusals_.push_back(why);
        },
        Operators({"teleop"}));
  }
  static bool eventually(const std::function<bool()>& f, std::chrono::milliseconds t = 5s) {
    const auto end = std::chrono::steady_clock::now() + t;
    while (std::chrono::steady_clock::now() < end) {
      if (f()) return true;
      std::this_thread::sleep_for(10ms);
    }
    return f();
  }
  template <class W>
  static void wait_matched(const W& w, int n) {
    ASSERT_TRUE(eventually([&] { return w.matched() >= n; })) << "writer never matched";
  }
  std::size_t refusals() {
    std::lock_guard l(m_);
    return refusals_.size();
  }

  testing::DdsIsolation iso_ = testing::isolate_dds();
  std::mutex m_;
  std::vector<std::string> refusals_;
};

TEST_P(EStopAuthority, AReleaseUnderAnotherServicesNameIsRefused) {
  auto vehicle = participant("sim@local");
  auto mon = monitor(*vehicle);
  auto planner = participant("planner@local");
  EStopSwitch planner_estop(*planner);
  auto rogue = participant("rogue@laptop");
  auto forged = topics::writer(*rogue, topics::estop);
  wait_matched(forged, 1);

  planner_estop.engage("e-stop button (teleop@local)");
  ASSERT_TRUE(eventually([&] { return mon->engaged(); }));
  // The stranger writes the planner's release under the planner's name.
  msg::EStop e{};
  e.header.source = "planner@local";
  e.header.seq = 99;
  e.engaged = false;
  forged.write_unstamped(e);
  EXPECT_TRUE(eventually([&] { return refusals() > 0; })) << "the refusal was not reported";
  std::this_thread::sleep_for(300ms);
  EXPECT_TRUE(mon->engaged()) << "a release written under another service's name released the e-stop";
  // The planner's own release (its writer, after the operator's reset) is applied.
  planner_estop.release();
  EXPECT_TRUE(eventually([&] { return !mon->engaged(); }));
}

TEST_P(EStopAuthority, ARestartedProcessReleasesOnlyAfterAnOperatorsReset) {
  auto vehicle = participant("sim@local");
  auto mon = monitor(*vehicle);
  {
    auto first = participant("planner@local");
    EStopSwitch s(*first);
    s.engage("e-stop button");
    ASSERT_TRUE(eventually([&] { return mon->engaged(); }));
  }  // the planner dies; its e-stop stays in force
  auto second = participant("planner@local");
  EStopSwitch s2(*second);
  auto teleop = participant("teleop@local");
  auto input = topics::writer(*teleop, topics::operator_input);
  wait_matched(input, 1);
  std::this_thread::sleep_for(200ms);
  s2.release();  // a new writer under the same name, no reset yet
  std::this_thread::sleep_for(300ms);
  EXPECT_TRUE(mon->engaged()) << "a new writer released without a reset";
  // The operator's reset within the confirmation window applies it.
  msg::OperatorInput in{};
  in.reset = true;
  input.write(in);
  EXPECT_TRUE(eventually([&] { return !mon->engaged(); })) << "the reset did not confirm the pending release";
}

TEST_P(EStopAuthority, AStrangersResetConfirmsNothing) {
  auto vehicle = participant("sim@local");
  auto mon = monitor(*vehicle);
  std::unique_ptr<dds::Participant> gone = participant("fuzzy_pid@local");
  auto s = std::make_unique<EStopSwitch>(*gone);
  s->engage("wheel targets lost");
  ASSERT_TRUE(eventually([&] { return mon->engaged(); }));
  s.reset();
  gone.reset();
  auto rogue = participant("rogue@laptop");
  auto input = topics::writer(*rogue, topics::operator_input);
  auto forged = topics::writer(*rogue, topics::estop);
  wait_matched(input, 1);
  wait_matched(forged, 1);
  msg::OperatorInput in{};
  in.reset = true;
  input.write(in);  // rogue@laptop: no operator
  msg::EStop e{};
  e.header.source = "fuzzy_pid@local";
  e.engaged = false;
  forged.write_unstamped(e);
  std::this_thread::sleep_for(500ms);
  EXPECT_TRUE(mon->engaged());
}

TEST_P(EStopAuthority, ALateJoinerReadsAReleasedEStopAsReleased) {
  auto planner = participant("planner@local");
  EStopSwitch s(*planner);
  s.engage("e-stop button");
  s.release();
  auto vehicle = participant("sim@local");
  std::atomic<int> changes{0};
  EStopMonitor mon(*vehicle, [&](bool, const std::string&) { ++changes; }, {}, {}, Operators({"teleop"}));
  std::this_thread::sleep_for(1s);
  EXPECT_FALSE(mon.engaged()) << "the history's release was not applied";
}

INSTANTIATE_TEST_SUITE_P(BothVendors, EStopAuthority, ::testing::Values(dds::Vendor::CycloneDds, dds::Vendor::FastDds),
                         [](const auto& info) { return std::string(dds::to_string(info.param)); });

}  // namespace
}  // namespace chassis::service
