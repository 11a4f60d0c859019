// HB-N of strip theory (issue 11): the analytic Jacobian against central differences, the
// reduction to the two-mode HB-N when every station shares the reference station's shapes, the
// settled time-domain cycle of a 2 + 2-mode, 8-station stall case, the lag states of
// state_at_phase against the system's own right-hand side, and the refusals.

#include "harmonic/strip_harmonic_balance.hpp"

#include <gtest/gtest.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <string>
#include <vector>

#include "case_file.hpp"
#include "cli_runner.hpp"
#include "harmonic/harmonic_balance_n.hpp"
#include "harmonic/spectrum.hpp"
#include "model/linear_stability.hpp"
#include "model/strip_aeroelastic_system.hpp"
#include "model/strip_structure.hpp"
#include "model/structural_model.hpp"
#include "numerics/angles.hpp"
#include "simulation/time_simulation.hpp"
#include "test_cases.hpp"
#include "settled_cycle.hpp"
#include "strip_taper.hpp"

namespace stallflutter {
namespace {

std::string shipped(const std::string& name) { return std::string(STALLFLUTTER_SOURCE_DIR) + "/cases/" + name + ".toml"; }

// A strip run from the static equilibrium disturbed by q1 += 0.02, as `simulate` starts a case.
struct StripCycle {
  SimulationSummary summary;
  StripCycleSamples samples;
};
StripCycle settled_strip_cycle(const StripStructure& structure, const AerodynamicsDefinition& aero, double root_rad,
                               double speed, const SimulationOptions& options) {
  StripAeroelasticSystem system(structure, aero, root_rad, speed);
  const StripEquilibrium eq = strip_static_equilibrium(system, Eigen::VectorXd::Zero(structure.mode_count()));
  EXPECT_TRUE(eq.found) << eq.message;
  std::vector<double> y0 = system.steady_state(eq.q);
  y0[system.index_q(0)] += 0.02;
  system.set_regions_from_state(0.0, y0);
  StripCycle out;
  out.summary = simulate_from_state(system, y0, eq.q, options);
  if (out.summary.outcome == Outcome::kLimitCycle) {
    out.samples = strip_cycle_samples(system, out.summary.cycle.samples, options, 1024);
  }
  return out;
}

// The 2 + 2-mode wing of cases/stall-flutter-strip.toml at `stations` stations.
Case strip_case(int stations) {
  return load_case(shipped("stall-flutter-strip"), {"aero.strip_stations=" + std::to_string(stations)});
}

TEST(StripHarmonicBalance, AnalyticJacobianEqualsCentralDifferences) {
  // Off any solution, with some stations stalled over part of the cycle: central differences
  // with step 1e-7 (1 + |v_i|), truncation ~1e-14, round-off ~1e-9 relative; a sample crossing
  // a kink within the step would be an isolated outlier (none at this point).
  // Both the case's wing and the same wing tapered 2:1 (every chord ratio rho_s its own, in the
  // stall rows' rho_s factors and each station's C(i nu rho_s)).
  const Case c = strip_case(4);
  const StripStructure tapered = testing::strip_of(
      testing::modal_wing_with_chord(c.model, testing::linear_taper(c.model, 0.5)), c.model, c.model.semi_chord_m(), 4);
  for (const StripStructure* structure : {c.strip.get(), &tapered}) {
    SCOPED_TRACE(structure == &tapered ? "tapered 2:1" : "constant chord");
    HbnOptions options;
    options.harmonics = 3;
    const StripHarmonicBalance hb(*structure, c.model.aero, c.model.root_angle_rad, 12.0, options);
    ASSERT_TRUE(hb.valid());
    StripHbnSolution x;
    x.harmonics = 3;
    x.phase_mode = 1;
    x.omega = 0.12;
    const double modal[4][7] = {{0.5, 0.1, -0.2, 0.01, 0.02, -0.003, 0.001},
                                {0.08, 0.0, 0.04, 0.002, -0.004, 0.001, 0.0005},
                                {0.01, 0.003, 0.002, 0.0, 0.001, 0.0, 0.0},
                                {0.002, -0.001, 0.004, 0.0005, 0.0, 0.0001, 0.0}};
    for (const auto& row : modal) x.q.push_back(Eigen::Map<const Eigen::VectorXd>(row, 7));
    for (int s = 0; s < 4; ++s) {
      Eigen::VectorXd a(7), b(7);
      a << -0.1 * s, 0.02, 0.01, -0.005, 0.003, 0.001, 0.0;
      b << 0.01 * s, -0.002, 0.003, 0.001, 0.0, 0.0, 0.0002;
      x.cl2.push_back(a);
      x.cm2.push_back(b);
    }
    // The alpha range of the point: some station must cross the stall angle (10 deg).
    double lo = 1e9, hi = -1e9;
    for (const FourierCoefficients& a : hb.alpha_coefficients(x)) {
      lo = std::min(lo, (a[0] - std::hypot(a[1], a[2])) * kDegPerRad);
      hi = std::max(hi, (a[0] + std::hypot(a[1], a[2])) * kDegPerRad);
    }
    ASSERT_LT(lo, 10.0);
    ASSERT_GT(hi, 10.0);
    const Eigen::VectorXd v = hb.pack_unknowns(x);
    const Eigen::MatrixXd jac = hb.jacobian(v, x.phase_mode);
    ASSERT_EQ(jac.rows(), (4 + 2 * 4) * 7);
    ASSERT_EQ(jac.cols(), jac.rows());
    for (Eigen::Index k = 0; k < v.size(); ++k) {
      const double h = 1e-7 * (1.0 + std::abs(v[k]));
      Eigen::VectorXd p = v, m = v;
      p[k] += h;
      m[k] -= h;
      const Eigen::VectorXd fd = (hb.residual(p, x.phase_mode) - hb.residual(m, x.phase_mode)) / (2 * h);
      EXPECT_LT((fd - jac.col(k)).cwiseAbs().maxCoeff(), 1e-6 * (1.0 + jac.col(k).cwiseAbs().maxCoeff())) << "column " << k;
    }
  }
}

TEST(StripHarmonicBalance, WithTheReferenceStationsShapesAtEveryStationIsTheTwoModeHbn) {
  // A typical section seen by 3 stations that share its shapes is the reference-station model
  // exactly (strip_aeroelastic_system_test), stall included: the same discrete equations up to
  // the order of the sums, so the same solution to Newton's tolerance (1e-10 on the residual).
  // The report's wing as a typical section (its mass ratio, radius of gyration and frequencies,
  // both axes at mid-chord) with its stall set: a stalled cycle at 12 m/s (alpha 10.6 +- 2 deg).
  ModelDefinition d = testing::stall_flutter_wing(8.0);
  d.structure.kind = StructureKind::kTypicalSection;
  d.structure.section = TypicalSection{};
  d.structure.section.elastic_axis_a_h = 0.0;
  d.structure.section.static_unbalance_x_alpha = 0.0;
  d.structure.section.frequency_ratio = 0.175;
  d.structure.section.mass_ratio_mu = 15.0;
  d.structure.section.pitch_frequency_rad_s = 154.6;
  const double speed = 12.0;
  HbnOptions options;
  options.harmonics = 4;
  const HarmonicBalanceN two_mode(d, speed, options);
  const StripStructure uniform = uniform_strip_structure(build_structural_model(d), d.semi_chord_m(), 3);
  const StripHarmonicBalance strip(uniform, d.aero, d.root_angle_rad, speed, options);
  // A start on the stalled cycle: the two-mode HB-N from the time domain's cycle.
  Disturbance disturbance;
  disturbance.q << 0.02, 0.0;
  const SimulationSummary td = simulate(d, speed, disturbance, testing::tight_options(200.0));
  ASSERT_EQ(td.outcome, Outcome::kLimitCycle) << td.FullReport();
  const HbnResult a = two_mode.solve(two_mode.guess_from_samples(td.cycle.samples, td.cycle.reduced_frequency));
  ASSERT_TRUE(a.converged()) << a.FullReport();
  // The same start for the strip solver, phase on q2 as HarmonicBalanceN's.
  StripHbnSolution guess;
  guess.harmonics = 4;
  guess.phase_mode = 1;
  guess.omega = a.solution.omega * 1.001;
  guess.q = {a.solution.q1 * 1.01, a.solution.q2 * 0.99};
  guess.cl2.assign(3, a.solution.cl2);
  guess.cm2.assign(3, a.solution.cm2);
  const StripHbnResult b = strip.solve(guess);
  ASSERT_TRUE(b.converged()) << b.FullReport();
  EXPECT_NEAR(b.frequency_hz / a.frequency_hz, 1.0, 1e-10);
  EXPECT_NEAR(b.modal_amplitudes[0] / a.q1_amplitude, 1.0, 1e-10);
  EXPECT_NEAR(b.modal_amplitudes[1] / a.q2_amplitude, 1.0, 1e-10);
  EXPECT_NEAR(b.solution.q[0][0], a.solution.q1[0], 1e-10 * std::abs(a.solution.q1[0]));
  for (int s = 0; s < 3; ++s) {
    EXPECT_NEAR(b.station_alpha_amplitude_deg[s], a.alpha_amplitude_deg, 1e-9 * a.alpha_amplitude_deg);
    EXPECT_NEAR((b.solution.cl2[s] - a.solution.cl2).cwiseAbs().maxCoeff(), 0.0, 1e-10);
  }
}


TEST(StripHarmonicBalance, ConvergesToTheSettledTimeDomainCycleOfAnEightStationStallCase) {
  // cases/stall-flutter-strip.toml (2 + 2 modes) at 8 stations and 12 m/s: the settled cycle at
  // CVODE 1e-10 / 1e-12 (settled to 1e-9 from cycle to cycle) against HB-N climbing N = 1, 2,
  // 4, 8, 16 from its samples. The issue asks 1e-6 in frequency and 1e-4 in the modal
  // first harmonics by N = 16; the time domain's own error is ~1e-9, far below.
  const Case c = strip_case(8);
  const double speed = 12.0;
  const StripCycle td =
      settled_strip_cycle(*c.strip, c.model.aero, c.model.root_angle_rad, speed, testing::tight_options(120.0));
  ASSERT_EQ(td.summary.outcome, Outcome::kLimitCycle) << td.summary.FullReport();
  ASSERT_TRUE(td.samples.usable) << td.samples.message;
  // The time domain's first harmonics, from its samples' spectrum (phase-free amplitudes).
  std::vector<double> td_amplitude;
  for (int k = 0; k < 4; ++k) {
    const Eigen::VectorXd column = td.samples.q.col(k);
    const SignalSpectrum spectrum = periodic_spectrum(std::span<const double>(column.data(), column.size()), 1, 1);
    ASSERT_TRUE(spectrum.usable());
    td_amplitude.push_back(spectrum.harmonics[0].amplitude);
  }
  StripHbnSolution x;
  std::vector<double> frequency_error, amplitude_error;
  for (int n : {1, 2, 4, 8, 16}) {
    HbnOptions options;
    options.harmonics = n;
    const StripHarmonicBalance hb(*c.strip, c.model.aero, c.model.root_angle_rad, speed, options);
    const StripHbnSolution start = n == 1 ? hb.guess_from_samples(td.samples) : x.resized(n);
    const StripHbnResult r = hb.solve(start);
    ASSERT_TRUE(r.converged()) << r.FullReport();
    x = r.solution;
    frequency_error.push_back(std::abs(r.frequency_hz / td.summary.cycle.frequency_hz - 1.0));
    double worst = 0.0;
    std::string modes;
    for (int k = 0; k < 4; ++k) {
      const double e = std::abs(r.modal_amplitudes[k] / td_amplitude[k] - 1.0);
      worst = std::max(worst, e);
      modes += fmt::format(" {:.2e}", e);
    }
    amplitude_error.push_back(worst);
    // The measured errors, in the XML report (--gtest_output=xml), for the docs.
    RecordProperty(fmt::format("N{}_frequency_error", n), fmt::format("{:.2e}", frequency_error.back()));
    RecordProperty(fmt::format("N{}_modal_amplitude_errors", n), modes);
  }
  EXPECT_LT(frequency_error.back(), 1e-6) << "by N = 16";
  EXPECT_LT(amplitude_error.back(), 1e-4) << "by N = 16";
  // One harmonic is far off (the stall parts' higher harmonics matter): the climb is real.
  EXPECT_GT(amplitude_error.front(), 10.0 * amplitude_error.back());
}

TEST(StripHarmonicBalance, StateAtPhaseSatisfiesTheStructureAndLagEquationsOfTheTimeDomain) {
  // The structure and lag equations are linear, so a truncated HB-N solution satisfies them
  // pointwise: the system's own right-hand side at state_at_phase(psi) gives the accelerations
  // and lag rates that omega d/dpsi of state_at_phase gives (central differences in psi, step
  // 1e-4: truncation ~1e-9 of the first harmonic).
  // The case's wing at 12 m/s, and the same wing tapered 2:1 (each station's lag with its rho_s)
  // at 1.2 times its stall onset, where it has a stable stall cycle too.
  const Case c = strip_case(4);
  const StripStructure tapered = testing::strip_of(
      testing::modal_wing_with_chord(c.model, testing::linear_taper(c.model, 0.5)), c.model, c.model.semi_chord_m(), 4);
  const StallOnset onset = strip_stall_onset_speed(tapered, c.model.aero, c.model.root_angle_rad, 100.0);
  ASSERT_TRUE(onset.found()) << onset.message;
  for (const auto& [structure, speed] : {std::pair<const StripStructure&, double>{*c.strip, 12.0},
                                         std::pair<const StripStructure&, double>{tapered, 1.2 * onset.speed_m_s}}) {
    SCOPED_TRACE(&structure == &tapered ? "tapered 2:1" : "constant chord");
    const StripCycle td =
        settled_strip_cycle(structure, c.model.aero, c.model.root_angle_rad, speed, testing::tight_options(120.0));
    ASSERT_TRUE(td.samples.usable) << td.summary.FullReport();
    HbnOptions options;
    options.harmonics = 6;
    const StripHarmonicBalance hb(structure, c.model.aero, c.model.root_angle_rad, speed, options);
    const StripHbnResult r = hb.solve(hb.guess_from_samples(td.samples));
    ASSERT_TRUE(r.converged()) << r.FullReport();
    StripAeroelasticSystem system(structure, c.model.aero, c.model.root_angle_rad, speed);
    const double h = 1e-4;
    for (double psi : {0.0, 1.0, 2.5, 4.0}) {
      std::vector<double> y = hb.state_at_phase(r.solution, psi);
      ASSERT_EQ(y.size(), system.state_size());
      const std::vector<double> plus = hb.state_at_phase(r.solution, psi + h), minus = hb.state_at_phase(r.solution, psi - h);
      system.set_regions_from_state(0.0, y);
      std::vector<double> ydot(y.size());
      ASSERT_TRUE(system.rhs(0.0, y, ydot));
      double scale = 0.0;
      for (double v : ydot) scale = std::max(scale, std::abs(v));
      for (std::size_t i = 0; i < y.size(); ++i) {
        const bool stall_rate = i >= system.index_cl2(0) && (i - system.index_cl2(0)) % 2 == 1;
        if (stall_rate) continue;  // Cz2'' is the AFT-balanced equation, not satisfied pointwise
        const double fd = r.solution.omega * (plus[i] - minus[i]) / (2 * h);
        EXPECT_NEAR(ydot[i], fd, 1e-7 * scale) << "state " << i << " at psi = " << psi;
      }
    }
  }
}

TEST(StripHarmonicBalance, UnstalledItsStructureRowsVanishAtTheEigenvalueFlutterPoint) {
  // Below stall (root angle 0, an amplitude of 1e-3: no station reaches 10 deg) the stall parts
  // vanish and the structure rows are G(k) Q = 0: at find_flutter_speed's point the flutter
  // eigenvector of the strip system's state matrix (an independent computation: eigenvalues of
  // the first-order system, not the frequency-domain G) must solve them, to the eigenvalue's
  // distance from the imaginary axis; 1 % off in frequency it must not.
  // The case's wing and the same wing tapered 2:1 (G(nu) with each station's C(i nu rho_s)
  // against the time domain's station lags).
  const Case c = strip_case(16);
  const StripStructure tapered = testing::strip_of(
      testing::modal_wing_with_chord(c.model, testing::linear_taper(c.model, 0.5)), c.model, c.model.semi_chord_m(), 16);
  for (const StripStructure* structure : {c.strip.get(), &tapered}) {
    SCOPED_TRACE(structure == &tapered ? "tapered 2:1" : "constant chord");
    const FlutterSearch flutter = find_flutter_speed(*structure, c.model.aero, 1.0, 100.0);
    ASSERT_TRUE(flutter.found()) << flutter.message;
    const double speed = flutter.speed_m_s;
    StripAeroelasticSystem system(*structure, c.model.aero, 0.0, speed);
    const Eigen::ComplexEigenSolver<Eigen::MatrixXd> eigen(system.linear_state_matrix());
    Eigen::Index best = -1;  // the oscillatory root nearest the imaginary axis
    for (Eigen::Index i = 0; i < eigen.eigenvalues().size(); ++i) {
      const std::complex<double> l = eigen.eigenvalues()[i];
      if (l.imag() > 1e-9 && (best < 0 || std::abs(l.real()) < std::abs(eigen.eigenvalues()[best].real()))) best = i;
    }
    ASSERT_GE(best, 0);
    const std::complex<double> lambda = eigen.eigenvalues()[best];
    const double omega = lambda.imag();
    EXPECT_LT(std::abs(lambda.real()), 1e-6 * omega);
    EXPECT_NEAR(omega * speed / c.model.semi_chord_m() / (2.0 * std::numbers::pi), flutter.frequency_hz,
                1e-6 * flutter.frequency_hz);
    Eigen::VectorXcd mode = eigen.eigenvectors().col(best).head(4);
    // q = Re(Q e^{i psi}) with the phase on q1 (Re Q_1 = 0) and max |Q| = 1e-3.
    mode *= std::complex<double>(0.0, 1.0) * std::abs(mode[0]) / mode[0];
    mode *= 1e-3 / mode.cwiseAbs().maxCoeff();
    HbnOptions options;
    options.harmonics = 2;
    const StripHarmonicBalance hb(*structure, c.model.aero, 0.0, speed, options);
    StripHbnSolution x;
    x.harmonics = 2;
    x.phase_mode = 0;
    x.omega = omega;
    for (int k = 0; k < 4; ++k) {
      FourierCoefficients q = FourierCoefficients::Zero(5);
      q[1] = mode[k].real();
      q[2] = -mode[k].imag();
      x.q.push_back(q);
    }
    x.cl2.assign(16, FourierCoefficients::Zero(5));
    x.cm2.assign(16, FourierCoefficients::Zero(5));
    for (const FourierCoefficients& a : hb.alpha_coefficients(x)) ASSERT_LT(std::abs(a[0]) + std::hypot(a[1], a[2]), 0.1);
    const double at = hb.residual(hb.pack_unknowns(x), 0).cwiseAbs().maxCoeff();
    x.omega *= 1.01;
    const double off = hb.residual(hb.pack_unknowns(x), 0).cwiseAbs().maxCoeff();
    EXPECT_LT(at, 1e-5 * off) << at << " vs " << off;
  }
}

TEST(StripHarmonicBalance, InvalidOptionsTheFrozenLawAndAMismatchedGuessAreRefusedSayingWhy) {
  const Case c = strip_case(4);
  HbnOptions bad;
  bad.harmonics = 0;
  const StripHarmonicBalance a(*c.strip, c.model.aero, c.model.root_angle_rad, 12.0, bad);
  std::string why;
  EXPECT_FALSE(a.valid(&why));
  const StripHbnResult ra = a.solve(StripHbnSolution{});
  EXPECT_EQ(ra.termination, HbTermination::kInvalidOptions);
  EXPECT_NE(ra.message.find("HbnOptions::harmonics = 0 must be at least 1"), std::string::npos) << ra.message;
  HbnOptions frozen;
  frozen.frozen_coefficients = true;
  const StripHarmonicBalance b(*c.strip, c.model.aero, c.model.root_angle_rad, 12.0, frozen);
  EXPECT_FALSE(b.valid(&why));
  EXPECT_NE(why.find("HbnOptions::frozen_coefficients = true must be false for strip theory"), std::string::npos) << why;
  const StripHarmonicBalance ok(*c.strip, c.model.aero, c.model.root_angle_rad, 12.0, HbnOptions{});
  StripHbnSolution two_modes;
  two_modes.q.assign(2, FourierCoefficients::Zero(11));
  const StripHbnResult rc = ok.solve(two_modes);
  EXPECT_EQ(rc.termination, HbTermination::kInvalidInput);
  EXPECT_NE(rc.message.find("has 2 modes (phase mode 0) for a structure of 4"), std::string::npos) << rc.message;
  // Samples that resolve no harmonic give an empty guess, which solve refuses the same way.
  EXPECT_TRUE(ok.guess_from_samples(StripCycleSamples{}).q.empty());
}

class StripHbCliTest : public testing::CliRunnerTest {
 protected:
  StripHbCliTest() : CliRunnerTest("stallflutter_strip_hb_cli_test_") {}
};

TEST_F(StripHbCliTest, HbnOnAStripCaseMeetsTheTimeDomainAndWritesEveryStation) {
  // The shipped 2 + 2-mode wing at 4 stations: HB-8 from the case's own settled cycle (CVODE
  // 1e-8) against `simulate` of the same case. HB-8's truncation is ~1e-5 on the two-mode wing
  // (section 8.2 of docs/model.md) and the case's cycle is settled to 1e-5: 1e-4 relative.
  const std::string strip = testing::shipped_case("stall-flutter-strip.toml");
  const std::vector<std::string> set = {"--set", "aero.strip_stations=4"};
  std::vector<std::string> hb = {"hb", strip, "--method", "hbn", "--speed", "12", "--harmonics", "8",
                                 "--out", (dir_ / "stations.csv").string()};
  hb.insert(hb.end(), set.begin(), set.end());
  const nlohmann::json h = run_json(hb);
  std::vector<std::string> sim = {"simulate", strip, "--speed", "12"};
  sim.insert(sim.end(), set.begin(), set.end());
  const nlohmann::json td = run_json(sim);
  ASSERT_EQ(td["outcome"], "limit_cycle");
  ASSERT_TRUE(h["converged"].get<bool>()) << h.dump();
  EXPECT_EQ(h["harmonics"], 8);
  EXPECT_EQ(h["strip_modes"], 4);
  EXPECT_EQ(h["strip_stations"], 4);
  EXPECT_NEAR(h["frequency_hz"].get<double>() / td["frequency_hz"].get<double>(), 1.0, 1e-4);
  EXPECT_NEAR(h["q1_amplitude"].get<double>() / td["q1_amplitude"].get<double>(), 1.0, 1e-4);
  EXPECT_NEAR(h["q2_amplitude"].get<double>() / td["q2_amplitude"].get<double>(), 1.0, 1e-4);
  ASSERT_EQ(h["modal_amplitudes"].size(), 4u);
  ASSERT_EQ(h["station_alpha_amplitudes_deg"].size(), 4u);
  EXPECT_EQ(h["tip_alpha_amplitude_deg"], h["station_alpha_amplitudes_deg"][3]);
  const testing::Csv csv = testing::read_csv(dir_ / "stations.csv");
  EXPECT_EQ(csv.header, "station,xi,alpha_mean_deg,alpha_amplitude_deg");
  ASSERT_EQ(csv.rows.size(), 4u);
  EXPECT_NEAR(testing::number(csv.rows[3][3]), h["tip_alpha_amplitude_deg"].get<double>(),
              1e-9 * h["tip_alpha_amplitude_deg"].get<double>());
}

TEST_F(StripHbCliTest, HbnIsRefusedWithoutASpeedOnATwoModeCaseAndAnUnknownMethodNamesTheFlag) {
  const std::string strip = testing::shipped_case("stall-flutter-strip.toml");
  run_failing({"hb", strip, "--method", "hbn", "--amplitude", "0.1"}, 2, "give --speed U");
  run_failing({"hb", strip, "--method", "hbn", "--speed", "12", "--harmonics", "0"}, 2, "--harmonics 0");
  run_failing({"hb", strip, "--method", "hb2", "--speed", "12"}, 2, "--method hb2: must be hb1");
  run_failing({"hb", strip, "--method", "hbn", "--speed", "12", "--listing-constants"}, 2, "--listing-constants");
  run_failing({"hb", testing::shipped_case("stall-flutter-lco.toml"), "--method", "hbn", "--speed", "12"}, 2,
              "hb --method hbn runs strip-theory cases");
  run_failing({"hb", strip, "--speed", "12"}, 2, "use hb --method hbn --speed U");
}

}  // namespace
}  // namespace stallflutter
