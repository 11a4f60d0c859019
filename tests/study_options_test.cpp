// The options of the studies (speed sweep, LCO branch, cross-check, bifurcation study): an
// invalid value is refused with a sentence naming the struct and the field, and the study
// returns that refusal instead of running. And the bifurcation study's time-domain rows are
// the speed sweep's, run for run.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "studies/bifurcation_study.hpp"
#include "studies/crosscheck.hpp"
#include "studies/lco_branch.hpp"
#include "studies/linear_analysis.hpp"
#include "studies/speed_sweep.hpp"
#include "studies/strip_simulation.hpp"
#include "test_cases.hpp"

namespace stallflutter {
namespace {

using ::testing::HasSubstr;

TEST(SweepOptions, NegativeThreadsAndMaxStepAreRefusedByName) {
  std::string why;
  EXPECT_TRUE(SweepOptions{}.IsValid(&why));
  SweepOptions o;
  o.threads = -1;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("SweepOptions::threads = -1"));
  o = SweepOptions{};
  o.max_step_s = NAN;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("SweepOptions::max_step_s"));
  o.max_step_s = -0.1;
  EXPECT_FALSE(o.IsValid(nullptr));
}

TEST(StripRunOptions, ANonFiniteStartStateItsSpeedAndANegativeSnapshotTimeAreRefusedByName) {
  std::string why;
  EXPECT_TRUE(StripRunOptions{}.IsValid(&why));
  StripRunOptions o;
  o.start_state = {0.0, NAN};
  o.start_state_speed_m_s = 12.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("StripRunOptions::start_state must be finite"));
  o.start_state = {0.0, 0.0};
  o.start_state_speed_m_s = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("StripRunOptions::start_state_speed_m_s = 0"));
  o = StripRunOptions{};
  o.snapshot_times_s = {0.5, -1.0};
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("StripRunOptions::snapshot_times_s holds -1 s"));
  o.snapshot_times_s = {INFINITY};
  EXPECT_FALSE(o.IsValid(nullptr));
  o = StripRunOptions{};
  o.floquet.stability_tolerance = -1.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("FloquetOptions::stability_tolerance"));
}

TEST(LinearAnalysisOptions, AnEmptyRangeAndTooFewSamplesAreRefusedByNameAndTheAnalysisSaysSo) {
  const ModelDefinition wing = testing::stall_flutter_wing();
  std::string why;
  LinearAnalysisOptions o = default_linear_analysis_options(wing, false);
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.speed_high_m_s = o.speed_low_m_s;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("LinearAnalysisOptions::speed_low_m_s"));
  const LinearAnalysis a = analyse_linear(wing, o);
  EXPECT_FALSE(a.eigenvalue.found);
  EXPECT_FALSE(a.stall_onset.found());
  EXPECT_THAT(a.pk.message, HasSubstr("0 < low < high"));
  o = default_linear_analysis_options(wing, false);
  o.pk_samples = 1;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("LinearAnalysisOptions::pk_samples = 1"));
  o.pk_samples = 200;
  o.eigenvalue_samples = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("LinearAnalysisOptions::eigenvalue_samples = 0"));
}

TEST(SweepOptions, TheSweepReturnsTheRefusalAndRunsNothing) {
  SweepOptions o;
  o.threads = -2;
  bool called = false;
  o.progress = [&](std::size_t, std::size_t, double) { called = true; };
  const SpeedSweepResult r = sweep_time_domain(testing::stall_flutter_wing(8.0), {12.0}, Disturbance{},
                                               SimulationOptions{}, o);
  EXPECT_EQ(r.termination, SweepTermination::kInvalidOptions);
  EXPECT_FALSE(r.usable());
  EXPECT_TRUE(r.points.empty());
  EXPECT_FALSE(called);
  EXPECT_THAT(r.message, HasSubstr("SweepOptions::threads = -2"));
  EXPECT_THAT(r.BriefReport(), HasSubstr("invalid_options"));
}

TEST(LcoBranchOptions, HarmonicsMinimumAmplitudeAndScalesAreRefusedByName) {
  std::string why;
  EXPECT_TRUE(LcoBranchOptions{}.IsValid(&why));
  LcoBranchOptions o;
  o.harmonics = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("LcoBranchOptions::harmonics = 0"));
  o = LcoBranchOptions{};
  o.minimum_q2_amplitude = -1e-6;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("LcoBranchOptions::minimum_q2_amplitude"));
  o = LcoBranchOptions{};
  o.q1_scale = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("LcoBranchOptions::q1_scale = 0"));
  o = LcoBranchOptions{};
  o.q2_scale = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("LcoBranchOptions::q2_scale = inf"));
}

TEST(LcoBranchOptions, TheContinuationReturnsTheRefusalWithoutAPoint) {
  LcoBranchOptions o;
  o.harmonics = -3;
  HbnSolution start;
  start.harmonics = 1;
  const LcoBranch b = continue_lco_branch(testing::stall_flutter_wing(8.0), 12.0, start, 1.0, o);
  EXPECT_EQ(b.termination, LcoBranchTermination::kInvalidOptions);
  EXPECT_FALSE(b.usable());
  EXPECT_TRUE(b.points.empty());
  EXPECT_THAT(b.message, HasSubstr("LcoBranchOptions::harmonics = -3"));
  const LcoBranchPair both = continue_lco_branch_both_ways(testing::stall_flutter_wing(8.0), 12.0, start, o, 2);
  EXPECT_EQ(both.down.termination, LcoBranchTermination::kInvalidOptions);
  EXPECT_EQ(both.up.termination, LcoBranchTermination::kInvalidOptions);
  EXPECT_TRUE(both.points.empty());
}

