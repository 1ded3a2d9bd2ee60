// dds_probe: one side of a multi-process DDS test. The test starts two of
// them (any vendor each) and asserts on what they print.
//
//   dds_probe send      --vendor V [--count N] [--hold-ms T]
//       every topic type: N pattern samples on probe/latched/<Type> (reliable,
//       transient-local) and one pattern sample repeated on probe/state/<Type>
//       (best-effort); prints "ready", then holds until SIGTERM.
//   dds_probe receive   --vendor V [--count N] [--timeout-ms T]
//       reads both, checks every field of every sample against the pattern,
//       prints "OK <Type> ..." or "MISMATCH <Type>" with the differing fields;
//       exit 0 when all types arrived intact, 1 on a mismatch, 2 on timeout.
//   dds_probe heartbeat --vendor V [--rate-hz R] [--for-ms T] [--deadline-ms D] [--lease-ms L]
//       writes probe/heartbeat for T ms, prints "stopped writing", then idles.
//   dds_probe watch     --vendor V [--deadline-ms D] [--lease-ms L] [--timeout-ms T]
//       prints every status event of a reader of probe/heartbeat, one per line.
//
// Domain and partition come from CHASSIS_DDS_DOMAIN / CHASSIS_DDS_PARTITION.
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "chassis/cli/cli.hpp"
#include "chassis/core/exit_code.hpp"
#include "chassis/dds/dds.hpp"
#include "chassis/testing/pattern.hpp"

using namespace std::chrono_literals;
namespace dds = chassis::dds;
namespace msg = chassis::msg;
namespace testing = chassis::testing;
namespace cli = chassis::cli;
namespace exit_code = chassis::exit_code;

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

struct Args {
  std::string mode;
  dds::Vendor vendor = dds::Vendor::CycloneDds;
  int count = 5;
  int hold_ms = 30000;
  int timeout_ms = 20000;
  int rate_hz = 50;
  int for_ms = 1500;
  int deadline_ms = 200;
  int lease_ms = 500;
};

// The command line, or the exit code to return at once (--help, a usage error).
std::variant<Args, int> parse(int argc, char** argv) {
  Args a;
  std::string vendor = "cyclonedds";
  cli::App app("dds_probe", "dds_probe — a DDS peer for the interop tests (see the head of dds_probe.cpp)");
  app.add_option("mode", a.mode, "send, receive, heartbeat or watch")
      ->type_name("MODE")
      ->required()
      ->check(cli::one_of({"send", "receive", "heartbeat", "watch"}));
  app.add_option("--vendor", vendor, "fastdds or cyclonedds")->type_name("V")->check(cli::one_of({"fastdds", "cyclonedds"}));
  app.add_option("--count", a.count, "samples per type")->type_name("N");
  app.add_option("--hold-ms", a.hold_ms, "send: how long to keep publishing")->type_name("T");
  app.add_option("--timeout-ms", a.timeout_ms, "receive, watch: how long to wait")->type_name("T");
  app.add_option("--rate-hz", a.rate_hz, "heartbeat: write rate")->type_name("R")->check(cli::positive());
  app.add_option("--for-ms", a.for_ms, "heartbeat: how long to write")->type_name("T");
  app.add_option("--deadline-ms", a.deadline_ms, "the QoS deadline")->type_name("D");
  app.add_option("--lease-ms", a.lease_ms, "the liveliness lease")->type_name("L");
  if (auto code = app.parse_command_line(argc, argv)) return *code;
  a.vendor = *dds::parse_vendor(vendor);
  return a;
}

dds::Participant make_participant(const Args& a) {
  auto o = dds::ParticipantOptions::from_environment("dds_probe-" + a.mode);
  o.vendor = a.vendor;
  return dds::Participant(o);
}

constexpr std::uint64_t kStateSeed = 777;
// receive's verdicts (the head of this file).
constexpr int kExitMismatch = exit_code::kFailure;
constexpr int kExitMissing = 2;

std::string short_name(std::string_view type) { return std::string(type.substr(type.rfind(':') + 1)); }
std::string latched_topic(std::string_view type) { return "probe/latched/" + short_name(type); }
std::string state_topic(std::string_view type) { return "probe/state/" + short_name(type); }

dds::Qos latched_qos(int count) { return dds::Qos::latched().with_depth(count + 2); }

int run_send(const Args& a) {
  auto p = make_participant(a);
  struct Entry {
    std::function<void()> publish_state;
    std::shared_ptr<void> keep;
  };
  std::vector<Entry> entries;
  for (const auto& info : msg::kTopicTypes) {
    msg::visit_topic_type(info.id, [&]<class T>() {
      auto latched = std::make_shared<dds::Writer<T>>(p, latched_topic(info.name), latched_qos(a.count));
      auto state = std::make_shared<dds::Writer<T>>(p, state_topic(info.name), dds::Qos::state());
      for (int i = 1; i <= a.count; ++i) {
        if (!latched->write_unstamped(testing::pattern<T>(static_cast<std::uint64_t>(i)))) {
          std::printf("write failed %s\n", std::string(info.name).c_str());
        }
      }
      const T s = testing::pattern<T>(kStateSeed);
      entries.push_back({[state, s] { state->write_unstamped(s); },
                         std::make_shared<std::pair<decltype(latched), decltype(state)>>(latched, state)});
    });
  }
  std::printf("ready\n");
  std::fflush(stdout);
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(a.hold_ms);
  while (!g_stop && std::chrono::steady_clock::now() < until) {
    for (auto& e : entries) e.publish_state();
    std::this_thread::sleep_for(20ms);
  }
  return exit_code::kOk;
}

