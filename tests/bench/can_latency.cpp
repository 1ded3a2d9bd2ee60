// can_latency: how long a MotorCommands sample takes to become its frames on
// the bus — DDS delivery, the gateway's I/O thread, encoding, the bus.
//
//   can_latency in-process [--vendor cyclonedds|fastdds] [--samples N] [--rate HZ]
//       The real Gateway core, I/O loop and hand-off to the publisher thread
//       (services/can_gateway) in this process, behind a DDS reader in a
//       participant of its own, four simulated CiA 402 drives on the
//       in-process bus, and a bus listener whose frames carry the bus's
//       delivery time. DDS crosses loopback UDP between the two
//       participants, as between two processes.
//
//   can_latency socketcan IFACE [--vendor V] [--samples N] [--rate HZ]
//       Against a running can_gateway process (and its drives) on IFACE, in
//       the DDS domain and partition of the environment (CHASSIS_DDS_*):
//       frames are timed by the kernel's receive timestamp on a raw socket.
//
// Each sample commands a distinct speed on wheel 1, which comes back in
// RPDO1's target velocity (deploy/drives/cia402_velocity.yaml, 30:1): the
// first frame carrying it ends that sample's latency. Times are
// CLOCK_MONOTONIC, taken just before the DDS write and at the frame.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <mutex>
#include <numbers>
#include <string>
#include <thread>
#include <vector>

#include "chassis/can/socketcan.hpp"
#include "chassis/can/virtual_bus.hpp"
#include "chassis/canopen_sim/network.hpp"
#include "chassis/cli/cli.hpp"
#include "chassis/core/clock.hpp"
#include "chassis/core/exit_code.hpp"
#include "chassis/dds/dds.hpp"
#include "chassis/service/topics.hpp"
#include "gateway.hpp"
#include "handoff.hpp"
#include "io_loop.hpp"

#ifndef CHASSIS_SOURCE_DIR
#error "CHASSIS_SOURCE_DIR must be defined by the build"
#endif

using namespace std::chrono_literals;
namespace cs = chassis;

namespace {

constexpr int kLevels = 400;  // distinct speeds before they repeat
constexpr double kGear = 30.0;

double wheel_speed(int k) { return 0.01 * (1 + k % kLevels); }
int rpm_of(int k) { return static_cast<int>(std::nearbyint(wheel_speed(k) * kGear * 60.0 / (2 * std::numbers::pi))); }

struct Outputs final : cs::can_gateway::Outputs {
  std::atomic<bool> running{false};
  void wheel_state(cs::msg::WheelState&) override {}
  void diagnostic(cs::msg::DiagnosticLevel l, const std::string& key, std::uint32_t, const std::string& m) override {
    if (l >= cs::msg::DiagnosticLevel::Error) std::fprintf(stderr, "can_latency: gateway: %s: %s\n", key.c_str(), m.c_str());
  }
  void estop(bool, const std::string&) override {}
  void started() override { running = true; }
};

struct Timing {
  std::mutex m;
  std::map<int, std::int64_t> sent;  // rpm -> send time of the sample now carrying it
  std::vector<double> latency_us;
  int last_rpm = -1;
  void on_frame(const cs::can::Frame& f) {
    // RPDO1 of wheel 1 (node 0x21): controlword, then target velocity int32 rpm.
    if (f.id != 0x221 || f.dlc < 6) return;
    std::int32_t rpm = 0;
    std::memcpy(&rpm, f.data.data() + 2, 4);
    std::lock_guard l(m);
    if (rpm == last_rpm) return;  // a repetition, not a new sample
    last_rpm = rpm;
    auto it = sent.find(rpm);
    if (it == sent.end()) return;
    latency_us.push_back(static_cast<double>(f.stamp_ns - it->second) * 1e-3);
    sent.erase(it);
  }
};

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size()))) - 1;
  return v[std::min(i, v.size() - 1)];
}

cs::dds::ParticipantOptions options(const std::string& name, const std::string& vendor) {
  auto o = cs::dds::ParticipantOptions::from_environment(name);
  if (!vendor.empty()) o.vendor = *cs::dds::parse_vendor(vendor);
  return o;
}

