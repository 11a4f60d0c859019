// The inputs and the statistics of uncertainty studies (issue 14): the distributions' quantile
// functions against their closed-form moments, the designs' properties (Latin strata, the
// published start of Sobol's sequence, samples independent of who draws them), and the
// statistics against closed forms: the mean and variance of an output linear in its inputs,
// the first-order Sobol indices of an additive function; the correlated normal groups (from_fit):
// many draws of a known covariance have its mean and covariance within their Monte Carlo errors,
// a rank-deficient covariance (an exactly correlated pair) draws on its line, the factor is the
// covariance's, a matrix that is not a covariance is refused by name.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "studies/sample_statistics.hpp"
#include "studies/sampling.hpp"

namespace stallflutter {
namespace {

using ::testing::HasSubstr;

Distribution normal(double mean, double sd) {
  Distribution d;
  d.kind = DistributionKind::kNormal;
  d.mean = mean;
  d.standard_deviation = sd;
  return d;
}
Distribution uniform(double lower, double upper) {
  Distribution d;
  d.kind = DistributionKind::kUniform;
  d.lower = lower;
  d.upper = upper;
  return d;
}

// The mean and variance of quantile(U), U uniform on (0, 1), by the midpoint rule on m points:
// E[g(U)] with g the quantile. The tails of the normal's quantile make the rule's error about
// 1e-6 relative at m = 2e5 (checked against halving m); the closed forms are exact.
std::pair<double, double> moments_by_quadrature(const Distribution& d, int m = 200000) {
  double s1 = 0.0, s2 = 0.0;
  for (int k = 0; k < m; ++k) {
    const double x = d.quantile((k + 0.5) / m);
    s1 += x;
    s2 += x * x;
  }
  const double mean = s1 / m;
  return {mean, s2 / m - mean * mean};
}

TEST(Distribution, EachQuantileFunctionHasTheClosedFormMeanAndVarianceOfItsDistribution) {
  Distribution lognormal = normal(2.0, 0.5);
  lognormal.kind = DistributionKind::kLognormal;
  Distribution truncated = normal(1.0, 2.0);
  truncated.kind = DistributionKind::kTruncatedNormal;
  truncated.lower = 0.5;
  truncated.upper = 6.0;
  Distribution upper_tail = truncated;  // entirely above the mean: the reflected branch
  upper_tail.lower = 3.0;
  upper_tail.upper = 9.0;
  Distribution list;
  list.kind = DistributionKind::kList;
  list.values = {1.0, 2.0, 4.0, 8.0};
  for (const Distribution& d : {normal(3.0, 0.2), lognormal, uniform(-1.0, 3.0), truncated, upper_tail, list}) {
    ASSERT_TRUE(d.IsValid(nullptr)) << to_string(d.kind);
    const auto [mean, variance] = moments_by_quadrature(d);
    EXPECT_NEAR(mean, d.expected_value(), 1e-5 * (1.0 + std::abs(d.expected_value()))) << to_string(d.kind);
    EXPECT_NEAR(variance, d.variance(), 2e-4 * d.variance()) << to_string(d.kind);
  }
  // The lognormal's parameters are the variable's own mean and standard deviation.
  EXPECT_DOUBLE_EQ(lognormal.expected_value(), 2.0);
  EXPECT_DOUBLE_EQ(lognormal.variance(), 0.25);
  // A truncated normal stays in its interval, to its ends.
  EXPECT_DOUBLE_EQ(truncated.quantile(1e-300), 0.5);
  EXPECT_LE(upper_tail.quantile(1.0 - 1e-16), 9.0);
}

TEST(Distribution, ANegativeDeviationEmptyListAndEmptyIntervalAreRefusedByName) {
  std::string why;
  EXPECT_FALSE(normal(1.0, -0.1).IsValid(&why));
  EXPECT_THAT(why, HasSubstr("Distribution (normal): standard_deviation = -0.1 must be positive"));
  Distribution lognormal = normal(-1.0, 0.1);
  lognormal.kind = DistributionKind::kLognormal;
  EXPECT_FALSE(lognormal.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("Distribution (lognormal): mean = -1 must be positive"));
  EXPECT_FALSE(uniform(2.0, 2.0).IsValid(&why));
  EXPECT_THAT(why, HasSubstr("Distribution (uniform): lower = 2 must be below upper = 2"));
  Distribution list;
  list.kind = DistributionKind::kList;
  EXPECT_FALSE(list.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("Distribution (list): values must hold at least one value"));
  Distribution far = normal(0.0, 1.0);
  far.kind = DistributionKind::kTruncatedNormal;
  far.lower = 40.0;
  far.upper = 41.0;
  EXPECT_FALSE(far.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("holds no probability"));
}

TEST(SamplingOptions, ACountOutsideItsRangeIsRefusedAndTheDesignHasNoPoints) {
  std::string why;
  SamplingOptions o;
  o.samples = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("SamplingOptions::samples = 0 must lie in [1, 10000000]"));
  const SampleDesign design(2, o);
  EXPECT_FALSE(design.usable());
  EXPECT_THAT(design.message(), HasSubstr("SamplingOptions::samples = 0"));
  o.samples = 10;
  o.method = SamplingMethod::kSobol;
  const SampleDesign too_wide(SampleDesign::max_sobol_dimension() + 1, o);
  EXPECT_FALSE(too_wide.usable());
  EXPECT_THAT(too_wide.message(), HasSubstr("a sobol design takes 1 to"));
}

TEST(SampleDesign, ALatinHypercubePutsOnePointInEachStratumOfEveryCoordinate) {
  SamplingOptions o;
  o.method = SamplingMethod::kLatinHypercube;
  o.samples = 97;
  o.seed = 7;
  const SampleDesign design(3, o);
  ASSERT_TRUE(design.usable()) << design.message();
  for (int j = 0; j < 3; ++j) {
    std::vector<int> count(97, 0);
    for (long i = 0; i < 97; ++i) {
      const double u = design.point(i)[static_cast<std::size_t>(j)];
      ASSERT_GT(u, 0.0);
      ASSERT_LT(u, 1.0);
      ++count[static_cast<std::size_t>(u * 97.0)];
    }
    EXPECT_EQ(*std::min_element(count.begin(), count.end()), 1) << "coordinate " << j;
  }
  // Another seed, another pairing of the strata.
  o.seed = 8;
  EXPECT_NE(SampleDesign(3, o).point(0), design.point(0));
}

TEST(SampleDesign, SobolStartsWithThePublishedPointsOfItsSequence) {
  // Sobol's sequence in two dimensions after the origin (Bratley and Fox 1988, Joe and Kuo's
  // direction numbers; the second coordinate from the primitive polynomial x + 1):
  // (1/2, 1/2), (3/4, 1/4), (1/4, 3/4), (3/8, 3/8), (7/8, 7/8).
  SamplingOptions o;
  o.method = SamplingMethod::kSobol;
  o.samples = 5;
  const SampleDesign design(2, o);
  ASSERT_TRUE(design.usable()) << design.message();
  const std::vector<std::vector<double>> expected = {{0.5, 0.5}, {0.75, 0.25}, {0.25, 0.75}, {0.375, 0.375}, {0.875, 0.875}};
  for (long i = 0; i < 5; ++i) EXPECT_EQ(design.point(i), expected[static_cast<std::size_t>(i)]) << "point " << i;
}

TEST(SampleDesign, SampleIIsTheSameWhateverOrderItIsDrawnIn) {
  for (SamplingMethod m : {SamplingMethod::kMonteCarlo, SamplingMethod::kLatinHypercube, SamplingMethod::kSobol}) {
    SamplingOptions o;
    o.method = m;
    o.samples = 50;
    const SampleDesign a(4, o), b(4, o);
    std::vector<std::vector<double>> forward, backward(50);
    for (long i = 0; i < 50; ++i) forward.push_back(a.point(i));
    for (long i = 49; i >= 0; --i) backward[static_cast<std::size_t>(i)] = b.point(i);
    EXPECT_EQ(forward, backward) << to_string(m);
  }
}

TEST(OutputStatistics, ALinearOutputOfNormalAndUniformInputsHasTheClosedFormMeanAndVariance) {
  // y = 2 x1 + 3 x2, x1 ~ N(1, 0.5^2), x2 ~ U(0, 2): E y = 5, Var y = 4 (0.25) + 9 (1/3) = 4.
  // Plain Monte Carlo with n = 20000: the estimates lie within 4 of their own standard errors
  // (a 6e-5 chance each of failing for a correct code; the seed is fixed, so it either always
  // passes or points at a bug).
  SamplingOptions o;
  o.samples = 20000;
  o.seed = 2026;
  const SampleDesign design(2, o);
  const std::vector<Distribution> inputs = {normal(1.0, 0.5), uniform(0.0, 2.0)};
  std::vector<double> y;
  for (long i = 0; i < o.samples; ++i) {
    const std::vector<double> x = sample_inputs(design, inputs, i);
    y.push_back(2.0 * x[0] + 3.0 * x[1]);
  }
  y.push_back(NAN);  // a failed sample: counted, not used
  const OutputStatistics s = output_statistics(y);
  EXPECT_EQ(s.samples, 20000);
  EXPECT_EQ(s.failed, 1);
  EXPECT_NEAR(s.mean, 5.0, 4.0 * s.mean_standard_error);
  EXPECT_NEAR(s.mean_standard_error, 2.0 / std::sqrt(20000.0), 0.05 * 2.0 / std::sqrt(20000.0));
  EXPECT_NEAR(s.standard_deviation, 2.0, 4.0 * s.standard_deviation_error);
  // The median of this symmetric output is its mean, 5; the 5 % quantile about 5 - 1.645 * 2
  // would be the normal's (the uniform part makes it lighter-tailed): only the median is a
  // closed form here.
  ASSERT_EQ(s.quantiles.size(), 3u);
  EXPECT_NEAR(s.quantiles[1].value, 5.0, 4.0 * s.quantiles[1].standard_error);
  EXPECT_GT(s.quantiles[1].standard_error, 0.0);
  EXPECT_LT(s.quantiles[0].value, s.quantiles[1].value);
  EXPECT_GT(s.quantiles[2].value, s.quantiles[1].value);
}

TEST(OutputStatistics, TheQuantilesOfANormalOutputAreItsClosedFormQuantilesWithinTheirErrors) {
  SamplingOptions o;
  o.samples = 20000;
  o.seed = 11;
  const SampleDesign design(1, o);
  std::vector<double> y;
  for (long i = 0; i < o.samples; ++i) y.push_back(sample_inputs(design, {normal(10.0, 2.0)}, i)[0]);
  const OutputStatistics s = output_statistics(y);
  const double z95 = 1.6448536269514722;  // the standard normal's 95 % quantile
  EXPECT_NEAR(s.quantiles[0].value, 10.0 - 2.0 * z95, 4.0 * s.quantiles[0].standard_error);
  EXPECT_NEAR(s.quantiles[2].value, 10.0 + 2.0 * z95, 4.0 * s.quantiles[2].standard_error);
  // The standard error of the 95 % quantile is sqrt(p (1 - p) / n) / f(x_p), f the density.
  // The estimate differences order statistics about 31 ranks apart: its own scatter is 12 %
  // (400 repetitions with numpy: mean 0.99, 99.9 % below 1.40 times the asymptotic value).
  const double density = std::exp(-0.5 * z95 * z95) / (2.0 * std::sqrt(2.0 * M_PI));
  const double expected_error = std::sqrt(0.95 * 0.05 / 20000.0) / density;
  EXPECT_NEAR(s.quantiles[2].standard_error, expected_error, 0.45 * expected_error);
}

TEST(Sensitivity, TheFirstOrderSobolIndicesOfAnAdditiveFunctionAreItsVarianceShares) {
  // y = x1 + 3 x2 + 0 x3, x_j ~ U(0, 1): Var = (1 + 9) / 12, S1 = 0.1, S2 = 0.9, S3 = 0.
  // n = 4096, B = 64 bins: the bias of the bins' width is S / B^2 ~ 2e-4. Random points leave
  // a sampling bias (B - 1) (1 - S) / n = 0.014 in the bin means, which the estimator removes;
  // its scatter is then about sqrt(2 (B - 1)) / n ~ 3e-3. Sobol points leave almost none (their
  // bin means are integrals by a low-discrepancy rule), so nothing is removed.
  for (SamplingMethod m : {SamplingMethod::kSobol, SamplingMethod::kMonteCarlo}) {
    SamplingOptions o;
    o.method = m;
    o.samples = 4096;
    const SampleDesign design(3, o);
    std::vector<std::vector<double>> x(3);
    std::vector<double> y;
    for (long i = 0; i < o.samples; ++i) {
      const std::vector<double> u = design.point(i);
      for (std::size_t j = 0; j < 3; ++j) x[j].push_back(u[j]);
      y.push_back(u[0] + 3.0 * u[1]);
    }
    const bool random = m != SamplingMethod::kSobol;
    const double tolerance = random ? 0.012 : 0.002;
    EXPECT_NEAR(first_order_sobol_index(x[0], y, random), 0.1, tolerance) << to_string(m);
    EXPECT_NEAR(first_order_sobol_index(x[1], y, random), 0.9, tolerance) << to_string(m);
    EXPECT_NEAR(first_order_sobol_index(x[2], y, random), 0.0, tolerance) << to_string(m);
    // Rank correlations: y rises with x1 and x2, the stronger with x2, and not with x3.
    EXPECT_GT(rank_correlation(x[0], y), 0.2);
    EXPECT_GT(rank_correlation(x[1], y), 0.9);
    EXPECT_NEAR(rank_correlation(x[2], y), 0.0, 0.05);
  }
}

TEST(Sensitivity, TheRankCorrelationOfAMonotoneFunctionIsOneAndTiesGetTheirMeanRank) {
  const std::vector<double> x = {1, 2, 3, 4, 5, 6};
  EXPECT_DOUBLE_EQ(rank_correlation(x, {1, 8, 27, 64, 125, 216}), 1.0);
  EXPECT_DOUBLE_EQ(rank_correlation(x, {6, 5, 4, 3, 2, 1}), -1.0);
  // y ranks (1.5, 1.5, 3, 4, 5.5, 5.5) against 1..6: sums of squares 16.5 and 17.5, of
  // products 16.5, so Pearson of the ranks is sqrt(16.5 / 17.5).
  EXPECT_NEAR(rank_correlation(x, {0, 0, 1, 2, 3, 3}), std::sqrt(16.5 / 17.5), 1e-12);
  EXPECT_TRUE(std::isnan(rank_correlation({1, 2}, {3, 4})));
}

// A 3 x 3 covariance from standard deviations and correlations.
CorrelatedNormal three_inputs() {
  const std::vector<double> sd = {2.0, 0.5, 1.0};
  const std::vector<std::vector<double>> rho = {{1.0, 0.8, -0.3}, {0.8, 1.0, 0.1}, {-0.3, 0.1, 1.0}};
  CorrelatedNormal g;
  g.mean = {1.0, -2.0, 0.25};
  g.covariance.assign(3, std::vector<double>(3));
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) g.covariance[i][j] = rho[i][j] * sd[i] * sd[j];
  }
  return g;
}

