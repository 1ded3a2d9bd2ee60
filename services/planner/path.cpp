#include "path.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace chassis::planner {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDegToRad = kPi / 180.0;

}  // namespace

double wrap_angle(double a) { return a - 2.0 * kPi * std::floor((a + kPi) / (2.0 * kPi)); }

// ---- building -------------------------------------------------------------

void PathBuilder::add(double x, double y, double heading, double curvature) {
  if (samples_.empty()) {
    samples_.push_back({0.0, x, y, heading, curvature});
    return;
  }
  const PathSample& last = samples_.back();
  const double ds = std::hypot(x - last.x_m, y - last.y_m);
  // Keep the heading continuous so that interpolation never goes the long way round.
  const double h = last.heading_rad + wrap_angle(heading - last.heading_rad);
  if (ds < 1e-9) return;  // a segment's first point is the previous one's last
  samples_.push_back({last.s_m + ds, x, y, h, curvature});
}

void PathBuilder::line(double length_m) {
  if (!(length_m > 0) || !std::isfinite(length_m)) throw std::invalid_argument("a line needs a length > 0");
  const double c = std::cos(heading_), s = std::sin(heading_);
  add(x_, y_, heading_, 0.0);
  const int n = std::max(1, static_cast<int>(std::ceil(length_m / kSpacing_m)));
  for (int k = 1; k <= n; ++k) {
    const double d = length_m * k / n;
    add(x_ + d * c, y_ + d * s, heading_, 0.0);
  }
  x_ += length_m * c;
  y_ += length_m * s;
}

void PathBuilder::arc(double radius_m, double angle_rad) {
  if (!(radius_m > 0) || !std::isfinite(radius_m)) throw std::invalid_argument("an arc needs a radius > 0");
  if (angle_rad == 0 || !std::isfinite(angle_rad)) throw std::invalid_argument("an arc needs a non-zero angle");
  const double sigma = angle_rad > 0 ? 1.0 : -1.0;
  // The centre lies on the side the arc turns to.
  const double cx = x_ - sigma * radius_m * std::sin(heading_);
  const double cy = y_ + sigma * radius_m * std::cos(heading_);
  auto point = [&](double phi) {
    return std::array<double, 2>{cx + sigma * radius_m * std::sin(phi), cy - sigma * radius_m * std::cos(phi)};
  };
  add(x_, y_, heading_, sigma / radius_m);
  const int n = std::max(1, static_cast<int>(std::ceil(radius_m * std::abs(angle_rad) / kSpacing_m)));
  for (int k = 1; k <= n; ++k) {
    const double phi = heading_ + angle_rad * k / n;
    const auto p = point(phi);
    add(p[0], p[1], phi, sigma / radius_m);
  }
  const auto end = point(heading_ + angle_rad);
  x_ = end[0];
  y_ = end[1];
  heading_ += angle_rad;
}

void PathBuilder::sine(double amplitude_m, double wavelength_m, double length_m, double phase_rad) {
  if (!std::isfinite(amplitude_m)) throw std::invalid_argument("a sine needs a finite amplitude");
  if (!(wavelength_m > 0) || !std::isfinite(wavelength_m)) throw std::invalid_argument("a sine needs a wavelength > 0");
  if (!(length_m > 0) || !std::isfinite(length_m)) throw std::invalid_argument("a sine needs a length > 0");
  const double k = 2.0 * kPi / wavelength_m;
  const double c = std::cos(heading_), s = std::sin(heading_);
  const double y0 = amplitude_m * std::sin(phase_rad);  // shifted so the wave starts at the current point
  auto place = [&](double u) {
    const double v = amplitude_m * std::sin(k * u + phase_rad) - y0;
    const double dv = amplitude_m * k * std::cos(k * u + phase_rad);
    const double ddv = -amplitude_m * k * k * std::sin(k * u + phase_rad);
    // Curvature of a graph v(u): v'' / (1 + v'^2)^(3/2).
    add(x_ + u * c - v * s, y_ + u * s + v * c, heading_ + std::atan(dv), ddv / std::pow(1.0 + dv * dv, 1.5));
  };
  const double du = kSpacing_m / std::sqrt(1.0 + amplitude_m * k * amplitude_m * k);
  const int n = std::max(1, static_cast<int>(std::ceil(length_m / du)));
  for (int i = 0; i <= n; ++i) place(length_m * i / n);
  const double v_end = amplitude_m * std::sin(k * length_m + phase_rad) - y0;
  x_ += length_m * c - v_end * s;
  y_ += length_m * s + v_end * c;
}