// Publishes the samples at `rate` and waits for their frames.
int measure(cs::dds::Writer<cs::msg::MotorCommands>& w, Timing& t, int samples, double rate, const char* what) {
  cs::msg::MotorCommands c{};
  c.enable = true;
  c.mode = cs::msg::CommandMode::Speed;
  // At rest first: the gateway's restart interlock opens on a zero command.
  for (int i = 0; i < 50; ++i) {
    w.write(c);
    std::this_thread::sleep_for(10ms);
  }
  const auto period = std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / rate));
  auto next = std::chrono::steady_clock::now();
  for (int k = 0; k < samples; ++k) {
    // As fuzzy_pid's PeriodicLoop: after a late wake-up, the next deadline
    // still ahead, never a burst of the missed ones.
    next += period;
    if (const auto now = std::chrono::steady_clock::now(); next < now) next = now + period;
    c.speed_radps = {wheel_speed(k), 0, 0, 0};
    {
      std::lock_guard l(t.m);
      t.sent[rpm_of(k)] = cs::clock::monotonic_ns();
    }
    w.write(c);
    std::this_thread::sleep_until(next);
  }
  std::this_thread::sleep_for(200ms);
  std::lock_guard l(t.m);
  const auto& v = t.latency_us;
  if (v.size() < static_cast<std::size_t>(samples) / 2) {
    std::fprintf(stderr, "can_latency: only %zu of %d samples reached the bus\n", v.size(), samples);
    return cs::exit_code::kFailure;
  }
  double sum = 0;
  for (double x : v) sum += x;
  std::printf("%s: %zu of %d samples at %.0f Hz: latency p50 %.0f us, p90 %.0f us, p99 %.0f us, max %.0f us, mean %.0f us\n",
              what, v.size(), samples, rate, percentile(v, 0.5), percentile(v, 0.9), percentile(v, 0.99),
              percentile(v, 1.0), sum / static_cast<double>(v.size()));
  return cs::exit_code::kOk;
}

int in_process(const std::string& vendor, int samples, double rate) {
  const std::string path = std::string(CHASSIS_SOURCE_DIR) + "/deploy/config/can_gateway.yaml";
  const auto cfg = cs::can_gateway::load_config(cs::config::Node::load_file(path), [&](const std::string& p) {
    return std::filesystem::path(path).parent_path() / p;
  });
  cs::can::VirtualBus bus;
  auto gw_bus = bus.open("gateway");
  auto probe = bus.open("probe");
  std::vector<std::unique_ptr<cs::canopen_sim::FirstOrderPlant>> plants;
  cs::canopen_sim::VirtualDriveNetwork drives(bus.open("drives"));
  for (const auto& d : cfg.drives) {
    plants.push_back(std::make_unique<cs::canopen_sim::FirstOrderPlant>());
    drives.add(d, *plants.back());
  }
  drives.start();

  // As in the service: the core's events and WheelState through the
  // lock-free hand-off to a publisher thread (services/can_gateway/main.cpp).
  Outputs out;
  cs::can_gateway::Handoff handoff;
  cs::can_gateway::Gateway gateway(cfg, *gw_bus, handoff);
  cs::can_gateway::Narrator narrator(cfg, gateway.links(), gw_bus->name());
  cs::can_gateway::Publisher publisher(handoff, narrator, out);
  cs::can_gateway::IoLoop loop(gateway, *gw_bus);
  cs::dds::Participant gw_participant(options("can_gateway@bench", vendor));
  auto reader = cs::topics::reader(gw_participant, cs::topics::motor_commands,
                                   [&](const cs::msg::MotorCommands& c, const cs::dds::SampleInfo&) {
                                     loop.post_command(c, cs::clock::monotonic_ns());
                                   });
  std::atomic<bool> stop{false};
  gateway.start(cs::clock::monotonic_ns());
  std::thread io([&] { loop.run(stop); });

  Timing t;
  std::thread listen([&] {
    std::array<cs::can::Frame, 64> buf{};
    while (!stop) {
      const auto n = probe->receive(buf, 10'000'000);
      for (std::size_t i = 0; i < n; ++i) t.on_frame(buf[i]);
    }
  });
  cs::dds::Participant controller(options("controller@bench", vendor));
  auto writer = cs::topics::writer(controller, cs::topics::motor_commands);
  // Both ends matched: a writer that sees the reader before the reader sees
  // it loses the at-rest commands, and without one the restart interlock
  // never opens.
  for (int i = 0; i < 500 && (writer.matched() < 1 || reader.matched() < 1 || !out.running); ++i) {
    std::this_thread::sleep_for(10ms);
  }
  loop.post_reset();  // the operator's reset: the start latch (latch_at_start) releases
  int rc = cs::exit_code::kFailure;
  if (!out.running) {
    std::fprintf(stderr, "can_latency: the simulated drives did not start\n");
  } else if (writer.matched() < 1 || reader.matched() < 1) {
    std::fprintf(stderr, "can_latency: the DDS reader never matched\n");
  } else {
    char what[96];
    std::snprintf(what, sizeof what, "in-process, %s", std::string(cs::dds::to_string(controller.vendor())).c_str());
    rc = measure(writer, t, samples, rate, what);
  }
  stop = true;
  probe->wake();
  listen.join();
  io.join();
  drives.stop();
  return rc;
}

