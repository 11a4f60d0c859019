// Strip theory with a chord that varies along the span (issue 11; docs/model.md section 4.1),
// against independent results: one physical wing described with two reference chords (its chord
// column 1.3 times geometry.chord_m, so every chord ratio rho_s = 1.3, against the geometry chord
// equal to the column, rho_s = 1) has the same physical answers in every analysis, which checks
// every factor of rho_s; a tapered wing's static generalised forces against a fine Simpson
// quadrature of the tabulated chord and shapes; and a constant chord column leaves the model as
// it was.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "case_file.hpp"
#include "cli_runner.hpp"
#include "harmonic/strip_harmonic_balance.hpp"
#include "model/lag_model.hpp"
#include "model/linear_stability.hpp"
#include "model/pk_method.hpp"
#include "model/strip_aeroelastic_system.hpp"
#include "model/strip_structure.hpp"
#include "simulation/time_simulation.hpp"
#include "stability/floquet.hpp"
#include "strip_taper.hpp"

namespace stallflutter {
namespace {

constexpr double kScale = 1.3;  // the column's chord over geometry.chord_m in the scaled description

// The 2 + 2-mode wing of cases/stall-flutter-strip.toml at 8 stations with its chord column
// 1.3 c, described with the reference semi-chord b = c / 2 (rho_s = 1.3: `scaled`) and
// b = 1.3 c / 2 (rho_s = 1: `plain`). The elastic axis is moved to a_h = -0.2 in both, so that the
// quarter chord's arm (1/2 + a_h) b_s enters too.
struct TwoDescriptions {
  Case c;
  StripStructure scaled, plain;
};
TwoDescriptions two_descriptions(int stations = 8) {
  TwoDescriptions t{load_case(testing::shipped_case("stall-flutter-strip.toml")), {}, {}};
  const ModelDefinition& d = t.c.model;
  ModalModel m = testing::modal_wing_with_chord(d, [&](double) { return kScale * d.chord_m; });
  std::fill(m.elastic_axis_a_h.begin(), m.elastic_axis_a_h.end(), -0.2);
  t.scaled = testing::strip_of(m, d, d.semi_chord_m(), stations);
  t.plain = testing::strip_of(m, d, kScale * d.semi_chord_m(), stations);
  return t;
}

TEST(StripVaryingChord, TheChordRatiosAreTheColumnsChordOverTheReferenceOne) {
  const TwoDescriptions t = two_descriptions();
  std::string why;
  ASSERT_TRUE(t.scaled.Validate(&why)) << why;
  ASSERT_TRUE(t.plain.Validate(&why)) << why;
  for (int s = 0; s < t.scaled.station_count(); ++s) {
    EXPECT_NEAR(t.scaled.chord_ratio[s], kScale, 1e-15);  // one rounding of 1.3 c / 2 / (c / 2)
    EXPECT_NEAR(t.plain.chord_ratios()[s], 1.0, 1e-15);  // stored empty: all 1
  }
  // A tapered column: rho_s = c(y_s) / c_root, linear in y (ModalModel::chord_at).
  const ModelDefinition& d = t.c.model;
  const StripStructure taper =
      testing::strip_of(testing::modal_wing_with_chord(d, testing::linear_taper(d, 0.5)), d, d.semi_chord_m(), 8);
  for (int s = 0; s < 8; ++s) EXPECT_NEAR(taper.chord_ratio[s], 1.0 - 0.5 * taper.xi[s], 1e-14) << "station " << s;
  StripStructure bad = taper;
  bad.chord_ratio[3] = 0.0;
  EXPECT_FALSE(bad.Validate(&why));
  EXPECT_NE(why.find("StripStructure::chord_ratio[3] = 0 must be positive"), std::string::npos) << why;
  bad.chord_ratio.resize(2);
  EXPECT_FALSE(bad.Validate(&why));
  EXPECT_NE(why.find("StripStructure::chord_ratio has 2 values for 8 stations"), std::string::npos) << why;
}

TEST(StripVaryingChord, AConstantChordColumnEqualToTheReferenceChangesNothing) {
  // rho_s = 1 multiplies and divides by exactly 1: the structure of the table with its chord
  // column is the structure without it, to the last bit, and so is every right-hand side.
  const Case c = load_case(testing::shipped_case("stall-flutter-strip.toml"), {"aero.strip_stations=8"});
  ModalModel without = cantilever_modal_model_of(c.model).model;
  without.chord_m.clear();
  const StripStructure a = testing::strip_of(without, c.model, c.model.semi_chord_m(), 8);
  EXPECT_EQ(a.h_qc, c.strip->h_qc);
  EXPECT_EQ(a.theta, c.strip->theta);
  EXPECT_EQ(a.chord_ratio, c.strip->chord_ratio);
  StripAeroelasticSystem x(a, c.model.aero, c.model.root_angle_rad, 12.0), y(*c.strip, c.model.aero,
                                                                            c.model.root_angle_rad, 12.0);
  std::vector<double> state = x.steady_state(Eigen::VectorXd::Constant(4, 0.1));
  for (std::size_t i = 0; i < state.size(); ++i) state[i] += 0.01 * std::sin(static_cast<double>(i));
  std::vector<double> fx(state.size()), fy(state.size());
  x.set_regions_from_state(0.0, state);
  y.set_regions_from_state(0.0, state);
  ASSERT_TRUE(x.rhs(0.0, state, fx));
  ASSERT_TRUE(y.rhs(0.0, state, fy));
  EXPECT_EQ(fx, fy);
}

// Two flutter points (FlutterSearch or PkFlutter) of one wing: found, at one speed and frequency.
template <class Point>
void expect_same_flutter_point(const Point& a, const Point& b) {
  ASSERT_TRUE(a.found()) << a.BriefReport();
  ASSERT_TRUE(b.found()) << b.BriefReport();
  EXPECT_NEAR(a.speed_m_s / b.speed_m_s, 1.0, 1e-9) << a.BriefReport() << " / " << b.BriefReport();
  EXPECT_NEAR(a.frequency_hz / b.frequency_hz, 1.0, 1e-9) << a.BriefReport() << " / " << b.BriefReport();
}

TEST(StripVaryingChord, OneWingWithTwoReferenceChordsHasOneFlutterDivergenceAndPkPoint) {
  // Linear analyses: eigenvalues, their zero crossing by bisection to 1e-13 relative, the
  // divergence eigenvalue, p-k's secant on k to 1e-13: the two descriptions are the same
  // equations in other units, so they agree to rounding amplified by the bisection, 1e-9.
  const TwoDescriptions t = two_descriptions();
  const AerodynamicsDefinition& aero = t.c.model.aero;
  const BracketingOptions tight{.relative_tolerance = 1e-13};
  const FlutterSearch a = find_flutter_speed(t.scaled, aero, 1.0, 200.0, tight);
  expect_same_flutter_point(a, find_flutter_speed(t.plain, aero, 1.0, 200.0, tight));
  // The larger chord moves the flutter point (the loads grow with the chord): the scaling is not
  // trivially satisfied by an analysis that ignores rho_s.
  const FlutterSearch original = find_flutter_speed(*t.c.strip, aero, 1.0, 200.0, tight);
  ASSERT_TRUE(original.found()) << original.BriefReport();
  EXPECT_GT(std::abs(original.speed_m_s / a.speed_m_s - 1.0), 1e-2);

  const double da = divergence_speed(t.scaled, aero), db = divergence_speed(t.plain, aero);
  ASSERT_TRUE(std::isfinite(da));
  EXPECT_NEAR(da / db, 1.0, 1e-12);  // one eigenvalue problem, no search

  const PkFlutter pa = pk_flutter(t.scaled, aero, 1.0, 200.0, tight);
  const PkFlutter pb = pk_flutter(t.plain, aero, 1.0, 200.0, tight);
  expect_same_flutter_point(pa, pb);
  // The reduced frequencies are per their own reference chords: k = omega b / U.
  EXPECT_NEAR(pa.reduced_frequency * kScale / pb.reduced_frequency, 1.0, 1e-9);
}

TEST(StripVaryingChord, OneWingWithTwoReferenceChordsHasOneStaticEquilibriumAndStallOnset) {
  // Newton to 1e-12 on the accelerations: the equilibria agree to ~1e-10 of q. Past the stall
  // onset (some stations on the stalled branch) as well as below it.
  const TwoDescriptions t = two_descriptions();
  const ModelDefinition& d = t.c.model;
  const BracketingOptions tight{.samples = 200, .relative_tolerance = 1e-12};
  const StallOnset a = strip_stall_onset_speed(t.scaled, d.aero, d.root_angle_rad, 200.0, tight);
  const StallOnset b = strip_stall_onset_speed(t.plain, d.aero, d.root_angle_rad, 200.0, tight);
  ASSERT_TRUE(a.found()) << a.message;
  ASSERT_TRUE(b.found()) << b.message;
  EXPECT_NEAR(a.speed_m_s / b.speed_m_s, 1.0, 1e-9);
  for (const double factor : {0.8, 1.2}) {
    const double u = factor * a.speed_m_s;
    StripAeroelasticSystem sa(t.scaled, d.aero, d.root_angle_rad, u), sb(t.plain, d.aero, d.root_angle_rad, u);
    const StripEquilibrium ea = strip_static_equilibrium(sa, Eigen::VectorXd::Zero(4));
    const StripEquilibrium eb = strip_static_equilibrium(sb, Eigen::VectorXd::Zero(4));
    ASSERT_TRUE(ea.found) << ea.message;
    ASSERT_TRUE(eb.found) << eb.message;
    EXPECT_LT((ea.q - eb.q).cwiseAbs().maxCoeff(), 1e-10 * eb.q.cwiseAbs().maxCoeff()) << "at " << u << " m/s";
    EXPECT_EQ(sa.regions(), sb.regions());
    const bool stalled = std::any_of(sa.regions().begin(), sa.regions().end(),
                                     [&](int r) { return r != sa.deviation().region(0.0); });
    EXPECT_EQ(stalled, factor > 1.0);
  }
}

// Runs the wing from its static equilibrium disturbed by q1 += 0.02 at speed u.
SimulationSummary run_from_equilibrium(StripAeroelasticSystem& system, const SimulationOptions& options) {
  const StripEquilibrium eq = strip_static_equilibrium(system, Eigen::VectorXd::Zero(system.modes()));
  EXPECT_TRUE(eq.found) << eq.message;
  std::vector<double> y0 = system.steady_state(eq.q);
  y0[system.index_q(0)] += 0.02;
  system.set_regions_from_state(0.0, y0);
  return simulate_from_state(system, y0, eq.q, options);
}

TEST(StripVaryingChord, OneWingWithTwoReferenceChordsHasOneHistoryThroughStallAndOneCycle) {
  // The time domain at the same physical times through 73 kink crossings (rtol 1e-10: the two
  // integrations take different steps in their own tau, so they differ by their accumulated
  // errors: measured 1.5e-9 of the motion over 4 s; tolerance 1e-8), then the settled cycle's
  // frequency in Hz (measured 1e-11 apart) and Floquet multipliers, and HB-4 from each cycle: the same discrete equations
  // in two units, so the same solution to Newton's tolerance (measured to rounding; 1e-9).
  const TwoDescriptions t = two_descriptions();
  const ModelDefinition& d = t.c.model;
  // 1.2 times the stall onset: where the original wing (12 m/s, onset 9.74 m/s) has its stable cycle.
  const StallOnset onset = strip_stall_onset_speed(t.plain, d.aero, d.root_angle_rad, 200.0);
  ASSERT_TRUE(onset.found()) << onset.message;
  const double u = 1.2 * onset.speed_m_s;
  StripAeroelasticSystem sa(t.scaled, d.aero, d.root_angle_rad, u), sb(t.plain, d.aero, d.root_angle_rad, u);
  SimulationOptions options = t.c.simulation;
  options.cvode.tolerances = {1e-10, 1e-12};
  options.duration_s = 4.0;
  options.early_stop = false;
  options.output_interval_s = 0.01;
  const SimulationSummary ha = run_from_equilibrium(sa, options), hb = run_from_equilibrium(sb, options);
  ASSERT_TRUE(ha.usable()) << ha.BriefReport();
  ASSERT_TRUE(hb.usable()) << hb.BriefReport();
  EXPECT_GT(ha.restarts, 0) << ha.BriefReport();  // it stalled
  ASSERT_EQ(ha.history.size(), hb.history.size());
  double scale = 0.0;
  for (const HistoryRow& row : hb.history) scale = std::max({scale, std::abs(row.q1), std::abs(row.q2)});
  for (std::size_t i = 0; i < ha.history.size(); ++i) {
    ASSERT_NEAR(ha.history[i].t_s, hb.history[i].t_s, 1e-12);
    EXPECT_NEAR(ha.history[i].q1, hb.history[i].q1, 1e-8 * scale) << "t = " << ha.history[i].t_s;
    EXPECT_NEAR(ha.history[i].q2, hb.history[i].q2, 1e-8 * scale) << "t = " << ha.history[i].t_s;
    EXPECT_NEAR(ha.history[i].alpha_deg, hb.history[i].alpha_deg, 1e-6) << "t = " << ha.history[i].t_s;
    EXPECT_NEAR(ha.history[i].cl, hb.history[i].cl, 1e-6) << "t = " << ha.history[i].t_s;
    // h at the elastic axis in metres: the arm (1/2 + a_h) b_s of the scaled description.
    EXPECT_NEAR(ha.history[i].h_m, hb.history[i].h_m, 1e-7 * std::abs(hb.history[i].h_m) + 1e-12);
  }

  // The settled cycle, then HB-4 from each.
  options.duration_s = 60.0;
  options.early_stop = true;
  options.record_history = false;
  options.settle_tolerance = 1e-8;
  const SimulationSummary ca = run_from_equilibrium(sa, options), cb = run_from_equilibrium(sb, options);
  ASSERT_EQ(ca.outcome, Outcome::kLimitCycle) << ca.BriefReport();
  ASSERT_EQ(cb.outcome, Outcome::kLimitCycle) << cb.BriefReport();
  EXPECT_NEAR(ca.cycle.frequency_hz / cb.cycle.frequency_hz, 1.0, 1e-7);
  // The Floquet multipliers are dimensionless: the flow maps over one period are similar (the
  // states differ by per-tau rates and the scale of H), so the same dominant multiplier, by
  // Krylov at its default tolerances (residuals 1e-9): measured 4e-10 apart (|mu| = 0.26); 1e-7.
  FloquetOptions floquet;
  floquet.start_tau = ca.cycle.samples.tau0;
  const FloquetResult fa = floquet_multipliers(sa, ca.cycle.samples.state_at_tau0, ca.cycle.samples.period_tau, floquet);
  floquet.start_tau = cb.cycle.samples.tau0;
  const FloquetResult fb = floquet_multipliers(sb, cb.cycle.samples.state_at_tau0, cb.cycle.samples.period_tau, floquet);
  ASSERT_TRUE(fa.usable()) << fa.BriefReport();
  ASSERT_TRUE(fb.usable()) << fb.BriefReport();
  EXPECT_NEAR(fa.largest_nontrivial_modulus, fb.largest_nontrivial_modulus, 1e-7);
  EXPECT_EQ(fa.stable, fb.stable);
  EXPECT_EQ(fa.kink_crossings, fb.kink_crossings);
  EXPECT_GT(fa.kink_crossings, 0);
  EXPECT_LT(std::abs(fa.trivial - 1.0), 1e-6);
  HbnOptions hbn;
  hbn.harmonics = 4;
  const StripHarmonicBalance ba(t.scaled, d.aero, d.root_angle_rad, u, hbn), bb(t.plain, d.aero, d.root_angle_rad, u, hbn);
  const StripHbnResult ra = ba.solve(ba.guess_from_samples(strip_cycle_samples(sa, ca.cycle.samples, options)));
  const StripHbnResult rb = bb.solve(bb.guess_from_samples(strip_cycle_samples(sb, cb.cycle.samples, options)));
  ASSERT_TRUE(ra.converged()) << ra.BriefReport();
  ASSERT_TRUE(rb.converged()) << rb.BriefReport();
  EXPECT_NEAR(ra.frequency_hz / rb.frequency_hz, 1.0, 1e-9);
  EXPECT_NEAR(ra.solution.omega * kScale / rb.solution.omega, 1.0, 1e-9);  // k = omega b / U, b_a = b_b / 1.3
  ASSERT_EQ(ra.modal_amplitudes.size(), rb.modal_amplitudes.size());
  for (std::size_t k = 0; k < ra.modal_amplitudes.size(); ++k) {
    EXPECT_NEAR(ra.modal_amplitudes[k], rb.modal_amplitudes[k], 1e-9 * rb.modal_amplitudes[0]) << "q" << k + 1;
  }
  for (std::size_t s = 0; s < ra.station_alpha_amplitude_deg.size(); ++s) {
    EXPECT_NEAR(ra.station_alpha_amplitude_deg[s], rb.station_alpha_amplitude_deg[s], 1e-8) << "station " << s;
  }
  // Against the time domain (the HB-4 truncation, ~1e-4 in frequency for this case).
  EXPECT_NEAR(ra.frequency_hz / ca.cycle.frequency_hz, 1.0, 1e-3);
}

TEST(StripVaryingChord, TheShippedTaperedGolandWingFluttersAtOneSpeedWhateverItsReferenceChord) {
  // cases/goland-wing-tapered.toml (root chord as geometry.chord_m, rho_s from 1 to 0.5) read
  // again with the tip chord as the reference (rho_s from 2 to 1), through the case reader and
  // strip_structure_of: one flutter point (1e-9, as above). Less chord outboard, less
  // aerodynamic load where the twist is largest: it flutters and diverges later than the
  // untapered wing of cases/goland-wing.toml.
  const Case root = load_case(testing::shipped_case("goland-wing-tapered.toml"));
  const Case tip = load_case(testing::shipped_case("goland-wing-tapered.toml"), {"geometry.chord_m=0.9144"});
  for (int s = 0; s < root.strip->station_count(); ++s) {
    // The CSV's chord is 1.8288 (1 - y / 2 l) to 17 digits, linear between its stations.
    const double xi = root.strip->xi[s];
    EXPECT_NEAR(root.strip->chord_ratio[s], 1.0 - 0.5 * xi, 1e-12) << "station " << s;
    EXPECT_NEAR(tip.strip->chord_ratio[s], 2.0 - xi, 1e-12) << "station " << s;
  }
  const BracketingOptions tight{.relative_tolerance = 1e-13};
  const FlutterSearch a = find_flutter_speed(*root.strip, root.model.aero, 50.0, 400.0, tight);
  expect_same_flutter_point(a, find_flutter_speed(*tip.strip, tip.model.aero, 50.0, 400.0, tight));
  // p-k with the model's own rational lag as C(k) is exact at p = i k: each station's C(rho_s k)
  // of p-k meets the time domain's station lags (rho_s z' = -p z + c w) at the eigenvalue
  // flutter point (1e-8, as for the constant chord in strip_aeroelastic_system_test).
  const LagModel lag = root.model.aero.lag_model();
  const PkFlutter pk = pk_flutter(*root.strip, root.model.aero, 50.0, 400.0, {.relative_tolerance = 1e-12},
                                  [&](double k) { return lag.at_reduced_frequency(k); });
  ASSERT_TRUE(pk.found()) << pk.BriefReport();
  EXPECT_NEAR(pk.speed_m_s / a.speed_m_s, 1.0, 1e-8) << pk.BriefReport() << " / " << a.BriefReport();
  EXPECT_NEAR(pk.frequency_hz / a.frequency_hz, 1.0, 1e-8) << pk.BriefReport() << " / " << a.BriefReport();
  const Case untapered = load_case(testing::shipped_case("goland-wing.toml"));
  const FlutterSearch u = find_flutter_speed(*untapered.strip, untapered.model.aero, 50.0, 400.0, tight);
  ASSERT_TRUE(u.found()) << u.BriefReport();
  EXPECT_GT(a.speed_m_s, 1.05 * u.speed_m_s);
  EXPECT_GT(divergence_speed(*root.strip, root.model.aero), 1.2 * divergence_speed(*untapered.strip, untapered.model.aero));
}

TEST(StripVaryingChord, TaperedWingsStaticLoadsAreTheQuadratureOfItsChordAndShapes) {
  // At rest at q = 0 with the root angle theta_R below stall, every station carries its static
  // loads L = q c(y) a0L theta_R at its quarter chord and M = q c(y)^2 a0M theta_R, so
  //     Q_k = int_0^l q a0 theta_R c(y) [a0L h_qc,k(y) + a0M c(y) theta_k(y)] dy / a0,
  //     h_qc,k = h_k + (1/2 + a_h) c(y) / 2 theta_k,
  // here by composite Simpson on 4000 panels of the tabulated chord (2:1 linear taper) and the
  // interpolated shapes (error ~ h^4 f'''' / 180: below 1e-12 relative). Without apparent mass
  // (s1 = s2 = s3 = 0) the accelerations at rest are M^-1 Q / (rho U^2 b^2 l). The station sum
  // is Gauss-Legendre at 32 stations of a piecewise-cubic integrand (the Hermite shapes, whose
  // third derivative jumps at the 201 table stations by O(h)): measured 1e-10; tolerance 1e-9.
  const Case c = load_case(testing::shipped_case("stall-flutter-strip.toml"));
  ModelDefinition d = c.model;
  d.aero.lift.s1 = d.aero.lift.s2 = d.aero.lift.s3 = 0.0;
  d.aero.moment = {0.0, 0.0, 0.0, 0.3};  // a moment slope, so that the 2 rho^2 Theta CM weight counts
  d.root_angle_rad = 2.0 * std::numbers::pi / 180.0;
  const ModalModel m = testing::modal_wing_with_chord(d, testing::linear_taper(d, 0.5));
  const double b = d.semi_chord_m(), u = 10.0, rho = d.air_density_kg_m3;
  const StripStructure st = testing::strip_of(m, d, b, 32);
  StripAeroelasticSystem system(st, d.aero, d.root_angle_rad, u);
  const std::vector<double> y = system.steady_state(Eigen::VectorXd::Zero(4));
  std::vector<double> ydot(y.size());
  ASSERT_TRUE(system.rhs(0.0, y, ydot));
  const Eigen::VectorXd acc = Eigen::Map<const Eigen::VectorXd>(ydot.data() + 4, 4);
  const Eigen::VectorXd q_strip = st.mass * acc * (rho * u * u * b * b * st.span_m);

  const int panels = 4000;
  const double y0 = m.y_m.front(), l = m.y_m.back() - y0, h = l / panels, q_dyn = 0.5 * rho * u * u;
  Eigen::VectorXd q_simpson = Eigen::VectorXd::Zero(4);
  for (int i = 0; i <= panels; ++i) {
    const double yi = y0 + i * h, weight = (i == 0 || i == panels) ? 1.0 : (i % 2 == 1 ? 4.0 : 2.0);
    const double chord = m.chord_at(yi), a_h = m.elastic_axis_a_h_at(yi);
    for (int k = 0; k < 4; ++k) {
      const SpanwiseDeflection s = m.mode(k, yi);
      const double h_qc = s.plunge_m + (0.5 + a_h) * 0.5 * chord * s.twist_rad;
      q_simpson[k] += weight * h / 3.0 * q_dyn * chord * d.root_angle_rad *
                      (d.aero.lift.a0 * h_qc + d.aero.moment.a0 * chord * s.twist_rad);
    }
  }
  EXPECT_LT((q_strip - q_simpson).cwiseAbs().maxCoeff(), 1e-9 * q_simpson.cwiseAbs().maxCoeff())
      << q_strip.transpose() << " vs " << q_simpson.transpose();
  // Not the loads of the root chord everywhere: the taper matters by tens of percent.
  const StripStructure constant = testing::strip_of(testing::modal_wing_with_chord(d, [&](double) { return d.chord_m; }),
                                                    d, b, 32);
  StripAeroelasticSystem untapered(constant, d.aero, d.root_angle_rad, u);
  ASSERT_TRUE(untapered.rhs(0.0, untapered.steady_state(Eigen::VectorXd::Zero(4)), ydot));
  const Eigen::VectorXd acc_constant = Eigen::Map<const Eigen::VectorXd>(ydot.data() + 4, 4);
  EXPECT_GT((acc_constant - acc).cwiseAbs().maxCoeff(), 0.1 * acc.cwiseAbs().maxCoeff());
}

}  // namespace
}  // namespace stallflutter
