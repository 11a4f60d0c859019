#include "harmonic/hbn_at_amplitude.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <complex>
#include <numbers>

#include "harmonic/report_harmonic_balance.hpp"
#include "model/aeroelastic_system.hpp"
#include "model/linear_stability.hpp"
#include "model/static_equilibrium.hpp"
#include "numerics/damped_newton.hpp"

namespace stallflutter {
namespace {

HbnResult refused(HbTermination termination, std::string why) {
  HbnResult r;
  r.termination = termination;
  r.message = std::move(why);
  return r;
}

}  // namespace

HbnResult solve_hbn_at_amplitude(const ModelDefinition& definition, double speed_guess_m_s, const HbnSolution& guess,
                                 double q2_amplitude, const HbnOptions& options) {
  if (!(q2_amplitude > 0.0) || !std::isfinite(q2_amplitude)) {
    return refused(HbTermination::kInvalidInput,
                   fmt::format("the prescribed q2 amplitude {} must be positive and finite", q2_amplitude));
  }
  if (!(speed_guess_m_s > 0.0) || !std::isfinite(speed_guess_m_s)) {
    return refused(HbTermination::kInvalidInput,
                   fmt::format("the speed guess {} m/s must be positive and finite", speed_guess_m_s));
  }
  const HarmonicBalanceN hbn(definition, speed_guess_m_s, options);
  std::string why;
  if (!hbn.valid(&why)) return refused(HbTermination::kInvalidOptions, why);
  if (guess.q1.size() == 0) return refused(HbTermination::kInvalidInput, "the guess has no coefficients");

  // y = (v, U) with v = pack_unknowns; q2's b1 sits at width + 2 (q2's block starts at width,
  // its a1 slot holds k). x = y without that entry: 4 width unknowns for 4 width equations.
  Eigen::VectorXd v = hbn.pack_unknowns(guess);
  const Eigen::Index m = v.size(), width = m / 4, fixed = width + 2;
  v[fixed] = q2_amplitude;
  auto y_of = [&](const Eigen::VectorXd& x) {
    Eigen::VectorXd y(m + 1);
    y.head(fixed) = x.head(fixed);
    y[fixed] = q2_amplitude;
    y.tail(m - fixed) = x.tail(m - fixed);  // the rest of v, then U
    return y;
  };
  Eigen::VectorXd x(m);
  x.head(fixed) = v.head(fixed);
  x.segment(fixed, m - fixed - 1) = v.tail(m - fixed - 1);
  x[m - 1] = speed_guess_m_s;

  Eigen::MatrixXd full;  // the Jacobian computed with the last residual
  DampedNewtonProblem problem;
  problem.residual = [&](const Eigen::VectorXd& z, Eigen::VectorXd& f) {
    if (!(z[m - 1] > 0.0)) return false;  // no speed at or below zero
    hbn.residual_with_speed(y_of(z), f, &full);
    return f.size() == m;
  };
  problem.jacobian = [&](const Eigen::VectorXd&, Eigen::MatrixXd& jac) {
    jac.resize(m, m);
    jac.leftCols(fixed) = full.leftCols(fixed);
    jac.rightCols(m - fixed) = full.rightCols(m - fixed);
    return true;
  };
  DampedNewtonOptions newton;
  newton.max_iterations = options.max_iterations;
  newton.residual_tolerance = options.residual_tolerance;
  newton.step_tolerance = options.step_tolerance;
  newton.factorization = DampedNewtonOptions::Factorization::kPartialPivLu;
  const DampedNewtonSummary summary = solve_damped_newton(newton, problem, x);
  if (!summary.converged()) {
    HbnResult r = refused(hb_termination(summary.termination),
                          fmt::format("HB-{} at the q2 amplitude {:.6g} (speed unknown): {}", options.harmonics,
                                      q2_amplitude, summary.message));
    r.iterations = summary.iterations;
    r.residual_norm = summary.residual_norm;
    r.step_norm = summary.step_norm;
    return r;
  }
  // The converged point, described at its own speed by the fixed-speed solver (which starts on
  // the solution: at most one more Newton step).
  const Eigen::VectorXd y = y_of(x);
  const HarmonicBalanceN at(definition, y[m], options);
  HbnResult r = at.solve(at.unpack_unknowns(y.head(m)));
  r.iterations += summary.iterations;
  if (r.converged()) {
    r.message = fmt::format("HB-{} at the q2 amplitude {:.6g}: {:.8g} m/s, {:.6g} Hz ({} Newton steps)",
                            options.harmonics, q2_amplitude, r.speed_m_s, r.frequency_hz, r.iterations);
  }
  return r;
}

HbnResult solve_hbn_from_hopf_point(const ModelDefinition& definition, double low_m_s, double high_m_s,
                                    double q2_amplitude, const HbnOptions& options) {
  const FlutterSearch flutter = find_flutter_speed(definition, low_m_s, high_m_s, {.samples = 400});
  if (!flutter.found()) return refused(HbTermination::kInvalidInput, "no linear flutter point: " + flutter.message);
  AeroelasticSystem at(definition, flutter.speed_m_s);
  const StaticEquilibrium eq = solve_static_equilibrium(at, 0.5 * std::numbers::pi);
  if (!eq.found()) {
    return refused(HbTermination::kInvalidInput,
                   fmt::format("no static equilibrium at the flutter speed {:.6g} m/s: {}", flutter.speed_m_s, eq.message));
  }
  // The flutter mode: the structure and lag block of the state matrix about the equilibrium as
  // find_flutter_speed takes it (the stall oscillators are undriven about an unstalled
  // equilibrium), its root nearest i omega_H.
  const auto n = static_cast<Eigen::Index>(at.index_cl2());
  const Eigen::EigenSolver<Eigen::MatrixXd> eig(linear_state_matrix_about_equilibrium(at).topLeftCorner(n, n));
  const double omega_tau = 2.0 * std::numbers::pi * flutter.frequency_hz * at.seconds_per_tau();
  const std::complex<double> target(0.0, omega_tau);
  Eigen::Index best = 0;
  for (Eigen::Index i = 1; i < eig.eigenvalues().size(); ++i) {
    if (std::abs(eig.eigenvalues()[i] - target) < std::abs(eig.eigenvalues()[best] - target)) best = i;
  }
  // q = Re(V e^{i k tau}) with V scaled so that q2 = A sin(k tau): V_2 = -i A. Then
  // q1 = Re(V_1) cos + (-Im V_1) sin.
  const Eigen::VectorXcd mode =
      eig.eigenvectors().col(best) * (std::complex<double>(0.0, -q2_amplitude) / eig.eigenvectors()(1, best));
  Hb1State s;
  s.q10 = eq.q[0];
  s.q20 = eq.q[1];
  s.q1c = mode[0].real();
  s.q1s = -mode[0].imag();
  s.q2s = q2_amplitude;
  s.reduced_frequency = omega_tau;
  const HarmonicBalanceN hbn(definition, flutter.speed_m_s, options);
  std::string why;
  if (!hbn.valid(&why)) return refused(HbTermination::kInvalidOptions, why);
  HbnResult r = solve_hbn_at_amplitude(definition, flutter.speed_m_s, hbn.guess_from_report(s), q2_amplitude, options);
  r.message += fmt::format(" (from the flutter mode at {:.8g} m/s, {:.6g} Hz)", flutter.speed_m_s, flutter.frequency_hz);
  return r;
}

}  // namespace stallflutter