int socketcan(const std::string& iface, const std::string& vendor, int samples, double rate) {
  cs::can::SocketCanOptions o;
  o.interface = iface;
  auto probe = cs::can::open_socketcan(o);
  probe->set_filters(std::vector<cs::can::Filter>{cs::can::Filter::exact(0x221)});
  Timing t;
  std::atomic<bool> stop{false};
  std::thread listen([&] {
    std::array<cs::can::Frame, 64> buf{};
    while (!stop) {
      const auto n = probe->receive(buf, 10'000'000);
      for (std::size_t i = 0; i < n; ++i) t.on_frame(buf[i]);
    }
  });
  cs::dds::Participant controller(options("controller@bench", vendor));
  auto writer = cs::topics::writer(controller, cs::topics::motor_commands);
  for (int i = 0; i < 2000 && writer.matched() < 1; ++i) std::this_thread::sleep_for(10ms);
  int rc = cs::exit_code::kFailure;
  if (writer.matched() < 1) {
    std::fprintf(stderr, "can_latency: no can_gateway matched on the domain (CHASSIS_DDS_DOMAIN/PARTITION?)\n");
  } else {
    // The gateway comes up latched (latch_at_start): this participant's reset
    // releases it when the gateway names it an operator
    // (CHASSIS_OPERATORS=controller, tests/bench/can_bench_vm.sh).
    auto buttons = cs::topics::writer(controller, cs::topics::operator_input);
    for (int i = 0; i < 500 && buttons.matched() < 1; ++i) std::this_thread::sleep_for(10ms);
    cs::msg::OperatorInput press{};
    press.reset = true;
    buttons.write(press);
    std::this_thread::sleep_for(100ms);
    press.reset = false;
    buttons.write(press);
    std::this_thread::sleep_for(100ms);
    rc = measure(writer, t, samples, rate, ("socketcan " + iface + ", " + std::string(cs::dds::to_string(controller.vendor()))).c_str());
  }
  stop = true;
  probe->wake();
  listen.join();
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  namespace exit_code = cs::exit_code;
  std::string mode, iface, vendor;
  int samples = 2000;
  double rate = 100;
  cs::cli::App app("can_latency", "can_latency — MotorCommands -> frames on the bus, the latency (see the head of the file)");
  app.add_option("mode", mode, "in-process or socketcan")->type_name("MODE")->required()->check(cs::cli::one_of({"in-process", "socketcan"}));
  app.add_option("iface", iface, "socketcan: the interface a running can_gateway drives")->type_name("IFACE");
  app.add_option("--vendor", vendor, "fastdds or cyclonedds (default: CHASSIS_DDS)")
      ->type_name("V")
      ->check(cs::cli::one_of({"fastdds", "cyclonedds"}));
  app.add_option("--samples", samples, "how many commands to time (default 2000)")->type_name("N")->check(cs::cli::at_least(1));
  app.add_option("--rate", rate, "commands per second (default 100)")->type_name("HZ")->check(cs::cli::positive());
  if (auto code = app.parse_command_line(argc, argv)) return *code;
  if (mode == "socketcan" && iface.empty()) return app.usage_error("socketcan needs IFACE");
  if (mode == "in-process" && !iface.empty()) return app.usage_error("in-process takes no IFACE");
  try {
    if (mode == "in-process") return in_process(vendor, samples, rate);
    return socketcan(iface, vendor, samples, rate);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "can_latency: %s\n", e.what());
    return exit_code::kSoftware;
  }
}
