// can_gateway's per-frame cost on one core, with Google Benchmark: the
// receive path (dispatch, TPDO decoding, heartbeats, WheelState building)
// and the send path (RPDO encoding and SYNC) of the real Gateway core, with
// four drives of each shipped profile brought up on the in-process bus first.
// The bus itself is a null sink here: what is measured is the gateway's own
// work per frame, the part a faster machine or kernel would not change.
//
//   build/bin/can_gateway_bench [--benchmark_min_time=2]
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <vector>

#include "chassis/can/virtual_bus.hpp"
#include "chassis/canopen_sim/virtual_drive.hpp"
#include "gateway.hpp"

#ifndef CHASSIS_SOURCE_DIR
#error "CHASSIS_SOURCE_DIR must be defined by the build"
#endif

namespace {

using namespace chassis;
constexpr std::int64_t kMs = 1'000'000;

struct Count final : can_gateway::Outputs {
  std::uint64_t states = 0;
  void wheel_state(msg::WheelState&) override { ++states; }
  void diagnostic(msg::DiagnosticLevel, const std::string&, std::uint32_t, const std::string&) override {}
  void estop(bool, const std::string&) override {}
};

can_gateway::GatewayConfig load(const char* file) {
  const std::string path = std::string(CHASSIS_SOURCE_DIR) + "/deploy/config/" + file;
  return can_gateway::load_config(config::Node::load_file(path),
                                  [&](const std::string& p) { return std::filesystem::path(path).parent_path() / p; });
}

// A gateway with its four drives running, and one SYNC period's worth of
// the drives' traffic captured, to be replayed at will.
struct Running {
  explicit Running(const char* file) : config(load(file)) {
    gateway = std::make_unique<can_gateway::Gateway>(config, *gw_bus, out);
    for (const auto& d : config.drives) {
      plants.push_back(std::make_unique<canopen_sim::FirstOrderPlant>());
      drives.push_back(std::make_unique<canopen_sim::VirtualDrive>(d, *plants.back()));
    }
    std::vector<can::Frame> o;
    for (auto& d : drives) d->power_on(now, o);
    for (const auto& f : o) drive_bus->send(f);
    gateway->start(now);
    for (int i = 0; i < 6000 && gateway->state() != can_gateway::State::Running; ++i) step(nullptr);
    if (gateway->state() != can_gateway::State::Running) throw std::runtime_error("the drives did not start");
    gateway->reset(now);  // the operator's reset: the start latch (latch_at_start) releases
    msg::MotorCommands zero{};
    zero.enable = true;
    gateway->command(zero, now);
    for (int i = 0; i < 50; ++i) step(nullptr);
    msg::MotorCommands c = zero;
    c.speed_radps = {2, 2, -2, -2};
    gateway->command(c, now);
    for (int i = 0; i < 500; ++i) step(nullptr);
    // 100 ms of what the drives send (heartbeats included), as the gateway
    // receives it, millisecond by millisecond.
    for (int i = 0; i < 100; ++i) {
      period.emplace_back();
      step(&period.back());
    }
  }

  void step(std::vector<can::Frame>* capture) {
    now += kMs;
    std::vector<can::Frame> in;
    std::array<can::Frame, 64> buf{};
    while (const auto n = gw_bus->receive(buf, 0)) {
      for (std::size_t i = 0; i < n; ++i) {
        buf[i].stamp_ns = now;
        in.push_back(buf[i]);
      }
    }
    if (capture != nullptr) capture->insert(capture->end(), in.begin(), in.end());
    gateway->on_frames(in, now);
    gateway->tick(now);
    std::vector<can::Frame> o;
    while (const auto n = drive_bus->receive(buf, 0)) {
      for (std::size_t i = 0; i < n; ++i) {
        for (auto& d : drives) d->on_frame(buf[i], now, o);
      }
    }
    for (auto& d : drives) d->poll(now, o);
    for (const auto& f : o) drive_bus->send(f);
  }

  can_gateway::GatewayConfig config;
  can::VirtualBus bus;
  std::unique_ptr<can::Bus> gw_bus = bus.open("gateway");
  std::unique_ptr<can::Bus> drive_bus = bus.open("drives");
  Count out;
  std::unique_ptr<can_gateway::Gateway> gateway;
  std::vector<std::unique_ptr<canopen_sim::FirstOrderPlant>> plants;
  std::vector<std::unique_ptr<canopen_sim::VirtualDrive>> drives;
  std::vector<std::vector<can::Frame>> period;  // per millisecond
  std::int64_t now = 1000 * kMs;
};

// Frames from the drives: the I/O loop's work for them, replayed from a
// 100 ms capture one millisecond at a time — on_frames() for what arrived,
// then the tick() that publishes the WheelState a complete set allows — with
// the stamps moved on so that nothing goes stale.
void receive(benchmark::State& state, const char* file) {
  Running r(file);
  auto capture = r.period;
  std::int64_t now = r.now;
  std::uint64_t frames = 0;
  const std::uint64_t states_before = r.out.states;
  for (auto _ : state) {
    for (auto& ms : capture) {
      now += kMs;
      for (auto& f : ms) f.stamp_ns = now;
      r.gateway->on_frames(ms, now);
      benchmark::DoNotOptimize(r.gateway->tick(now));
      frames += ms.size();
    }
  }
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
  state.counters["frames_per_100ms"] = static_cast<double>(frames) / static_cast<double>(state.iterations());
  state.counters["wheel_states_per_100ms"] =
      static_cast<double>(r.out.states - states_before) / static_cast<double>(state.iterations());
  if (r.gateway->state() != can_gateway::State::Running) state.SkipWithError(r.gateway->fault_reason().c_str());
}

// Commands to the drives: a new MotorCommands and the tick that encodes the
// four RPDOs (and a SYNC when due) and hands them to the bus.
void send(benchmark::State& state, const char* file) {
  Running r(file);
  msg::MotorCommands c{};
  c.enable = true;
  std::int64_t now = r.now;
  const std::int64_t period = static_cast<std::int64_t>(1e9 / r.config.rate_hz);
  std::uint64_t frames_before = r.gw_bus->stats().tx_frames;
  double w = 0;
  for (auto _ : state) {
    now += period;
    w = std::fmod(w + 0.01, 5.0);
    c.speed_radps = {w, w, -w, -w};
    r.gateway->command(c, now);
    benchmark::DoNotOptimize(r.gateway->tick(now));
  }
  const double frames = static_cast<double>(r.gw_bus->stats().tx_frames - frames_before);
  state.counters["frames_per_s"] = benchmark::Counter(frames, benchmark::Counter::kIsRate);
  state.counters["frames_per_cycle"] = frames / static_cast<double>(state.iterations());
}

BENCHMARK_CAPTURE(receive, cia402, "can_gateway.yaml")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(receive, curtis_vcl, "can_gateway_curtis.yaml")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(send, cia402, "can_gateway.yaml")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(send, curtis_vcl, "can_gateway_curtis.yaml")->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
