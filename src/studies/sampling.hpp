#pragma once
/// @file
/// The inputs of an uncertainty study (issue 14): the distribution of each uncertain input and
/// the design that draws the samples (plain Monte Carlo, Latin hypercube, Sobol). No I/O.
///
/// Sample i of a design is a point u_i of the open unit cube (0, 1)^d, one coordinate per
/// input; input j of sample i is quantile_j(u_ij), the inverse of input j's distribution
/// function. Sample i depends on the seed, the method, the sample count and i only, never on
/// which thread or process draws it, so that a study gives the same samples however it runs.
///
/// A correlated normal group (CorrelatedNormal: the ONERA coefficients of a fit, `from_fit`)
/// takes k consecutive coordinates u of the point: z_j = Phi^-1(u_j), then x = mean + L z with
/// L L^T the group's covariance (docs/studies.md, "from_fit").

#include <cstdint>
#include <initializer_list>
#include <string>
#include <vector>

namespace stallflutter {

enum class DistributionKind {
  kNormal,           ///< mean, standard_deviation
  kLognormal,        ///< mean, standard_deviation of the variable itself (> 0 each)
  kUniform,          ///< lower, upper
  kTruncatedNormal,  ///< the normal (mean, standard_deviation) restricted to [lower, upper]
  kList,             ///< one of `values`, each equally likely
};
/// "normal", "lognormal", "uniform", "truncated_normal", "list".
const char* to_string(DistributionKind kind);

/// The distribution of one uncertain input, in the input's own unit.
struct Distribution {
  DistributionKind kind = DistributionKind::kNormal;
  double mean = 0.0;                ///< normal, lognormal, truncated normal (of the parent normal)
  double standard_deviation = 0.0;  ///< > 0 (normal, lognormal, truncated normal)
  double lower = 0.0, upper = 0.0;  ///< uniform, truncated normal: lower < upper
  std::vector<double> values;       ///< list: at least one, finite

  /// The fields the kind uses are finite and as documented (a truncated normal's interval must
  /// hold some probability: within 37 standard deviations of its mean). *why names the field.
  [[nodiscard]] bool IsValid(std::string* why) const;

  /// The inverse distribution function at u in (0, 1) (list: values[floor(u n)]).
  [[nodiscard]] double quantile(double u) const;
  /// The distribution's mean and variance in closed form.
  [[nodiscard]] double expected_value() const;
  [[nodiscard]] double variance() const;
};

/// The multivariate normal N(mean, covariance) of k inputs drawn together (the coefficients of
/// a least-squares fit and their covariance).
struct CorrelatedNormal {
  std::vector<double> mean;                     ///< k >= 1 values, finite
  std::vector<std::vector<double>> covariance;  ///< k rows of k, finite, symmetric, positive semi-definite

  /// Symmetric to rounding: |C_ij - C_ji| <= kCovarianceTolerance sqrt(C_ii C_jj); positive
  /// semi-definite to rounding: every eigenvalue of (C + C^T)/2 >= -kCovarianceTolerance times
  /// the largest. A file written with 17 digits is symmetric and semi-definite to about 1e-16;
  /// 1e-9 also admits a matrix copied by hand to 10 digits while refusing one that is not a
  /// covariance (a correlation above 1 by more than that). *why names the field and the entry.
  [[nodiscard]] bool IsValid(std::string* why) const;

  /// L (row-major k x k) with L L^T = (C + C^T)/2: Cholesky's lower factor when the
  /// covariance is positive definite; otherwise (semi-definite: an exactly correlated pair, a
  /// zero variance) V diag(sqrt(lambda)) from the eigen-decomposition, the eigenvalues below
  /// k eps lambda_max (zero to rounding, or negative by rounding) set to zero, so that the
  /// draws lie in the covariance's range. For a valid group (IsValid).
  [[nodiscard]] std::vector<double> factor() const;
};
inline constexpr double kCovarianceTolerance = 1e-9;

/// The uncertain inputs of a study: scalar inputs (one coordinate of the design each) and
/// correlated normal groups (k coordinates each), in the order of their coordinates.
class SampleInputs {
 public:
  SampleInputs() = default;
  SampleInputs(const std::vector<Distribution>& scalars);  // NOLINT(google-explicit-constructor): a list of scalars is inputs
  SampleInputs(std::initializer_list<Distribution> scalars);