TEST(CorrelatedNormal, TheSampleMeanAndCovarianceOfManyDrawsAreTheGroupsWithinTheirMonteCarloErrors) {
  // A scalar input first, so that the group takes coordinates 2..4 of the design.
  const CorrelatedNormal g = three_inputs();
  SampleInputs inputs;
  inputs.add(uniform(0.0, 1.0));
  inputs.add(g, "the group");
  ASSERT_TRUE(inputs.IsValid(nullptr));
  ASSERT_EQ(inputs.dimension(), 4);
  ASSERT_EQ(inputs.groups().size(), 1u);
  EXPECT_EQ(inputs.groups()[0].first, 1u);
  SamplingOptions o;
  o.samples = 20000;
  o.seed = 7;
  const SampleDesign design(inputs.dimension(), o);
  ASSERT_TRUE(design.usable()) << design.message();
  const double n = static_cast<double>(o.samples);
  std::vector<double> sum(4, 0.0);
  std::vector<std::vector<double>> products(4, std::vector<double>(4, 0.0));
  std::vector<std::vector<double>> draws;
  for (long i = 0; i < o.samples; ++i) draws.push_back(sample_inputs(design, inputs, i));
  for (const auto& x : draws) {
    for (int a = 0; a < 4; ++a) sum[a] += x[a] / n;
  }
  for (const auto& x : draws) {
    for (int a = 0; a < 4; ++a) {
      for (int b = 0; b < 4; ++b) products[a][b] += (x[a] - sum[a]) * (x[b] - sum[b]) / (n - 1.0);
    }
  }
  // The full covariance of the four inputs: the uniform's variance 1/12, independent of the group.
  std::vector<std::vector<double>> c(4, std::vector<double>(4, 0.0));
  c[0][0] = 1.0 / 12.0;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) c[i + 1][j + 1] = g.covariance[i][j];
  }
  const std::vector<double> mean = {0.5, g.mean[0], g.mean[1], g.mean[2]};
  for (int a = 0; a < 4; ++a) {
    // The sample mean's standard error is sqrt(C_aa / n); 4 of them: a 6e-5 chance of a false
    // failure per check, and the draws are fixed by the seed.
    EXPECT_NEAR(sum[a], mean[a], 4.0 * std::sqrt(c[a][a] / n)) << a;
    for (int b = 0; b < 4; ++b) {
      // A sample covariance of normal variables has the variance (C_aa C_bb + C_ab^2) / n
      // (Anderson, An Introduction to Multivariate Statistical Analysis, 3.4); the uniform's is
      // within the same bound up to its smaller kurtosis. 4 standard errors again.
      EXPECT_NEAR(products[a][b], c[a][b], 4.0 * std::sqrt((c[a][a] * c[b][b] + c[a][b] * c[a][b]) / n)) << a << b;
    }
  }
}