void PathBuilder::waypoints(const std::vector<std::array<double, 2>>& points, double corner_radius_m) {
  if (!(corner_radius_m >= 0) || !std::isfinite(corner_radius_m)) {
    throw std::invalid_argument("corner radius must be >= 0");
  }
  std::vector<std::array<double, 2>> p{{x_, y_}};
  for (const auto& q : points) {
    if (!std::isfinite(q[0]) || !std::isfinite(q[1])) throw std::invalid_argument("waypoints must be finite");
    if (std::hypot(q[0] - p.back()[0], q[1] - p.back()[1]) > 1e-9) p.push_back(q);
  }
  if (p.size() < 2) throw std::invalid_argument("waypoints need at least one point away from the start");
  const std::size_t legs = p.size() - 1;
  std::vector<double> heading(legs), length(legs);
  for (std::size_t i = 0; i < legs; ++i) {
    heading[i] = std::atan2(p[i + 1][1] - p[i][1], p[i + 1][0] - p[i][0]);
    length[i] = std::hypot(p[i + 1][0] - p[i][0], p[i + 1][1] - p[i][1]);
  }
  // Corner i sits between leg i-1 and leg i: turn angle, and the length of
  // leg it takes on each side (tangent length r tan(|turn|/2)), at most half
  // of either leg so that neighbouring corners never overlap.
  std::vector<double> turn(legs, 0.0), tangent(legs, 0.0), radius(legs, 0.0);
  for (std::size_t i = 1; i < legs; ++i) {
    turn[i] = wrap_angle(heading[i] - heading[i - 1]);
    if (std::abs(turn[i]) > kPi - 1e-6) {
      throw std::invalid_argument("waypoint " + std::to_string(i) + " reverses the path onto itself; use two corners");
    }
    if (corner_radius_m == 0 || std::abs(turn[i]) < 1e-9) continue;
    const double half = std::tan(0.5 * std::abs(turn[i]));
    tangent[i] = std::min(corner_radius_m * half, 0.5 * std::min(length[i - 1], length[i]));
    radius[i] = tangent[i] / half;
  }
  heading_ = heading[0];
  for (std::size_t i = 0; i < legs; ++i) {
    const double straight = length[i] - tangent[i] - (i + 1 < legs ? tangent[i + 1] : 0.0);
    if (straight > 1e-9) line(straight);
    if (i + 1 < legs) {
      if (radius[i + 1] > 0) {
        arc(radius[i + 1], turn[i + 1]);
      } else {
        heading_ += turn[i + 1];  // a sharp corner
      }
    }
  }
}

std::vector<PathSample> PathBuilder::finish() const {
  if (samples_.size() < 2) throw std::invalid_argument("the path is empty");
  return samples_;
}

// ---- the path file --------------------------------------------------------

namespace {

// Plausible ranges, argued in deploy/scenarios/README.md: a path of a
// facility, sampled every kSpacing_m (a kilometre is 50 000 samples).
constexpr config::InRange<double> kLength{0.01, 1000.0};
constexpr config::InRange<double> kCoordinate{-1000.0, 1000.0};

void add_segment(PathBuilder& b, const config::Node& seg) {
  if (!seg.is_map()) seg.fail_expected("a mapping with one of line, arc, sine, waypoints");
  const auto entries = seg.entries();
  if (entries.size() != 1) {
    seg.fail("a segment is exactly one of line, arc, sine, waypoints; got " + std::to_string(entries.size()) + " keys");
  }
  const auto& [kind, n] = entries.front();
  try {
    if (kind == "line") {
      b.line(n.get<double>("length_m", kLength));
    } else if (kind == "arc") {
      const double r = n.get<double>("radius_m", config::in_range(0.1, 1000.0));
      const double a = n.get<double>("angle_deg", config::magnitude_in_range(0.1, 3600.0));
      b.arc(r, a * kDegToRad);
    } else if (kind == "sine") {
      const double amp = n.get<double>("amplitude_m", config::in_range(-100.0, 100.0));
      const double wl = n.get<double>("wavelength_m", config::in_range(0.5, 1000.0));
      const double len = n.get<double>("length_m", kLength);
      const double ph = n.get_or<double>("phase_deg", 0.0, config::in_range(-360.0, 360.0));
      b.sine(amp, wl, len, ph * kDegToRad);
    } else if (kind == "waypoints") {
      std::vector<std::array<double, 2>> pts;
      for (const auto& q : n.at("points_m").items()) pts.push_back(q.as<std::array<double, 2>>(kCoordinate));
      b.waypoints(pts, n.get_or<double>("corner_radius_m", 0.0, config::in_range(0.0, 100.0)));
    } else {
      seg.fail("unknown segment '" + kind + "': expected line, arc, sine or waypoints");
    }
  } catch (const std::invalid_argument& e) {
    n.fail(e.what());
  }
  n.check_all_used();
}

}  // namespace

