// Strip theory with stall at every station (issue 11), against independent results: the
// Gauss-Legendre rule against exact polynomial integrals, the reference-station model
// (AeroelasticSystem) where every station sees one angle of attack, the exactly integrated
// linear loads of the report's cantilever, and the report's wing rebuilt from its Ritz modes.

#include "model/strip_aeroelastic_system.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include "integrators/cvode_integrator.hpp"
#include "integrators/event_driven_integration.hpp"
#include "model/aeroelastic_system.hpp"
#include "model/cantilever_structure.hpp"
#include "model/linear_stability.hpp"
#include "model/modal_model.hpp"
#include "model/pk_method.hpp"
#include "model/mode_shapes.hpp"
#include "model/strip_structure.hpp"
#include "model/structural_model.hpp"
#include "numerics/angles.hpp"
#include "numerics/quadrature.hpp"
#include "simulation/time_simulation.hpp"
#include "test_cases.hpp"

namespace stallflutter {
namespace {

TEST(GaussLegendreRule, IntegratesPolynomialsUpToDegreeTwoNMinusOneExactly) {
  for (int n = 1; n <= 40; ++n) {
    const QuadratureRule rule = gauss_legendre_rule(n, 0.0, 1.0);
    ASSERT_EQ(rule.nodes.size(), static_cast<std::size_t>(n));
    for (int degree = 0; degree <= 2 * n - 1; ++degree) {
      double sum = 0.0;
      for (int i = 0; i < n; ++i) sum += rule.weights[i] * std::pow(rule.nodes[i], degree);
      // int_0^1 x^d = 1 / (d + 1); the sum of n positive terms rounds to a few ulp times n.
      EXPECT_NEAR(sum, 1.0 / (degree + 1), 1e-14 * n) << "n = " << n << ", degree " << degree;
    }
    EXPECT_TRUE(std::is_sorted(rule.nodes.begin(), rule.nodes.end()));
  }
  // The tabulated 5-point nodes on [-1, 1] (Abramowitz and Stegun, table 25.4).
  const QuadratureRule five = gauss_legendre_rule(5, -1.0, 1.0);
  EXPECT_NEAR(five.nodes[4], 0.906179845938664, 1e-15);
  EXPECT_NEAR(five.weights[4], 0.236926885056189, 1e-15);
  EXPECT_NEAR(five.nodes[2], 0.0, 1e-16);
  EXPECT_TRUE(gauss_legendre_rule(0, 0.0, 1.0).nodes.empty());
  EXPECT_TRUE(gauss_legendre_rule(3, 1.0, 1.0).nodes.empty());
}

// Integrates a piecewise-smooth system with CVODE, switching regions at its events, and samples
// the first `modes` coordinates at `times`.
template <class System, class Switch>
std::vector<std::vector<double>> sampled_modes(System& system, std::vector<double> y0, const std::vector<double>& times,
                                               int modes, Switch switch_region) {
  CvodeOptions options;
  options.tolerances = {1e-11, 1e-13};
  CvodeIntegrator integrator(system, options);
  struct Caller {
    System& system;
    const std::vector<double>& times;
    int modes;
    Switch switch_region;
    std::vector<std::vector<double>> samples;
    [[nodiscard]] double next_output_time() const {
      return samples.size() < times.size() ? times[samples.size()] : std::numeric_limits<double>::infinity();
    }
    void output(double, std::span<const double> y) { samples.emplace_back(y.begin(), y.begin() + modes); }
    StepAction on_step(const StepView& step, std::vector<double>& restart_state) {
      if (step.status != StepStatus::kEventFound) return StepAction::kContinue;
      bool switched = false;
      for (std::size_t k = 0; k < step.events.size(); ++k) {
        if (step.events[k] != 0) switched = switch_region(system, k, step.events[k], step.t, step.y) || switched;
      }
      if (!switched) return StepAction::kContinue;
      restart_state.assign(step.y.begin(), step.y.end());
      return StepAction::kRestart;
    }
  } caller{system, times, modes, switch_region, {}};
  const IntegrationRun run = integrate_with_events(integrator, 0.0, y0, times.back(), caller);
  EXPECT_TRUE(run.usable()) << run.BriefReport();
  return caller.samples;
}

TEST(StripAeroelasticSystem, WithEqualShapesAtEveryStationIsTheReferenceStationModelThroughStall) {
  // Every station of a typical section sees the same angle of attack, so the strip model with
  // any number of stations is the reference-station model, stall included: the same q(tau)
  // through kinks at every station, to the integration tolerance (1e-11 relative, ~1e-9 over
  // the run's some hundred steps of accumulated error).
  const ModelDefinition d = testing::stalling_section();
  const double speed = 18.0;
  AeroelasticSystem reference(d, speed);
  const StructuralModel structure = build_structural_model(d);
  StripAeroelasticSystem strip(uniform_strip_structure(structure, d.semi_chord_m(), 3), d.aero, d.root_angle_rad, speed);
  // A nose-up pitch rate large enough to stall: alpha passes 10 deg and comes back.
  std::vector<double> y_ref = reference.steady_state(Eigen::Vector2d::Zero());
  std::vector<double> y_strip = strip.steady_state(Eigen::VectorXd::Zero(2));
  y_ref[3] += 0.05;
  y_strip[strip.index_rate(1)] += 0.05;
  std::vector<double> times;
  for (int i = 1; i <= 60; ++i) times.push_back(5.0 * i);
  int reference_crossings = 0, strip_crossings = 0;
  const auto a = sampled_modes(reference, y_ref, times, 2,
                               [&](AeroelasticSystem& s, std::size_t k, int direction, double t, std::span<const double> y) {
                                 if (k != kEventNodeBelow && k != kEventNodeAbove) return false;
                                 s.update_region_after_event(static_cast<int>(k), direction, s.alpha_reference(t, y));
                                 ++reference_crossings;
                                 return true;
                               });
  const auto b = sampled_modes(strip, y_strip, times, 2,
                               [&](StripAeroelasticSystem& s, std::size_t k, int direction, double t, std::span<const double> y) {
                                 if (k >= 2 * static_cast<std::size_t>(s.stations())) return false;
                                 s.cross(k, direction, t, y);
                                 ++strip_crossings;
                                 return true;
                               });
  ASSERT_EQ(a.size(), times.size());
  ASSERT_EQ(b.size(), times.size());
  EXPECT_GE(reference_crossings, 2);                  // it did stall and reattach
  EXPECT_EQ(strip_crossings, 3 * reference_crossings);  // at each of the 3 stations
  double scale = 0.0;
  for (const auto& row : a) scale = std::max({scale, std::abs(row[0]), std::abs(row[1])});
  for (std::size_t i = 0; i < times.size(); ++i) {
    EXPECT_NEAR(b[i][0], a[i][0], 1e-8 * scale) << "tau = " << times[i];
    EXPECT_NEAR(b[i][1], a[i][1], 1e-8 * scale) << "tau = " << times[i];
  }
}

// The report's cantilever at N Gauss stations: its mode shapes there, its modal matrices.
StripStructure report_wing_strip(const ModelDefinition& d, int stations) {
  const StructuralModel model = build_structural_model(d);
  const QuadratureRule rule = gauss_legendre_rule(stations, 0.0, 1.0);
  StripStructure s = uniform_strip_structure(model, d.semi_chord_m(), stations);
  for (int i = 0; i < stations; ++i) {
    const double phi_h = bending_mode(rule.nodes[i]), phi_a = torsion_mode(rule.nodes[i]);
    s.xi[i] = rule.nodes[i];
    s.weights[i] = rule.weights[i];
    s.h_qc.row(i) << phi_h, 0.25 * phi_a;  // the report's coordinates (structural_model.cpp)
    s.theta.row(i) << 0.0, 0.5 * phi_a;
  }
  return s;
}

// The eigenvalue of largest real part: the flutter mode near the flutter speed.
std::complex<double> least_stable(const Eigen::MatrixXd& a) {
  const Eigen::VectorXcd e = a.eigenvalues();
  Eigen::Index best = 0;
  for (Eigen::Index i = 1; i < e.size(); ++i) {
    if (e[i].real() > e[best].real()) best = i;
  }
  return e[best];
}

TEST(StripAeroelasticSystem, LinearLoadsOfTheReportsWingConvergeToItsExactModeIntegrals) {
  // AeroelasticSystem integrates the linear loads with the mode integrals I1..I5 (composite
  // 80-point quadrature, machine precision); strip theory sums them over N Gauss stations. The
  // shapes are smooth, so the station sums converge spectrally: by N = 12 the flutter
  // eigenvalue agrees to 1e-10 of its modulus; with 2 stations it is still visibly off.
  const ModelDefinition d;  // the report's wing
  const double speed = 12.0;
  const std::complex<double> exact = least_stable(AeroelasticSystem(d, speed).linear_state_matrix());
  const std::complex<double> twelve =
      least_stable(StripAeroelasticSystem(report_wing_strip(d, 12), d.aero, 0.0, speed).linear_state_matrix());
  const std::complex<double> two =
      least_stable(StripAeroelasticSystem(report_wing_strip(d, 2), d.aero, 0.0, speed).linear_state_matrix());
  EXPECT_LT(std::abs(twelve - exact), 1e-10 * std::abs(exact)) << twelve << " vs " << exact;
  EXPECT_GT(std::abs(two - exact), 1e-6 * std::abs(exact)) << two << " vs " << exact;
}

TEST(StripAeroelasticSystem, TheReportsWingFromItsRitzModesHasTheSameFlutterEigenvalue) {
  // modal_model_from_cantilever (1 + 1 assumed modes, both axes at mid-chord) and
  // strip_structure_from_modal: the report's wing in other coordinates (q2 = 2 q_t) and other
  // units, through the modal table's interpolation (1e-11 b at 201 stations). The eigenvalues do
  // not depend on the coordinates.
  const ModelDefinition d;
  const double speed = 12.0;
  const CantileverModes modes = compute_cantilever_modes(cantilever_properties(d.structure.cantilever, d.chord_m),
                                                         CantileverModesOptions{1, 1});
  ASSERT_TRUE(modes.usable()) << modes.message;
  CantileverModalOptions modal;
  modal.basis = CantileverModalBasis::kAssumed;
  const CantileverModalModel table = modal_model_from_cantilever(modes, modal);
  ASSERT_TRUE(table.usable()) << table.message;
  StripOptions options;
  options.stations = 16;
  const StripStructureResult built = strip_structure_from_modal(table.model, d.air_density_kg_m3, 0.0, 0.0, options);
  ASSERT_TRUE(built.usable()) << built.BriefReport();
  std::string why;
  ASSERT_TRUE(built.structure.Validate(&why)) << why;
  EXPECT_DOUBLE_EQ(built.structure.semi_chord_m, d.semi_chord_m());
  const std::complex<double> exact = least_stable(AeroelasticSystem(d, speed).linear_state_matrix());
  const std::complex<double> strip =
      least_stable(StripAeroelasticSystem(built.structure, d.aero, 0.0, speed).linear_state_matrix());
  EXPECT_LT(std::abs(strip - exact), 1e-9 * std::abs(exact)) << strip << " vs " << exact;
}

TEST(StripAeroelasticSystem, StallBeginsAtTheStationsOfLargestTwist) {
  // At rest with a torsion displacement, alpha_s = theta_R + phi_a(xi_s) q2 / 2 grows along the
  // span (phi_a = sin(pi xi / 2)): exactly the stations with alpha_s > 10 deg are stalled.
  const ModelDefinition d;
  StripAeroelasticSystem strip(report_wing_strip(d, 16), d.aero, 6.0 * kRadPerDeg, 12.0);
  const double q2 = 0.2;  // tip alpha 11.7 deg
  std::vector<StripStationOutputs> out(16);
  const std::vector<double> y = strip.steady_state(Eigen::Vector2d(0.0, q2));
  strip.station_outputs(0.0, y, out);
  int stalled = 0;
  for (int s = 0; s < 16; ++s) {
    const double alpha = 6.0 * kRadPerDeg + torsion_mode(strip.structure().xi[s]) * q2 / 2.0;
    EXPECT_NEAR(out[s].alpha, alpha, 1e-15);
    EXPECT_EQ(out[s].stalled, alpha > 10.0 * kRadPerDeg) << "station " << s;
    EXPECT_EQ(strip.regions()[s], strip.deviation().region(alpha));
    // At rest the stall parts are the static polar's: Cz2 = -dCz.
    EXPECT_NEAR(out[s].cl2, -strip.deviation().lift(alpha), 1e-15);
    EXPECT_NEAR(out[s].cm2, -strip.deviation().moment(alpha), 1e-15);
    stalled += out[s].stalled;
  }
  EXPECT_GT(stalled, 0);
  EXPECT_LT(stalled, 16);
}

// The Goland wing (CantileverProperties' defaults) as strip theory with `modes` + `modes`
// coupled Ritz modes at `stations` stations, thin-aerofoil lift slope 2 pi, Jones' lag.
StripStructure goland_strip(int modes, int stations) {
  const CantileverModes m = compute_cantilever_modes(CantileverProperties{}, CantileverModesOptions{modes, modes});
  StripOptions options;
  options.stations = stations;
  return strip_structure_from_modal(modal_model_from_cantilever(m).model, 1.225, 0.0, 0.0, options).structure;
}

AerodynamicsDefinition thin_aerofoil_with_jones_lag() {
  AerodynamicsDefinition aero;
  aero.lift.a0 = 2.0 * std::numbers::pi;
  aero.lag = LagKind::kJones;
  return aero;
}

TEST(StripAeroelasticSystem, GolandWingDivergesAtTheClosedFormSpeedOfAUniformWingInTorsion) {
  // Static torsion of a uniform cantilever, GJ theta'' + q c e a0 theta = 0 with theta(0) = 0
  // and theta'(l) = 0, e = (1/2 + a_h) b the quarter chord ahead of the elastic axis: divergence
  // at q_D = pi^2 GJ / (4 l^2 c e a0), whose mode sin(pi y / 2 l) is the first torsion Ritz
  // function, so the Ritz model holds it exactly; bending does not change alpha statically. What
  // is left is the station sum of sin^2, spectrally exact by 16 stations: 1e-10.
  const CantileverProperties p;
  const double e = (0.5 + p.elastic_axis_a_h) * p.semi_chord_m();
  const double q_d = std::pow(std::numbers::pi, 2) * p.torsion_stiffness_n_m2 /
                     (4.0 * p.semi_span_m * p.semi_span_m * p.chord_m * e * 2.0 * std::numbers::pi);
  const double closed_form = std::sqrt(2.0 * q_d / 1.225);
  for (int modes : {1, 3}) {
    EXPECT_NEAR(divergence_speed(goland_strip(modes, 16), thin_aerofoil_with_jones_lag()), closed_form,
                1e-10 * closed_form)
        << modes << " + " << modes << " modes";
  }
}

TEST(StripAeroelasticSystem, GolandWingFluttersAtThePublishedSpeedAndFrequency) {
  // Goland (1945, J. Appl. Mech. 12, A197), the exact solution with Theodorsen's strip theory:
  // 137.2 m/s (450 ft/s) and 70.7 rad/s, as the later literature quotes it. Here the eigenvalues
  // with Jones' two-pole approximation of C(k), which is off by up to ~1 % in F and G around the
  // flutter point's k = 0.46; converged in modes (3 + 3 moves the speed by < 1e-5 from 2 + 2) and
  // stations (Gauss, 16): 0.5 % in speed and 2.5 % in frequency.
  const FlutterSearch f = find_flutter_speed(goland_strip(3, 16), thin_aerofoil_with_jones_lag(), 50.0, 400.0);
  ASSERT_TRUE(f.found()) << f.BriefReport();
  EXPECT_NEAR(f.speed_m_s, 137.2, 0.005 * 137.2) << f.BriefReport();
  EXPECT_NEAR(2.0 * std::numbers::pi * f.frequency_hz, 70.7, 0.025 * 70.7) << f.BriefReport();
  const FlutterSearch two = find_flutter_speed(goland_strip(2, 16), thin_aerofoil_with_jones_lag(), 50.0, 400.0);
  EXPECT_NEAR(two.speed_m_s, f.speed_m_s, 1e-5 * f.speed_m_s);
}

TEST(StripAeroelasticSystem, PkWithTheRationalLagIsExactAtTheEigenvalueFlutterPoint) {
  // At the flutter point p = i k, where p-k is exact: with Jones' lag as C(k), p-k on the
  // frequency-domain matrices must find the time-domain state matrix's flutter point. Two
  // assemblies of the same strip loads (pk_method.cpp, strip_aeroelastic_system.cpp) meet there.
  const StripStructure wing = goland_strip(2, 16);
  const AerodynamicsDefinition aero = thin_aerofoil_with_jones_lag();
  const FlutterSearch eig = find_flutter_speed(wing, aero, 50.0, 400.0, {.relative_tolerance = 1e-12});
  ASSERT_TRUE(eig.found()) << eig.BriefReport();
  const LagModel lag = aero.lag_model();
  const PkFlutter pk = pk_flutter(wing, aero, 50.0, 400.0, {.relative_tolerance = 1e-12},
                                  [&](double k) { return lag.at_reduced_frequency(k); });
  ASSERT_TRUE(pk.found()) << pk.BriefReport();
  EXPECT_NEAR(pk.speed_m_s / eig.speed_m_s, 1.0, 1e-8);
  EXPECT_NEAR(pk.frequency_hz / eig.frequency_hz, 1.0, 1e-8);
  // With Theodorsen's exact C(k), Goland's own aerodynamics: closer to his 137.2 m/s, 70.7 rad/s
  // than Jones' lag is (the remaining ~0.3 % is Ritz versus his exact beam solution).
  const PkFlutter exact = pk_flutter(goland_strip(3, 16), aero, 50.0, 400.0);
  ASSERT_TRUE(exact.found()) << exact.BriefReport();
  EXPECT_NEAR(exact.speed_m_s, 137.2, 0.005 * 137.2) << exact.BriefReport();
  EXPECT_NEAR(2.0 * std::numbers::pi * exact.frequency_hz, 70.7, 0.01 * 70.7) << exact.BriefReport();
}

TEST(StripStructure, RefusesInconsistentInputNamingTheField) {
  std::string why;
  StripOptions options;
  options.stations = 0;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("StripOptions::stations = 0"), std::string::npos) << why;
  const ModelDefinition d;
  StripStructure s = report_wing_strip(d, 4);
  ASSERT_TRUE(s.Validate(&why)) << why;
  s.weights[2] = -0.1;
  EXPECT_FALSE(s.Validate(&why));
  EXPECT_NE(why.find("weights"), std::string::npos) << why;
  s = report_wing_strip(d, 4);
  s.mass(0, 1) = s.mass(1, 0) = 10.0 * s.mass.norm();
  EXPECT_FALSE(s.Validate(&why));
  EXPECT_NE(why.find("positive definite"), std::string::npos) << why;
  ModalModel tapered;
  const StripStructureResult r = strip_structure_from_modal(tapered, 1.2, 0.1, 0.0);
  EXPECT_EQ(r.termination, StripStructureTermination::kInvalidModel) << r.BriefReport();
}

}  // namespace
}  // namespace stallflutter

