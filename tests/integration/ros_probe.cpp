// ros_probe: a DDS participant that knows nothing of the stack's types, for
// the ROS 2 wire tests (tests/js/ros_wire.mjs drives it). Samples are raw
// CDR bytes (with their 4-byte encapsulation header) in hex; what they mean
// is decided by the npm ROS 2 (de)serialiser on the other side of the pipe.
//
//   ros_probe publish --topic rt/cmd_vel --type geometry_msgs::msg::dds_::Twist_
//                     [--reliability reliable|best_effort] [--durability volatile|transient_local] [--depth N]
//       one sample per line of stdin, in hex, written as it is; prints
//       "ready", "matched N" when readers come and go, "wrote N" per line.
//   ros_probe capture [--prefix rt/] --for-ms T
//       every writer on the domain whose topic starts with the prefix: its
//       discovery data as one JSON line {"endpoint": ...} (readers too), and
//       every sample it writes as {"topic", "type", "t_ns", "cdr"} (a
//       reliable reader where the writer is reliable, best-effort otherwise).
//   ros_probe schemas
//       every ROS type this build knows, as JSON: DDS name, ROS name, ros2msg
//       and omgidl texts.
//
// Vendor, domain and partition from CHASSIS_DDS, CHASSIS_DDS_DOMAIN,
// CHASSIS_DDS_PARTITION.
#include <signal.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "chassis/cli/cli.hpp"
#include "chassis/core/exit_code.hpp"
#include "chassis/dds/dds.hpp"

namespace dds = chassis::dds;
namespace msg = chassis::msg;
using namespace std::chrono_literals;

namespace {

std::atomic<bool> g_stop{false};
std::mutex g_out;

void say(const std::string& line) {
  std::lock_guard lock(g_out);
  std::fwrite(line.data(), 1, line.size(), stdout);
  std::fputc('\n', stdout);
  std::fflush(stdout);
}

std::string json_string(std::string_view s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", c);
      o += b;
      continue;
    }
    o += c;
  }
  return o + "\"";
}

std::string hex(std::span<const std::uint8_t> b) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  s.reserve(b.size() * 2);
  for (auto v : b) {
    s += digits[v >> 4];
    s += digits[v & 15];
  }
  return s;
}

bool unhex(const std::string& s, std::vector<std::uint8_t>& out) {
  out.clear();
  if (s.size() % 2 != 0) return false;
  auto nibble = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  for (std::size_t i = 0; i < s.size(); i += 2) {
    const int h = nibble(s[i]), l = nibble(s[i + 1]);
    if (h < 0 || l < 0) return false;
    out.push_back(static_cast<std::uint8_t>(h * 16 + l));
  }
  return true;
}

dds::Participant participant() {
  return dds::Participant(dds::ParticipantOptions::from_environment("ros_probe@test"));
}

int publish(const std::string& topic, const std::string& type, const dds::Qos& qos) {
  auto p = participant();
  dds::WriterEvents ev;
  ev.matched = [](const dds::MatchedStatus& m) { say("matched " + std::to_string(m.current)); };
  dds::RawWriter w(p, topic, type, qos, ev);
  say("ready");
  std::string line;
  std::vector<std::uint8_t> cdr;
  std::uint64_t n = 0;
  while (!g_stop && std::getline(std::cin, line)) {
    if (line.empty()) continue;
    if (!unhex(line, cdr) || cdr.size() < 4) {
      say("bad line: " + line.substr(0, 40));
      return chassis::exit_code::kData;
    }
    if (!w.write(cdr)) {
      say("write refused");
      return chassis::exit_code::kSoftware;
    }
    say("wrote " + std::to_string(++n));
  }
  return chassis::exit_code::kOk;
}