  /// The next coordinate: one scalar input.
  void add(const Distribution& distribution);
  /// The next k = group.mean.size() coordinates, drawn together; `name` says where the group
  /// comes from in messages (e.g. `inputs[2] (from_fit = "fitted.toml")`).
  void add(const CorrelatedNormal& group, const std::string& name);

  /// The coordinates of a correlated group among the inputs.
  struct Group {
    std::size_t first = 0, size = 0;
    std::string name;
  };
  [[nodiscard]] const std::vector<Group>& groups() const { return groups_; }
  /// The number of coordinates (the design's dimension).
  [[nodiscard]] int dimension() const { return static_cast<int>(kinds_.size()); }

  /// Every distribution and group is valid; *why names the input (1-based coordinate or group).
  [[nodiscard]] bool IsValid(std::string* why) const;
  /// The inputs at the unit-cube point u (dimension() coordinates in (0, 1)).
  [[nodiscard]] std::vector<double> values(const std::vector<double>& u) const;

 private:
  struct Correlated {
    CorrelatedNormal group;
    std::vector<double> factor;  // L, row-major
  };
  std::vector<int> kinds_;  // per coordinate: -1 scalar (scalars_[j]), else the index of its group
  std::vector<Distribution> scalars_;  // per coordinate (unused for group coordinates)
  std::vector<Correlated> correlated_;
  std::vector<Group> groups_;
};

enum class SamplingMethod {
  kMonteCarlo,      ///< independent uniform points (a counter-based generator: point i from (seed, i))
  kLatinHypercube,  ///< one point in each of the n strata of every coordinate, randomly paired
  kSobol,           ///< Sobol's low-discrepancy sequence (Boost.Random), points 1..n (the origin left out)
};
/// "monte_carlo", "latin_hypercube", "sobol".
const char* to_string(SamplingMethod method);

/// The most samples of one design.
inline constexpr long kMaxStudySamples = 10'000'000;

struct SamplingOptions {
  SamplingMethod method = SamplingMethod::kMonteCarlo;
  std::uint64_t seed = 1;  ///< the same seed, method and count give the same samples
  long samples = 1000;     ///< in [1, kMaxStudySamples]

  [[nodiscard]] bool IsValid(std::string* why) const;
};

/// The unit-cube points of a design. Latin hypercube and Sobol points are computed when the
/// design is built (n d doubles); Monte Carlo points are computed on demand.
class SampleDesign {
 public:
  /// `dimension` inputs, >= 1 (Sobol: at most max_sobol_dimension()). Check IsValid first:
  /// an invalid design has no points (usable() false, message() says why).
  SampleDesign(int dimension, const SamplingOptions& options);

  [[nodiscard]] bool usable() const { return message_.empty(); }
  [[nodiscard]] const std::string& message() const { return message_; }
  [[nodiscard]] int dimension() const { return dimension_; }
  [[nodiscard]] long size() const { return options_.samples; }

  /// The point of sample i in [0, size()), every coordinate in (0, 1).
  [[nodiscard]] std::vector<double> point(long i) const;

  /// The largest dimension Boost.Random's Sobol generator supports.
  static int max_sobol_dimension();

 private:
  int dimension_ = 0;
  SamplingOptions options_;
  std::string message_;
  std::vector<double> points_;  // row-major size() x dimension_ (Latin hypercube, Sobol)
};

/// The inputs of sample i: inputs.values(design.point(i)) (a scalar input j:
/// quantile_j(u_ij)).
std::vector<double> sample_inputs(const SampleDesign& design, const SampleInputs& inputs, long i);

}  // namespace stallflutter
