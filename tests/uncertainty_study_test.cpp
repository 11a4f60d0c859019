// The uncertainty study's runner (issue 14): an output linear in a normal input has the closed
// form's mean and standard deviation; the samples are the same, in the same order, whatever
// the threads; skipped samples are not run; a refused case is a sample with its reason; a stop
// leaves a prefix of the study; invalid options are refused by name.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cmath>
#include <string>
#include <vector>

#include "model/static_equilibrium.hpp"
#include "studies/sample_statistics.hpp"
#include "studies/uncertainty_study.hpp"
#include "test_cases.hpp"

namespace stallflutter {
namespace {

using ::testing::HasSubstr;

// The report's wing with input 0 as its torsion frequency (rad/s); inputs above `refuse_above`
// are refused, as the case reader refuses a draw.
StudyCaseBuilder torsion_frequency_builder(double refuse_above = INFINITY) {
  return [refuse_above](const std::vector<double>& x, StudyCase* c, std::string* why) {
    if (x[0] > refuse_above) {
      *why = "structure.cantilever.torsion_frequency_rad_s too high for this test";
      return false;
    }
    c->model = testing::stall_flutter_wing();
    c->model.structure.cantilever.torsion_frequency_rad_s = x[0];
    return true;
  };
}

Distribution normal(double mean, double sd) {
  Distribution d;
  d.mean = mean;
  d.standard_deviation = sd;
  return d;
}

std::vector<StudySample> run_all(const UncertaintyStudyOptions& o, const StudyCaseBuilder& build,
                                 const std::function<bool(long)>& skip = {}) {
  std::vector<StudySample> samples;
  const UncertaintyStudyResult r = run_uncertainty_study(o, {normal(154.6, 4.6)}, build, skip,
                                                         [&](const StudySample& s) { samples.push_back(s); });
  EXPECT_TRUE(r.usable()) << r.BriefReport();
  return samples;
}

TEST(UncertaintyStudy, TheDivergenceSpeedLinearInTheTorsionFrequencyHasTheClosedFormMeanAndSpread) {
  // The static aerodynamic loads depend on the twist alone, so det(K (b/U)^2 - G) = 0 gives
  // U_D^2 proportional to the torsional stiffness: U_D = c omega_alpha exactly, c from one
  // independent divergence_speed call. With omega_alpha ~ N(m, s): E U_D = c m, sd = c s.
  // Monte Carlo with n = 200: within 4 standard errors (fixed seed: it passes or finds a bug).
  ModelDefinition base = testing::stall_flutter_wing();
  const double c = divergence_speed(base) / base.structure.cantilever.torsion_frequency_rad_s;
  UncertaintyStudyOptions o;
  o.sampling.samples = 200;
  o.sampling.seed = 5;
  o.threads = 2;
  const std::vector<StudySample> samples = run_all(o, torsion_frequency_builder());
  ASSERT_EQ(samples.size(), 200u);
  const std::vector<std::string> names = study_output_names(o.analyses);
  ASSERT_EQ(names[2], "divergence_speed_m_s");
  std::vector<double> divergence;
  for (const StudySample& s : samples) {
    ASSERT_TRUE(s.ok) << s.message;
    divergence.push_back(s.outputs[2]);
    EXPECT_NEAR(s.outputs[2], c * s.inputs[0], 1e-9 * s.outputs[2]) << "sample " << s.index;
  }
  const OutputStatistics st = output_statistics(divergence);
  EXPECT_NEAR(st.mean, c * 154.6, 4.0 * st.mean_standard_error);
  EXPECT_NEAR(st.standard_deviation, c * 4.6, 4.0 * st.standard_deviation_error);
  EXPECT_NEAR(st.mean_standard_error, c * 4.6 / std::sqrt(200.0), 0.2 * c * 4.6 / std::sqrt(200.0));
}

TEST(UncertaintyStudy, TheSamplesAreTheSameInTheSameOrderWithOneOrTwoThreadsAndSkippedOnesAreNotRun) {
  UncertaintyStudyOptions o;
  o.sampling.method = SamplingMethod::kLatinHypercube;
  o.sampling.samples = 12;
  o.analyses.lco_speeds_m_s = {12.0};
  o.threads = 1;
  const std::vector<StudySample> one = run_all(o, torsion_frequency_builder());
  o.threads = 2;
  const std::vector<StudySample> two = run_all(o, torsion_frequency_builder());
  ASSERT_EQ(one.size(), 12u);
  ASSERT_EQ(two.size(), 12u);
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i].index, static_cast<long>(i));
    EXPECT_EQ(two[i].index, static_cast<long>(i));
    EXPECT_EQ(one[i].inputs, two[i].inputs);
    // Bit for bit (NaN compares unequal, so compare their text).
    for (std::size_t k = 0; k < one[i].outputs.size(); ++k) {
      EXPECT_EQ(fmt::format("{}", one[i].outputs[k]), fmt::format("{}", two[i].outputs[k])) << i << " " << k;
    }
    EXPECT_EQ(one[i].outcomes, two[i].outcomes);
  }
  EXPECT_EQ(one[0].outcomes.front(), "limit_cycle");
  const std::vector<StudySample> odd = run_all(o, torsion_frequency_builder(), [](long i) { return i % 2 == 0; });
  ASSERT_EQ(odd.size(), 6u);
  for (std::size_t k = 0; k < odd.size(); ++k) {
    EXPECT_EQ(odd[k].index, static_cast<long>(2 * k + 1));
    EXPECT_EQ(odd[k].inputs, one[2 * k + 1].inputs);
  }
}

