// Floquet stability and shooting on strip-theory cycles (issues 11 and 16), against independent
// results: the reference-station model's multipliers where every station shares one angle of
// attack, the full monodromy against the dominant multipliers by Krylov, the time domain's
// period against shooting's, and a decaying run (no cycle, no claim).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include "case_file.hpp"
#include "cli_runner.hpp"
#include "model/aeroelastic_system.hpp"
#include "model/strip_aeroelastic_system.hpp"
#include "model/strip_structure.hpp"
#include "model/structural_model.hpp"
#include "numerics/angles.hpp"
#include "simulation/time_simulation.hpp"
#include "stability/floquet.hpp"
#include "test_cases.hpp"
#include "studies/strip_simulation.hpp"

namespace stallflutter {
namespace {

TEST(StripFloquet, OneStationSectionHasTheReferenceStationModelsMonodromyEigenvaluesThroughStall) {
  // The typical section at one strip station is the reference-station model (the reduction of
  // strip_aeroelastic_system_test): the same flow, so the same eigenvalues of the flow map over
  // any stretch of trajectory, here 100 tau from a pitch-rate kick that stalls and reattaches
  // (kinks, saltations). The two-mode system carries P more lag states (its generalised and its
  // reference lags are proportional for one station): its extra eigenvalues are exp(-p_k T),
  // below 1e-6 here, so the leading ones must be the strip system's. Tolerance 1e-7: both
  // monodromies at rtol 1e-10 over ~100 tau with central-difference Jacobians (step 1e-7).
  const ModelDefinition d = testing::stalling_section();
  const double speed = 18.0;
  AeroelasticSystem reference(d, speed);
  StripAeroelasticSystem strip(uniform_strip_structure(build_structural_model(d), d.semi_chord_m(), 1), d.aero,
                               d.root_angle_rad, speed);
  std::vector<double> y_ref = reference.steady_state(Eigen::Vector2d::Zero());
  std::vector<double> y_strip = strip.steady_state(Eigen::VectorXd::Zero(2));
  y_ref[reference.index_rate(1)] += 0.05;
  y_strip[strip.index_rate(1)] += 0.05;
  FloquetOptions full;
  full.method = FloquetMethod::kFullMonodromy;
  const FloquetResult a = floquet_multipliers(reference, y_ref, 100.0, full);
  const FloquetResult b = floquet_multipliers(strip, y_strip, 100.0, full);
  ASSERT_TRUE(a.usable()) << a.BriefReport();
  ASSERT_TRUE(b.usable()) << b.BriefReport();
  EXPECT_GE(b.kink_crossings, 2);  // it stalled and reattached
  EXPECT_EQ(a.kink_crossings, b.kink_crossings);
  ASSERT_EQ(a.multipliers.size(), b.multipliers.size() + 2 * reference.lag_poles());
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(std::abs(b.multipliers[i]), std::abs(a.multipliers[i]), 1e-7) << "multiplier " << i;
    EXPECT_NEAR(std::abs(b.multipliers[i] - a.multipliers[i]), 0.0, 1e-7) << "multiplier " << i;
  }
}

// The 2 + 2-mode, 16-station cycle of cases/stall-flutter-strip.toml at 12 m/s, settled tightly
// (settle tolerance 1e-8), without its stability.
StripRun settled_strip_cycle(const Case& c) {
  SimulationOptions options = c.simulation;
  options.record_history = false;
  options.settle_tolerance = 1e-8;
  options.duration_s = 150.0;
  StripRunOptions run;
  run.stability = false;
  return simulate_strip(c.model, *c.strip, 12.0, c.disturbance, options, run);
}

TEST(StripFloquet, DominantMultipliersOfTheSixteenStationCycleAgreeWithTheFullMonodromy) {
  const Case c = load_case(testing::shipped_case("stall-flutter-strip.toml"));
  const StripRun run = settled_strip_cycle(c);
  ASSERT_EQ(run.summary.outcome, Outcome::kLimitCycle) << run.summary.BriefReport();
  ASSERT_FALSE(run.stability.has_value());
  const SettledSamples& s = run.summary.cycle.samples;
  StripAeroelasticSystem system(*c.strip, c.model.aero, c.model.root_angle_rad, 12.0);
  FloquetOptions full;
  full.method = FloquetMethod::kFullMonodromy;
  full.start_tau = s.tau0;
  const FloquetResult reference = floquet_multipliers(system, s.state_at_tau0, s.period_tau, full);
  ASSERT_TRUE(reference.usable()) << reference.BriefReport();
  EXPECT_EQ(reference.multipliers.size(), system.state_size());
  // The trivial multiplier is 1 to the accuracy of the computation (the cycle's closure and the
  // tolerances): a check that the node events were all taken as switching surfaces.
  EXPECT_LT(std::abs(reference.trivial - 1.0), 1e-6);
  EXPECT_GT(reference.kink_crossings, 0);
  // The strip run's default: the dominant one by Krylov (StripRunOptions::floquet).
  FloquetOptions krylov = StripRunOptions{}.floquet;
  krylov.start_tau = s.tau0;
  const FloquetResult dominant = floquet_multipliers(system, s.state_at_tau0, s.period_tau, krylov);
  ASSERT_TRUE(dominant.usable()) << dominant.BriefReport();
  // Krylov at 1e-9 with Ritz residuals <= 1e-6 (strip_floquet_defaults: the directional
  // differences leave a residual floor of about 2e-7 on this cycle while the Ritz value has
  // settled), the full monodromy at 1e-10: measured 1.9e-8 apart, bound 1e-7.
  EXPECT_NEAR(dominant.largest_nontrivial_modulus, reference.largest_nontrivial_modulus, 1e-7);
  EXPECT_LE(dominant.products, 12) << "the residual floor is not chased";
  EXPECT_EQ(dominant.stable, reference.stable);
  EXPECT_TRUE(reference.stable);
  // The largest is a real multiplier inside the unit circle (a stable cycle, well away from 1).
  EXPECT_LT(reference.largest_nontrivial_modulus, 0.9);
  EXPECT_EQ(dominant.kink_crossings, reference.kink_crossings);
}

TEST(StripFloquet, ShootingClosesTheSettledCycleWithTheTimeDomainsPeriod) {
  const Case c = load_case(testing::shipped_case("stall-flutter-strip.toml"));
  const StripRun run = settled_strip_cycle(c);
  ASSERT_EQ(run.summary.outcome, Outcome::kLimitCycle) << run.summary.BriefReport();
  const SettledSamples& s = run.summary.cycle.samples;
  StripAeroelasticSystem system(*c.strip, c.model.aero, c.model.root_angle_rad, 12.0);
  PeriodicOrbitOptions options;
  options.floquet.start_tau = s.tau0;
  const PeriodicOrbit orbit = find_periodic_orbit(system, s.state_at_tau0, s.period_tau, options);
  ASSERT_TRUE(orbit.converged()) << orbit.BriefReport();
  EXPECT_LE(orbit.closure_error, options.tolerance);
  // The time domain settled to 1e-8 cycle to cycle in amplitude and period: its period is the
  // exact one's to about that (relative).
  EXPECT_NEAR(orbit.period_tau, s.period_tau, 1e-7 * s.period_tau);
  EXPECT_NEAR(orbit.period_tau * system.seconds_per_tau(), run.summary.cycle.period_s, 1e-7 * run.summary.cycle.period_s);
  EXPECT_LT(std::abs(orbit.state[system.index_rate(0)]), 1e-9);  // the phase condition: a maximum of q1
  EXPECT_TRUE(orbit.floquet.stable);
  // A section mode the structure does not have is refused by name, before any integration.
  PeriodicOrbitOptions bad = options;
  bad.section_mode = 4;
  const PeriodicOrbit refused = find_periodic_orbit(system, s.state_at_tau0, s.period_tau, bad);
  EXPECT_EQ(refused.termination, PeriodicOrbitTermination::kInvalidOptions);
  EXPECT_NE(refused.message.find("PeriodicOrbitOptions::section_mode = 4"), std::string::npos) << refused.message;
}

TEST(StripFloquet, ADecayingRunBelowTheFlutterSpeedClaimsNoStability) {
  const Case c = load_case(testing::shipped_case("stall-flutter-strip.toml"));
  const StripRun run = simulate_strip(c.model, *c.strip, 5.0, c.disturbance, c.simulation);
  ASSERT_TRUE(run.started()) << run.message;
  EXPECT_EQ(run.summary.outcome, Outcome::kDecayed) << run.summary.BriefReport();
  EXPECT_FALSE(run.stability.has_value());
  // At 12 m/s the same call settles and says the cycle is stable (the default: stability on).
  const StripRun lco = simulate_strip(c.model, *c.strip, 12.0, c.disturbance, c.simulation);
  ASSERT_EQ(lco.summary.outcome, Outcome::kLimitCycle) << lco.summary.BriefReport();
  ASSERT_TRUE(lco.stability.has_value());
  EXPECT_TRUE(lco.stability->usable()) << lco.stability->BriefReport();
  EXPECT_TRUE(lco.stability->stable);
}

TEST(StripFloquet, TheStripRunRefusesAnImpulseAsAValueNamingTheKeys) {
  const Case c = load_case(testing::shipped_case("stall-flutter-strip.toml"));
  Disturbance impulse = c.disturbance;
  impulse.impulse_q_rate_per_s << 0.0, 1.0;
  const StripRun run = simulate_strip(c.model, *c.strip, 12.0, impulse, c.simulation);
  EXPECT_EQ(run.status, StripRunStatus::kImpulseDisturbance);
  EXPECT_NE(run.message.find("disturbance.impulse_q1_rate_per_s"), std::string::npos) << run.message;
  EXPECT_TRUE(run.summary.history.empty());
}

}  // namespace
}  // namespace stallflutter