int run_receive(const Args& a) {
  auto p = make_participant(a);
  struct Result {
    std::string name;
    std::mutex m;
    int latched_ok = 0;
    int latched_seen = 0;
    int state_ok = 0;
    std::string errors;
  };
  std::vector<std::unique_ptr<Result>> results;
  std::vector<std::shared_ptr<void>> readers;
  for (const auto& info : msg::kTopicTypes) {
    auto* r = results.emplace_back(std::make_unique<Result>()).get();
    r->name = std::string(info.name);
    msg::visit_topic_type(info.id, [&]<class T>() {
      const int count = a.count;
      auto check = [r](const T& got, const T& want, const char* what) {
        const bool equal = got == want && dds::serialize(got) == dds::serialize(want);
        if (!equal) r->errors += std::string(what) + ":\n" + testing::diff(want, got);
        return equal;
      };
      readers.push_back(std::make_shared<dds::Reader<T>>(
          p, latched_topic(info.name), latched_qos(count), [r, check, count](const T& got, const dds::SampleInfo&) {
            std::lock_guard lock(r->m);
            ++r->latched_seen;
            // Samples arrive in the order written: the k-th has seed k.
            if (r->latched_seen <= count && check(got, testing::pattern<T>(static_cast<std::uint64_t>(r->latched_seen)),
                                                  "latched sample")) {
              ++r->latched_ok;
            }
          }));
      readers.push_back(std::make_shared<dds::Reader<T>>(p, state_topic(info.name), dds::Qos::state(),
                                                         [r, check](const T& got, const dds::SampleInfo&) {
                                                           std::lock_guard lock(r->m);
                                                           if (check(got, testing::pattern<T>(kStateSeed),
                                                                     "state sample")) {
                                                             ++r->state_ok;
                                                           }
                                                         }));
    });
  }
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(a.timeout_ms);
  while (!g_stop && std::chrono::steady_clock::now() < until) {
    bool done = true;
    bool failed = false;
    for (auto& r : results) {
      std::lock_guard lock(r->m);
      done = done && r->latched_ok == a.count && r->state_ok >= 3;
      failed = failed || !r->errors.empty();
    }
    if (done || failed) break;
    std::this_thread::sleep_for(10ms);
  }
  readers.clear();  // no more callbacks
  int rc = exit_code::kOk;
  for (auto& r : results) {
    if (!r->errors.empty()) {
      std::printf("MISMATCH %s\n%s", r->name.c_str(), r->errors.c_str());
      rc = kExitMismatch;
    } else if (r->latched_ok != a.count || r->state_ok < 3) {
      std::printf("MISSING %s latched=%d/%d state=%d\n", r->name.c_str(), r->latched_ok, a.count, r->state_ok);
      if (rc == exit_code::kOk) rc = kExitMissing;
    } else {
      std::printf("OK %s latched=%d state=%d\n", r->name.c_str(), r->latched_ok, r->state_ok);
    }
  }
  std::fflush(stdout);
  return rc;
}

dds::Qos heartbeat_qos(const Args& a) {
  return dds::Qos::state()
      .with_deadline(std::chrono::milliseconds(a.deadline_ms))
      .with_liveliness(std::chrono::milliseconds(a.lease_ms));
}

int run_heartbeat(const Args& a) {
  auto p = make_participant(a);
  dds::Writer<msg::WheelState> w(p, "probe/heartbeat", heartbeat_qos(a));
  std::printf("ready\n");
  std::fflush(stdout);
  msg::WheelState s{};
  const auto period = std::chrono::microseconds(1'000'000 / a.rate_hz);
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(a.for_ms);
  auto next = std::chrono::steady_clock::now();
  while (!g_stop && std::chrono::steady_clock::now() < until) {
    w.write(s);
    next += period;
    std::this_thread::sleep_until(next);
  }
  std::printf("stopped writing\n");
  std::fflush(stdout);
  while (!g_stop) std::this_thread::sleep_for(20ms);
  return exit_code::kOk;
}

int run_watch(const Args& a) {
  auto p = make_participant(a);
  std::mutex m;
  auto say = [&m](const std::string& line) {
    std::lock_guard lock(m);
    std::printf("%s\n", line.c_str());
    std::fflush(stdout);
  };
  std::atomic<int> samples{0};
  dds::ReaderEvents ev;
  ev.matched = [&](const dds::MatchedStatus& s) { say("matched current=" + std::to_string(s.current)); };
  ev.deadline_missed = [&](const dds::DeadlineStatus& s) {
    say("deadline_missed total=" + std::to_string(s.total) + " samples=" + std::to_string(samples.load()));
  };
  ev.liveliness_changed = [&](const dds::LivelinessStatus& s) {
    say("liveliness alive=" + std::to_string(s.alive) + " not_alive=" + std::to_string(s.not_alive));
  };
  dds::Reader<msg::WheelState> r(
      p, "probe/heartbeat", heartbeat_qos(a),
      [&](const msg::WheelState&, const dds::SampleInfo&) {
        if (samples.fetch_add(1) == 0) say("first sample");
      },
      ev);
  say("ready");
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(a.timeout_ms);
  while (!g_stop && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(10ms);
  return exit_code::kOk;
}

}  // namespace

int main(int argc, char** argv) {
  signal(SIGTERM, on_signal);
  signal(SIGINT, on_signal);
  const auto parsed = parse(argc, argv);
  if (const int* code = std::get_if<int>(&parsed)) return *code;
  const Args& a = std::get<Args>(parsed);
  try {
    if (a.mode == "send") return run_send(a);
    if (a.mode == "receive") return run_receive(a);
    if (a.mode == "heartbeat") return run_heartbeat(a);
    return run_watch(a);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dds_probe: %s\n", e.what());
    return exit_code::kSoftware;
  }
}
