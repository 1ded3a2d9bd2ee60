#include "stats.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace chassis::campaign {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double median_of_sorted(const std::vector<double>& v) {
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

double binomial_half_cdf(std::size_t k, std::size_t n) {
  if (k >= n) return 1.0;
  // Sum of C(n, i) / 2^n in log space.
  double sum = 0.0;
  const double ln2n = static_cast<double>(n) * std::log(2.0);
  for (std::size_t i = 0; i <= k; ++i) {
    const double ln = std::lgamma(static_cast<double>(n) + 1.0) - std::lgamma(static_cast<double>(i) + 1.0) -
                      std::lgamma(static_cast<double>(n - i) + 1.0) - ln2n;
    sum += std::exp(ln);
  }
  return std::min(sum, 1.0);
}

double quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return kNaN;
  const double pos = q * static_cast<double>(sorted.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(pos));
  if (i + 1 >= sorted.size()) return sorted.back();
  return sorted[i] + (pos - static_cast<double>(i)) * (sorted[i + 1] - sorted[i]);
}

MedianCi median_ci(std::vector<double> values, double confidence) {
  values.erase(std::remove_if(values.begin(), values.end(), [](double v) { return std::isnan(v); }), values.end());
  std::sort(values.begin(), values.end());
  MedianCi r;
  r.n = values.size();
  if (r.n == 0) return {0, kNaN, kNaN, kNaN};
  r.median = median_of_sorted(values);
  // The largest j with P(X < j) = P(X <= j - 1) <= (1 - confidence) / 2:
  // [x_(j), x_(n+1-j)] (1-based) covers the median with at least `confidence`.
  const double tail = (1.0 - confidence) / 2.0;
  std::size_t j = 0;
  while (j + 1 <= r.n / 2 && binomial_half_cdf(j, r.n) <= tail) ++j;
  if (j == 0) {
    r.lo = r.hi = kNaN;  // too few values for the interval
  } else {
    r.lo = values[j - 1];
    r.hi = values[r.n - j];
  }
  return r;
}

Paired paired(const std::vector<double>& a, const std::vector<double>& b) {
  Paired r;
  std::vector<double> d;
  double lower = 0.0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    if (std::isnan(a[i]) || std::isnan(b[i])) continue;
    d.push_back(a[i] - b[i]);
    lower += a[i] < b[i] ? 1.0 : a[i] == b[i] ? 0.5 : 0.0;
  }
  r.n = d.size();
  if (r.n == 0) return r;
  r.share_a_lower = lower / static_cast<double>(r.n);
  r.difference = median_ci(d);
  // Wilcoxon signed-rank: zero differences dropped, ranks of |d| with ties
  // averaged.
  std::vector<double> nz;
  for (double x : d) {
    if (x != 0.0) nz.push_back(x);
  }
  const std::size_t m = nz.size();
  if (m == 0) {
    r.p = 1.0;
    return r;
  }
  std::vector<std::size_t> order(m);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return std::abs(nz[x]) < std::abs(nz[y]); });
  std::vector<double> rank(m);
  double ties = 0.0;  // sum of t^3 - t over groups of ties
  for (std::size_t i = 0; i < m;) {
    std::size_t k = i;
    while (k + 1 < m && std::abs(nz[order[k + 1]]) == std::abs(nz[order[i]])) ++k;
    const double avg = 0.5 * (static_cast<double>(i + 1) + static_cast<double>(k + 1));
    for (std::size_t t = i; t <= k; ++t) rank[order[t]] = avg;
    const double t = static_cast<double>(k - i + 1);
    ties += t * t * t - t;
    i = k + 1;
  }
  for (std::size_t i = 0; i < m; ++i) {
    if (nz[i] > 0) r.w_plus += rank[i];
  }
  const double n = static_cast<double>(m);
  const double mean = n * (n + 1.0) / 4.0;
  const double var = n * (n + 1.0) * (2.0 * n + 1.0) / 24.0 - ties / 48.0;
  if (var <= 0.0) {
    r.p = 1.0;
    return r;
  }
  const double dev = r.w_plus - mean;
  const double corrected = std::max(0.0, std::abs(dev) - 0.5);
  r.z = std::copysign(corrected / std::sqrt(var), dev);
  r.p = std::erfc(corrected / std::sqrt(var) / std::sqrt(2.0));
  return r;
}

std::vector<double> holm(const std::vector<double>& p) {
  const std::size_t m = p.size();
  std::vector<std::size_t> order(m);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p[a] < p[b]; });
  std::vector<double> out(m);
  double running = 0.0;
  for (std::size_t i = 0; i < m; ++i) {
    const double adj = std::min(1.0, static_cast<double>(m - i) * p[order[i]]);
    running = std::max(running, adj);
    out[order[i]] = running;
  }
  return out;
}

}  // namespace chassis::campaign
