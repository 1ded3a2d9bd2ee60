#include "common.hpp"

#include <cstdio>

#include "chassis/dds/ros_names.hpp"
#include <ctime>
#include <stdexcept>

namespace chassis::logger {

bool glob_match(std::string_view p, std::string_view t) {
  // Iterative with one backtrack point: linear for the patterns topics use.
  std::size_t pi = 0, ti = 0, star = std::string_view::npos, mark = 0;
  while (ti < t.size()) {
    if (pi < p.size() && (p[pi] == '?' || p[pi] == t[ti])) {
      ++pi;
      ++ti;
    } else if (pi < p.size() && p[pi] == '*') {
      star = pi++;
      mark = ti;
    } else if (star != std::string_view::npos) {
      pi = star + 1;
      ti = ++mark;
    } else {
      return false;
    }
  }
  while (pi < p.size() && p[pi] == '*') ++pi;
  return pi == p.size();
}

bool TopicFilter::accepts(std::string_view topic) const {
  bool in = include.empty();
  for (const auto& p : include) in = in || glob_match(p, topic);
  if (!in) return false;
  for (const auto& p : exclude) {
    if (glob_match(p, topic)) return false;
  }
  return true;
}

std::vector<std::string> split_list(std::string_view s) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= s.size()) {
    const auto comma = s.find(',', start);
    const auto item = s.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    if (!item.empty()) out.emplace_back(item);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

void qos_to_metadata(const dds::Qos& q, mcap::KeyValues& out) {
  out[std::string(kMetaReliability)] = q.reliability == dds::Reliability::Reliable ? "reliable" : "best_effort";
  out[std::string(kMetaDurability)] = q.durability == dds::Durability::TransientLocal ? "transient_local" : "volatile";
  out[std::string(kMetaDepth)] = std::to_string(q.depth);
  out[std::string(kMetaDeadline)] = std::to_string(q.deadline.count());
  out[std::string(kMetaLiveliness)] = std::to_string(q.liveliness_lease.count());
  out[std::string(kMetaQos)] = dds::to_string(q);
}

namespace {

std::int64_t to_int(const mcap::KeyValues& m, std::string_view key, std::int64_t lo) {
  const auto it = m.find(std::string(key));
  if (it == m.end()) throw std::runtime_error("channel metadata lacks '" + std::string(key) + "'");
  std::size_t used = 0;
  long long v = 0;
  try {
    v = std::stoll(it->second, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != it->second.size() || it->second.empty() || v < lo) {
    throw std::runtime_error("channel metadata '" + std::string(key) + "': expected an integer >= " +
                             std::to_string(lo) + ", got '" + it->second + "'");
  }
  return v;
}

}  // namespace

std::string ros2_qos_profiles(const dds::Qos& q) {
  // rmw enums: reliability 1 reliable, 2 best effort; durability 1
  // transient local, 2 volatile; liveliness 1 automatic. A zero duration
  // (not set) is rmw's infinite, {2147483647, 4294967295}.
  auto duration = [](std::chrono::nanoseconds d) {
    if (d.count() <= 0) return std::string("\n    sec: 2147483647\n    nsec: 4294967295");
    return "\n    sec: " + std::to_string(d.count() / 1'000'000'000) + "\n    nsec: " + std::to_string(d.count() % 1'000'000'000);
  };
  return "- history: 3\n  depth: 0\n  reliability: " +
         std::string(q.reliability == dds::Reliability::Reliable ? "1" : "2") +
         "\n  durability: " + std::string(q.durability == dds::Durability::TransientLocal ? "1" : "2") +
         "\n  deadline:" + duration(q.deadline) + "\n  lifespan:" + duration({}) +
         "\n  liveliness: 1\n  liveliness_lease_duration:" + duration(q.liveliness_lease) +
         "\n  avoid_ros_namespace_conventions: false\n";
}

std::string recorded_topic_name(std::string_view dds_topic, bool ros_type) {
  if (ros_type) {
    if (auto ros = dds::dds_topic_to_ros(dds_topic)) return *ros;
  }
  return std::string(dds_topic);
}

std::string dds_topic_of_recorded(std::string_view recorded_topic, bool ros_type) {
  if (ros_type && !recorded_topic.empty() && recorded_topic[0] == '/') {
    return std::string(dds::kRosTopicPrefix) + std::string(recorded_topic);
  }
  return std::string(recorded_topic);
}

std::optional<dds::Qos> qos_from_metadata(const mcap::KeyValues& m) {
  const auto rel = m.find(std::string(kMetaReliability));
  if (rel == m.end()) return std::nullopt;
  dds::Qos q;
  if (rel->second == "reliable") {
    q.reliability = dds::Reliability::Reliable;
  } else if (rel->second == "best_effort") {
    q.reliability = dds::Reliability::BestEffort;
  } else {
    throw std::runtime_error("channel metadata '" + std::string(kMetaReliability) +
                             "': expected 'reliable' or 'best_effort', got '" + rel->second + "'");
  }
  const auto dur = m.find(std::string(kMetaDurability));
  if (dur == m.end() || (dur->second != "volatile" && dur->second != "transient_local")) {
    throw std::runtime_error("channel metadata '" + std::string(kMetaDurability) +
                             "': expected 'volatile' or 'transient_local'");
  }
  q.durability = dur->second == "volatile" ? dds::Durability::Volatile : dds::Durability::TransientLocal;
  q.depth = static_cast<std::int32_t>(to_int(m, kMetaDepth, 1));
  q.deadline = std::chrono::nanoseconds(to_int(m, kMetaDeadline, 0));
  q.liveliness_lease = std::chrono::nanoseconds(to_int(m, kMetaLiveliness, 0));
  return q;
}

std::string human_bytes(double b) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  int u = 0;
  while (b >= 1024.0 && u < 4) {
    b /= 1024.0;
    ++u;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, u == 0 ? "%.0f %s" : "%.1f %s", b, units[u]);
  return buf;
}

std::string utc_time(std::int64_t ns) {
  const time_t s = static_cast<time_t>(ns / 1'000'000'000);
  tm t{};
  gmtime_r(&s, &t);
  char buf[64];
  const std::size_t n = std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &t);
  std::snprintf(buf + n, sizeof buf - n, ".%09lldZ", static_cast<long long>(ns % 1'000'000'000));
  return buf;
}

}  // namespace chassis::logger
