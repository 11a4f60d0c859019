#include "studies/sampling.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <boost/math/distributions/normal.hpp>
#include <boost/random/sobol.hpp>
#include <cmath>
#include <limits>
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

bool CorrelatedNormal::IsValid(std::string* why) const {
  const std::size_t k = mean.size();
  if (k == 0) return refuse(why, "CorrelatedNormal: mean must hold at least one value");
  for (std::size_t i = 0; i < k; ++i) {
    if (!finite(mean[i])) return refuse(why, fmt::format("CorrelatedNormal: mean[{}] = {} must be finite", i + 1, mean[i]));
  }
  if (covariance.size() != k) {
    return refuse(why, fmt::format("CorrelatedNormal: covariance has {} rows; it must be {} x {} like the mean",
                                   covariance.size(), k, k));
  }
  for (std::size_t i = 0; i < k; ++i) {
    if (covariance[i].size() != k) {
      return refuse(why, fmt::format("CorrelatedNormal: covariance row {} has {} values; it must have {} (square)", i + 1,
                                     covariance[i].size(), k));
    }
    for (std::size_t j = 0; j < k; ++j) {
      if (!finite(covariance[i][j])) {
        return refuse(why, fmt::format("CorrelatedNormal: covariance[{}][{}] = {} must be finite", i + 1, j + 1,
                                       covariance[i][j]));
      }
    }
    if (covariance[i][i] < 0.0) {
      return refuse(why, fmt::format("CorrelatedNormal: covariance[{}][{}] = {} is a variance: it must be >= 0", i + 1,
                                     i + 1, covariance[i][i]));
    }
  }
  for (std::size_t i = 0; i < k; ++i) {
    for (std::size_t j = i + 1; j < k; ++j) {
      const double scale = std::sqrt(covariance[i][i] * covariance[j][j]);
      if (std::abs(covariance[i][j] - covariance[j][i]) > kCovarianceTolerance * scale) {
        return refuse(why, fmt::format("CorrelatedNormal: covariance[{}][{}] = {} and covariance[{}][{}] = {} differ: "
                                       "the covariance must be symmetric (to {:g} of sqrt(C_ii C_jj))",
                                       i + 1, j + 1, covariance[i][j], j + 1, i + 1, covariance[j][i],
                                       kCovarianceTolerance));
      }
    }
  }
  Eigen::MatrixXd c(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(k));
  for (std::size_t i = 0; i < k; ++i) {
    for (std::size_t j = 0; j < k; ++j) {
      c(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = 0.5 * (covariance[i][j] + covariance[j][i]);
    }
  }
  const Eigen::VectorXd lambda = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(c, Eigen::EigenvaluesOnly).eigenvalues();
  if (lambda.minCoeff() < -kCovarianceTolerance * std::max(lambda.maxCoeff(), 0.0)) {
    return refuse(why, fmt::format("CorrelatedNormal: the covariance has the eigenvalue {:.6g} (the largest is {:.6g}): "
                                   "it must be positive semi-definite",
                                   lambda.minCoeff(), lambda.maxCoeff()));
  }
  return true;
}

std::vector<double> CorrelatedNormal::factor() const {
  if (!IsValid(nullptr)) return {};
  const auto k = static_cast<Eigen::Index>(mean.size());
  Eigen::MatrixXd c(k, k);
  for (Eigen::Index i = 0; i < k; ++i) {
    for (Eigen::Index j = 0; j < k; ++j) {
      c(i, j) = 0.5 * (covariance[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] +
                       covariance[static_cast<std::size_t>(j)][static_cast<std::size_t>(i)]);
    }
  }
  Eigen::MatrixXd l;
  const Eigen::LLT<Eigen::MatrixXd> cholesky(c);
  if (cholesky.info() == Eigen::Success) {
    l = cholesky.matrixL();
  } else {
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(c);
    Eigen::VectorXd lambda = eigen.eigenvalues();
    const double zero = static_cast<double>(k) * std::numeric_limits<double>::epsilon() * std::max(lambda.maxCoeff(), 0.0);
    for (Eigen::Index j = 0; j < k; ++j) lambda(j) = lambda(j) > zero ? std::sqrt(lambda(j)) : 0.0;
    l = eigen.eigenvectors() * lambda.asDiagonal();
  }
  std::vector<double> out(static_cast<std::size_t>(k * k));
  for (Eigen::Index i = 0; i < k; ++i) {
    for (Eigen::Index j = 0; j < k; ++j) out[static_cast<std::size_t>(i * k + j)] = l(i, j);
  }
  return out;
}

SampleInputs::SampleInputs(const std::vector<Distribution>& scalars) {
  for (const Distribution& d : scalars) add(d);
}
SampleInputs::SampleInputs(std::initializer_list<Distribution> scalars) {
  for (const Distribution& d : scalars) add(d);
}

void SampleInputs::add(const Distribution& distribution) {
  kinds_.push_back(-1);
  scalars_.push_back(distribution);
}

void SampleInputs::add(const CorrelatedNormal& group, const std::string& name) {
  const int index = static_cast<int>(correlated_.size());
  correlated_.push_back({group, group.factor()});
  groups_.push_back({kinds_.size(), group.mean.size(), name});
  for (std::size_t j = 0; j < group.mean.size(); ++j) {
    kinds_.push_back(index);
    scalars_.emplace_back();
  }
}

bool SampleInputs::IsValid(std::string* why) const {
  for (std::size_t j = 0; j < kinds_.size(); ++j) {
    std::string reason;
    if (kinds_[j] < 0 && !scalars_[j].IsValid(&reason)) return refuse(why, fmt::format("input {}: {}", j + 1, reason));
  }
  for (std::size_t g = 0; g < correlated_.size(); ++g) {
    if (std::string reason; !correlated_[g].group.IsValid(&reason)) {
      return refuse(why, fmt::format("{}: {}", groups_[g].name, reason));
    }
  }
  return true;
}

std::vector<double> SampleInputs::values(const std::vector<double>& u) const {
  std::vector<double> x(kinds_.size(), NAN);
  for (std::size_t j = 0; j < kinds_.size() && j < u.size(); ++j) {
    if (kinds_[j] < 0) x[j] = scalars_[j].quantile(u[j]);
  }
  for (std::size_t g = 0; g < groups_.size(); ++g) {
    const Group& group = groups_[g];
    const std::vector<double>& l = correlated_[g].factor;
    if (l.size() != group.size * group.size || group.first + group.size > u.size()) continue;
    std::vector<double> z(group.size);
    for (std::size_t j = 0; j < group.size; ++j) z[j] = standard_normal_quantile(u[group.first + j]);
    for (std::size_t r = 0; r < group.size; ++r) {
      double v = correlated_[g].group.mean[r];
      for (std::size_t c = 0; c < group.size; ++c) v += l[r * group.size + c] * z[c];
      x[group.first + r] = v;
    }
  }
  return x;
}

std::vector<double> sample_inputs(const SampleDesign& design, const SampleInputs& inputs, long i) {
  return inputs.values(design.point(i));
}

}  // namespace stallflutter