int capture(const std::string& prefix, int for_ms) {
  auto p = participant();
  std::mutex m;
  std::map<std::string, std::unique_ptr<dds::RawReader>> readers;  // by topic
  struct Wanted {
    std::string type;
    dds::Qos qos;
  };
  std::map<std::string, Wanted> pending;  // topic -> what to subscribe with
  p.watch_discovery([&](const dds::DiscoveredEndpoint& e) {
    if (e.topic.rfind(prefix, 0) != 0) return;
    const auto& q = e.qos;
    say("{\"endpoint\":{\"kind\":\"" + std::string(e.kind == dds::DiscoveredEndpoint::Kind::Writer ? "writer" : "reader") +
        "\",\"alive\":" + (e.alive ? "true" : "false") + ",\"topic\":" + json_string(e.topic) +
        ",\"type\":" + json_string(e.type_name) + ",\"reliability\":\"" +
        (q.reliability == dds::Reliability::Reliable ? "reliable" : "best_effort") + "\",\"durability\":\"" +
        (q.durability == dds::Durability::TransientLocal ? "transient_local" : "volatile") +
        "\",\"deadline_ns\":" + std::to_string(q.deadline.count()) +
        ",\"liveliness_lease_ns\":" + std::to_string(q.liveliness_lease.count()) +
        ",\"partitions\":" + std::to_string(e.partitions.size()) + "}}");
    if (e.kind != dds::DiscoveredEndpoint::Kind::Writer || !e.alive) return;
    std::lock_guard lock(m);
    if (!readers.contains(e.topic) && !pending.contains(e.topic)) {
      // As requested by a ROS subscriber: what the writer offers, keep-last 100.
      pending[e.topic] = {e.type_name, dds::Qos{q.reliability, q.durability, 100, {}, {}}};
    }
  });
  say("ready");
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(for_ms);
  while (!g_stop && std::chrono::steady_clock::now() < end) {
    std::map<std::string, Wanted> discovered;
    {
      std::lock_guard lock(m);
      discovered.swap(pending);
    }
    // Readers are made here, not in the discovery callback (the vendor's thread).
    for (const auto& [topic, wanted] : discovered) {
      const std::string& type = wanted.type;
      auto r = std::make_unique<dds::RawReader>(
          p, topic, type, wanted.qos,
          [topic = topic, type = type](std::span<const std::uint8_t> cdr, const dds::SampleInfo& i) {
            say("{\"topic\":" + json_string(topic) + ",\"type\":" + json_string(type) +
                ",\"t_ns\":" + std::to_string(i.receive_stamp_ns) + ",\"cdr\":\"" + hex(cdr) + "\"}");
          });
      std::lock_guard lock(m);
      readers[topic] = std::move(r);
    }
    std::this_thread::sleep_for(20ms);
  }
  std::lock_guard lock(m);
  readers.clear();
  return chassis::exit_code::kOk;
}

int schemas() {
  std::string out = "[";
  for (const auto& t : msg::kTopicTypes) {
    if (t.ros_name.empty()) continue;
    out += std::string(out.size() > 1 ? "," : "") + "\n{\"name\":" + json_string(t.name) +
           ",\"ros_name\":" + json_string(t.ros_name) + ",\"ros2msg\":" + json_string(t.ros2msg) +
           ",\"idl\":" + json_string(t.idl) + "}";
  }
  std::printf("%s\n]\n", out.c_str());
  return chassis::exit_code::kOk;
}

}  // namespace

int main(int argc, char** argv) {
  signal(SIGINT, [](int) { g_stop = true; });
  signal(SIGTERM, [](int) { g_stop = true; });
  signal(SIGPIPE, SIG_IGN);

  chassis::cli::App app("ros_probe", "A DDS participant outside the stack, for the ROS 2 wire tests",
                        "Vendor, domain and partition from CHASSIS_DDS, CHASSIS_DDS_DOMAIN, CHASSIS_DDS_PARTITION.");
  app.require_subcommand(1);
  auto* pub = app.add_subcommand("publish", "raw samples from stdin (hex, one per line) onto a topic");
  std::string topic, type, reliability = "reliable", durability = "volatile", prefix = "rt/";
  int depth = 10, for_ms = 10000;
  pub->add_option("--topic", topic, "DDS topic name")->required();
  pub->add_option("--type", type, "DDS type name")->required();
  pub->add_option("--reliability", reliability, "reliable or best_effort")->check(chassis::cli::one_of({"reliable", "best_effort"}));
  pub->add_option("--durability", durability, "volatile or transient_local")
      ->check(chassis::cli::one_of({"volatile", "transient_local"}));
  pub->add_option("--depth", depth, "keep-last depth")->check(chassis::cli::in_range(1, 1000));
  auto* cap = app.add_subcommand("capture", "discovery data and raw samples of every writer under a prefix");
  cap->add_option("--prefix", prefix, "topic prefix");
  cap->add_option("--for-ms", for_ms, "how long")->check(chassis::cli::in_range(1, 3'600'000));
  auto* sch = app.add_subcommand("schemas", "the ROS types this build knows, as JSON");
  if (auto code = app.parse_command_line(argc, argv)) return *code;
  try {
    if (*pub) {
      const dds::Qos q{reliability == "reliable" ? dds::Reliability::Reliable : dds::Reliability::BestEffort,
                       durability == "volatile" ? dds::Durability::Volatile : dds::Durability::TransientLocal, depth, {}, {}};
      return publish(topic, type, q);
    }
    if (*cap) return capture(prefix, for_ms);
    if (*sch) return schemas();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ros_probe: %s\n", e.what());
    return chassis::exit_code::kUnavailable;
  }
  return chassis::exit_code::kUsage;
}