TEST(CrosscheckOptions, HarmonicsAndSpectrumPeriodsAreRefusedByName) {
  std::string why;
  EXPECT_TRUE(CrosscheckOptions{}.IsValid(&why));
  CrosscheckOptions o;
  o.harmonics = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("CrosscheckOptions::harmonics = 0"));
  o = CrosscheckOptions{};
  o.spectrum_periods = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("CrosscheckOptions::spectrum_periods = 0"));
}

TEST(CrosscheckOptions, TheCrosscheckReturnsTheRefusalWithoutSimulating) {
  CrosscheckOptions o;
  o.spectrum_periods = -1;
  const CrosscheckResult r = run_crosscheck(testing::stall_flutter_wing(8.0), 12.0, Disturbance{}, o);
  EXPECT_EQ(r.termination, CrosscheckTermination::kInvalidOptions);
  EXPECT_FALSE(r.usable());
  EXPECT_EQ(r.td.steps, 0);
  EXPECT_THAT(r.message, HasSubstr("CrosscheckOptions::spectrum_periods = -1"));
  EXPECT_THAT(r.BriefReport(), HasSubstr("invalid_options"));
}

BifurcationStudyOptions valid_study() {
  BifurcationStudyOptions o;
  o.speed_min_m_s = 11.0;
  o.speed_max_m_s = 13.0;
  o.speed_count = 2;
  o.sweep.threads = 2;
  o.simulation.integrator = IntegratorKind::kDopri5;
  o.simulation.record_history = false;
  o.disturbance.q << 0.02, 0.0;
  return o;
}

TEST(BifurcationStudyOptions, EachInvalidFieldIsRefusedByName) {
  std::string why;
  EXPECT_TRUE(valid_study().IsValid(&why)) << why;
  auto refused = [](BifurcationStudyOptions o) {
    std::string message;
    EXPECT_FALSE(o.IsValid(&message));
    return message;
  };
  BifurcationStudyOptions o = valid_study();
  o.speed_min_m_s = 0.0;
  EXPECT_THAT(refused(o), HasSubstr("BifurcationStudyOptions::speed_min_m_s = 0"));
  o = valid_study();
  o.speed_max_m_s = 10.0;
  EXPECT_THAT(refused(o), HasSubstr("BifurcationStudyOptions::speed_max_m_s = 10"));
  o = valid_study();
  o.speed_count = 0;
  EXPECT_THAT(refused(o), HasSubstr("BifurcationStudyOptions::speed_count = 0"));
  o = valid_study();
  o.root_angles_deg = {6.0, 95.0};
  EXPECT_THAT(refused(o), HasSubstr("BifurcationStudyOptions::root_angles_deg holds 95"));
  o = valid_study();
  o.harmonics = 0;
  EXPECT_THAT(refused(o), HasSubstr("BifurcationStudyOptions::harmonics = 0"));
  o = valid_study();
  o.method = static_cast<BifurcationMethod>(7);
  EXPECT_THAT(refused(o), HasSubstr("BifurcationStudyOptions::method = 7"));
  o = valid_study();
  o.descending = true;
  EXPECT_THAT(refused(o), HasSubstr("BifurcationStudyOptions::descending"));
  o = valid_study();
  o.sweep.threads = -1;
  EXPECT_THAT(refused(o), HasSubstr("SweepOptions::threads = -1"));
}

TEST(BifurcationStudyOptions, TheStudyReturnsTheRefusalAndRunsNothing) {
  BifurcationStudyOptions o = valid_study();
  o.harmonics = -1;
  bool staged = false;
  o.stage = [&](BifurcationStage, double) { staged = true; };
  const BifurcationStudy study = run_bifurcation_study(testing::stall_flutter_wing(8.0), o);
  EXPECT_EQ(study.termination, BifurcationTermination::kInvalidOptions);
  EXPECT_FALSE(study.usable());
  EXPECT_TRUE(study.angles.empty());
  EXPECT_FALSE(staged);
  EXPECT_THAT(study.message, HasSubstr("BifurcationStudyOptions::harmonics = -1"));
  EXPECT_THAT(study.BriefReport(), HasSubstr("invalid_options"));
}

TEST(BifurcationStudy, TheTimeDomainRowsAreTheSpeedSweepsRuns) {
  const ModelDefinition wing = testing::stall_flutter_wing(8.0);
  BifurcationStudyOptions o = valid_study();
  const BifurcationStudy study = run_bifurcation_study(wing, o);
  ASSERT_TRUE(study.usable()) << study.BriefReport();
  ASSERT_EQ(study.angles.size(), 1u);
  const BifurcationAngle& a = study.angles[0];
  EXPECT_NEAR(a.root_angle_deg, 8.0, 1e-12);
  EXPECT_FALSE(a.branch.requested);
  SweepOptions s = o.sweep;
  s.stability = true;
  const SpeedSweepResult alone = sweep_time_domain(wing, {11.0, 13.0}, o.disturbance, o.simulation, s);
  ASSERT_EQ(a.td.size(), alone.points.size());
  for (std::size_t i = 0; i < a.td.size(); ++i) {
    EXPECT_EQ(a.td[i].speed_m_s, alone.points[i].speed_m_s);
    EXPECT_EQ(a.td[i].summary.outcome, alone.points[i].summary.outcome);
    EXPECT_EQ(a.td[i].summary.final_state, alone.points[i].summary.final_state);
    EXPECT_EQ(a.td[i].stability.has_value(), alone.points[i].stability.has_value());
  }
  // Neither the flutter nor the divergence speed depends on the root angle.
  EXPECT_TRUE(study.flutter.found());
  EXPECT_GT(study.divergence_speed_m_s, 13.0);
}

}  // namespace
}  // namespace stallflutter
