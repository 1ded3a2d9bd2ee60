// What a campaign records of one run: tools/experiment's metrics of its
// experiment kind, by name, with their units in the names.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "report.hpp"

namespace chassis::campaign {

struct Metric {
  std::string name;   // e.g. "yaw_mean_degps"
  double value = 0;   // NaN when the run did not give it (the analysis found no steady part, ...)
};

// Step and sine (3.1, 3.2): speed_mean_mps, speed_band_mps, yaw_mean_degps,
// yaw_band_degps (and rise_10_90_s for a step). Paths (3.3, 3.5 and the
// disturbance line): path_rms_cm, path_max_cm, end_error_cm. Circle (3.4):
// radius_error_pct (the largest |R/R0 - 1| over the lateral-acceleration
// bins) and radius_slope_pct_per_mps2.
std::vector<Metric> metrics_of(const experiment::Run& run, experiment::Kind kind);

// The metric names metrics_of gives for a kind, in order.
std::vector<std::string> metric_names(experiment::Kind kind);

// Plain words for a metric name, with its unit, for reports.
std::string describe_metric(const std::string& name);

}  // namespace chassis::campaign
