// Freeplay in pitch (issue 12): the oscillator's period against its closed form on both
// time-domain backends and by HB-N (algebraic convergence in N), the corner events, the static
// equilibrium inside and outside the gap against the closed form, HB-N against the time domain
// and Floquet (Krylov against the full monodromy) on the shipped case's cycle, the refusals.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "case_file.hpp"
#include "conservative_pitch_cycle.hpp"
#include "harmonic/harmonic_balance_n.hpp"
#include "model/aeroelastic_system.hpp"
#include "model/freeplay.hpp"
#include "model/linear_stability.hpp"
#include "model/model_definition.hpp"
#include "model/static_equilibrium.hpp"
#include "simulation/time_simulation.hpp"
#include "stability/floquet.hpp"

namespace stallflutter {
namespace {

constexpr double kPi = std::numbers::pi;

Case freeplay_case() {
  return load_case(std::string(STALLFLUTTER_SOURCE_DIR) + "/cases/freeplay-section.toml");
}

// A pitch-only freeplay oscillator: no aerodynamic load at all (every ONERA coefficient zero,
// so nothing is neglected), no static unbalance (plunge decoupled), no damping:
// theta'' + w^2 F(theta) = 0 with a gap `gap` centred at zero.
ModelDefinition freeplay_oscillator(double gap_rad) {
  ModelDefinition d = testing::conservative_pitch_section();
  d.structure.section.pitch_freeplay_gap_rad = gap_rad;
  return d;
}

// The period of theta'' + w^2 F(theta) = 0 at amplitude A > delta/2 (F as model/freeplay.hpp,
// centred at 0): beyond a corner the motion is harmonic about it with amplitude a = A - delta/2,
// half a spring period pi / w on each side; across the gap it flies free at the speed the spring
// released it with, w a, twice over the width delta: T = 2 pi / w + 2 delta / (w (A - delta/2)).
double freeplay_period(double omega, double gap, double amplitude) {
  return 2.0 * kPi / omega + 2.0 * gap / (omega * (amplitude - 0.5 * gap));
}

TEST(Freeplay, TheFunctionIsContinuousAndPiecewiseLinear) {
  const Freeplay f = Freeplay::of(0.2, 0.05);  // corners -0.05 and 0.15
  EXPECT_DOUBLE_EQ(f.lower, -0.05);
  EXPECT_DOUBLE_EQ(f.upper, 0.15);
  EXPECT_EQ(f.force(0.0), 0.0);
  EXPECT_DOUBLE_EQ(f.force(0.25), 0.1);
  EXPECT_DOUBLE_EQ(f.force(-0.15), -0.1);
  // Each corner is where its two neighbouring branches meet.
  EXPECT_EQ(f.force(f.lower, 0), 0.0);
  EXPECT_EQ(f.force(f.lower, 1), 0.0);
  EXPECT_NEAR(f.force(f.upper, 1), 0.0, 1e-17);
  EXPECT_NEAR(f.force(f.upper, 2), 0.0, 1e-17);
  EXPECT_EQ(f.region(f.lower), 1);  // as StaticDeviation::region: the corners at or below
  EXPECT_EQ(f.region(f.upper), 2);
}

TEST(Freeplay, TheTimeDomainPeriodIsTheClosedFormOnEveryBackend) {
  // theta(0) = A at rest: amplitude A exactly. The period is measured between Poincare crossings
  // located to the integrator's tolerance (1e-10 relative), and the corners are located as
  // events (no step straddles one), so 1e-6 relative covers it with margin.
  const double gap = 0.02, amplitude = 0.05, omega = 10.0;
  const ModelDefinition d = freeplay_oscillator(gap);
  for (const IntegratorKind kind : {IntegratorKind::kCvode, IntegratorKind::kDopri5, IntegratorKind::kFehlberg78}) {
    SCOPED_TRACE(to_string(kind));
    const SimulationSummary s = testing::simulate_conservative_pitch(d, kind, amplitude);
    ASSERT_EQ(s.outcome, Outcome::kLimitCycle) << s.BriefReport();
    const double period = freeplay_period(omega, gap, amplitude);
    EXPECT_NEAR(s.cycle.period_s, period, 1e-6 * period);
    EXPECT_NEAR(s.cycle.q2.half_range, amplitude, 1e-6);
  }
}

TEST(Freeplay, HarmonicBalanceConvergesAlgebraicallyToTheClosedFormPeriod) {
  // F has corners, so theta'' (= -w^2 F) has kinks and the harmonics of theta fall like n^-4
  // only: the error of HB-N falls algebraically in N, not spectrally as for the smooth Duffing
  // spring. Measured here: the error in the frequency at N and 2N, against the closed form at the
  // amplitude HB-N itself gives.
  const double gap = 0.02, omega_alpha = 10.0, speed = 10.0, b = 1.0;
  const ModelDefinition d = freeplay_oscillator(gap);
  std::vector<double> errors;
  for (const int n : {5, 10, 20, 40}) {
    // The family of cycles through b1 = 0.05 (testing::solve_conservative_pitch_cycle).
    HbnOptions options;
    options.harmonics = n;
    const HarmonicBalanceN hb(d, speed, options);
    ASSERT_TRUE(hb.valid(nullptr));
    const testing::ConservativePitchCycle c =
        testing::solve_conservative_pitch_cycle(hb, n, 0.05, omega_alpha * b / speed, speed, 40);
    ASSERT_LT(c.residual, 1e-12) << "N = " << n;
    const double omega = c.solution.omega, amplitude = c.amplitude;
    const double exact = 2.0 * kPi / freeplay_period(omega_alpha, gap, amplitude) * b / speed;
    errors.push_back(std::abs(omega - exact) / exact);
  }
  for (std::size_t i = 1; i < errors.size(); ++i) {
    SCOPED_TRACE(i);
    // Algebraic: each doubling of N divides the error by at least 4 (a rate N^-2 or faster),
    // and by no more than 2^8 (not spectral: a smooth spring's error falls by orders of magnitude).
    EXPECT_LT(errors[i], errors[i - 1] / 4.0) << errors[i - 1] << " -> " << errors[i];
    EXPECT_GT(errors[i], errors[i - 1] / 256.0) << errors[i - 1] << " -> " << errors[i];
  }
  EXPECT_LT(errors.back(), 1e-5);
}

TEST(Freeplay, TheFieldIsContinuousAcrossACornerSoTheSaltationIsTheIdentity) {
  // At a corner the two regions' right-hand sides agree (F is continuous): f+ - f- vanishes to
  // rounding, so the saltation matrix I + (f+ - f-) grad^T / (grad . f-) is the identity.
  ModelDefinition d = freeplay_case().model;
  AeroelasticSystem system(d, 5.0);
  ASSERT_TRUE(system.pitch_freeplay());
  ASSERT_EQ(system.event_count(), static_cast<std::size_t>(kEventCountWithFreeplay));
  const Freeplay& f = system.structure().freeplay;
  std::vector<double> y = system.steady_state(Eigen::Vector2d(0.001, f.upper));
  y[system.index_rate(1)] = 0.01;
  std::vector<double> below(y.size()), above(y.size()), g(system.event_count());
  system.set_freeplay_region(1);
  ASSERT_TRUE(system.rhs(0.0, y, below));
  system.events(0.0, y, g);
  EXPECT_EQ(g[kEventFreeplayAbove], 0.0);  // q2 - upper, exactly on the corner
  system.set_freeplay_region(2);
  ASSERT_TRUE(system.rhs(0.0, y, above));
  for (std::size_t i = 0; i < y.size(); ++i) EXPECT_NEAR(above[i], below[i], 1e-15 * (1.0 + std::abs(below[i]))) << i;
  // The crossing switches one region on; a reversed report falls back to the state's region.
  system.set_freeplay_region(1);
  system.update_freeplay_region_after_event(kEventFreeplayAbove, +1, f.upper);
  EXPECT_EQ(system.freeplay_region(), 2);
  system.update_freeplay_region_after_event(kEventFreeplayBelow, -1, f.upper);
  EXPECT_EQ(system.freeplay_region(), 1);
  // Without freeplay the events are the five of before.
  d.structure.section.pitch_freeplay_gap_rad = 0.0;
  EXPECT_EQ(AeroelasticSystem(d, 5.0).event_count(), static_cast<std::size_t>(kEventCount));
}

// A section whose elastic axis is ahead of the quarter chord (a_h = -0.6), with a lift slope:
// the static lift's moment restores, and the pitch equation decouples from the heave:
// K22 F(q2) = a0 (1/2 + a_h) (theta_R + q2)   (K22 the pitch stiffness in K(U)).
ModelDefinition static_section(double gap_rad, double root_angle_rad) {
  ModelDefinition d = freeplay_oscillator(gap_rad);
  d.structure.section.elastic_axis_a_h = -0.6;
  d.aero.lift.a0 = 2.0 * kPi;
  d.root_angle_rad = root_angle_rad;
  return d;
}

TEST(Freeplay, TheStaticEquilibriumIsTheClosedFormInsideAndOutsideTheGap) {
  const double gap = 0.02, half = 0.01, speed = 10.0;
  for (const double root : {0.004, -0.007, 0.03, -0.05}) {
    SCOPED_TRACE(root);
    const ModelDefinition d = static_section(gap, root);
    const AeroelasticSystem system(d, speed);
    const double c = 2.0 * kPi * (0.5 - 0.6) / system.stiffness()(1, 1);  // < 0: restoring
    // Inside: no spring, so the lift itself must vanish: q2 = -theta_R (in the gap if
    // |theta_R| <= delta/2). Beyond: the spring acts from the corner on,
    // q2 - corner = c (theta_R + q2), q2 = (corner + c theta_R) / (1 - c), the corner the one
    // below for theta_R > delta/2 (nose-down, the lift pushing the nose down onto it).
    const double expected = std::abs(root) <= half ? -root
                            : root > 0.0          ? (-half + c * root) / (1.0 - c)
                                                  : (half + c * root) / (1.0 - c);
    const StaticEquilibrium eq = solve_static_equilibrium(system, 1.0);
    ASSERT_TRUE(eq.found()) << eq.message;
    EXPECT_NEAR(eq.q[1], expected, 1e-14);
    EXPECT_EQ(eq.freeplay_region, system.structure().freeplay.region(expected));
    EXPECT_FALSE(eq.on_freeplay_corner);
  }
  // A root angle of exactly delta/2 puts the equilibrium on the lower corner: said so.
  const StaticEquilibrium corner = solve_static_equilibrium(AeroelasticSystem(static_section(gap, half), speed), 1.0);
  ASSERT_TRUE(corner.found()) << corner.message;
  EXPECT_NEAR(corner.q[1], -half, 1e-15);
  EXPECT_TRUE(corner.on_freeplay_corner);
  EXPECT_NE(corner.message.find("on a corner"), std::string::npos) << corner.message;
}

TEST(Freeplay, TheLinearRootsAreThoseOfTheRegionOfTheEquilibrium) {
  // Outside the gap the section is the linear one (its roots, to rounding); inside it has no pitch
  // stiffness: a root at zero (a free pitch with no aerodynamic pitch stiffness at a_h = -0.5).
  ModelDefinition d = freeplay_case().model;
  ModelDefinition linear = d;
  linear.structure.section.pitch_freeplay_gap_rad = 0.0;
  const std::vector<LinearRoot> in_gap = linear_roots(d, 5.0);
  double smallest = 1e300;
  for (const LinearRoot& r : in_gap) smallest = std::min(smallest, std::abs(r.eigenvalue_per_s));
  EXPECT_LT(smallest, 1e-10);
  // A gap far below zero pitch with a_h = -0.6 (the lift's moment restores): the equilibrium
  // q2 = upper / (1 - c) lies above the gap, off its corner, where the spring acts in full.
  d.structure.section.pitch_freeplay_offset_rad = -0.1;
  d.structure.section.elastic_axis_a_h = linear.structure.section.elastic_axis_a_h = -0.6;
  const std::vector<LinearRoot> beyond = linear_roots(d, 5.0), reference = linear_roots(linear, 5.0);
  ASSERT_EQ(beyond.size(), reference.size());
  for (std::size_t i = 0; i < beyond.size(); ++i) {
    EXPECT_NEAR(std::abs(beyond[i].eigenvalue_per_s - reference[i].eigenvalue_per_s), 0.0,
                1e-12 * std::abs(reference[i].eigenvalue_per_s));
  }
}

SimulationSummary settled_case_cycle() {
  const Case c = freeplay_case();
  SimulationOptions o = c.simulation;
  o.record_history = false;
  o.settle_tolerance = 1e-9;
  o.spectrum_periods = 2;
  o.harmonic_samples = 512;
  o.cvode.tolerances.relative = 1e-10;
  o.cvode.tolerances.absolute = 1e-12;
  return simulate(c.model, *c.speed_m_s, c.disturbance, o);
}

TEST(Freeplay, HarmonicBalanceMatchesTheTimeDomainOnTheShippedCase) {
  const Case c = freeplay_case();
  const SimulationSummary td = settled_case_cycle();
  ASSERT_EQ(td.outcome, Outcome::kLimitCycle) << td.BriefReport();
  HbnOptions o;
  o.harmonics = 15;
  const HarmonicBalanceN hbn(c.model, *c.speed_m_s, o);
  const HbnResult r = hbn.solve(hbn.guess_from_samples(td.cycle.samples, td.cycle.reduced_frequency));
  ASSERT_TRUE(r.converged()) << r.FullReport();
  // The tolerances are the HB-N truncation at N = 15 measured on the oscillator above (the
  // frequency to 9e-6 at N = 10 and 7e-7 at N = 20), times 3 to 10 for the aerodynamics'
  // coupling; the time domain's cycle is settled to 1e-9 and integrated to 1e-10.
  EXPECT_NEAR(r.frequency_hz, td.cycle.frequency_hz, 3e-5 * td.cycle.frequency_hz);
  const std::vector<double> alpha = hbn.alpha_samples(r.solution);
  double lo = 1e300, hi = -1e300;
  for (double a : alpha) lo = std::min(lo, a), hi = std::max(hi, a);
  EXPECT_NEAR(0.5 * (hi - lo), td.cycle.alpha_deg.half_range * kPi / 180.0, 1e-4 * 0.5 * (hi - lo));
}

TEST(Freeplay, FloquetOnTheShippedCycleKrylovAgreesWithTheFullMonodromy) {
  const Case c = freeplay_case();
  const SimulationSummary td = settled_case_cycle();
  ASSERT_EQ(td.outcome, Outcome::kLimitCycle) << td.BriefReport();
  const SettledSamples& samples = td.cycle.samples;
  AeroelasticSystem system(c.model, *c.speed_m_s);
  FloquetOptions full;
  full.start_tau = samples.tau0;
  full.method = FloquetMethod::kFullMonodromy;
  const FloquetResult f = floquet_multipliers(system, samples.state_at_tau0, samples.period_tau, full);
  ASSERT_TRUE(f.usable()) << f.message;
  // Four corner crossings per cycle (through the gap and back), each with the identity saltation.
  EXPECT_EQ(f.kink_crossings, 4);
  // The trivial multiplier: 1 to the cycle's closure (settled to 1e-9) and the integration's
  // tolerance (1e-10) amplified by the monodromy's largest modulus: 1e-6 is generous.
  EXPECT_LT(std::abs(f.trivial - 1.0), 1e-6) << f.message;
  EXPECT_TRUE(f.stable) << f.message;  // the time domain settled on it
  FloquetOptions krylov = full;
  krylov.method = FloquetMethod::kKrylov;
  const FloquetResult k = floquet_multipliers(system, samples.state_at_tau0, samples.period_tau, krylov);
  ASSERT_TRUE(k.usable()) << k.message;
  EXPECT_EQ(k.stable, f.stable);
  EXPECT_NEAR(k.largest_nontrivial_modulus, f.largest_nontrivial_modulus, 1e-6) << k.message << "\n" << f.message;
}

TEST(Freeplay, ANegativeGapAndFreeplayWithThePitchPolynomialAreRefusedNamingTheKeys) {
  ModelDefinition d = freeplay_oscillator(0.02);
  std::string why, key;
  ASSERT_TRUE(d.Validate(&why, &key)) << why;
  d.structure.section.pitch_freeplay_gap_rad = -0.01;
  EXPECT_FALSE(d.Validate(&why, &key));
  EXPECT_EQ(key, "structure.typical_section.pitch_freeplay_gap_deg") << why;
  EXPECT_NE(why.find("must be >= 0"), std::string::npos) << why;
  d = freeplay_oscillator(0.02);
  d.structure.section.pitch_freeplay_offset_rad = NAN;
  EXPECT_FALSE(d.Validate(&why, &key));
  EXPECT_EQ(key, "structure.typical_section.pitch_freeplay_offset_deg") << why;
  d = freeplay_oscillator(0.02);
  d.structure.section.pitch_c3_per_rad2 = 10.0;
  EXPECT_FALSE(d.Validate(&why, &key));
  EXPECT_NE(why.find("pitch_c2_per_rad"), std::string::npos) << why;
  EXPECT_NE(why.find("exclusive"), std::string::npos) << why;
  // Through the case reader, in the file's degrees, and in the SI form with its own key names.
  try {
    (void)load_case(std::string(STALLFLUTTER_SOURCE_DIR) + "/cases/freeplay-section.toml",
                    {"structure.typical_section.pitch_freeplay_gap_deg=-0.5"});
    ADD_FAILURE() << "loaded a negative gap";
  } catch (const CaseError& e) {
    EXPECT_NE(std::string(e.what()).find("structure.typical_section.pitch_freeplay_gap_deg = -0.5"), std::string::npos)
        << e.what();
  }
  try {
    (void)load_case(std::string(STALLFLUTTER_SOURCE_DIR) + "/cases/bristol-rig-model-1.toml",
                    {"structure.typical_section.pitch_freeplay_gap_deg=1"});
    ADD_FAILURE() << "loaded freeplay with the rig's polynomial pitch spring";
  } catch (const CaseError& e) {
    EXPECT_NE(std::string(e.what()).find("pitch_stiffness2_n_m_rad2"), std::string::npos) << e.what();
  }
  // The SI form carries the gap through to the section.
  const Case si = load_case(std::string(STALLFLUTTER_SOURCE_DIR) + "/cases/bristol-rig-model-1.toml",
                            {"structure.typical_section.pitch_freeplay_gap_deg=1",
                             "structure.typical_section.pitch_stiffness2_n_m_rad2=0",
                             "structure.typical_section.pitch_stiffness3_n_m_rad3=0"});
  EXPECT_NEAR(si.model.typical_section().pitch_freeplay_gap_rad, kPi / 180.0, 1e-16);
}

}  // namespace
}  // namespace stallflutter
