// logger_traffic: the traffic the logger tests record.
//
//   logger_traffic patterns --for-ms T [--rate-hz R] [--expected FILE]
//       every topic type on test/<Type> (ROS types on test/<pkg>/msg/<Name>;
//       reliable, volatile, depth 64): pattern samples (type limits, -0.0,
//       denormals, infinities, full-length strings, empty and filled
//       sequences) at R Hz each; with --expected, one JSON line per sample
//       published: {"topic", "type", "seq", "value"} with every number as a
//       string (int64 and -0.0 survive JSON that way); seq is null for ROS
//       types, which have no sequence number.
//   logger_traffic stack --for-ms T
//       what the stack's upstream would send the distributor: BodySetpoint at
//       50 Hz and WheelState at 100 Hz on their real topics, slowly varying.
//   logger_traffic unknown --for-ms T
//       a type this build does not know, as raw CDR on test/unknown.
//
// Prints "ready" once its writers exist, "done N" after T ms with the count
// of samples written. Domain and partition from CHASSIS_DDS_DOMAIN /
// CHASSIS_DDS_PARTITION.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "chassis/cli/cli.hpp"
#include "chassis/core/clock.hpp"
#include "chassis/core/exit_code.hpp"
#include "chassis/dds/dds.hpp"
#include "chassis/service/topics.hpp"
#include "chassis/testing/pattern.hpp"

using namespace std::chrono_literals;
namespace cs = chassis;
namespace dds = chassis::dds;
namespace msg = chassis::msg;

namespace {

std::string json_string(std::string_view s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      o += '\\';
      o += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", c);
      o += b;
    } else {
      o += c;
    }
  }
  return o + "\"";
}

template <class F>
std::string float_text(F v) {
  if (std::isinf(v)) return v > 0 ? "Infinity" : "-Infinity";
  if (v == 0 && std::signbit(v)) return "-0";
  char b[40];
  std::snprintf(b, sizeof b, std::is_same_v<F, float> ? "%.9g" : "%.17g", static_cast<double>(v));
  return b;
}

struct Json {
  std::string& out;
  bool first = true;
  template <class T>
  void operator()(std::string_view name, const T& v) {
    out += first ? "" : ",";
    first = false;
    out += json_string(name) + ":";
    value(v);
  }
  template <class T>
  void value(const T& v) {
    if constexpr (std::is_same_v<T, bool>) {
      out += v ? "true" : "false";
    } else if constexpr (std::is_enum_v<T>) {
      out += "\"" + std::to_string(static_cast<std::int64_t>(v)) + "\"";
    } else if constexpr (std::is_floating_point_v<T>) {
      out += "\"" + float_text(v) + "\"";
    } else if constexpr (std::is_integral_v<T>) {
      out += "\"" + std::to_string(+v) + "\"";
    } else if constexpr (msg::is_string_v<T>) {
      out += json_string(std::string_view(v));
    } else if constexpr (msg::is_array_v<T> || msg::is_sequence_v<T>) {
      out += "[";
      for (std::size_t i = 0; i < v.size(); ++i) {
        if (i > 0) out += ",";
        const typename T::value_type e = v[i];  // std::vector<bool> has no element references
        value(e);
      }
      out += "]";
    } else {
      out += "{";
      Json inner{out};
      msg::visit_fields(v, inner);
      out += "}";
    }
  }
};

dds::ParticipantOptions options() { return dds::ParticipantOptions::from_environment("logger_traffic@test"); }

