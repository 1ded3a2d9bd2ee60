// A campaign's report (report.md and figures/ in its folder): per scenario and
// metric the distribution over the vehicles as box plots (gnuplot, when it is
// installed) and per controller the median with its 95 % interval; paired
// differences on the same vehicles with Wilcoxon's test and Holm's
// adjustment; the worst vehicles, each with the command that replays it
// through the whole stack.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "campaign.hpp"

namespace chassis::campaign {

struct ReportInfo {
  std::string command;      // how the results were made
  std::string machine;      // load and cores while they were made
  double wall_s = 0;
  std::size_t failed = 0;   // runs that threw
};

// Returns report.md's path.
std::filesystem::path write_campaign_report(const std::filesystem::path& dir, const Config& c,
                                            const std::vector<ResultRow>& rows, const ReportInfo& info);

}  // namespace chassis::campaign
