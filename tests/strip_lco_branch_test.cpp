// The LCO branch of strip theory in airspeed (issue 11): StripHarmonicBalance::residual_with_speed
// (its speed column against central differences, its speed-dependent parts following y's U), and
// continue_strip_lco_branch on the 2 + 2-mode wing of cases/stall-flutter-strip.toml at 8
// stations: its points against independent HB-N solves at fixed speeds and against the settled
// time-domain cycle, the speed range it covers, the refusals.

#include "studies/strip_lco_branch.hpp"

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "case_file.hpp"
#include "harmonic/spectrum.hpp"
#include "model/strip_aeroelastic_system.hpp"
#include "studies/strip_simulation.hpp"
#include "settled_cycle.hpp"

namespace stallflutter {
namespace {

std::string shipped(const std::string& name) { return std::string(STALLFLUTTER_SOURCE_DIR) + "/cases/" + name + ".toml"; }

Case strip_case(int stations) {
  return load_case(shipped("stall-flutter-strip"), {"aero.strip_stations=" + std::to_string(stations)});
}

// The settled strip cycle at `speed` (the case's disturbance, simulate_strip) sampled at 1024
// points of one period.
StripCycleSamples settled_samples(const Case& c, double speed, SimulationSummary* summary = nullptr) {
  StripRunOptions run_options;
  run_options.stability = false;
  const SimulationOptions options = testing::tight_options(120.0);
  const StripRun run = simulate_strip(c.model, *c.strip, speed, c.disturbance, options, run_options);
  EXPECT_EQ(run.summary.outcome, Outcome::kLimitCycle) << run.summary.FullReport();
  if (summary != nullptr) *summary = run.summary;
  StripAeroelasticSystem system(*c.strip, c.model.aero, c.model.root_angle_rad, speed);
  return strip_cycle_samples(system, run.summary.cycle.samples, options, 1024);
}

// HB-N at `speed` from the settled cycle there, climbing N = 1, 2, 4, ..., n.
StripHbnResult hbn_from_cycle(const Case& c, double speed, int n) {
  const StripCycleSamples samples = settled_samples(c, speed);
  EXPECT_TRUE(samples.usable) << samples.message;
  StripHbnSolution x;
  StripHbnResult r;
  for (int m = 1; m <= n; m *= 2) {
    HbnOptions options;
    options.harmonics = m;
    const StripHarmonicBalance hb(*c.strip, c.model.aero, c.model.root_angle_rad, speed, options);
    r = hb.solve(m == 1 ? hb.guess_from_samples(samples) : x.resized(m));
    EXPECT_TRUE(r.converged()) << r.FullReport();
    x = r.solution;
  }
  return r;
}

// One converged HB-4 solution at 12 m/s, shared by the tests (the settled run costs ~1 s).
const StripHbnResult& hb4_at_12() {
  static const StripHbnResult r = hbn_from_cycle(strip_case(8), 12.0, 4);
  return r;
}

TEST(StripHbnResidualWithSpeed, SpeedColumnEqualsCentralDifferencesAndTheResidualVanishesAtASolution) {
  const Case c = strip_case(8);
  HbnOptions options;
  options.harmonics = 4;
  const StripHarmonicBalance hb(*c.strip, c.model.aero, c.model.root_angle_rad, 12.0, options);
  const StripHbnResult& start = hb4_at_12();
  ASSERT_TRUE(start.converged());
  const Eigen::VectorXd v = hb.pack_unknowns(start.solution);
  Eigen::VectorXd y(v.size() + 1);
  y << v, 12.0;
  Eigen::VectorXd f;
  Eigen::MatrixXd jac;
  hb.residual_with_speed(y, start.solution.phase_mode, f, &jac);
  // At its own speed, y is the converged solution: f is residual(v), within Newton's tolerance.
  EXPECT_LT(f.cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ((f - hb.residual(v, start.solution.phase_mode)).cwiseAbs().maxCoeff(), 0.0);
  ASSERT_EQ(jac.rows(), v.size());
  ASSERT_EQ(jac.cols(), v.size() + 1);
  EXPECT_EQ((jac.leftCols(v.size()) - hb.jacobian(v, start.solution.phase_mode)).cwiseAbs().maxCoeff(), 0.0);
  // The residual is a rational function of U (K ~ U^-2, D ~ U^-1) without kinks: central
  // differences with h = 1e-4 m/s have truncation ~h^2 |d3r/dU3| ~ 1e-9 and round-off ~1e-12 / h.
  const double h = 1e-4;
  Eigen::VectorXd p = y, m = y, fp, fm;
  p[v.size()] += h;
  m[v.size()] -= h;
  hb.residual_with_speed(p, start.solution.phase_mode, fp, nullptr);
  hb.residual_with_speed(m, start.solution.phase_mode, fm, nullptr);
  const Eigen::VectorXd fd = (fp - fm) / (2.0 * h);
  const Eigen::VectorXd column = jac.col(v.size());
  EXPECT_GT(column.cwiseAbs().maxCoeff(), 1e-3);  // the speed matters
  EXPECT_LT((fd - column).cwiseAbs().maxCoeff(), 1e-7 * (1.0 + column.cwiseAbs().maxCoeff()));
  // The speed-dependent parts follow y's U: the residual at U = 13 m/s of the solver built at
  // 12 m/s is that of the solver built at 13 m/s (the same arithmetic: bit for bit).
  const StripHarmonicBalance at_13(*c.strip, c.model.aero, c.model.root_angle_rad, 13.0, options);
  y[v.size()] = 13.0;
  hb.residual_with_speed(y, start.solution.phase_mode, f, &jac);
  EXPECT_EQ((f - at_13.residual(v, start.solution.phase_mode)).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((jac.leftCols(v.size()) - at_13.jacobian(v, start.solution.phase_mode)).cwiseAbs().maxCoeff(), 0.0);
}

StripLcoBranchOptions branch_options() {
  StripLcoBranchOptions o;
  o.harmonics = 4;
  o.continuation.max_points = 40;
  o.continuation.max_step = 0.2;
  o.continuation.parameter_min = 10.0 - 0.5;
  o.continuation.parameter_max = 14.0 + 0.5;
  return o;
}

TEST(StripLcoBranch, FromTwelveMetresPerSecondCoversTenToFourteenAndItsPointsAreIndependentHbnSolves) {
  const Case c = strip_case(8);
  const StripHbnResult& start = hb4_at_12();
  ASSERT_TRUE(start.converged());
  const StripLcoBranchPair pair =
      continue_strip_lco_branch_both_ways(c.model, *c.strip, 12.0, start.solution, branch_options(), 2);
  ASSERT_TRUE(pair.down.usable()) << pair.down.BriefReport();
  ASSERT_TRUE(pair.up.usable()) << pair.up.BriefReport();
  ASSERT_GE(pair.points.size(), 5u) << pair.down.BriefReport() << "\n" << pair.up.BriefReport();
  double lo = 1e9, hi = -1e9;
  for (const StripLcoBranchPoint& p : pair.points) {
    lo = std::min(lo, p.speed_m_s);
    hi = std::max(hi, p.speed_m_s);
  }
  EXPECT_LE(lo, 10.0) << pair.down.BriefReport();
  EXPECT_GE(hi, 14.0) << pair.up.BriefReport();
  HbnOptions options;
  options.harmonics = 4;
  // The branch is subcritical: from the onset it turns back once at a fold below it (two
  // cycles at the speeds between), then grows with the speed.
  ASSERT_TRUE(pair.down.onset_found) << pair.down.BriefReport();
  ASSERT_EQ(pair.down.fold_speeds_m_s.size(), 1u) << pair.down.BriefReport();
  EXPECT_TRUE(pair.up.fold_speeds_m_s.empty()) << pair.up.BriefReport();
  const double fold = pair.down.fold_speeds_m_s[0];
  EXPECT_LT(fold, pair.down.onset_speed_m_s);
  EXPECT_GT(fold, pair.down.onset_speed_m_s - 0.5);
  // Every third point against HB-N solved afresh at its speed from a perturbed start, but for
  // those where the fixed-speed problem is singular: at the fold (its Jacobian singular) and
  // at the onset (the phase undefined as the amplitude vanishes). The corrector's tolerance is
  // 1e-10 on the residual and the Jacobian well conditioned off the fold: 1e-8 relative on the
  // frequency and the modal amplitudes.
  for (std::size_t i = 0; i < pair.points.size(); i += 3) {
    const StripLcoBranchPoint& p = pair.points[i];
    if (std::abs(p.speed_m_s - fold) < 0.02 || p.modal_amplitudes[0] < 1e-3) continue;
    const StripHarmonicBalance hb(*c.strip, c.model.aero, c.model.root_angle_rad, p.speed_m_s, options);
    StripHbnSolution guess = p.solution;
    guess.omega *= 1.001;
    for (FourierCoefficients& q : guess.q) q *= 1.01;
    const StripHbnResult r = hb.solve(guess);
    ASSERT_TRUE(r.converged()) << r.FullReport();
    EXPECT_NEAR(p.frequency_hz / r.frequency_hz, 1.0, 1e-8) << "at " << p.speed_m_s << " m/s";
    for (std::size_t k = 0; k < p.modal_amplitudes.size(); ++k) {
      EXPECT_NEAR(p.modal_amplitudes[k] / r.modal_amplitudes[k], 1.0, 1e-8) << "mode " << k << " at " << p.speed_m_s;
    }
    EXPECT_NEAR(p.monitor_alpha_amplitude_deg / r.monitor_alpha_amplitude_deg, 1.0, 1e-8);
  }
}

TEST(StripLcoBranch, ItsPointAtThirteenMetresPerSecondMeetsTheSettledTimeDomainCycle) {
  // The branch from 12 m/s, run up past 13 m/s (parameter_max), its last point below 13 m/s
  // corrected there by HB-4, against the cycle settled at 13 m/s (CVODE 1e-10 / 1e-12, its own
  // error ~1e-9). The difference is HB-4's truncation, measured here: 6.2e-6 in frequency and
  // 2.2e-2 in the worst modal first harmonic; the same start padded to HB-8 gives 2.0e-6 and
  // 2.5e-4 (the frequency's error is not monotone in N, as at 12 m/s: docs/model.md 4.2), so
  // the branch point is the HB-4 truncation of the settled cycle and not another solution.
  const Case c = strip_case(8);
  const StripHbnResult& start = hb4_at_12();
  ASSERT_TRUE(start.converged());
  StripLcoBranchOptions o = branch_options();
  o.continuation.parameter_max = 13.0;
  const StripLcoBranch up = continue_strip_lco_branch(c.model, *c.strip, 12.0, start.solution, 1.0, o);
  ASSERT_GE(up.points.size(), 2u) << up.BriefReport();
  ASSERT_GT(up.points.back().speed_m_s, 13.0);
  SimulationSummary td;
  const StripCycleSamples samples = settled_samples(c, 13.0, &td);
  ASSERT_TRUE(samples.usable) << samples.message;
  std::vector<double> td_amplitude;
  for (int k = 0; k < 4; ++k) {
    const Eigen::VectorXd column = samples.q.col(k);
    const SignalSpectrum s = periodic_spectrum(std::span<const double>(column.data(), column.size()), 1, 1);
    ASSERT_TRUE(s.usable());
    td_amplitude.push_back(s.harmonics[0].amplitude);
  }
  std::vector<double> frequency_error, amplitude_error;
  for (int n : {4, 8}) {
    HbnOptions options;
    options.harmonics = n;
    const StripHarmonicBalance hb(*c.strip, c.model.aero, c.model.root_angle_rad, 13.0, options);
    const StripHbnResult r = hb.solve(up.points[up.points.size() - 2].solution.resized(n));
    ASSERT_TRUE(r.converged()) << r.FullReport();
    frequency_error.push_back(std::abs(r.frequency_hz / td.cycle.frequency_hz - 1.0));
    double worst = 0.0;
    for (int k = 0; k < 4; ++k) worst = std::max(worst, std::abs(r.modal_amplitudes[k] / td_amplitude[k] - 1.0));
    amplitude_error.push_back(worst);
    RecordProperty(fmt::format("N{}_frequency_error", n), fmt::format("{:.2e}", frequency_error.back()));
    RecordProperty(fmt::format("N{}_modal_amplitude_error", n), fmt::format("{:.2e}", worst));
  }
  EXPECT_LT(frequency_error[0], 2e-5);
  EXPECT_LT(amplitude_error[0], 4e-2);
  EXPECT_LT(frequency_error[1], 5e-6);
  EXPECT_LT(amplitude_error[1], 0.1 * amplitude_error[0]);
}

TEST(StripLcoBranch, HillsMultipliersAlongTheBranchAreTheTimeDomainFloquetOfEveryPointsHbnState) {
  // The HB-8 branch from 12 m/s up to 13 m/s with stability by both methods: the time domain's
  // Floquet through every point's HB-8 state and Hill's method on the HB-8 solution, seeded by
  // the time domain at the first point only. Each differs from the settled cycle's multiplier by
  // its own HB-8 error (Hill's: the truncated cycle's, 2.6e-5 at 12 m/s on 16 stations,
  // tests/strip_hill_test.cpp; the time domain's: the orbit's closure, 1e-5 against the settled
  // 0.354988 below), both growing with the amplitude as HB-8's: measured 6.7e-5 at most up to
  // 13.1 m/s, bound 2e-4. At HB-4 the same comparison differs by up to 3.5e-3 (HB-4's 2e-2 in
  // the modal amplitudes at 13 m/s), so the agreement is HB-8's and not a coincidence.
  const Case c = strip_case(8);
  ASSERT_TRUE(hb4_at_12().converged());
  StripLcoBranchOptions o = branch_options();
  o.harmonics = 8;
  const StripHarmonicBalance hb8(*c.strip, c.model.aero, c.model.root_angle_rad, 12.0, [] {
    HbnOptions h;
    h.harmonics = 8;
    return h;
  }());
  const StripHbnResult start = hb8.solve(hb4_at_12().solution.resized(8));
  ASSERT_TRUE(start.converged()) << start.FullReport();
  o.stability = true;
  o.continuation.parameter_max = 13.0;
  o.stability_method = StripBranchStability::kTimeDomain;
  const StripLcoBranch td = continue_strip_lco_branch(c.model, *c.strip, 12.0, start.solution, 1.0, o);
  o.stability_method = StripBranchStability::kHill;
  const StripLcoBranch hill = continue_strip_lco_branch(c.model, *c.strip, 12.0, start.solution, 1.0, o);
  ASSERT_GE(td.points.size(), 4u) << td.BriefReport();
  ASSERT_EQ(hill.points.size(), td.points.size()) << hill.BriefReport();
  double worst = 0.0;
  for (std::size_t i = 0; i < td.points.size(); ++i) {
    ASSERT_TRUE(td.points[i].stability_known && hill.points[i].stability_known) << "point " << i;
    EXPECT_EQ(hill.points[i].stable, td.points[i].stable) << "at " << td.points[i].speed_m_s << " m/s";
    worst = std::max(worst, std::abs(hill.points[i].largest_multiplier - td.points[i].largest_multiplier));
  }
  RecordProperty("largest_difference", fmt::format("{:.2e}", worst));
  EXPECT_LT(worst, 2e-4);
  // The first point is the time domain's itself (the seed), the others Hill's own.
  EXPECT_EQ(hill.points.front().largest_multiplier, td.points.front().largest_multiplier);
  EXPECT_NE(hill.points[1].largest_multiplier, td.points[1].largest_multiplier);
  StripLcoBranchOptions bad = o;
  bad.hill.max_iterations = 0;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("HillOptions::max_iterations = 0"), std::string::npos) << why;
}

TEST(StripLcoBranch, WithStabilityItsStartIsStableWithTheSettledCyclesFloquetMultiplier) {
  // At 12 m/s the time domain settles: the cycle is stable, and the largest nontrivial Floquet
  // multiplier of the branch's first point (from the HB-4 state and period) is the settled
  // cycle's (simulate_strip's Floquet, Krylov to 1e-8) to HB-4's closure error of the orbit:
  // measured 0.354925 against 0.354988, 6e-5; bound 5e-4.
  const Case c = strip_case(8);
  const StripHbnResult& start = hb4_at_12();
  ASSERT_TRUE(start.converged());
  StripLcoBranchOptions o = branch_options();
  o.stability = true;
  o.continuation.max_points = 2;
  const StripLcoBranch up = continue_strip_lco_branch(c.model, *c.strip, 12.0, start.solution, 1.0, o);
  ASSERT_EQ(up.points.size(), 2u) << up.BriefReport();
  const StripLcoBranchPoint& p = up.points.front();
  ASSERT_TRUE(p.stability_known);
  EXPECT_TRUE(p.stable);
  StripRunOptions run_options;
  const StripRun run = simulate_strip(c.model, *c.strip, 12.0, c.disturbance, testing::tight_options(120.0), run_options);
  ASSERT_TRUE(run.stability.has_value() && run.stability->usable()) << run.summary.FullReport();
  RecordProperty("branch_multiplier", fmt::format("{:.6g}", p.largest_multiplier));
  RecordProperty("td_multiplier", fmt::format("{:.6g}", run.stability->largest_nontrivial_modulus));
  EXPECT_NEAR(p.largest_multiplier, run.stability->largest_nontrivial_modulus, 5e-4);
}

TEST(StripLcoBranch, InvalidOptionsAreRefusedNamingTheField) {
  const Case c = strip_case(8);
  StripHbnSolution x;
  StripLcoBranchOptions o;
  o.modal_scale = 0.0;
  StripLcoBranch b = continue_strip_lco_branch(c.model, *c.strip, 12.0, x, 1.0, o);
  EXPECT_EQ(b.termination, LcoBranchTermination::kInvalidOptions);
  EXPECT_NE(b.message.find("StripLcoBranchOptions::modal_scale = 0"), std::string::npos) << b.message;
  o = StripLcoBranchOptions{};
  o.monitor_station = 8;
  b = continue_strip_lco_branch(c.model, *c.strip, 12.0, x, 1.0, o);
  EXPECT_NE(b.message.find("StripLcoBranchOptions::monitor_station = 8"), std::string::npos) << b.message;
  o = StripLcoBranchOptions{};
  b = continue_strip_lco_branch(c.model, *c.strip, 12.0, x, 1.0, o);  // a guess of no modes
  EXPECT_EQ(b.termination, LcoBranchTermination::kInvalidOptions);
  EXPECT_TRUE(b.points.empty());
}

}  // namespace
}  // namespace stallflutter
