// The limit-cycle branch of the Bristol rig (issue 12): HB-N at a prescribed amplitude with the
// speed unknown, the branch's start at the Hopf point, and the subcritical branch through its
// fold, against the eigenvalues of the linearisation and the time domain.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>
#include <string>

#include "case_file.hpp"
#include "harmonic/harmonic_balance_n.hpp"
#include "harmonic/hbn_at_amplitude.hpp"
#include "model/aeroelastic_system.hpp"
#include "model/static_equilibrium.hpp"
#include "model/linear_stability.hpp"
#include "simulation/time_simulation.hpp"
#include "studies/bifurcation_study.hpp"

namespace stallflutter {
namespace {

Case bristol(int model) {
  return load_case(std::string(STALLFLUTTER_SOURCE_DIR) + "/cases/bristol-rig-model-" + std::to_string(model) +
                   ".toml");
}

HbnOptions hb8() {
  HbnOptions o;
  o.harmonics = 8;
  return o;
}

TEST(RigBranch, AtTheTimeDomainsAmplitudeHarmonicBalanceFindsTheTimeDomainsSpeed) {
  // Model 1 at 17 m/s, between the fold and the Hopf point: a large disturbance settles on the
  // stable cycle. Given that cycle's q2 amplitude, HB-8 with the speed unknown must return 17 m/s.
  // The time domain's amplitude is good to about 1e-6 relative (its tolerances); the stable
  // branch rises about 0.02 in q2 over 4 m/s there, so dU = (dU/dA) dA ~ 200 x 0.085e-6 ~ 2e-5
  // m/s. HB-8's truncation is far below that (the attached-flow cycle is smooth).
  const Case c = bristol(1);
  Disturbance large;
  large.q[1] = 0.08;
  const SimulationSummary td = simulate(c.model, 17.0, large, simulation_options_at(c, 17.0));
  ASSERT_EQ(td.outcome, Outcome::kLimitCycle) << td.termination;
  const HarmonicBalanceN at_td(c.model, 17.0, hb8());
  const HbnSolution guess = at_td.guess_from_limit_cycle(td.cycle);
  const HbnResult r = solve_hbn_at_amplitude(c.model, 16.5, guess, td.cycle.q2.first_harmonic, hb8());
  ASSERT_TRUE(r.converged()) << r.message;
  EXPECT_NEAR(r.speed_m_s, 17.0, 1e-4);
  EXPECT_NEAR(r.frequency_hz, td.cycle.frequency_hz, 1e-6 * td.cycle.frequency_hz);
}

TEST(RigBranch, NearTheHopfPointTheBranchDepartsQuadraticallyFromTheLinearFlutterSpeed) {
  // U(A) - U_H = c A^2 + O(A^4) (U is even in A: A -> -A is the same cycle half a period
  // later), so halving A divides the departure by 4, up to a relative O(A^2) term: with the
  // spring's c2 = 13.9 /rad and c3 = 92.5 /rad^2 and A <= 2e-3 rad, (c2 A)^2 and c3 A^2 are
  // below 1e-3; 1 % covers it. The limit is the eigenvalues' flutter speed and frequency.
  const Case c = bristol(1);
  const FlutterSearch flutter = find_flutter_speed(c.model, 5.0, 60.0);
  ASSERT_TRUE(flutter.found()) << flutter.message;
  const HbnResult a = solve_hbn_from_hopf_point(c.model, 5.0, 60.0, 2e-3, hb8());
  const HbnResult b = solve_hbn_from_hopf_point(c.model, 5.0, 60.0, 1e-3, hb8());
  ASSERT_TRUE(a.converged()) << a.message;
  ASSERT_TRUE(b.converged()) << b.message;
  const double da = a.speed_m_s - flutter.speed_m_s, db = b.speed_m_s - flutter.speed_m_s;
  EXPECT_LT(da, 0.0) << "subcritical: the cycles lie below the flutter speed";
  EXPECT_NEAR(da / db, 4.0, 0.04);
  EXPECT_NEAR(b.frequency_hz, flutter.frequency_hz, 1e-3 * flutter.frequency_hz);
  EXPECT_NEAR(b.q2_amplitude, 1e-3, 1e-12);
}

TEST(RigBranch, TheBranchFromTheHopfPointIsUnstableDownToItsFoldAndStableBeyondAsTheTimeDomainSees) {
  // Speeds below the Hopf point only: the time domain from the case's small disturbance decays
  // everywhere, so the study starts the branch at the Hopf point. The same branch from a
  // settled time-domain cycle above the Hopf point (18 m/s) must turn at the same fold; the
  // folds are interpolated from the continuation's points (quadratic in arclength through
  // points some 0.01 m/s apart near the fold: an error of a few 1e-6 m/s), so 1e-5 m/s. The
  // onset, extrapolated quadratically in amplitude from the last three cycles, meets the
  // eigenvalues' flutter speed to the size of the A^4 term it leaves out, ~1e-5 here: 1e-4.
  const Case c = bristol(1);
  BifurcationStudyOptions o;
  o.speed_min_m_s = 12.0;
  o.speed_max_m_s = 17.0;
  o.speed_count = 6;
  o.method = BifurcationMethod::kHarmonicBalance;
  o.simulation = simulation_options_at(c, 12.0);
  o.disturbance = c.disturbance;
  const BifurcationStudy below = run_bifurcation_study(c.model, o);
  ASSERT_TRUE(below.usable()) << below.message;
  const BifurcationBranch& b = below.angles.at(0).branch;
  ASSERT_NE(b.start.find("linear flutter point"), std::string::npos) << b.start;
  std::vector<double> folds = b.down.fold_speeds_m_s;
  folds.insert(folds.end(), b.up.fold_speeds_m_s.begin(), b.up.fold_speeds_m_s.end());
  ASSERT_EQ(folds.size(), 1u);
  const double fold = folds[0];

  o.speed_max_m_s = 20.0;
  o.speed_count = 9;
  const BifurcationStudy across = run_bifurcation_study(c.model, o);
  ASSERT_TRUE(across.usable()) << across.message;
  const BifurcationBranch& t = across.angles.at(0).branch;
  ASSERT_NE(t.start.find("time-domain cycle"), std::string::npos) << t.start;
  std::vector<double> t_folds = t.down.fold_speeds_m_s;
  t_folds.insert(t_folds.end(), t.up.fold_speeds_m_s.begin(), t.up.fold_speeds_m_s.end());
  ASSERT_EQ(t_folds.size(), 1u);
  EXPECT_NEAR(t_folds[0], fold, 1e-5);
  ASSERT_TRUE(t.onset_speed_m_s.has_value());
  EXPECT_NEAR(*t.onset_speed_m_s, across.flutter.speed_m_s, 1e-4);

  // Stability along the branch (in branch order from the low end): the small cycles, between
  // the fold and the Hopf point, unstable; the large ones beyond the fold stable. Near the fold
  // the nontrivial multiplier passes through 1: points within 0.01 m/s of it are not judged.
  const double fold_amplitude = [&] {
    const auto it = std::min_element(b.points.begin(), b.points.end(),
                                     [](const LcoBranchPoint& x, const LcoBranchPoint& y) { return x.speed_m_s < y.speed_m_s; });
    return it->q2_amplitude;
  }();
  int judged = 0;
  for (const LcoBranchPoint& p : b.points) {
    if (!p.stability_known || p.speed_m_s < fold + 0.01) continue;
    ++judged;
    EXPECT_EQ(p.stable, p.q2_amplitude > fold_amplitude) << p.speed_m_s << " m/s, q2 " << p.q2_amplitude;
  }
  EXPECT_GT(judged, 20);

  // The time domain at 16 m/s: bistable. The case's small disturbance decays; a large one
  // settles on the stable cycle, whose amplitude the branch has (linear interpolation between
  // points 0.1 m/s apart on a curve of curvature ~1e-3 per (m/s)^2 in q2: 1e-5; the time
  // domain's own error ~1e-7).
  const SimulationOptions at16 = simulation_options_at(c, 16.0);
  const SimulationSummary small = simulate(c.model, 16.0, c.disturbance, at16);
  EXPECT_EQ(small.outcome, Outcome::kDecayed) << small.termination;
  Disturbance large;
  large.q[1] = 0.08;
  const SimulationSummary settled = simulate(c.model, 16.0, large, at16);
  ASSERT_EQ(settled.outcome, Outcome::kLimitCycle) << settled.termination;
  const LcoBranchPoint* lo = nullptr;
  const LcoBranchPoint* hi = nullptr;
  for (std::size_t i = 1; i < b.points.size(); ++i) {
    const LcoBranchPoint &p = b.points[i - 1], &q = b.points[i];
    if (p.q2_amplitude > fold_amplitude && (p.speed_m_s - 16.0) * (q.speed_m_s - 16.0) <= 0.0) {
      lo = &p;
      hi = &q;
    }
  }
  ASSERT_NE(lo, nullptr) << "the stable part of the branch does not cross 16 m/s";
  const double w = (16.0 - lo->speed_m_s) / (hi->speed_m_s - lo->speed_m_s);
  const double branch_q2 = lo->q2_amplitude + w * (hi->q2_amplitude - lo->q2_amplitude);
  EXPECT_NEAR(settled.cycle.q2.first_harmonic, branch_q2, 1e-4 * branch_q2 + 1e-5);
}

TEST(RigBranch, WithPitchFreeplayAndNoTimeDomainCycleTheStudySaysThereIsNoStartAndWhy) {
  // The freeplay section at 1.5 to 4 m/s, where its time domain does not settle (its motion is
  // aperiodic there): the branch would have to start at the gap's flutter point, which the study
  // does not do; it must say so rather than start from a wrong cycle.
  const Case c = load_case(std::string(STALLFLUTTER_SOURCE_DIR) + "/cases/freeplay-section.toml",
                           {"simulation.duration_s=200"});
  BifurcationStudyOptions o;
  o.speed_min_m_s = 1.5;
  o.speed_max_m_s = 4.0;
  o.speed_count = 2;
  o.method = BifurcationMethod::kHarmonicBalance;
  o.simulation = simulation_options_at(c, 1.5);
  o.disturbance = c.disturbance;
  const BifurcationStudy s = run_bifurcation_study(c.model, o);
  ASSERT_EQ(s.angles.size(), 1u);
  EXPECT_EQ(s.angles[0].termination, BifurcationTermination::kNoStart);
  EXPECT_NE(s.angles[0].message.find("pitch freeplay"), std::string::npos) << s.angles[0].message;
}

TEST(RigBranch, AboutATwistedEquilibriumTheLinearisationIsTheRightHandSidesJacobian) {
  // Model 1 with its elastic axis moved aft of the quarter chord (a_h = -0.3; at -0.5 the lift
  // has no arm) at 3 deg root angle and 15 m/s: the lift twists the section nose up, and the
  // quadratic + cubic pitch spring's tangent stiffness there, K (1 + 2 c2 q0 + 3 c3 q0^2),
  // differs from K. The assembled matrix about the equilibrium against central differences of
  // the right-hand side (polynomial of degree 3 in the state: the error is h^2 times its third
  // derivative, ~1e-12 with h = 1e-6): 1e-7 absolute on entries of order 1.
  Case c = bristol(1);
  c.model.root_angle_rad = 3.0 * std::numbers::pi / 180.0;
  ASSERT_TRUE(c.model.structure.section_si.has_value());
  c.model.structure.section_si->elastic_axis_a_h = -0.3;
  AeroelasticSystem system(c.model, 15.0);
  const StaticEquilibrium eq = solve_static_equilibrium(system, 0.5 * std::numbers::pi);
  ASSERT_TRUE(eq.found()) << eq.message;
  ASSERT_GT(std::abs(eq.q[1]), 1e-3) << "the section must twist for the test to mean anything";
  const std::vector<double> y0 = system.steady_state(eq.q);
  const std::size_t n = y0.size(), rows = system.index_cl2();
  Eigen::MatrixXd fd(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(n));
  std::vector<double> y = y0, fp(n), fm(n);
  for (std::size_t j = 0; j < n; ++j) {
    const double h = 1e-6;
    y[j] = y0[j] + h;
    system.rhs(0.0, y, fp);
    y[j] = y0[j] - h;
    system.rhs(0.0, y, fm);
    y[j] = y0[j];
    for (std::size_t i = 0; i < rows; ++i) fd(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = (fp[i] - fm[i]) / (2.0 * h);
  }
  const Eigen::MatrixXd about = linear_state_matrix_about_equilibrium(system).topRows(static_cast<Eigen::Index>(rows));
  EXPECT_LT((about - fd).cwiseAbs().maxCoeff(), 1e-7);
  // The linearisation about zero misses the tangent stiffness by far more than that.
  EXPECT_GT((system.linear_state_matrix().topRows(static_cast<Eigen::Index>(rows)) - fd).cwiseAbs().maxCoeff(), 1e-3);
}

}  // namespace
}  // namespace stallflutter
