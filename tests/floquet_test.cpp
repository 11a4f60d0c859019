// Floquet multipliers: the monodromy code path on systems with closed-form answers (a damped
// oscillator, one-dimensional crossings of fixed and moving surfaces, a relay oscillator whose
// saltation matrices carry the whole stability), then the settled stall-flutter cycles of the
// report's wing, checked against the cycle-to-cycle convergence the time domain shows.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

#include "stability/floquet.hpp"
#include "integrators/cvode_integrator.hpp"
#include "simulation/time_simulation.hpp"
#include "settled_cycle.hpp"
#include "test_cases.hpp"
#include "test_systems.hpp"

namespace stallflutter {
namespace {

constexpr double kPi = std::numbers::pi;

// x'' + 2 zeta w x' + w^2 x = 0, no switching.
class DampedOscillator final : public PiecewiseOdeSystem {
 public:
  DampedOscillator(double w, double zeta) : w_(w), zeta_(zeta) {}
  [[nodiscard]] std::size_t state_size() const override { return 2; }
  bool rhs(double, std::span<const double> y, std::span<double> ydot) override {
    ydot[0] = y[1];
    ydot[1] = -2.0 * zeta_ * w_ * y[1] - w_ * w_ * y[0];
    return true;
  }
  [[nodiscard]] Eigen::Matrix2d matrix() const {
    Eigen::Matrix2d a;
    a << 0.0, 1.0, -w_ * w_, -2.0 * zeta_ * w_;
    return a;
  }

 private:
  double w_, zeta_;
};

TEST(Monodromy, DampedOscillatorOverOnePeriod) {
  const double w = 1.3, zeta = 0.05, period = 2.0 * kPi / w;
  DampedOscillator system(w, zeta);
  const std::vector<double> y0 = {0.4, -0.1};
  const Monodromy m = monodromy(system, y0, 0.7, period);
  ASSERT_TRUE(m.usable()) << m.message;
  EXPECT_EQ(m.crossings, 0);
  const Eigen::Matrix2d exact = (system.matrix() * period).exp();
  EXPECT_LT((m.matrix - exact).cwiseAbs().maxCoeff(), 1e-8) << m.matrix << "\n" << exact;
  const FloquetResult f = classify_multipliers(m.matrix, 1e-6);
  ASSERT_TRUE(f.usable());
  ASSERT_EQ(f.multipliers.size(), 2u);
  const std::complex<double> lambda(-zeta * w, w * std::sqrt(1.0 - zeta * zeta));
  // A conjugate pair, sorted by decreasing imaginary part: over T = 2 pi / w the phase
  // w_d T falls just short of 2 pi, so exp(conj(lambda) T) has the positive imaginary part.
  EXPECT_LT(std::abs(f.multipliers[0] - std::exp(std::conj(lambda) * period)), 1e-8) << f.multipliers[0];
  EXPECT_LT(std::abs(f.multipliers[1] - std::exp(lambda * period)), 1e-8) << f.multipliers[1];
  EXPECT_GT(f.multipliers[0].imag(), 1e-3);
  EXPECT_TRUE(f.stable);
}

// y' = a below the surface y = s t, y' = b above it: one crossing, upwards.
class MovingSurface final : public PiecewiseOdeSystem {
 public:
  MovingSurface(double a, double b, double s) : a_(a), b_(b), s_(s) {}
  [[nodiscard]] std::size_t state_size() const override { return 1; }
  bool rhs(double, std::span<const double>, std::span<double> ydot) override {
    ydot[0] = above_ ? b_ : a_;
    return true;
  }
  [[nodiscard]] std::size_t event_count() const override { return 1; }
  void events(double t, std::span<const double> y, std::span<double> g) override {
    g[0] = y[0] - s_ * t;
  }
  void cross(std::size_t, int direction, double, std::span<const double>) override { above_ = direction > 0; }
  bool above_ = false;