std::map<std::string, PathSpec> load_paths(const config::Node& root) {
  std::map<std::string, PathSpec> out;
  const auto paths = root.at("paths");
  if (!paths.is_map()) paths.fail_expected("a mapping of path names to paths");
  for (const auto& [name, node] : paths.entries()) {
    // The name travels in OperatorInput.path_name, a string<31>.
    if (name.empty() || name.size() > 31) node.fail("a path name has 1 to 31 characters");
    PathSpec p;
    p.name = name;
    p.speed_mps = node.get<double>("speed_mps", config::in_range(0.01, 5.0));
    p.heading = node.get_enum_or<HeadingMode>("heading", HeadingMode::Tangent,
                                              {{"tangent", HeadingMode::Tangent}, {"held", HeadingMode::Held}});
    p.heading_offset_rad = node.get_or<double>("heading_offset_deg", 0.0, config::in_range(-180.0, 180.0)) * kDegToRad;
    p.anchor = node.get_enum_or<Anchor>("anchor", Anchor::StartPose,
                                        {{"start_pose", Anchor::StartPose}, {"odometry", Anchor::OdometryFrame}});
    p.align = node.get_enum_or<Alignment>("align", Alignment::Axis,
                                          {{"axis", Alignment::Axis}, {"start_tangent", Alignment::StartTangent}});
    if (p.align != Alignment::Axis && p.anchor != Anchor::StartPose) {
      node.at("align").fail("a path in odometry coordinates (anchor: odometry) is not turned at the start; "
                            "align needs anchor: start_pose");
    }
    const auto segments = node.at("segments");
    const auto items = segments.items();
    if (items.empty()) segments.fail("a path needs at least one segment");
    PathBuilder b;
    for (const auto& seg : items) add_segment(b, seg);
    try {
      p.samples = b.finish();
    } catch (const std::invalid_argument& e) {
      segments.fail(e.what());
    }
    out.emplace(name, std::move(p));
  }
  if (out.empty()) paths.fail("no paths defined");
  return out;
}

// ---- following ------------------------------------------------------------

kinematics::Pose2d PathSpec::origin(const kinematics::Pose2d& start) const {
  if (anchor == Anchor::OdometryFrame) return {};
  kinematics::Pose2d o = start;
  if (align == Alignment::StartTangent && !samples.empty()) o.yaw_rad -= samples.front().heading_rad;
  return o;
}

PathTrack::PathTrack(const std::vector<PathSample>& path_frame, const kinematics::Pose2d& origin) {
  if (path_frame.size() < 2) throw std::invalid_argument("a path needs at least two samples");
  const double c = std::cos(origin.yaw_rad), s = std::sin(origin.yaw_rad);
  samples_.reserve(path_frame.size());
  for (const auto& p : path_frame) {
    samples_.push_back({p.s_m, origin.x_m + c * p.x_m - s * p.y_m, origin.y_m + s * p.x_m + c * p.y_m,
                        p.heading_rad + origin.yaw_rad, p.curvature_1pm});
  }
}

Projection PathTrack::project(double x, double y, double behind_m, double ahead_m) {
  const double s0 = samples_[index_].s_m;
  std::size_t lo = index_;
  while (lo > 0 && samples_[lo].s_m > s0 - behind_m) --lo;
  std::size_t hi = index_;
  while (hi + 1 < samples_.size() && samples_[hi].s_m < s0 + ahead_m) ++hi;
  if (hi == lo) hi = std::min(lo + 1, samples_.size() - 1);
  if (hi == lo) lo = hi - 1;

  double best = std::numeric_limits<double>::infinity();
  std::size_t best_i = lo;
  double best_t = 0;
  for (std::size_t i = lo; i < hi; ++i) {
    const auto& a = samples_[i];
    const auto& b = samples_[i + 1];
    const double dx = b.x_m - a.x_m, dy = b.y_m - a.y_m;
    const double len2 = dx * dx + dy * dy;
    const double t = len2 > 0 ? std::clamp(((x - a.x_m) * dx + (y - a.y_m) * dy) / len2, 0.0, 1.0) : 0.0;
    const double ex = x - (a.x_m + t * dx), ey = y - (a.y_m + t * dy);
    const double d2 = ex * ex + ey * ey;
    if (d2 < best) {
      best = d2;
      best_i = i;
      best_t = t;
    }
  }
  index_ = best_i;
  const auto& a = samples_[best_i];
  const auto& b = samples_[best_i + 1];
  Projection p;
  p.index = best_i;
  p.point = {a.s_m + best_t * (b.s_m - a.s_m), a.x_m + best_t * (b.x_m - a.x_m), a.y_m + best_t * (b.y_m - a.y_m),
             a.heading_rad + best_t * (b.heading_rad - a.heading_rad),
             a.curvature_1pm + best_t * (b.curvature_1pm - a.curvature_1pm)};
  p.lateral_m = -(x - p.point.x_m) * std::sin(p.point.heading_rad) + (y - p.point.y_m) * std::cos(p.point.heading_rad);
  return p;
}

PathSample PathTrack::at(double s_m) const {
  if (s_m <= samples_.front().s_m) return samples_.front();
  if (s_m >= samples_.back().s_m) return samples_.back();
  const auto it = std::upper_bound(samples_.begin(), samples_.end(), s_m,
                                   [](double s, const PathSample& p) { return s < p.s_m; });
  const auto& b = *it;
  const auto& a = *(it - 1);
  const double t = (s_m - a.s_m) / (b.s_m - a.s_m);
  return {s_m, a.x_m + t * (b.x_m - a.x_m), a.y_m + t * (b.y_m - a.y_m),
          a.heading_rad + t * (b.heading_rad - a.heading_rad), a.curvature_1pm + t * (b.curvature_1pm - a.curvature_1pm)};
}

}  // namespace chassis::planner