int patterns(int for_ms, int rate_hz, const std::string& expected_path) {
  dds::Participant p(options());
  std::ofstream expected;
  if (!expected_path.empty()) expected.open(expected_path);
  struct Any {
    std::function<void(std::uint64_t)> write;
  };
  std::vector<Any> writers;
  for (const auto& t : msg::kTopicTypes) {
    msg::visit_topic_type(t.id, [&]<class T>() {
      // test/<Type> for the stack's own, test/<pkg>/msg/<Name> for ROS types;
      // "type" is the name the recording's schema carries.
      const bool ros = !t.ros_name.empty();
      const std::string topic = "test/" + std::string(ros ? t.ros_name : t.name.substr(9));
      const std::string type(ros ? t.ros_name : t.name);
      auto w = std::make_shared<dds::Writer<T>>(p, topic, dds::Qos::setpoint().with_depth(64));
      writers.push_back({[w, &expected, topic, type](std::uint64_t seed) {
        T m = cs::testing::pattern<T>(seed);
        w->write(m);  // stamps the header of the stack's own types
        if (expected.is_open()) {
          // ROS types have no sequence number: the reader matches them by value.
          std::string seq = "null";
          if constexpr (msg::TypeTraits<T>::stamped) seq = "\"" + std::to_string(m.header.seq) + "\"";
          std::string line = "{\"topic\":" + json_string(topic) + ",\"type\":" + json_string(type) +
                             ",\"seq\":" + seq + ",\"value\":";
          Json j{line};
          j.value(m);
          expected << line << "}\n";
        }
      }});
    });
  }
  std::printf("ready\n");
  std::fflush(stdout);
  const auto period = std::chrono::nanoseconds(1'000'000'000 / rate_hz);
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(for_ms);
  auto next = std::chrono::steady_clock::now();
  std::uint64_t n = 0, seed = 1;
  while (std::chrono::steady_clock::now() < end) {
    for (auto& w : writers) w.write(seed * 131 + n % 7);
    n += writers.size();
    ++seed;
    next += period;
    std::this_thread::sleep_until(next);
  }
  expected.flush();
  std::printf("done %llu\n", static_cast<unsigned long long>(n));
  std::fflush(stdout);
  return chassis::exit_code::kOk;
}

int stack(int for_ms) {
  dds::Participant p(options());
  auto sp = cs::topics::writer(p, cs::topics::body_setpoint);
  auto ws = cs::topics::writer(p, cs::topics::wheel_state);
  std::printf("ready\n");
  std::fflush(stdout);
  const auto t0 = std::chrono::steady_clock::now();
  const auto end = t0 + std::chrono::milliseconds(for_ms);
  auto next = t0;
  std::uint64_t n = 0;
  for (int tick = 0; std::chrono::steady_clock::now() < end; ++tick) {
    const double t = tick * 0.01;
    msg::WheelState w{};
    for (int i = 0; i < 4; ++i) {
      w.speed_radps[i] = 2.0 * std::sin(t + i);
      w.position_rad[i] = t * i;
      w.current_a[i] = static_cast<float>(10 + i);
      w.temperature_c[i] = 40.0f;
    }
    ws.write(w);
    ++n;
    if (tick % 2 == 0) {
      msg::BodySetpoint s{};
      s.enable = true;
      s.mode = msg::DriveMode::Omni;
      s.vx_mps = 0.5 * std::sin(t);
      s.vy_mps = 0.2 * std::cos(t);
      s.wz_radps = 0.1;
      sp.write(s);
      ++n;
    }
    next += 10ms;
    std::this_thread::sleep_until(next);
  }
  std::printf("done %llu\n", static_cast<unsigned long long>(n));
  std::fflush(stdout);
  return chassis::exit_code::kOk;
}

int unknown(int for_ms) {
  dds::Participant p(options());
  // A type no IDL of this build defines: XCDR1 little endian, one uint32.
  dds::RawWriter w(p, "test/unknown", "other::Counter", dds::Qos::setpoint());
  std::printf("ready\n");
  std::fflush(stdout);
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(for_ms);
  std::uint32_t n = 0;
  while (std::chrono::steady_clock::now() < end) {
    std::uint8_t b[8] = {0x00, 0x01, 0x00, 0x00};
    ++n;
    std::memcpy(b + 4, &n, 4);
    w.write(b);
    std::this_thread::sleep_for(20ms);
  }
  std::printf("done %u\n", n);
  std::fflush(stdout);
  return chassis::exit_code::kOk;
}

}  // namespace

int main(int argc, char** argv) {
  namespace exit_code = chassis::exit_code;
  std::string mode;
  int for_ms = 2000, rate_hz = 20;
  std::string expected;
  chassis::cli::App app("logger_traffic", "logger_traffic — publishes the traffic the logger tests record");
  app.add_option("mode", mode, "patterns, stack or unknown")
      ->type_name("MODE")
      ->required()
      ->check(chassis::cli::one_of({"patterns", "stack", "unknown"}));
  app.add_option("--for-ms", for_ms, "how long to publish")->type_name("T");
  app.add_option("--rate-hz", rate_hz, "patterns: samples per second and topic")->type_name("R");
  app.add_option("--expected", expected, "patterns: write what was sent into FILE")->type_name("FILE");
  if (auto code = app.parse_command_line(argc, argv)) return *code;
  try {
    if (mode == "patterns") return patterns(for_ms, std::max(rate_hz, 1), expected);
    if (mode == "stack") return stack(for_ms);
    return unknown(for_ms);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "logger_traffic: %s\n", e.what());
    return exit_code::kFailure;
  }
}