 private:
  double a_, b_, s_;
};

TEST(Monodromy, OneDimensionalCrossingsGiveTheRatioOfTheFields) {
  // Fixed surface y = 0: d y(T) / d y0 = b / a (the default, differenced gradient).
  {
    MovingSurface system(0.8, 2.5, 0.0);
    const std::vector<double> y0 = {-1.0};
    const Monodromy m = monodromy(system, y0, 0.0, 3.0);
    ASSERT_TRUE(m.usable()) << m.message;
    EXPECT_EQ(m.crossings, 1);
    EXPECT_TRUE(system.above_);
    EXPECT_NEAR(m.final_state[0], 2.5 * (3.0 - 1.0 / 0.8), 1e-9);
    EXPECT_NEAR(m.matrix(0, 0), 2.5 / 0.8, 1e-9);
  }
  // Moving surface y = s t (dg/dt = -s): d y(T) / d y0 = (b - s) / (a - s).
  {
    const double a = 0.8, b = 2.5, s = 0.3;
    MovingSurface system(a, b, s);
    const std::vector<double> y0 = {-1.0};
    const Monodromy m = monodromy(system, y0, 0.0, 4.0);
    ASSERT_TRUE(m.usable()) << m.message;
    EXPECT_EQ(m.crossings, 1);
    const double t_cross = 1.0 / (a - s);
    EXPECT_NEAR(m.final_state[0], s * t_cross + b * (4.0 - t_cross), 1e-9);
    EXPECT_NEAR(m.matrix(0, 0), (b - s) / (a - s), 1e-9);
  }
  // No crossing within the duration: the identity.
  {
    MovingSurface system(0.8, 2.5, 0.0);
    const std::vector<double> y0 = {-1.0};
    const Monodromy m = monodromy(system, y0, 0.0, 1.0);
    ASSERT_TRUE(m.usable());
    EXPECT_EQ(m.crossings, 0);
    EXPECT_NEAR(m.matrix(0, 0), 1.0, 1e-12);
  }
}

using testing::RelayOscillator;

TEST(Monodromy, RelayOscillatorCycleNeedsTheSaltationMatrices) {
  const double zeta = 0.08, force = 0.3;
  const testing::RelayCycle cycle = testing::relay_cycle(zeta, force);
  const std::vector<double>& y0 = cycle.y0;
  const double period = cycle.period, e2 = cycle.multiplier;
  RelayOscillator system(zeta, force);
  const Monodromy m = monodromy(system, y0, 0.0, period);
  ASSERT_TRUE(m.usable()) << m.message;
  EXPECT_EQ(m.crossings, 2);
  EXPECT_FALSE(system.rising_);
  EXPECT_NEAR(m.final_state[0], y0[0], 1e-8);
  EXPECT_NEAR(m.final_state[1], y0[1], 1e-8);
  const FloquetResult f = classify_multipliers(m.matrix, 1e-6);
  ASSERT_TRUE(f.usable());
  EXPECT_LT(std::abs(f.trivial - 1.0), 1e-8) << f.trivial;
  EXPECT_NEAR(f.largest_nontrivial_modulus, e2, 1e-8);
  EXPECT_NEAR(m.matrix.determinant(), e2, 1e-8);
  EXPECT_TRUE(f.stable);
}

TEST(Monodromy, RefusesBadInput) {
  DampedOscillator system(1.0, 0.0);
  const Monodromy short_state = monodromy(system, std::vector<double>{1.0}, 0.0, 1.0);
  EXPECT_FALSE(short_state.usable());
  EXPECT_EQ(short_state.termination, MonodromyTermination::kInvalidInput);
  EXPECT_THAT(short_state.message, ::testing::HasSubstr("the state has 1 components, the system 2"));
  const Monodromy no_duration = monodromy(system, std::vector<double>{1.0, 0.0}, 0.0, 0.0);
  EXPECT_EQ(no_duration.termination, MonodromyTermination::kInvalidInput);
  EXPECT_THAT(no_duration.BriefReport(), ::testing::HasSubstr("invalid_input"));
  MonodromyOptions bad;
  bad.max_internal_steps = 0;
  const Monodromy refused = monodromy(system, std::vector<double>{1.0, 0.0}, 0.0, 1.0, bad);
  EXPECT_EQ(refused.termination, MonodromyTermination::kInvalidOptions);
  EXPECT_THAT(refused.message, ::testing::HasSubstr("MonodromyOptions::max_internal_steps = 0"));
  EXPECT_EQ(refused.steps, 0);
  EXPECT_FALSE(classify_multipliers(Eigen::MatrixXd(2, 3), 1e-6).usable());
}

TEST(Monodromy, MoreCrossingsThanAllowedEndTheIntegration) {
  // y' = 0.8 below y = 0 crosses the surface once, at t = 1.25 from y0 = -1: with no crossing
  // allowed the run ends there; with one it reaches the end.
  MovingSurface system(0.8, 2.5, 0.0);
  const std::vector<double> y0 = {-1.0};
  MonodromyOptions none;
  none.max_crossings = 0;
  const Monodromy m = monodromy(system, y0, 0.0, 3.0, none);
  EXPECT_FALSE(m.usable());
  EXPECT_EQ(m.termination, MonodromyTermination::kCrossingLimit);
  EXPECT_EQ(m.message, "monodromy: more than 0 crossings");
  EXPECT_EQ(m.crossings, 1);
  MovingSurface again(0.8, 2.5, 0.0);
  MonodromyOptions one;
  one.max_crossings = 1;
  const Monodromy full = monodromy(again, y0, 0.0, 3.0, one);
  EXPECT_EQ(full.termination, MonodromyTermination::kComputed);
  EXPECT_THAT(full.message, ::testing::HasSubstr("1 crossings"));
}

// --- The report's wing ---------------------------------------------------------------------

SimulationSummary settle(const ModelDefinition& d, double speed) {
  Disturbance disturbance;
  disturbance.q << 0.02, 0.0;
  SimulationOptions options;
  options.record_history = false;
  return simulate(d, speed, disturbance, options);
}

// The time domain's own estimate of the leading nontrivial multiplier (real, positive): from a
// small kick off the cycle, successive maxima of q1 approach their limit in the ratio mu.
double peak_convergence_ratio(const ModelDefinition& d, double speed, std::vector<double> y0) {
  AeroelasticSystem system(d, speed);
  y0[0] += 1e-3;
  CvodeOptions options;
  options.tolerances.relative = 1e-12;
  options.tolerances.absolute = 1e-14;
  system.set_section_mode(0);
  system.set_limits(1.0, 1e3);
  system.set_region(system.deviation().region(system.alpha_reference(0.0, y0)));
  CvodeIntegrator integrator(system, options);
  EXPECT_TRUE(integrator.initialize(0.0, y0));
  std::vector<double> peaks;
  while (peaks.size() < 13) {
    const StepStatus s = integrator.step(1e9);
    if (s == StepStatus::kFailure) {
      ADD_FAILURE() << integrator.message();
      return 0.0;
    }
    if (s != StepStatus::kEventFound) continue;
    const std::vector<double> y(integrator.y().begin(), integrator.y().end());
    bool kink = false;
    for (int e : {kEventNodeBelow, kEventNodeAbove}) {
      if (integrator.events()[e] != 0) {
        system.update_region_after_event(e, integrator.events()[e], system.alpha_reference(integrator.t(), y));
        kink = true;
      }
    }
    if (integrator.events()[kEventSection] < 0) peaks.push_back(y[0]);
    if (kink) {
      EXPECT_TRUE(integrator.restart(integrator.t(), y));
    }
  }
  double sum = 0.0;
  for (std::size_t k = 7; k <= 11; ++k) sum += (peaks[k + 1] - peaks[k]) / (peaks[k] - peaks[k - 1]);
  return sum / 5.0;
}

TEST(Floquet, SettledCycleAtTwelveMetresPerSecondIsStable) {
  const ModelDefinition d = testing::stall_flutter_wing(8.0);
  const SimulationSummary s = settle(d, 12.0);
  ASSERT_EQ(s.outcome, Outcome::kLimitCycle) << s.FullReport();
  const SettledSamples& samples = s.cycle.samples;
  ASSERT_EQ(samples.state_at_tau0.size(), 11u);
  AeroelasticSystem system(d, 12.0);
  EXPECT_EQ(samples.region_at_tau0, system.deviation().region(system.alpha_reference(samples.tau0, samples.state_at_tau0)));
  FloquetOptions options;
  options.start_tau = samples.tau0;
  options.method = FloquetMethod::kFullMonodromy;  // all eleven multipliers
  const FloquetResult f = floquet_multipliers(system, samples.state_at_tau0, samples.period_tau, options);
  SCOPED_TRACE(f.BriefReport());
  ASSERT_TRUE(f.usable()) << f.message;
  ASSERT_EQ(f.multipliers.size(), 11u);
  EXPECT_LT(std::abs(f.trivial - 1.0), 1e-6) << f.trivial;
  EXPECT_TRUE(f.stable);
  EXPECT_LT(f.largest_nontrivial_modulus, 1.0);
  EXPECT_EQ(f.kink_crossings, 2);  // into stall and out of it, once each
  EXPECT_LT(f.closure_error, 1e-6);
  for (std::size_t i = 1; i < f.multipliers.size(); ++i) {
    EXPECT_GE(std::abs(f.multipliers[i - 1]), std::abs(f.multipliers[i]));
  }
  // The leading nontrivial multiplier is real here: it is the rate at which the time domain
  // converges onto the cycle, measured independently from the maxima of q1.
  std::complex<double> leading;
  for (const std::complex<double>& mu : f.multipliers) {
    if (mu != f.trivial) {
      leading = mu;
      break;
    }
  }
  ASSERT_NEAR(leading.imag(), 0.0, 1e-12);
  EXPECT_NEAR(peak_convergence_ratio(d, 12.0, samples.state_at_tau0), leading.real(), 3e-4);
  // The convenience overload from the LimitCycle gives the same.
  FloquetOptions full;
  full.method = FloquetMethod::kFullMonodromy;
  const FloquetResult g = floquet_multipliers(d, 12.0, s.cycle, full);
  ASSERT_TRUE(g.usable());
  EXPECT_NEAR(std::abs(g.multipliers[1] - f.multipliers[1]), 0.0, 1e-12);
}

TEST(Floquet, SaltationAtKinksWhereTheFieldJumps) {
  // With r30 != 0 the stall oscillators' forcing r3 dCz' jumps at the stall angle (for the
  // shipped set r3 vanishes there and the field is continuous): the saltation matrices matter.
  // Leaving them out moves the trivial multiplier by 1e-2 and the leading one by 2.4e-3.
  ModelDefinition d = testing::stall_flutter_wing(8.0);
  d.aero.stall.r30 = 0.5;
  const SimulationSummary s = settle(d, 12.0);
  ASSERT_EQ(s.outcome, Outcome::kLimitCycle) << s.FullReport();
  const FloquetResult f = floquet_multipliers(d, 12.0, s.cycle);
  SCOPED_TRACE(f.BriefReport());
  ASSERT_TRUE(f.usable()) << f.message;
  EXPECT_EQ(f.kink_crossings, 2);
  EXPECT_LT(std::abs(f.trivial - 1.0), 1e-6) << f.trivial;
  EXPECT_TRUE(f.stable);
  ASSERT_NEAR(f.multipliers[1].imag(), 0.0, 1e-12);
  EXPECT_NEAR(peak_convergence_ratio(d, 12.0, s.cycle.samples.state_at_tau0), f.multipliers[1].real(), 3e-4);
}

TEST(Floquet, SettledCyclesFromElevenToFifteenMetresPerSecondAreStable) {
  const ModelDefinition d = testing::stall_flutter_wing(8.0);
  for (double speed : {11.0, 13.0, 15.0}) {
    const SimulationSummary s = settle(d, speed);
    ASSERT_EQ(s.outcome, Outcome::kLimitCycle) << s.FullReport();
    const FloquetResult f = floquet_multipliers(d, speed, s.cycle);
    SCOPED_TRACE(f.BriefReport());
    ASSERT_TRUE(f.usable()) << f.message;
    EXPECT_LT(std::abs(f.trivial - 1.0), 1e-6) << "U = " << speed;
    EXPECT_TRUE(f.stable) << "U = " << speed;
    EXPECT_LT(f.largest_nontrivial_modulus, 0.5) << "U = " << speed;
  }
}

std::complex<double> leading_nontrivial(const FloquetResult& f) {
  for (const std::complex<double>& mu : f.multipliers) {
    if (mu != f.trivial) return mu;
  }
  return {};
}

TEST(Floquet, TheBranchLosesStabilityThroughAComplexPairNearSixteenPointTwo) {
  // The time domain settles at 16 m/s (slowly: a complex pair at |mu| = 0.93). Shooting from
  // there continues the cycle past the point where the time domain can follow it: the pair
  // leaves the unit circle between 16.1 and 16.2 m/s (a Neimark-Sacker, or torus, bifurcation),
  // and the time domain diverges instead. The unstable cycle persists to 17 m/s.
  const ModelDefinition d = testing::stall_flutter_wing(8.0);
  const SimulationSummary s = testing::settle_tightly(d, 16.0);
  ASSERT_EQ(s.outcome, Outcome::kLimitCycle) << s.FullReport();
  const FloquetResult settled = floquet_multipliers(d, 16.0, s.cycle);
  SCOPED_TRACE(settled.BriefReport());
  ASSERT_TRUE(settled.usable());
  EXPECT_LT(std::abs(settled.trivial - 1.0), 1e-6);
  EXPECT_TRUE(settled.stable);

  std::vector<double> y = s.cycle.samples.state_at_tau0;
  double period = s.cycle.samples.period_tau;
  const std::vector<double> speeds = {16.0, 16.1, 16.2, 16.3, 16.32, 16.34, 16.36, 16.38, 16.4, 16.42, 16.44,
                                      16.46, 16.48, 16.5, 16.55, 16.6, 16.7, 16.8, 16.9};
  for (double speed : speeds) {
    AeroelasticSystem system(d, speed);
    const PeriodicOrbit orbit = find_periodic_orbit(system, y, period);
    ASSERT_TRUE(orbit.converged()) << "U = " << speed << ": " << orbit.message;
    y = orbit.state;
    period = orbit.period_tau;
    const FloquetResult& f = orbit.floquet;
    EXPECT_LT(std::abs(f.trivial - 1.0), 1e-6) << "U = " << speed;
    const std::complex<double> mu = leading_nontrivial(f);
    SCOPED_TRACE(orbit.BriefReport());
    if (speed == 16.0) {
      EXPECT_NEAR(std::abs(mu), settled.largest_nontrivial_modulus, 1e-5);
    }
    // A complex pair throughout, inside the unit circle up to 16.1 m/s and outside from 16.2.
    EXPECT_GT(std::abs(mu.imag()), 0.1) << "U = " << speed;
    if (speed <= 16.1) {
      EXPECT_TRUE(f.stable) << "U = " << speed;
    }
    if (speed >= 16.2) {
      EXPECT_FALSE(f.stable) << "U = " << speed;
      EXPECT_GT(std::abs(mu), 1.0) << "U = " << speed;
    }
  }
  // The time domain cannot settle on the unstable cycles: from the usual kick it diverges.
  for (double speed : {16.5, 16.9}) {
    const SimulationSummary t = settle(d, speed);
    EXPECT_EQ(t.outcome, Outcome::kDiverged) << t.FullReport();
  }
}

// --- The solver convention ------------------------------------------------------------------

TEST(FloquetOptions, RefuseEachInvalidFieldByName) {
  std::string why;
  EXPECT_TRUE(FloquetOptions{}.IsValid(&why));
  EXPECT_TRUE(MonodromyOptions{}.IsValid(&why));
  EXPECT_TRUE(PeriodicOrbitOptions{}.IsValid(&why));
  FloquetOptions f;
  f.tolerances.relative = 2.0;
  EXPECT_FALSE(f.IsValid(&why));
  EXPECT_THAT(why, ::testing::HasSubstr("FloquetOptions::tolerances.relative = 2"));
  f = {};
  f.stability_tolerance = -1e-3;
  EXPECT_FALSE(f.IsValid(&why));
  EXPECT_THAT(why, ::testing::HasSubstr("FloquetOptions::stability_tolerance"));
  f = {};
  f.max_internal_steps = 0;
  EXPECT_FALSE(f.IsValid(&why));
  EXPECT_THAT(why, ::testing::HasSubstr("FloquetOptions::max_internal_steps = 0"));
  MonodromyOptions m;
  m.jacobian_step = 0.0;
  EXPECT_FALSE(m.IsValid(&why));
  EXPECT_THAT(why, ::testing::HasSubstr("MonodromyOptions::jacobian_step = 0"));
  m = {};
  m.tolerances.absolute = -1.0;
  EXPECT_FALSE(m.IsValid(&why));
  EXPECT_THAT(why, ::testing::HasSubstr("MonodromyOptions::tolerances.absolute"));
  m = {};
  m.max_crossings = -1;
  EXPECT_FALSE(m.IsValid(&why));
  EXPECT_THAT(why, ::testing::HasSubstr("MonodromyOptions::max_crossings = -1"));
  PeriodicOrbitOptions p;
  p.section_mode = 2;
  EXPECT_FALSE(p.IsValid(&why));
  EXPECT_THAT(why, ::testing::HasSubstr("PeriodicOrbitOptions::section_mode = 2"));
  p = {};
  p.tolerance = 0.0;
  EXPECT_FALSE(p.IsValid(&why));
  EXPECT_THAT(why, ::testing::HasSubstr("PeriodicOrbitOptions::tolerance = 0"));
  p = {};
  p.floquet.jacobian_step = 2.0;
  EXPECT_FALSE(p.IsValid(&why));
  EXPECT_THAT(why, ::testing::HasSubstr("FloquetOptions::jacobian_step = 2"));
}

TEST(FloquetOptions, FloquetAndShootingReturnTheRefusalInsteadOfIntegrating) {
  const ModelDefinition d = testing::stall_flutter_wing(8.0);
  AeroelasticSystem system(d, 12.0);
  const std::vector<double> y0(system.state_size(), 0.01);
  FloquetOptions f;
  f.tolerances.absolute = 0.0;
  const FloquetResult r = floquet_multipliers(system, y0, 10.0, f);
  EXPECT_EQ(r.termination, FloquetTermination::kInvalidOptions);
  EXPECT_FALSE(r.usable());
  EXPECT_TRUE(r.multipliers.empty());
  EXPECT_THAT(r.message, ::testing::HasSubstr("FloquetOptions::tolerances.absolute = 0"));
  EXPECT_THAT(r.BriefReport(), ::testing::HasSubstr("invalid_options"));

  PeriodicOrbitOptions p;
  p.max_iterations = 0;
  const PeriodicOrbit orbit = find_periodic_orbit(system, y0, 10.0, p);
  EXPECT_EQ(orbit.termination, PeriodicOrbitTermination::kInvalidOptions);
  EXPECT_FALSE(orbit.converged());
  EXPECT_EQ(orbit.iterations, 0);
  EXPECT_THAT(orbit.message, ::testing::HasSubstr("PeriodicOrbitOptions::max_iterations = 0"));
  EXPECT_THAT(orbit.BriefReport(), ::testing::HasSubstr("invalid_options"));
  // A wrong state is invalid input, not invalid options.
  EXPECT_EQ(find_periodic_orbit(system, {1.0, 2.0}, 10.0).termination, PeriodicOrbitTermination::kInvalidInput);
  EXPECT_EQ(floquet_multipliers(system, {1.0, 2.0}, 10.0).termination, FloquetTermination::kInvalidInput);
}

}  // namespace
}  // namespace stallflutter