namespace stallflutter {
namespace {

TEST(StripSimulation, TheTimeDomainRunIsTheReferenceModelsWhenEveryStationSharesAlpha) {
  // simulate_from_state on both systems of the typical section, from the same disturbed rest:
  // the same outcome and the same history, kinks at every station (tolerance: 1e-9 relative to
  // the motion, the two integrations' accumulated error at rtol 1e-11).
  const ModelDefinition d = testing::stalling_section();
  for (const double speed : {30.0, 40.0}) {
    AeroelasticSystem reference(d, speed);
    StripAeroelasticSystem strip(uniform_strip_structure(build_structural_model(d), d.semi_chord_m(), 4), d.aero,
                                 d.root_angle_rad, speed);
    std::vector<double> y_ref = reference.steady_state(Eigen::Vector2d::Zero());
    std::vector<double> y_strip = strip.steady_state(Eigen::VectorXd::Zero(2));
    y_ref[3] += 0.05;
    y_strip[strip.index_rate(1)] += 0.05;
    SimulationOptions options;
    options.duration_s = 0.5;
    options.early_stop = false;
    options.cvode.tolerances = {1e-11, 1e-13};
    options.output_interval_s = 0.005;  // the default differs (uncoupled against coupled frequencies)
    const SimulationSummary a = simulate_from_state(reference, y_ref, Eigen::Vector2d::Zero(), options);
    const SimulationSummary b = simulate_from_state(strip, y_strip, Eigen::VectorXd::Zero(2), options);
    ASSERT_TRUE(a.usable()) << a.BriefReport();
    ASSERT_TRUE(b.usable()) << b.BriefReport();
    EXPECT_EQ(a.outcome, b.outcome) << a.BriefReport() << " / " << b.BriefReport();
    EXPECT_GT(a.restarts, 0);            // it stalled
    EXPECT_EQ(b.restarts, a.restarts);  // the 4 stations cross together: one restart each time
    ASSERT_EQ(a.history.size(), b.history.size());
    double scale = 0.0;
    for (const HistoryRow& row : a.history) scale = std::max({scale, std::abs(row.q1), std::abs(row.q2)});
    for (std::size_t i = 0; i < a.history.size(); ++i) {
      EXPECT_NEAR(b.history[i].q1, a.history[i].q1, 1e-9 * scale) << "t = " << a.history[i].t_s;
      EXPECT_NEAR(b.history[i].q2, a.history[i].q2, 1e-9 * scale) << "t = " << a.history[i].t_s;
      EXPECT_NEAR(b.history[i].alpha_deg, a.history[i].alpha_deg, 1e-7) << "t = " << a.history[i].t_s;
      EXPECT_NEAR(b.history[i].cl, a.history[i].cl, 1e-7) << "t = " << a.history[i].t_s;
    }
  }
}

}  // namespace
}  // namespace stallflutter
