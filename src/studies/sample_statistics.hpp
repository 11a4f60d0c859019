#pragma once
/// @file
/// What an uncertainty study says of one output over its samples (issue 14): the moments and
/// quantiles with their Monte Carlo errors, and the sensitivity to each input (rank
/// correlation; first-order Sobol indices). No I/O.
///
/// Failed samples (NaN outputs) are counted, not used: every estimate is over the finite ones.

#include <vector>

namespace stallflutter {

/// A quantile of the output and its Monte Carlo standard error.
struct QuantileEstimate {
  double probability = 0.0;  ///< p in (0, 1)
  double value = 0.0;        ///< the sample quantile (linear between order statistics)
  /// Distribution-free: half the spread of the order statistics at ranks n p -+ sqrt(n p (1 - p))
  /// (the binomial standard deviation of the count below the quantile).
  double standard_error = 0.0;
};

struct OutputStatistics {
  long samples = 0;  ///< finite values used
  long failed = 0;   ///< non-finite values left out
  double mean = 0.0;
  double mean_standard_error = 0.0;  ///< s / sqrt(n) (plain Monte Carlo; a bound for the other designs)
  double standard_deviation = 0.0;   ///< with Bessel's correction
  /// sqrt(Var(s^2)) / (2 s), Var(s^2) ~ (m4 - s^4) / n: the delta method on the sample variance.
  double standard_deviation_error = 0.0;
  std::vector<QuantileEstimate> quantiles;  ///< at the requested probabilities, in their order
};

/// The statistics of `values` (NaN: a failed sample) at quantile probabilities in (0, 1)
/// (default 5, 50, 95 %). With fewer than 2 finite values the spread and errors are NaN.
OutputStatistics output_statistics(const std::vector<double>& values,
                                   const std::vector<double>& probabilities = {0.05, 0.5, 0.95});

/// Spearman's rank correlation of x and y over the pairs where both are finite (ties get
/// their mean rank); NaN with fewer than 3 pairs or a constant variable.
double rank_correlation(const std::vector<double>& x, const std::vector<double>& y);

/// The first-order Sobol index S = Var(E[y | x]) / Var(y) of the input x, from the same
/// samples (the correlation ratio): the pairs sorted by x and cut into B = floor(sqrt(n))
/// bins of equal count; the variance of the bin means over the variance of y. With random
/// points (Monte Carlo, Latin hypercube: `random_design`) the bin means scatter by the other
/// inputs' variance, which adds (B - 1) W / n (W the pooled variance within bins) to their
/// variance: that bias is removed. Sobol points integrate each bin with a low-discrepancy rule
/// and leave almost none, so nothing is removed (random_design = false). The bins' width leaves
/// a bias of about E[Var(E[y|x] within a bin)] / Var(y), of order 1 / B^2 for a smooth E[y|x].
/// NaN with fewer than 8 pairs or a constant y.
double first_order_sobol_index(const std::vector<double>& x, const std::vector<double>& y, bool random_design = true);

}  // namespace stallflutter