TEST(UncertaintyStudy, ARefusedCaseIsASampleWithItsReasonAndNoOutputs) {
  UncertaintyStudyOptions o;
  o.sampling.samples = 40;
  o.analyses.lco_speeds_m_s = {12.0};
  o.analyses.linear = false;
  const std::vector<StudySample> samples = run_all(o, torsion_frequency_builder(154.6));
  ASSERT_EQ(samples.size(), 40u);
  int refused = 0;
  for (const StudySample& s : samples) {
    if (s.inputs[0] <= 154.6) {
      EXPECT_TRUE(s.ok);
      continue;
    }
    ++refused;
    EXPECT_FALSE(s.ok);
    EXPECT_THAT(s.message, HasSubstr("too high for this test"));
    EXPECT_TRUE(std::isnan(s.outputs[0]));
    EXPECT_EQ(s.outcomes, std::vector<std::string>{"refused"});
  }
  EXPECT_GT(refused, 5);
}

TEST(UncertaintyStudy, AStopLeavesThePrefixOfTheStudyItHandedBack) {
  UncertaintyStudyOptions o;
  o.sampling.samples = 50;
  o.threads = 2;
  int calls = 0;
  o.stop = [&calls] { return ++calls >= 5; };
  std::vector<long> emitted;
  const UncertaintyStudyResult r = run_uncertainty_study(o, {normal(154.6, 4.6)}, torsion_frequency_builder(), {},
                                                         [&](const StudySample& s) { emitted.push_back(s.index); });
  EXPECT_EQ(r.termination, StudyTermination::kStopped);
  EXPECT_GE(emitted.size(), 4u);
  EXPECT_LT(emitted.size(), 50u);
  for (std::size_t k = 0; k < emitted.size(); ++k) EXPECT_EQ(emitted[k], static_cast<long>(k));
  EXPECT_EQ(r.samples_run, static_cast<long>(emitted.size()));
}

TEST(UncertaintyStudyOptions, NegativeThreadsASpeedOfZeroAndNoAnalysisAreRefusedByName) {
  std::string why;
  UncertaintyStudyOptions o;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.threads = -2;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("UncertaintyStudyOptions::threads = -2"));
  o.threads = 0;
  o.analyses.lco_speeds_m_s = {12.0, 0.0};
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("UncertaintyStudyOptions::analyses.lco_speeds_m_s holds 0"));
  o.analyses.lco_speeds_m_s.clear();
  o.analyses.linear = false;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("asks for nothing"));
  o.analyses.linear = true;
  o.sampling.samples = -1;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("SamplingOptions::samples = -1"));
  // The runner refuses them, and a distribution that is invalid, before anything runs.
  bool emitted = false;
  const UncertaintyStudyResult r = run_uncertainty_study(o, {normal(1.0, 1.0)}, torsion_frequency_builder(), {},
                                                         [&](const StudySample&) { emitted = true; });
  EXPECT_EQ(r.termination, StudyTermination::kInvalidOptions);
  EXPECT_FALSE(emitted);
  o.sampling.samples = 5;
  const UncertaintyStudyResult bad = run_uncertainty_study(o, {normal(1.0, -1.0)}, torsion_frequency_builder(), {},
                                                           [&](const StudySample&) { emitted = true; });
  EXPECT_EQ(bad.termination, StudyTermination::kInvalidOptions);
  EXPECT_THAT(bad.message, HasSubstr("input 1: Distribution (normal): standard_deviation = -1"));
  EXPECT_FALSE(emitted);
}

}  // namespace
}  // namespace stallflutter
