// The statistics of a campaign's report, distribution-free, since the
// metrics of a population of vehicles are skewed and heavy-tailed:
//   - the median with its 95 % confidence interval from order statistics
//     (exact binomial: the interval between the j-th and k-th smallest of n
//     covers the median with probability >= 95 %);
//   - paired comparisons on the same vehicles: the median of the differences
//     with the same interval, the share of vehicles on which the first is
//     better, and Wilcoxon's signed-rank test (normal approximation with the
//     tie correction, continuity-corrected; exact enough for n >= 50);
//   - Holm's step-down adjustment of a family of p-values.
#pragma once

#include <cstddef>
#include <vector>

namespace chassis::campaign {

struct MedianCi {
  std::size_t n = 0;
  double median = 0, lo = 0, hi = 0;  // lo, hi: the 95 % interval (NaN if n is too small)
};
// NaNs are left out (and not counted in n).
MedianCi median_ci(std::vector<double> values, double confidence = 0.95);

struct Paired {
  std::size_t n = 0;         // pairs where both are numbers
  MedianCi difference;       // of a - b
  double share_a_lower = 0;  // fraction of pairs with a < b (ties count half)
  double w_plus = 0;         // Wilcoxon's W+ (the sum of the ranks of positive differences)
  double z = 0;
  double p = 1;              // two-sided
};
// a[i] and b[i] are the same vehicle's.
Paired paired(const std::vector<double>& a, const std::vector<double>& b);

// Holm's adjusted p-values, in the order given.
std::vector<double> holm(const std::vector<double>& p);

// P(X <= k) for X ~ Binomial(n, 1/2).
double binomial_half_cdf(std::size_t k, std::size_t n);

// Quantile q in [0, 1] of sorted values (linear between order statistics).
double quantile(const std::vector<double>& sorted, double q);

}  // namespace chassis::campaign
