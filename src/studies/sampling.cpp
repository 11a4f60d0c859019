#include "studies/sampling.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <boost/math/distributions/normal.hpp>
#include <boost/random/sobol.hpp>
#include <cmath>
#include <numeric>

#include "numerics/option_checks.hpp"

namespace stallflutter {
namespace {

// SplitMix64 (Steele, Lea and Flood 2014): a bijective mix of 64 bits, so that a counter gives
// independent-looking numbers and sample i is computed from (seed, i) alone.
std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

// A number in (0, 1) from the 53 high bits of a hash of (seed, stream, index).
double unit_open(std::uint64_t seed, std::uint64_t stream, std::uint64_t index) {
  const std::uint64_t h = splitmix64(splitmix64(splitmix64(seed) ^ stream) ^ index);
  return (static_cast<double>(h >> 11) + 0.5) * 0x1p-53;
}

double standard_normal_quantile(double u) {
  return boost::math::quantile(boost::math::normal_distribution<double>(0.0, 1.0), u);
}
double standard_normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }
double standard_normal_pdf(double x) { return std::exp(-0.5 * x * x) / std::sqrt(2.0 * M_PI); }

bool finite(double v) { return std::isfinite(v); }

// The truncated standard normal on [a, b] (in standard deviations from the mean).
struct Truncation {
  double a, b, cdf_a, mass;
};
Truncation truncation_of(const Distribution& d) {
  const double a = (d.lower - d.mean) / d.standard_deviation, b = (d.upper - d.mean) / d.standard_deviation;
  return {a, b, standard_normal_cdf(a), standard_normal_cdf(b) - standard_normal_cdf(a)};
}

// The lognormal's log-space parameters from the variable's mean m and standard deviation s:
// sigma^2 = ln(1 + (s/m)^2), mu = ln m - sigma^2 / 2.
std::pair<double, double> lognormal_parameters(const Distribution& d) {
  const double sigma2 = std::log1p((d.standard_deviation / d.mean) * (d.standard_deviation / d.mean));
  return {std::log(d.mean) - 0.5 * sigma2, std::sqrt(sigma2)};
}

}  // namespace

const char* to_string(DistributionKind kind) {
  switch (kind) {
    case DistributionKind::kNormal: return "normal";
    case DistributionKind::kLognormal: return "lognormal";
    case DistributionKind::kUniform: return "uniform";
    case DistributionKind::kTruncatedNormal: return "truncated_normal";
    case DistributionKind::kList: return "list";
  }
  return "unknown";
}

const char* to_string(SamplingMethod method) {
  switch (method) {
    case SamplingMethod::kMonteCarlo: return "monte_carlo";
    case SamplingMethod::kLatinHypercube: return "latin_hypercube";
    case SamplingMethod::kSobol: return "sobol";
  }
  return "unknown";
}

bool Distribution::IsValid(std::string* why) const {
  const std::string kind_name = to_string(kind);
  auto positive_deviation = [&] {
    if (standard_deviation > 0.0 && finite(standard_deviation)) return true;
    return refuse(why, fmt::format("Distribution ({}): standard_deviation = {} must be positive and finite", kind_name,
                                   standard_deviation));
  };
  auto ordered_bounds = [&] {
    if (finite(lower) && finite(upper) && lower < upper) return true;
    return refuse(why, fmt::format("Distribution ({}): lower = {} must be below upper = {}, both finite", kind_name,
                                   lower, upper));
  };
  switch (kind) {
    case DistributionKind::kNormal:
      if (!finite(mean)) return refuse(why, fmt::format("Distribution (normal): mean = {} must be finite", mean));
      return positive_deviation();
    case DistributionKind::kLognormal:
      if (!(mean > 0.0 && finite(mean))) {
        return refuse(why, fmt::format("Distribution (lognormal): mean = {} must be positive and finite", mean));
      }
      return positive_deviation();
    case DistributionKind::kUniform: return ordered_bounds();
    case DistributionKind::kTruncatedNormal: {
      if (!finite(mean)) {
        return refuse(why, fmt::format("Distribution (truncated_normal): mean = {} must be finite", mean));
      }
      if (!positive_deviation() || !ordered_bounds()) return false;
      const Truncation t = truncation_of(*this);
      if (!(t.b > -37.0 && t.a < 37.0)) {
        return refuse(why, fmt::format("Distribution (truncated_normal): [lower, upper] = [{}, {}] lies more than 37 "
                                       "standard deviations from the mean {}: it holds no probability",
                                       lower, upper, mean));
      }
      return true;
    }
    case DistributionKind::kList:
      if (values.empty()) return refuse(why, "Distribution (list): values must hold at least one value");
      if (!std::all_of(values.begin(), values.end(), finite)) {
        return refuse(why, "Distribution (list): every value must be finite");
      }
      return true;
  }
  return refuse(why, fmt::format("Distribution: kind = {} is not a DistributionKind", static_cast<int>(kind)));
}

double Distribution::quantile(double u) const {
  switch (kind) {
    case DistributionKind::kNormal: return mean + standard_deviation * standard_normal_quantile(u);
    case DistributionKind::kLognormal: {
      const auto [mu, sigma] = lognormal_parameters(*this);
      return std::exp(mu + sigma * standard_normal_quantile(u));
    }
    case DistributionKind::kUniform: return lower + u * (upper - lower);
    case DistributionKind::kTruncatedNormal: {
      // Above the mean the lower tail's probabilities lose digits: reflect so that the interval
      // always reaches below the mean, where Phi keeps them.
      if (lower > mean) {
        Distribution mirror = *this;
        mirror.lower = 2.0 * mean - upper;
        mirror.upper = 2.0 * mean - lower;
        return 2.0 * mean - mirror.quantile(1.0 - u);
      }
      const Truncation t = truncation_of(*this);
      const double x = mean + standard_deviation * standard_normal_quantile(t.cdf_a + u * t.mass);
      return std::clamp(x, lower, upper);
    }
    case DistributionKind::kList: {
      const auto n = static_cast<double>(values.size());
      const auto k = static_cast<std::size_t>(std::min(n - 1.0, std::floor(u * n)));
      return values[k];
    }
  }
  return NAN;
}

