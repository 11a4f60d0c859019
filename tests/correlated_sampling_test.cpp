// The correlated normal groups of uncertainty studies (issue 14, `from_fit`): many draws of a
// known covariance have its mean and covariance within their Monte Carlo errors; a rank-deficient
// covariance (an exactly correlated pair) draws on its line; the factor is the covariance's; a
// matrix that is not a covariance is refused by name.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "studies/sampling.hpp"

namespace stallflutter {
namespace {

using ::testing::HasSubstr;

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

Distribution uniform(double lower, double upper) {
  Distribution d;
  d.kind = DistributionKind::kUniform;
  d.lower = lower;
  d.upper = upper;
  return d;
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
      if (j > i) EXPECT_EQ(l[i * 3 + j], 0.0) << "lower triangular";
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
