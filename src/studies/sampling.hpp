#pragma once
/// @file
/// The inputs of an uncertainty study (issue 14): the distribution of each uncertain input and
/// the design that draws the samples (plain Monte Carlo, Latin hypercube, Sobol). No I/O.
///
/// Sample i of a design is a point u_i of the open unit cube (0, 1)^d, one coordinate per
/// input; input j of sample i is quantile_j(u_ij), the inverse of input j's distribution
/// function. Sample i depends on the seed, the method, the sample count and i only, never on
/// which thread or process draws it, so that a study gives the same samples however it runs.

#include <cstdint>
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

/// The inputs of sample i: distributions[j].quantile(design.point(i)[j]).
std::vector<double> sample_inputs(const SampleDesign& design, const std::vector<Distribution>& distributions, long i);

}  // namespace stallflutter
