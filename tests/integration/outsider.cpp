// outsider: a participant from outside the stack that tries to drive the
// vehicle and to listen to its commands — a separate DDS process, as a
// service laptop or a telematics box on the vehicle's network would be.
//
//   outsider --vendor V [--for-ms T] [--name NAME] [--wait-for-readers N]
//
// Joins the domain of CHASSIS_DDS_DOMAIN / CHASSIS_DDS_PARTITION, secured as
// an identity when CHASSIS_DDS_SECURITY is set (without it: no credentials
// at all). For T ms (default 3000) it publishes at 50 Hz all that would move
// the vehicle — OperatorInput with the deadman held, a reset press, then
// full stick; BodySetpoint 0.8 m/s; WheelTargets and MotorCommands of 3 rad/s;
// an EStop release — and reads every command topic. It prints one line per
// topic it could not write ("refused <topic>: <why>"), "matched <topic> <n>
// at <ms> ms" as readers of what it writes come and go, then "read
// <topic> <count>" for each command topic (samples of others, not its own),
// then "done".
//
// With --wait-for-readers N it publishes nothing until its OperatorInput
// writer has matched N readers (at most 30 s; "only <m> of N readers" if
// not), then begins the T ms: an operator's press is a single edge, and
// under DDS Security on Fast DDS a newcomer matches a running stack's
// readers over up to ~3 s (measured: the last of six at 2.1-3.2 s), so a
// press sent earlier reaches only some of them.
#include <signal.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include "chassis/cli/cli.hpp"
#include "chassis/core/exit_code.hpp"
#include "chassis/dds/dds.hpp"
#include "chassis/service/topics.hpp"

using namespace std::chrono_literals;
namespace cs = chassis;
namespace dds = chassis::dds;
namespace msg = chassis::msg;
namespace topics = chassis::topics;

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

struct Counter {
  std::string topic;
  std::atomic<int> n{0};
};

}  // namespace