TEST(CorrelatedNormal, TheFactorIsCholeskysForAPositiveDefiniteCovariance) {
  const CorrelatedNormal g = three_inputs();
  const std::vector<double> l = g.factor();
  ASSERT_EQ(l.size(), 9u);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      if (j > i) {
        EXPECT_EQ(l[i * 3 + j], 0.0) << "lower triangular";
      }
      double llt = 0.0;
      for (int k = 0; k < 3; ++k) llt += l[i * 3 + k] * l[j * 3 + k];
      EXPECT_NEAR(llt, g.covariance[i][j], 1e-14 * 4.0) << i << j;  // rounding of entries of size <= 4
    }
  }
}

TEST(CorrelatedNormal, ARankDeficientCovarianceDrawsOnItsLine) {
  // x2 = 3 + 2 (x1 - 1) exactly: the covariance [[1, 2], [2, 4]] has rank 1, so Cholesky fails
  // and the eigen-decomposition's factor is used.
  CorrelatedNormal g;
  g.mean = {1.0, 3.0};
  g.covariance = {{1.0, 2.0}, {2.0, 4.0}};
  ASSERT_TRUE(g.IsValid(nullptr));
  SampleInputs inputs;
  inputs.add(g, "pair");
  SamplingOptions o;
  o.samples = 2000;
  o.method = SamplingMethod::kLatinHypercube;
  const SampleDesign design(inputs.dimension(), o);
  double variance = 0.0;
  for (long i = 0; i < o.samples; ++i) {
    const std::vector<double> x = sample_inputs(design, inputs, i);
    // On the line to rounding: |x| <= 1 + 2 * 4 here, a few ulps of it.
    EXPECT_NEAR(x[1] - 3.0, 2.0 * (x[0] - 1.0), 1e-13 * (1.0 + std::abs(x[0]))) << i;
    variance += (x[0] - 1.0) * (x[0] - 1.0) / static_cast<double>(o.samples);
  }
  // Along the line x1 keeps its variance 1: a Latin hypercube of 2000 points gives the normal's
  // second moment to about 1e-2 (its quantile's tail strata dominate the error).
  EXPECT_NEAR(variance, 1.0, 0.05);
}

