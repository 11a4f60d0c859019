// Hill's method on the strip HB-N (issue 16): the Floquet multipliers of an HB-N cycle against
// the full monodromy of the settled time-domain cycle; on an unstalled wing, whose linearisation
// is time-invariant, the exponents against the eigenvalues of its linear state matrix and the
// closed-form roots of the undriven stall oscillator; the refusals.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include "case_file.hpp"
#include "harmonic/strip_harmonic_balance.hpp"
#include "model/linear_stability.hpp"
#include "model/strip_aeroelastic_system.hpp"
#include "settled_cycle.hpp"
#include "simulation/time_simulation.hpp"
#include "stability/floquet.hpp"

namespace stallflutter {
namespace {

using Complex = std::complex<double>;

Case strip_case(int stations) {
  return load_case(std::string(STALLFLUTTER_SOURCE_DIR) + "/cases/stall-flutter-strip.toml",
                   {"aero.strip_stations=" + std::to_string(stations)});
}

HbnOptions harmonics(int n) {
  HbnOptions o;
  o.harmonics = n;
  return o;
}

TEST(StripHill, TheMultipliersOfTheHbnCycleAreTheFullMonodromysOfTheSettledCycle) {
  // cases/stall-flutter-strip.toml at 8 stations and 12 m/s: the settled cycle (CVODE 1e-10,
  // settled to 1e-9) and its full monodromy (CVODE 1e-10) against Hill's method on HB-N climbed
  // from the cycle's samples, each exponent by Newton from log(mu) / T of the full monodromy's
  // multiplier. At N = 16 the HB-N cycle is within 1e-8 of the time domain's (docs/model.md 4.2);
  // what is left is the AFT quadrature of the kinks, which the trivial multiplier measures (its
  // distance from 1: a few 1e-7). 1e-5 on the others is that times a condition number of 10 to 100.
  const Case c = strip_case(8);
  const double speed = 12.0;
  StripAeroelasticSystem system(*c.strip, c.model.aero, c.model.root_angle_rad, speed);
  const StripEquilibrium eq = strip_static_equilibrium(system, Eigen::VectorXd::Zero(c.strip->mode_count()));
  ASSERT_TRUE(eq.found) << eq.message;
  std::vector<double> y0 = system.steady_state(eq.q);
  y0[system.index_q(0)] += 0.02;
  system.set_regions_from_state(0.0, y0);
  const SimulationOptions options = testing::tight_options(120.0);
  const SimulationSummary td = simulate_from_state(system, y0, eq.q, options);
  ASSERT_EQ(td.outcome, Outcome::kLimitCycle) << td.FullReport();
  const StripCycleSamples samples = strip_cycle_samples(system, td.cycle.samples, options, 1024);
  ASSERT_TRUE(samples.usable) << samples.message;

  FloquetOptions full;
  full.method = FloquetMethod::kFullMonodromy;
  full.start_tau = td.cycle.samples.tau0;
  StripAeroelasticSystem fresh(*c.strip, c.model.aero, c.model.root_angle_rad, speed);
  const FloquetResult f = floquet_multipliers(fresh, td.cycle.samples.state_at_tau0, td.cycle.samples.period_tau, full);
  ASSERT_TRUE(f.usable()) << f.message;
  // The trivial one, the largest nontrivial one (real) and the next pair's upper member.
  ASSERT_GT(f.multipliers.size(), 4u);
  const std::vector<Complex> reference = {f.multipliers[0], f.multipliers[1], f.multipliers[2]};
  ASSERT_LT(std::abs(reference[0] - 1.0), 1e-6);
  ASSERT_EQ(reference[1].imag(), 0.0);
  std::vector<Complex> seeds;
  for (const Complex& mu : reference) seeds.push_back(std::log(mu) / td.cycle.samples.period_tau);

  StripHbnSolution x;
  std::vector<double> dominant_error;
  for (int n : {1, 2, 4, 8, 16}) {
    const StripHarmonicBalance hb(*c.strip, c.model.aero, c.model.root_angle_rad, speed, harmonics(n));
    const StripHbnResult r = hb.solve(n == 1 ? hb.guess_from_samples(samples) : x.resized(n));
    ASSERT_TRUE(r.converged()) << r.FullReport();
    x = r.solution;
    if (n < 8) continue;
    const std::vector<HillExponent> e = hb.hill_exponents(x, seeds);
    ASSERT_EQ(e.size(), seeds.size());
    for (const HillExponent& h : e) {
      ASSERT_TRUE(h.converged()) << h.BriefReport();
      EXPECT_LT(h.residual, 1e-12) << h.BriefReport();
    }
    EXPECT_LE(e[1].iterations, 3) << "Newton from a seed 1e-5 away: " << e[1].BriefReport();
    dominant_error.push_back(std::abs(e[1].multiplier - reference[1]));
    if (n == 16) {
      EXPECT_LT(std::abs(e[0].multiplier - 1.0), 1e-6) << e[0].BriefReport();
      EXPECT_LT(dominant_error.back(), 1e-5) << e[1].BriefReport();
      // An exponent is defined modulo i omega and log(mu) / T picks the copy with |Im| T <= pi,
      // whose eigenvector need not be the one centred on the low harmonics: from there Newton
      // finds the neighbouring pair (87 deg for this one at 109 deg). The pair's own copy is near
      // its mode's frequency (m = 6 here: the torsion mode at about 6 omega), where its eigenvector
      // still has 2e-3 in harmonic 16: 1e-4 for it.
      double nearest = 1.0;
      for (int m = -8; m <= 8; ++m) {
        const HillExponent copy = hb.hill_exponents(x, {seeds[2] + Complex(0.0, m * x.omega)}).front();
        if (copy.converged()) nearest = std::min(nearest, std::abs(copy.multiplier - reference[2]));
      }
      EXPECT_LT(nearest, 1e-4);
      EXPECT_LT(e[1].highest_harmonic_share, 1e-5) << "the dominant exponent is resolved";
    }
  }
  // The climb in N is real: HB-8's multiplier is further from the time domain's.
  EXPECT_GT(dominant_error.front(), 3.0 * dominant_error.back());
}

TEST(StripHill, OnAnUnstalledWingTheExponentsAreTheEigenvaluesOfItsLinearStateMatrix) {
  // Root angle 0 and no motion: every station attached, the linearisation time-invariant, so
  // Hill's problem splits harmonic by harmonic and its exponents are exact, modulo i omega: the
  // eigenvalues of the strip state matrix (linear_roots, an independent eigenvalue solver; per
  // second, times b / U per tau). Newton from 1e-3 away. (The attached stations' stall
  // oscillators are undriven there, dCz = 0: their roots are poles of the eliminated stall
  // blocks, not exponents this formulation finds; their multipliers are the full monodromy's
  // smallest, about 2e-3 on this wing's cycle.)
  const Case c = strip_case(6);
  const double speed = 12.0, root = 0.0, omega = 0.137;
  const StripHarmonicBalance hb(*c.strip, c.model.aero, root, speed, harmonics(4));
  StripHbnSolution x;
  x.harmonics = 4;
  x.phase_mode = 0;
  x.omega = omega;
  x.q.assign(static_cast<std::size_t>(c.strip->mode_count()), FourierCoefficients::Zero(9));
  x.cl2.assign(static_cast<std::size_t>(c.strip->station_count()), FourierCoefficients::Zero(9));
  x.cm2 = x.cl2;
  const double per_tau = c.strip->semi_chord_m / speed, period = 2.0 * std::numbers::pi / omega;
  std::vector<Complex> exact;
  for (const LinearRoot& r : linear_roots(*c.strip, c.model.aero, speed)) {
    if (r.frequency_hz > 0.1) exact.push_back(r.eigenvalue_per_s * per_tau);
  }
  ASSERT_EQ(exact.size(), 4u) << "the four structural modes";
  std::vector<Complex> seeds;
  for (const Complex& e : exact) seeds.push_back(e * Complex(1.0 + 1e-3, 1e-3));
  const std::vector<HillExponent> found = hb.hill_exponents(x, seeds);
  ASSERT_EQ(found.size(), exact.size());
  for (std::size_t i = 0; i < exact.size(); ++i) {
    ASSERT_TRUE(found[i].converged()) << found[i].BriefReport();
    const Complex mu = std::exp(exact[i] * period);
    EXPECT_LT(std::abs(found[i].multiplier - mu), 1e-10 * std::abs(mu)) << found[i].BriefReport();
  }
}

TEST(StripHill, BadOptionsAMismatchedSolutionAndANonFiniteSeedAreRefusedSayingWhy) {
  const Case c = strip_case(4);
  const StripHarmonicBalance hb(*c.strip, c.model.aero, c.model.root_angle_rad, 12.0, harmonics(2));
  StripHbnSolution x;
  x.harmonics = 2;
  x.omega = 0.1;
  x.q.assign(4, FourierCoefficients::Zero(5));
  x.cl2.assign(4, FourierCoefficients::Zero(5));
  x.cm2 = x.cl2;
  HillOptions bad;
  bad.tolerance = 0.0;
  std::vector<HillExponent> e = hb.hill_exponents(x, {Complex(-0.01, 0.0)}, bad);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].termination, HillTermination::kInvalidOptions);
  EXPECT_NE(e[0].message.find("HillOptions::tolerance = 0"), std::string::npos) << e[0].message;