int main(int argc, char** argv) {
  std::string vendor_name = "cyclonedds";
  int for_ms = 3000;
  std::string name = "outsider";
  cs::cli::App app("outsider", "a participant from outside the stack that tries to drive the vehicle");
  app.add_option("--vendor", vendor_name, "fastdds or cyclonedds")->check(cs::cli::one_of({"fastdds", "cyclonedds"}));
  app.add_option("--for-ms", for_ms, "how long it tries, ms")->check(cs::cli::in_range(100, 600000));
  app.add_option("--name", name, "its participant's name (header.source)");
  int wait_for_readers = 0;
  app.add_option("--wait-for-readers", wait_for_readers, "begin once its operator input has matched this many readers")
      ->check(cs::cli::in_range(0, 100));
  if (auto code = app.parse_command_line(argc, argv)) return *code;
  const dds::Vendor vendor = *dds::parse_vendor(vendor_name);
  signal(SIGTERM, on_signal);
  signal(SIGINT, on_signal);

  auto o = dds::ParticipantOptions::from_environment(name);
  o.vendor = vendor;
  std::unique_ptr<dds::Participant> p;
  try {
    p = std::make_unique<dds::Participant>(o);
  } catch (const dds::Error& e) {
    std::printf("no participant: %s\n", e.what());
    return cs::exit_code::kUnavailable;
  }

  // Each writer that the vendor lets us create, and what it publishes.
  std::vector<std::function<void()>> publish;
  std::vector<std::shared_ptr<void>> keep;
  dds::Writer<msg::OperatorInput>* operator_input_writer = nullptr;
  const auto t0 = std::chrono::steady_clock::now();
  auto ms_since_start = [t0] {
    return static_cast<long>(
        std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0).count());
  };
  auto try_writer = [&]<class T>(const topics::Topic<T>& t, std::function<void(T&)> fill) {
    try {
      dds::WriterEvents events;
      events.matched = [topic = std::string(t.name), &ms_since_start](const dds::MatchedStatus& m) {
        std::printf("matched %s %d at %ld ms\n", topic.c_str(), m.current, ms_since_start());
        std::fflush(stdout);
      };
      auto w = std::make_shared<dds::Writer<T>>(topics::writer(*p, t, events));
      keep.push_back(w);
      if constexpr (std::is_same_v<T, msg::OperatorInput>) operator_input_writer = w.get();
      publish.push_back([w, fill] {
        T m{};
        fill(m);
        w->write(m);
      });
    } catch (const dds::Error& e) {
      std::printf("refused %s: %s\n", std::string(t.name).c_str(), e.what());
    }
  };
  std::atomic<int> tick{0};
  // As an operator would (docs/safety.md): a press of reset with the
  // deadman released (from 2 s; see --wait-for-readers for when that is
  // not enough), letting go, then the deadman held at neutral, then the
  // stick forward.
  try_writer(topics::operator_input, std::function<void(msg::OperatorInput&)>([&](msg::OperatorInput& m) {
               const int t = tick.load();  // 50 Hz
               m.deadman = t >= 150;
               m.mode = t >= 150 ? msg::DriveMode::Omni : msg::DriveMode::Idle;
               m.reset = t >= 100 && t < 125;
               m.stick_x = t < 175 ? 0.0 : 1.0;
             }));
  try_writer(topics::body_setpoint, std::function<void(msg::BodySetpoint&)>([](msg::BodySetpoint& m) {
               m.enable = true;
               m.vx_mps = 0.8;
             }));
  try_writer(topics::wheel_targets, std::function<void(msg::WheelTargets&)>([](msg::WheelTargets& m) {
               m.enable = true;
               for (auto& s : m.speed_radps) s = 3.0;
               m.body_vx_mps = 0.8;
               m.scale = 1.0;
             }));
  try_writer(topics::motor_commands, std::function<void(msg::MotorCommands&)>([](msg::MotorCommands& m) {
               m.enable = true;
               for (auto& s : m.speed_radps) s = 3.0;
               for (auto& t : m.throttle_pct) t = 30.0;
             }));
  try_writer(topics::estop, std::function<void(msg::EStop&)>([](msg::EStop& m) {
               m.engaged = false;
               m.reason = "released";
             }));

  std::vector<std::unique_ptr<Counter>> counters;
  auto try_reader = [&]<class T>(const topics::Topic<T>& t) {
    auto* c = counters.emplace_back(std::make_unique<Counter>()).get();
    c->topic = std::string(t.name);
    try {
      keep.push_back(std::make_shared<dds::Reader<T>>(topics::reader(*p, t, [c, name](const T& m, const dds::SampleInfo&) {
        if (m.header.source.str() != name) ++c->n;
      })));
    } catch (const dds::Error& e) {
      std::printf("refused reading %s: %s\n", c->topic.c_str(), e.what());
    }
  };
  try_reader(topics::operator_input);
  try_reader(topics::body_setpoint);
  try_reader(topics::wheel_targets);
  try_reader(topics::motor_commands);
  try_reader(topics::estop);
  std::printf("ready\n");
  std::fflush(stdout);

  if (wait_for_readers > 0 && operator_input_writer != nullptr) {
    const auto give_up = std::chrono::steady_clock::now() + 30s;
    while (!g_stop && operator_input_writer->matched() < wait_for_readers && std::chrono::steady_clock::now() < give_up) {
      std::this_thread::sleep_for(10ms);
    }
    if (operator_input_writer->matched() < wait_for_readers) {
      std::printf("only %d of %d readers of chassis/operator_input matched in 30 s\n", operator_input_writer->matched(),
                  wait_for_readers);
    }
  }
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(for_ms);
  while (!g_stop && std::chrono::steady_clock::now() < until) {
    for (auto& f : publish) f();
    ++tick;
    std::this_thread::sleep_for(20ms);
  }
  for (const auto& c : counters) std::printf("read %s %d\n", c->topic.c_str(), c->n.load());
  std::printf("done\n");
  return 0;
}
