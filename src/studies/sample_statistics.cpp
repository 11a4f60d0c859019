#include "studies/sample_statistics.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

namespace stallflutter {
namespace {

std::vector<double> finite_values(const std::vector<double>& values) {
  std::vector<double> v;
  v.reserve(values.size());
  for (double x : values) {
    if (std::isfinite(x)) v.push_back(x);
  }
  return v;
}

// The sample quantile of sorted values at probability p: linear between the order statistics
// at (n - 1) p (Hyndman and Fan's type 7, numpy's default).
double sorted_quantile(const std::vector<double>& sorted, double p) {
  const double h = (static_cast<double>(sorted.size()) - 1.0) * std::clamp(p, 0.0, 1.0);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

// The pairs where both are finite.
std::pair<std::vector<double>, std::vector<double>> finite_pairs(const std::vector<double>& x,
                                                                 const std::vector<double>& y) {
  std::pair<std::vector<double>, std::vector<double>> p;
  for (std::size_t i = 0; i < std::min(x.size(), y.size()); ++i) {
    if (std::isfinite(x[i]) && std::isfinite(y[i])) {
      p.first.push_back(x[i]);
      p.second.push_back(y[i]);
    }
  }
  return p;
}

// Ranks 1..n, ties at their mean rank.
std::vector<double> ranks(const std::vector<double>& v) {
  std::vector<std::size_t> order(v.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&v](std::size_t a, std::size_t b) { return v[a] < v[b]; });
  std::vector<double> r(v.size());
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
    const double mean_rank = 0.5 * static_cast<double>(i + j) + 1.0;
    for (std::size_t k = i; k <= j; ++k) r[order[k]] = mean_rank;
    i = j + 1;
  }
  return r;
}

double pearson(const std::vector<double>& x, const std::vector<double>& y) {
  const auto n = static_cast<double>(x.size());
  const double mx = std::accumulate(x.begin(), x.end(), 0.0) / n, my = std::accumulate(y.begin(), y.end(), 0.0) / n;
  double sxy = 0.0, sxx = 0.0, syy = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  if (!(sxx > 0.0 && syy > 0.0)) return NAN;
  return sxy / std::sqrt(sxx * syy);
}

}  // namespace

OutputStatistics output_statistics(const std::vector<double>& values, const std::vector<double>& probabilities) {
  OutputStatistics s;
  std::vector<double> v = finite_values(values);
  s.samples = static_cast<long>(v.size());
  s.failed = static_cast<long>(values.size() - v.size());
  const auto n = static_cast<double>(v.size());
  if (v.empty()) {
    s.mean = s.mean_standard_error = s.standard_deviation = s.standard_deviation_error = NAN;
    for (double p : probabilities) s.quantiles.push_back({p, NAN, NAN});
    return s;
  }
  s.mean = std::accumulate(v.begin(), v.end(), 0.0) / n;
  double m2 = 0.0, m4 = 0.0;
  for (double x : v) {
    const double d2 = (x - s.mean) * (x - s.mean);
    m2 += d2;
    m4 += d2 * d2;
  }
  if (v.size() >= 2) {
    const double variance = m2 / (n - 1.0);
    s.standard_deviation = std::sqrt(variance);
    s.mean_standard_error = s.standard_deviation / std::sqrt(n);
    const double variance_of_variance = std::max(0.0, (m4 / n - (m2 / n) * (m2 / n)) / n);
    s.standard_deviation_error = s.standard_deviation > 0.0 ? std::sqrt(variance_of_variance) / (2.0 * s.standard_deviation) : 0.0;
  } else {
    s.standard_deviation = s.mean_standard_error = s.standard_deviation_error = NAN;
  }
  std::sort(v.begin(), v.end());
  for (double p : probabilities) {
    QuantileEstimate q{p, sorted_quantile(v, p), NAN};
    if (v.size() >= 2) {
      const double spread = std::sqrt(n * p * (1.0 - p)) / (n - 1.0);
      q.standard_error = 0.5 * (sorted_quantile(v, p + spread) - sorted_quantile(v, p - spread));
    }
    s.quantiles.push_back(q);
  }
  return s;
}

double rank_correlation(const std::vector<double>& x, const std::vector<double>& y) {
  const auto [fx, fy] = finite_pairs(x, y);
  if (fx.size() < 3) return NAN;
  return pearson(ranks(fx), ranks(fy));
}

double first_order_sobol_index(const std::vector<double>& x, const std::vector<double>& y, bool random_design) {
  // Named references, not a structured binding: a lambda below captures fx (clang refuses to
  // capture a binding before C++20's P1091 is implemented).
  const auto pairs = finite_pairs(x, y);
  const std::vector<double>& fx = pairs.first;
  const std::vector<double>& fy = pairs.second;
  const std::size_t n = fx.size();
  if (n < 8) return NAN;
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&fx](std::size_t a, std::size_t b) { return fx[a] < fx[b]; });
  const double mean = std::accumulate(fy.begin(), fy.end(), 0.0) / static_cast<double>(n);
  double total = 0.0;
  for (double v : fy) total += (v - mean) * (v - mean);
  if (!(total > 0.0)) return NAN;
  const auto bins = static_cast<std::size_t>(std::floor(std::sqrt(static_cast<double>(n))));
  double between = 0.0, within = 0.0;
  for (std::size_t b = 0; b < bins; ++b) {
    const std::size_t from = b * n / bins, to = (b + 1) * n / bins;
    double m = 0.0;
    for (std::size_t k = from; k < to; ++k) m += fy[order[k]];
    m /= static_cast<double>(to - from);
    between += static_cast<double>(to - from) * (m - mean) * (m - mean);
    for (std::size_t k = from; k < to; ++k) within += (fy[order[k]] - m) * (fy[order[k]] - m);
  }
  // Random points: E[between] = n Var(E[y|bin]) + (B - 1) W, W = within / (n - B) the pooled variance.
  const double pooled = within / static_cast<double>(n - bins);
  return (between - (random_design ? static_cast<double>(bins - 1) * pooled : 0.0)) / total;
}

}  // namespace stallflutter