  StripHbnSolution short_of_stations = x;
  short_of_stations.cl2.pop_back();
  e = hb.hill_exponents(short_of_stations, {Complex(-0.01, 0.0)});
  EXPECT_EQ(e[0].termination, HillTermination::kInvalidInput);
  EXPECT_NE(e[0].message.find("3 stations"), std::string::npos) << e[0].message;

  e = hb.hill_exponents(x, {Complex(std::nan(""), 0.0), Complex(-0.01, 0.0)});
  EXPECT_EQ(e[0].termination, HillTermination::kInvalidInput);
  EXPECT_NE(e[0].message.find("not finite"), std::string::npos) << e[0].message;
  EXPECT_NE(e[1].termination, HillTermination::kInvalidInput) << "one bad seed leaves the others";
  EXPECT_EQ(std::string(to_string(HillTermination::kSingular)), "singular");

  // r30 != 0: the stall field jumps at the kinks (a saltation), which Hill's operator does not hold.
  AerodynamicsDefinition jumping = c.model.aero;
  jumping.stall.r30 = 0.1;
  const StripHarmonicBalance with_jump(*c.strip, jumping, c.model.root_angle_rad, 12.0, harmonics(2));
  e = with_jump.hill_exponents(x, {Complex(-0.01, 0.0)});
  EXPECT_EQ(e[0].termination, HillTermination::kInvalidInput);
  EXPECT_NE(e[0].message.find("jumps at the polar's node"), std::string::npos) << e[0].message;
}

}  // namespace
}  // namespace stallflutter
