#include "clock_offset.hpp"

#include <algorithm>

#include "chassis/core/units.hpp"

namespace chassis::launcher {

void ClockOffsetEstimator::prune(std::deque<Point>& points, std::int64_t now_ns) const {
  while (!points.empty() && now_ns - points.front().at_ns > window_ns_) points.pop_front();
}

void ClockOffsetEstimator::add(const std::string& host, std::int64_t stamp_ns, std::int64_t receive_ns,
                               std::int64_t now_ns) {
  auto& points = points_[host];
  prune(points, now_ns);
  points.push_back({now_ns, stamp_ns - receive_ns});
}

std::optional<ClockOffsetEstimator::Estimate> ClockOffsetEstimator::estimate(const std::string& host,
                                                                              std::int64_t now_ns) {
  auto it = points_.find(host);
  if (it == points_.end()) return std::nullopt;
  prune(it->second, now_ns);
  if (it->second.empty()) return std::nullopt;
  const auto best = std::max_element(it->second.begin(), it->second.end(),
                                     [](const Point& a, const Point& b) { return a.ahead_ns < b.ahead_ns; });
  return Estimate{units::ns_to_ms(best->ahead_ns), static_cast<int>(it->second.size())};
}

std::map<std::string, ClockOffsetEstimator::Estimate> ClockOffsetEstimator::estimates(std::int64_t now_ns) {
  std::map<std::string, Estimate> out;
  for (const auto& [host, points] : points_) {
    if (auto e = estimate(host, now_ns)) out[host] = *e;
  }
  return out;
}

std::string host_of_source(const std::string& source) {
  const auto at = source.rfind('@');
  return at == std::string::npos ? std::string() : source.substr(at + 1);
}

}  // namespace chassis::launcher