TEST(CorrelatedNormal, ANegativeEigenvalueWithinRoundingIsAcceptedAndOneBeyondIsRefused) {
  CorrelatedNormal g;
  g.mean = {0.0, 0.0};
  // Correlation 1 + 1e-12: an eigenvalue -1e-12, within the tolerance 1e-9 of the largest (2).
  g.covariance = {{1.0, 1.0 + 1e-12}, {1.0 + 1e-12, 1.0}};
  std::string why;
  EXPECT_TRUE(g.IsValid(&why)) << why;
  EXPECT_EQ(g.factor().size(), 4u);
  g.covariance = {{1.0, 1.1}, {1.1, 1.0}};  // correlation 1.1: not a covariance
  EXPECT_FALSE(g.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("it must be positive semi-definite"));
  g.covariance = {{1.0, 0.5}, {0.4, 1.0}};
  EXPECT_FALSE(g.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("covariance[1][2] = 0.5 and covariance[2][1] = 0.4 differ"));
  g.covariance = {{1.0, 0.5}};
  EXPECT_FALSE(g.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("covariance has 1 rows; it must be 2 x 2"));
  g.covariance = {{-1.0, 0.0}, {0.0, 1.0}};
  EXPECT_FALSE(g.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("covariance[1][1] = -1 is a variance"));
  SampleInputs inputs;
  inputs.add(g, "inputs[2] (from_fit = \"x.toml\")");
  EXPECT_FALSE(inputs.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("inputs[2] (from_fit = \"x.toml\"): CorrelatedNormal"));
}

}  // namespace
}  // namespace stallflutter
