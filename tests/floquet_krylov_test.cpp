// The dominant Floquet multipliers by Arnoldi on the monodromy operator (floquet_krylov.hpp):
// against closed forms (a chain of damped linear oscillators, the relay oscillator whose
// multiplier comes from its saltations, a cycle whose stability changes at a known parameter),
// against the full monodromy matrix (a forced piecewise-linear chain; the report's wing, on the
// settled cycles and on the shooting orbits across the torus bifurcation near 16.2 m/s), and
// the solver convention (refusals, no convergence is a termination).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include "case_file.hpp"
#include "simulation/time_simulation.hpp"
#include "stability/floquet.hpp"
#include "stability/floquet_krylov.hpp"
#include "studies/speed_sweep.hpp"
#include "settled_cycle.hpp"
#include "test_cases.hpp"
#include "test_systems.hpp"

namespace stallflutter {
namespace {

// The largest-modulus eigenvalue of the full monodromy other than the one nearest 1.
std::complex<double> leading_nontrivial(const FloquetResult& f) {
  std::complex<double> largest = 0.0;
  for (const std::complex<double>& mu : f.multipliers) {
    if (mu != f.trivial && std::abs(mu) > std::abs(largest)) largest = mu;
  }
  return largest;
}

TEST(DominantMultipliers, DampedLinearChainGivesExpOfItsLeastDampedEigenvaluesTimesThePeriod) {
  // OscillatorChain without forcing or preload is linear, y' = A y: the monodromy over T is
  // exp(A T), whose dominant eigenvalues are exp(lambda T) of the least damped mode, the first:
  // lambda = -zeta w +- i w sqrt(1 - zeta^2), w = 2 sqrt(k) sin(pi / (2 (m + 1))) and
  // 2 zeta w = a + b w^2 (Rayleigh damping grows with the frequency). Not autonomous (the
  // origin is an equilibrium): nothing is deflated.
  const int m = 6;
  const double k = 1.0, a = 0.0, b = 0.5, period = 10.0;
  testing::OscillatorChain chain(m, k, a, b, 0.0, 1.0, 0.0);
  const std::vector<double> y0(2 * m, 0.0);
  DominantMultipliersOptions options;
  options.autonomous = false;
  options.one_pass_up_to = 0;  // Arnoldi, not the whole space at once
  const DominantMultipliers d = dominant_multipliers(chain, y0, 0.0, period, options);
  SCOPED_TRACE(d.BriefReport());
  ASSERT_TRUE(d.converged()) << d.message;
  ASSERT_GE(d.wanted, 2);
  const double w = 2.0 * std::sqrt(k) * std::sin(std::numbers::pi / (2.0 * (m + 1)));
  const double two_zeta_w = a + b * w * w;
  const std::complex<double> lambda(-0.5 * two_zeta_w, std::sqrt(w * w - 0.25 * two_zeta_w * two_zeta_w));
  const std::complex<double> exact = std::exp(lambda * period);
  // A conjugate pair (either order: the moduli are equal up to rounding). 1e-8: the integration
  // is at 1e-9 relative, the residual tolerance 1e-9, and the pair is well separated (0.61; the
  // next mode's have modulus 0.15) and well conditioned (A is normal up to the damping).
  const std::complex<double> first = d.multipliers[0], second = d.multipliers[1];
  EXPECT_LT(std::min(std::abs(first - exact), std::abs(first - std::conj(exact))), 1e-8) << first << " vs " << exact;
  EXPECT_LT(std::abs(second - std::conj(first)), 1e-8) << second;
  EXPECT_LE(d.residuals[0], options.residual_tolerance);
  EXPECT_TRUE(std::isnan(d.trivial.real()));  // nothing deflated, no trivial check
  // Fewer products than the dimension 12: the dominant pair is well separated.
  EXPECT_LT(d.products, 2 * m);
}

TEST(DominantMultipliers, RelayOscillatorMultiplierComesFromTheSaltations) {
  // The multipliers are 1 and E^2 (test_systems.hpp); E^2 exists only through the saltation at
  // the two switchings. Deflating the phase direction leaves a one-dimensional space: one
  // product gives E^2, and the trivial check is the second direction of the same integration.
  const double zeta = 0.08, force = 0.3;
  const testing::RelayCycle cycle = testing::relay_cycle(zeta, force);
  testing::RelayOscillator system(zeta, force);
  DominantMultipliersOptions options;
  options.count = 1;
  for (const SensitivityBackend backend : {SensitivityBackend::kAuto, SensitivityBackend::kCvode,
                                           SensitivityBackend::kDopri5}) {
    options.backend = backend;
    system.rising_ = false;
    const DominantMultipliers d = dominant_multipliers(system, cycle.y0, 0.0, cycle.period, options,
                                                       [&system] { system.rising_ = false; });
    SCOPED_TRACE(to_string(backend));
    ASSERT_TRUE(d.converged()) << d.message;
    ASSERT_EQ(d.multipliers.size(), 1u);
    EXPECT_NEAR(d.multipliers[0].real(), cycle.multiplier, 1e-8);
    EXPECT_EQ(d.multipliers[0].imag(), 0.0);
    EXPECT_LT(std::abs(d.trivial - 1.0), 1e-8) << d.trivial;
    EXPECT_EQ(d.crossings, 2);
    EXPECT_EQ(d.integrations, 1);
    EXPECT_EQ(d.products, 2);
  }
}

TEST(DominantMultipliers, RadialCycleChangesStabilityWhereItsRadialMultiplierCrossesOne) {
  // r' = s r (1 - r^2): the radial multiplier exp(-2 s T) is < 1 for s > 0 and > 1 for s < 0,
  // also within 1e-3 of the unit circle (s = +-1e-4: |mu| - 1 = -+6.3e-4).
  for (const double s : {0.3, 1e-4, -1e-4, -0.3}) {
    const double w = 2.0, kappa = 0.8;
    testing::RadialCycle system(s, w, kappa);
    const double period = system.period();
    const std::vector<double> y0 = {std::cos(0.4), std::sin(0.4), 0.0};
    const DominantMultipliers d = dominant_multipliers(system, y0, 0.0, period);
    SCOPED_TRACE(d.BriefReport());
    ASSERT_TRUE(d.converged()) << d.message;
    ASSERT_EQ(d.multipliers.size(), 2u);  // 3 states, the phase deflated
    const double radial = std::exp(-2.0 * s * period), axial = std::exp(-kappa * period);
    std::vector<double> expected = {radial, axial};
    std::sort(expected.begin(), expected.end(), std::greater<>());
    EXPECT_NEAR(d.multipliers[0].real(), expected[0], 1e-8) << "s = " << s;
    EXPECT_NEAR(d.multipliers[1].real(), expected[1], 1e-8) << "s = " << s;
    EXPECT_LT(std::abs(d.trivial - 1.0), 1e-8);
    EXPECT_EQ(std::max(radial, axial) < 1.0, s > 0.0);
  }
}

TEST(DominantMultipliers, ForcedPiecewiseLinearChainAgreesWithTheFullMonodromy) {
  // 20 states, a relay preload at the first mass (a jump of the field at x_1 = 0, so saltations
  // at every crossing), from a state after a few forcing periods. The full monodromy (CVODE,
  // 420 equations) is the reference: the dominant pair agrees to 1e-8 (both integrations at
  // 1e-10 relative; the difference is what the two integrators' errors leave).
  testing::OscillatorChain chain(10, 1.0, 0.0, 0.5, 1.0, 0.3, 0.1);
  const double period = chain.period();
  std::vector<double> y0(20, 0.0);
  y0[0] = 1.0;
  const Monodromy settle = monodromy(chain, y0, 0.0, 5.0 * period);  // y only matters: onto the response
  ASSERT_TRUE(settle.usable()) << settle.message;
  y0 = settle.final_state;
  const bool region = chain.positive;
  const Monodromy full = monodromy(chain, y0, 0.0, period);
  ASSERT_TRUE(full.usable()) << full.message;
  ASSERT_GE(full.crossings, 2);
  const FloquetResult reference = classify_multipliers(full.matrix, 1e-6);
  ASSERT_TRUE(reference.usable());
  DominantMultipliersOptions options;
  options.autonomous = false;
  options.one_pass_up_to = 0;  // Arnoldi
  const DominantMultipliers d =
      dominant_multipliers(chain, y0, 0.0, period, options, [&chain, region] { chain.positive = region; });
  SCOPED_TRACE(d.BriefReport());
  ASSERT_TRUE(d.converged()) << d.message;
  EXPECT_EQ(d.crossings, full.crossings);
  EXPECT_NEAR(std::abs(d.multipliers[0]), std::abs(reference.multipliers[0]), 1e-8);
  EXPECT_LT(std::min(std::abs(d.multipliers[0] - reference.multipliers[0]),
                     std::abs(d.multipliers[0] - std::conj(reference.multipliers[0]))),
            1e-8);
  EXPECT_LT(d.products, 20);
  EXPECT_LT(d.rhs_evaluations, full.system_rhs_evaluations);
}

// --- The report's wing -----------------------------------------------------------------------

using testing::settle_tightly;

TEST(Floquet, KrylovAgreesWithTheFullMonodromyOnTheSettledCyclesAndAcrossTheTorusBifurcation) {
  // The criterion: the largest nontrivial multiplier to 1e-8 in modulus, and the same
  // verdict at every speed, also those within 1e-3 of the unit circle (16.1 to 16.3 m/s, reached
  // by shooting from the settled cycle at 16 m/s: the time domain diverges there).
  const ModelDefinition d = testing::stall_flutter_wing(8.0);
  FloquetOptions full;
  full.method = FloquetMethod::kFullMonodromy;
  std::vector<double> y;
  double period = 0.0;
  for (const double speed : {11.0, 12.0, 14.0, 16.0}) {
    const SimulationSummary s = settle_tightly(d, speed);
    ASSERT_EQ(s.outcome, Outcome::kLimitCycle) << s.FullReport();
    const FloquetResult krylov = floquet_multipliers(d, speed, s.cycle);
    const FloquetResult reference = floquet_multipliers(d, speed, s.cycle, full);
    SCOPED_TRACE(krylov.BriefReport());
    ASSERT_TRUE(krylov.usable()) << krylov.message;
    ASSERT_TRUE(reference.usable()) << reference.message;
    EXPECT_EQ(krylov.method, FloquetMethod::kKrylov);
    EXPECT_EQ(krylov.monodromy.size(), 0);
    EXPECT_NEAR(krylov.largest_nontrivial_modulus, reference.largest_nontrivial_modulus, 1e-8) << "U = " << speed;
    EXPECT_EQ(krylov.stable, reference.stable) << "U = " << speed;
    EXPECT_LT(std::abs(krylov.trivial - 1.0), 1e-6) << "U = " << speed;
    EXPECT_EQ(krylov.kink_crossings, reference.kink_crossings);
    y = s.cycle.samples.state_at_tau0;
    period = s.cycle.samples.period_tau;
  }
  FloquetOptions krylov_options;
  for (const double speed : {16.1, 16.2, 16.3}) {
    AeroelasticSystem system(d, speed);
    const PeriodicOrbit orbit = find_periodic_orbit(system, y, period);
    ASSERT_TRUE(orbit.converged()) << "U = " << speed << ": " << orbit.message;
    y = orbit.state;
    period = orbit.period_tau;
    const FloquetResult krylov = floquet_multipliers(system, orbit.state, orbit.period_tau, krylov_options);
    SCOPED_TRACE(krylov.BriefReport());
    ASSERT_TRUE(krylov.usable()) << krylov.message;
    const double reference = orbit.floquet.largest_nontrivial_modulus;
    EXPECT_LT(std::abs(reference - 1.0), 0.05) << "U = " << speed;  // close to the circle
    EXPECT_NEAR(krylov.largest_nontrivial_modulus, reference, 1e-8) << "U = " << speed;
    EXPECT_EQ(krylov.stable, orbit.floquet.stable) << "U = " << speed;
    const std::complex<double> mu = leading_nontrivial(krylov), reference_mu = leading_nontrivial(orbit.floquet);
    // The pair itself to 1e-7 (its angle is not part of the verdict; the modulus is, above).
    EXPECT_LT(std::min(std::abs(mu - reference_mu), std::abs(mu - std::conj(reference_mu))), 1e-7) << "U = " << speed;
  }
}

TEST(Floquet, TheReferenceLagsArePassiveAndTheirMultipliersAreTheFullMonodromysExpOfMinusPT) {
  // zr[k]' = -p_k zr[k] + c_k w feeds only the outputs: the Jacobian's zr columns are zero but for
  // -p_k on the diagonal, the switching function alpha_ref does not see them, and the monodromy is
  // block-triangular in them with the multiplier exp(-p_k T). The Krylov path leaves them out of
  // its directions and adds exp(-p_k T): every multiplier, theirs included, must be the full
  // monodromy's (1e-8, as the branch's criterion).
  const ModelDefinition d = testing::stall_flutter_wing(8.0);
  const double speed = 12.0;
  const SimulationSummary s = settle_tightly(d, speed);
  ASSERT_EQ(s.outcome, Outcome::kLimitCycle) << s.FullReport();
  AeroelasticSystem system(d, speed);
  const std::vector<PiecewiseOdeSystem::PassiveState> passive = system.passive_states();
  ASSERT_EQ(passive.size(), system.lag_poles());
  const std::vector<double>& y = s.cycle.samples.state_at_tau0;
  const std::size_t n = system.state_size();
  system.set_regions_from_state(0.0, y);
  std::vector<double> jacobian(n * n);
  system.jacobian(0.0, y, jacobian);
  std::vector<double> moved = y;
  for (const PiecewiseOdeSystem::PassiveState& p : passive) {
    EXPECT_LT(p.rate, 0.0);
    for (std::size_t r = 0; r < n; ++r) EXPECT_EQ(jacobian[p.index * n + r], r == p.index ? p.rate : 0.0) << r;
    moved[p.index] += 1.0;
  }
  EXPECT_EQ(system.alpha_reference(0.0, moved), system.alpha_reference(0.0, y));

  FloquetOptions every;
  every.krylov.count = static_cast<int>(n) - 1;
  FloquetOptions full;
  full.method = FloquetMethod::kFullMonodromy;
  const FloquetResult krylov = floquet_multipliers(d, speed, s.cycle, every);
  const FloquetResult reference = floquet_multipliers(d, speed, s.cycle, full);
  ASSERT_TRUE(krylov.usable()) << krylov.message;
  ASSERT_TRUE(reference.usable()) << reference.message;
  ASSERT_EQ(krylov.multipliers.size(), n);
  auto nearest = [](const std::vector<std::complex<double>>& list, std::complex<double> mu) {
    double distance = INFINITY;
    for (const std::complex<double>& other : list) distance = std::min(distance, std::abs(other - mu));
    return distance;
  };
  for (const PiecewiseOdeSystem::PassiveState& p : passive) {
    const std::complex<double> expected = std::exp(p.rate * s.cycle.samples.period_tau);
    EXPECT_EQ(nearest(krylov.multipliers, expected), 0.0);
    EXPECT_LT(nearest(reference.multipliers, expected), 1e-8);
  }
  for (const std::complex<double>& mu : reference.multipliers) EXPECT_LT(nearest(krylov.multipliers, mu), 1e-8) << mu;
}

TEST(Floquet, KrylovAgreesWithTheFullMonodromyOnEverySettledCycleOfTheHundredSpeedSweep) {
  // The criterion on bench/sweep_bench.cpp's sweep (8 to 17 m/s, fehlberg78 at the case's
  // tolerances): the 72 settled cycles, the largest nontrivial |mu| to 1e-8 (measured: 5.6e-9
  // at most, both methods integrating at 1e-9 to 1e-10) and the same verdict.
  const Case c = load_case(std::string(STALLFLUTTER_SOURCE_DIR) + "/cases/stall-flutter-lco.toml", {});
  SimulationOptions options = c.simulation;
  options.integrator = IntegratorKind::kFehlberg78;
  options.record_history = false;
  std::vector<double> speeds;
  for (int i = 0; i < 100; ++i) speeds.push_back(8.0 + 9.0 * i / 99);
  SweepOptions sweep;
  sweep.threads = 2;
  sweep.max_step_s = c.max_step_s;
  ASSERT_TRUE(sweep.stability);  // the default now
  const std::vector<SweepPoint> points = sweep_time_domain(c.model, speeds, c.disturbance, options, sweep).points;
  FloquetOptions full;
  full.method = FloquetMethod::kFullMonodromy;
  int cycles = 0;
  for (const SweepPoint& p : points) {
    if (p.summary.outcome != Outcome::kLimitCycle) continue;
    ASSERT_TRUE(p.stability.has_value());
    ASSERT_TRUE(p.stability->usable()) << p.speed_m_s << ": " << p.stability->message;
    const FloquetResult reference = floquet_multipliers(c.model, p.speed_m_s, p.summary.cycle, full);
    ASSERT_TRUE(reference.usable()) << reference.message;
    EXPECT_NEAR(p.stability->largest_nontrivial_modulus, reference.largest_nontrivial_modulus, 1e-8)
        << "U = " << p.speed_m_s;
    EXPECT_EQ(p.stability->stable, reference.stable) << "U = " << p.speed_m_s;
    ++cycles;
  }
  EXPECT_EQ(cycles, 72);
}

// --- The solver convention --------------------------------------------------------------------

TEST(DominantMultipliersOptions, RefuseEachInvalidFieldByName) {
  std::string why;
  EXPECT_TRUE(DominantMultipliersOptions{}.IsValid(&why));
  auto refused = [&](DominantMultipliersOptions o, const char* text) {
    EXPECT_FALSE(o.IsValid(&why)) << text;
    EXPECT_THAT(why, ::testing::HasSubstr(text));
  };
  DominantMultipliersOptions o;
  o.count = 0;
  refused(o, "DominantMultipliersOptions::count = 0");
  o = {};
  o.max_dimension = 1;
  refused(o, "DominantMultipliersOptions::max_dimension = 1 must be at least count = 2");
  o = {};
  o.residual_tolerance = 0.0;
  refused(o, "DominantMultipliersOptions::residual_tolerance = 0");
  o = {};
  o.tolerances.relative = 2.0;
  refused(o, "DominantMultipliersOptions::tolerances.relative = 2");
  o = {};
  o.jacobian_step = 1.0;
  refused(o, "DominantMultipliersOptions::jacobian_step = 1");
  o = {};
  o.max_internal_steps = 0;
  refused(o, "DominantMultipliersOptions::max_internal_steps = 0");
  o = {};
  o.max_crossings = -1;
  refused(o, "DominantMultipliersOptions::max_crossings = -1");
  FloquetOptions f;
  f.krylov.count = 0;
  EXPECT_FALSE(f.IsValid(&why));
  EXPECT_THAT(why, ::testing::HasSubstr("DominantMultipliersOptions::count = 0"));
  f.method = FloquetMethod::kFullMonodromy;  // the Krylov options do not matter then
  EXPECT_TRUE(f.IsValid(&why));
}

TEST(DominantMultipliers, RefusalsAndNoConvergenceAreTerminationsWithAReason) {
  testing::RadialCycle cycle(0.3, 2.0, 0.8);
  const std::vector<double> on_cycle = {1.0, 0.0, 0.0};
  DominantMultipliersOptions bad;
  bad.count = 0;
  const DominantMultipliers refused = dominant_multipliers(cycle, on_cycle, 0.0, 1.0, bad);
  EXPECT_EQ(refused.termination, DominantMultipliersTermination::kInvalidOptions);
  EXPECT_THAT(refused.BriefReport(), ::testing::HasSubstr("invalid_options"));
  EXPECT_EQ(refused.integrations, 0);
  EXPECT_EQ(dominant_multipliers(cycle, std::vector<double>{1.0}, 0.0, 1.0).termination,
            DominantMultipliersTermination::kInvalidInput);
  EXPECT_EQ(dominant_multipliers(cycle, on_cycle, 0.0, 0.0).termination, DominantMultipliersTermination::kInvalidInput);
  // An equilibrium has no phase direction to deflate.
  const DominantMultipliers equilibrium = dominant_multipliers(cycle, std::vector<double>{0.0, 0.0, 0.0}, 0.0, 1.0);
  EXPECT_EQ(equilibrium.termination, DominantMultipliersTermination::kInvalidInput);
  EXPECT_THAT(equilibrium.message, ::testing::HasSubstr("autonomous = false"));
  // A residual tolerance below what the integration can deliver, in a space too small to
  // become invariant: not converged, with the residual in the message, and no verdict.
  testing::OscillatorChain chain(10, 1.0, 0.02, 0.05, 0.0, 1.0, 0.0);
  DominantMultipliersOptions strict;
  strict.autonomous = false;
  strict.max_dimension = 3;
  strict.one_pass_up_to = 0;
  strict.residual_tolerance = 1e-300;
  const DominantMultipliers d = dominant_multipliers(chain, std::vector<double>(20, 0.0), 0.0, 3.0, strict);
  EXPECT_EQ(d.termination, DominantMultipliersTermination::kNotConverged);
  EXPECT_FALSE(d.usable());
  EXPECT_EQ(d.dimension, 3);
  EXPECT_THAT(d.message, ::testing::HasSubstr("no verdict"));
}

}  // namespace
}  // namespace stallflutter
