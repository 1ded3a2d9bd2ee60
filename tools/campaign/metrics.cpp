#include "metrics.hpp"

#include <cmath>
#include <limits>

namespace chassis::campaign {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

std::vector<std::string> metric_names(experiment::Kind kind) {
  using experiment::Kind;
  switch (kind) {
    case Kind::Step:
      return {"speed_mean_mps", "speed_band_mps", "yaw_mean_degps", "yaw_band_degps", "rise_10_90_s"};
    case Kind::Sine:
      return {"speed_mean_mps", "speed_band_mps", "yaw_mean_degps", "yaw_band_degps"};
    case Kind::Line:
    case Kind::Snake:
      return {"path_rms_cm", "path_max_cm", "end_error_cm"};
    case Kind::Circle:
      return {"radius_error_pct", "radius_slope_pct_per_mps2"};
  }
  return {};
}

std::vector<Metric> metrics_of(const experiment::Run& run, experiment::Kind kind) {
  std::vector<Metric> out;
  for (const auto& name : metric_names(kind)) out.push_back({name, kNaN});
  auto set = [&](const char* name, double v) {
    for (auto& m : out) {
      if (m.name == name) m.value = v;
    }
  };
  if (run.tracking) {
    set("speed_mean_mps", run.tracking->speed_mean_mps);
    set("speed_band_mps", run.tracking->speed_band_mps);
    set("yaw_mean_degps", run.tracking->yaw_mean_degps);
    set("yaw_band_degps", run.tracking->yaw_band_degps);
  }
  if (run.rise && run.rise->rise_10_90_s) set("rise_10_90_s", *run.rise->rise_10_90_s);
  if (run.path) {
    set("path_rms_cm", run.path->rms_lateral_m * 100.0);
    set("path_max_cm", run.path->max_lateral_m * 100.0);
    set("end_error_cm", run.path->end_error_m * 100.0);
  }
  if (run.circle && !run.circle->points.empty()) {
    double worst = 0.0;
    for (const auto& p : run.circle->points) worst = std::max(worst, std::abs(p.radius_ratio - 1.0));
    set("radius_error_pct", worst * 100.0);
    set("radius_slope_pct_per_mps2", run.circle->slope_per_mps2 * 100.0);
  }
  return out;
}

std::string describe_metric(const std::string& name) {
  if (name == "speed_mean_mps") return "speed error, mean |v - v_sp| (m/s)";
  if (name == "speed_band_mps") return "speed error, max |v - v_sp| (m/s)";
  if (name == "yaw_mean_degps") return "yaw-rate error, mean |wz - wz_sp| (deg/s)";
  if (name == "yaw_band_degps") return "yaw-rate error, max |wz - wz_sp| (deg/s)";
  if (name == "rise_10_90_s") return "speed rise time 10-90 % (s)";
  if (name == "path_rms_cm") return "lateral path error, RMS (cm)";
  if (name == "path_max_cm") return "lateral path error, max (cm)";
  if (name == "end_error_cm") return "distance from the path's end at rest (cm)";
  if (name == "radius_error_pct") return "turning-radius error, max |R/R0 - 1| over the bins (%)";
  if (name == "radius_slope_pct_per_mps2") return "turning-radius ratio slope, understeer > 0 (%/(m/s^2))";
  return name;
}

}  // namespace chassis::campaign