double Distribution::expected_value() const {
  switch (kind) {
    case DistributionKind::kNormal:
    case DistributionKind::kLognormal: return mean;
    case DistributionKind::kUniform: return 0.5 * (lower + upper);
    case DistributionKind::kTruncatedNormal: {
      const Truncation t = truncation_of(*this);
      return mean + standard_deviation * (standard_normal_pdf(t.a) - standard_normal_pdf(t.b)) / t.mass;
    }
    case DistributionKind::kList:
      return std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
  }
  return NAN;
}

double Distribution::variance() const {
  switch (kind) {
    case DistributionKind::kNormal:
    case DistributionKind::kLognormal: return standard_deviation * standard_deviation;
    case DistributionKind::kUniform: return (upper - lower) * (upper - lower) / 12.0;
    case DistributionKind::kTruncatedNormal: {
      const Truncation t = truncation_of(*this);
      const double pa = standard_normal_pdf(t.a), pb = standard_normal_pdf(t.b);
      const double shift = (pa - pb) / t.mass;
      return standard_deviation * standard_deviation * (1.0 + (t.a * pa - t.b * pb) / t.mass - shift * shift);
    }
    case DistributionKind::kList: {
      const double m = expected_value();
      double sum = 0.0;
      for (double v : values) sum += (v - m) * (v - m);
      return sum / static_cast<double>(values.size());
    }
  }
  return NAN;
}

bool SamplingOptions::IsValid(std::string* why) const {
  if (!(samples >= 1 && samples <= kMaxStudySamples)) {
    return refuse(why, fmt::format("SamplingOptions::samples = {} must lie in [1, {}]", samples, kMaxStudySamples));
  }
  if (method != SamplingMethod::kMonteCarlo && method != SamplingMethod::kLatinHypercube &&
      method != SamplingMethod::kSobol) {
    return refuse(why, fmt::format("SamplingOptions::method = {} is not a SamplingMethod", static_cast<int>(method)));
  }
  return true;
}

int SampleDesign::max_sobol_dimension() { return static_cast<int>(boost::random::default_sobol_table::max_dimension); }

SampleDesign::SampleDesign(int dimension, const SamplingOptions& options) : dimension_(dimension), options_(options) {
  if (!options.IsValid(&message_)) return;
  if (dimension < 1 || (options.method == SamplingMethod::kSobol && dimension > max_sobol_dimension())) {
    message_ = fmt::format("SampleDesign: {} inputs; a {} design takes 1 to {}", dimension, to_string(options.method),
                           options.method == SamplingMethod::kSobol ? max_sobol_dimension() : 1 << 30);
    return;
  }
  const auto n = static_cast<std::size_t>(options.samples), d = static_cast<std::size_t>(dimension);
  if (options.method == SamplingMethod::kLatinHypercube) {
    // Per coordinate: a Fisher-Yates permutation of the strata (our own, so that the design is
    // the same with any standard library), and a uniform position inside each stratum.
    points_.resize(n * d);
    std::vector<std::size_t> strata(n);
    for (std::size_t j = 0; j < d; ++j) {
      std::iota(strata.begin(), strata.end(), std::size_t{0});
      for (std::size_t k = n - 1; k > 0; --k) {
        const auto r = static_cast<std::size_t>(unit_open(options.seed, 2 * j + 1, k) * static_cast<double>(k + 1));
        std::swap(strata[k], strata[std::min(r, k)]);
      }
      for (std::size_t i = 0; i < n; ++i) {
        points_[i * d + j] =
            (static_cast<double>(strata[i]) + unit_open(options.seed, 2 * j + 2, i)) / static_cast<double>(n);
      }
    }
  } else if (options.method == SamplingMethod::kSobol) {
    // Boost's generator starts at the sequence's point 1 (the origin, where the normal's
    // quantile is infinite, is left out). The sequence is deterministic; the seed does not
    // change it.
    boost::random::sobol generator(d);
    points_.resize(n * d);
    constexpr double kBelowOne = 1.0 - 0x1p-53;
    for (double& u : points_) u = std::min(static_cast<double>(generator()) * 0x1p-64, kBelowOne);
  }
}

std::vector<double> SampleDesign::point(long i) const {
  std::vector<double> u(static_cast<std::size_t>(dimension_), NAN);
  if (!usable() || i < 0 || i >= size()) return u;
  const auto d = static_cast<std::size_t>(dimension_), row = static_cast<std::size_t>(i);
  if (options_.method == SamplingMethod::kMonteCarlo) {
    for (std::size_t j = 0; j < d; ++j) u[j] = unit_open(options_.seed, 0, row * d + j);
  } else {
    std::copy_n(points_.begin() + static_cast<std::ptrdiff_t>(row * d), d, u.begin());
  }
  return u;
}

std::vector<double> sample_inputs(const SampleDesign& design, const std::vector<Distribution>& distributions, long i) {
  std::vector<double> x = design.point(i);
  for (std::size_t j = 0; j < x.size() && j < distributions.size(); ++j) x[j] = distributions[j].quantile(x[j]);
  return x;
}

}  // namespace stallflutter
