#include "harmonic/report_harmonic_balance.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <fmt/format.h>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "harmonic/aero_transfer.hpp"
#include "model/linear_stability.hpp"
#include "model/static_equilibrium.hpp"
#include "numerics/angles.hpp"
#include "numerics/bracketing.hpp"
#include "numerics/damped_newton.hpp"

namespace stallflutter {

namespace {

// Positions in the vector of all eight harmonic quantities.
enum Slot { kQ10, kQ20, kQ1s, kQ1c, kQ2s, kQ2c, kK, kKa };

using Complex = std::complex<double>;
double real_part(double x) { return x; }
double real_part(const Complex& x) { return x.real(); }

// The listing's phase of the stall crossing: asin of the penetration, clamped at +-pi/2.
template <class T>
T crossing_phase(const T& penetration, double half_pi_clamp) {
  if (real_part(penetration) > 1.0) return T(half_pi_clamp);
  if (real_part(penetration) < -1.0) return T(-half_pi_clamp);
  using std::asin;
  return asin(penetration);
}

// Mean and sin(phi) component of the break-point deviation for alpha = a0 + av sin(phi):
// the report's (2.41)-(2.42) for the positive branch plus Appendix 1's negative branch.
template <class T>
void deviation_harmonics(const T& a0, const T& av, double alpha1, double slope, double pi_c,
                         double half_pi_c, double half_pi_clamp, T& mean, T& first) {
  using std::cos;
  using std::sin;
  const T pent = (alpha1 - a0) / av;
  const T pent2 = (-alpha1 - a0) / av;
  const T phi1 = crossing_phase(pent, half_pi_clamp);
  const T phi1t = crossing_phase(pent2, half_pi_clamp);
  const T scale = slope * av / pi_c;
  mean = scale * (-pent * (half_pi_c - phi1) + cos(phi1)) - scale * (pent2 * (half_pi_c + phi1t) + cos(phi1t));
  first = scale * ((half_pi_c - phi1) - 0.5 * sin(2.0 * phi1)) -
          scale * (-(half_pi_c + phi1t) - 0.5 * sin(2.0 * phi1t));
}

// First harmonic (sine, cosine in phi) of the stall part, with r's frozen at the mean deviation.
template <class T>
void stall_response(const OneraStallCoefficients& r, const T& dc0, const T& dcs1, const T& k, T& a, T& b) {
  const T dc2 = dc0 * dc0;
  const T r1 = r.r10 + r.r12 * dc2;
  const T root = r.r20 + r.r22 * dc2;
  const T r2 = root * root;
  const T r3 = (r.r30 + r.r32 * dc2) * r2;
  const T k1 = r2 - k * k, k2 = r1 * k;
  const T rs = -r2 * dcs1, rc = -r3 * k * dcs1;
  const T det = k1 * k1 + k2 * k2;
  a = (k1 * rs + k2 * rc) / det;
  b = (k1 * rc - k2 * rs) / det;
}

}  // namespace

DeviationHarmonics break_point_harmonics(double alpha0, double alpha_v, double stall_angle,
                                         double slope, bool listing_constants) {
  const double pi_c = listing_constants ? 3.14159 : std::numbers::pi;
  const double half_pi_c = listing_constants ? 1.571 : 0.5 * std::numbers::pi;
  DeviationHarmonics h;
  deviation_harmonics(alpha0, alpha_v, stall_angle, slope, pi_c, half_pi_c, 0.5 * pi_c, h.mean, h.first_sine);
  return h;
}

const char* to_string(HbTermination t) {
  switch (t) {
    case HbTermination::kConverged: return "converged";
    case HbTermination::kNoConvergence: return "no_convergence";
    case HbTermination::kSingularJacobian: return "singular_jacobian";
    case HbTermination::kLineSearchFailed: return "line_search_failed";
    case HbTermination::kTrivialSolution: return "trivial_solution";
    case HbTermination::kNonphysical: return "nonphysical_solution";
    case HbTermination::kNonFinite: return "non_finite";
    case HbTermination::kInvalidInput: return "invalid_input";
    case HbTermination::kInvalidOptions: return "invalid_options";
  }
  return "invalid_input";
}

HbTermination hb_termination(DampedNewtonTermination t) {
  switch (t) {
    case DampedNewtonTermination::kConverged: return HbTermination::kConverged;
    case DampedNewtonTermination::kMaxIterations: return HbTermination::kNoConvergence;
    case DampedNewtonTermination::kLineSearchFailed: return HbTermination::kLineSearchFailed;
    case DampedNewtonTermination::kDiverged: return HbTermination::kNoConvergence;
    case DampedNewtonTermination::kSingularJacobian: return HbTermination::kSingularJacobian;
    case DampedNewtonTermination::kNonFiniteResidual: return HbTermination::kNonFinite;
    case DampedNewtonTermination::kEvaluationFailed: return HbTermination::kNonFinite;
    case DampedNewtonTermination::kInvalidOptions: return HbTermination::kInvalidOptions;
  }
  return HbTermination::kInvalidOptions;
}

namespace {
// HB-1's Newton: full pivoting (the 6 x 6 system mixes amplitudes and frequencies), up to 20
// step halvings.
DampedNewtonOptions newton_options(const HarmonicBalanceOptions& options) {
  return {.max_iterations = options.max_iterations,
          .residual_tolerance = options.residual_tolerance,
          .step_tolerance = options.step_tolerance,
          .line_search = options.line_search,
          .max_halvings = 20,
          .factorization = DampedNewtonOptions::Factorization::kFullPivLu,
          .min_rcond = 1e-14};
}
}  // namespace

bool HarmonicBalanceOptions::IsValid(std::string* why) const {
  return newton_options(*this).IsValid(why, "HarmonicBalanceOptions");
}

ReportHarmonicBalance::ReportHarmonicBalance(const ModelDefinition& definition, double alpha_limit_rad)
    : definition_(definition),
      system_(definition, 1.0),
      omega_a_(definition.torsion_frequency_rad_s()),
      semi_chord_(definition.semi_chord_m()),
      divergence_speed_m_s_(divergence_speed(definition)),
      alpha_limit_rad_(alpha_limit_rad) {}

HbSanity hb_sanity(double speed_m_s, double alpha_mean_deg, double divergence_speed_m_s, double alpha_limit_deg) {
  HbSanity s;
  s.divergence_speed_m_s = divergence_speed_m_s;
  s.alpha_limit_deg = alpha_limit_deg;
  s.beyond_divergence = speed_m_s > divergence_speed_m_s;
  s.mean_alpha_past_limit = std::abs(alpha_mean_deg) > alpha_limit_deg;
  return s;
}

std::string HbSanity::warning(double speed_m_s, double alpha_mean_deg) const {
  std::vector<std::string> parts;
  if (beyond_divergence) {
    parts.push_back(fmt::format("its speed {:.6g} m/s is beyond the static divergence speed {:.6g} m/s",
                                speed_m_s, divergence_speed_m_s));
  }
  if (mean_alpha_past_limit) {
    parts.push_back(fmt::format("its mean alpha {:.6g} deg is past the alpha limit +-{:.6g} deg", alpha_mean_deg,
                                alpha_limit_deg));
  }
  if (parts.empty()) return {};
  return fmt::format("the solution lies outside the model's validity: {}", fmt::join(parts, "; "));
}

template <class T>
void ReportHarmonicBalance::evaluate(const std::array<T, 8>& v, bool listing_constants,
                                     std::array<T, 6>& f) const {
  using std::sqrt;
  const StructuralModel& s = system_.structure();
  const T k = v[kK];
  const T b_over_u = v[kKa] / omega_a_;  // ka = omega_a b / U
  const T q0[2] = {v[kQ10], v[kQ20]};
  const T qs[2] = {v[kQ1s], v[kQ2s]};
  const T qc[2] = {v[kQ1c], v[kQ2c]};

  // Angle of attack at the reference station: alpha = theta - h_qc'.
  const Eigen::Vector2d& tr = s.theta_reference;
  const Eigen::Vector2d& hr = s.h_reference;
  const T alpha0 = definition_.root_angle_rad + tr[0] * q0[0] + tr[1] * q0[1];
  const T alpha_s = tr[0] * qs[0] + tr[1] * qs[1] + k * (hr[0] * qc[0] + hr[1] * qc[1]);
  const T alpha_c = tr[0] * qc[0] + tr[1] * qc[1] - k * (hr[0] * qs[0] + hr[1] * qs[1]);
  const T alpha_v = sqrt(alpha_s * alpha_s + alpha_c * alpha_c);

  const double pi_c = listing_constants ? 3.14159 : std::numbers::pi;
  const double half_pi_c = listing_constants ? 1.571 : 0.5 * std::numbers::pi;
  const PolarDefinition& polar = definition_.aero.polar;
  T dcl0, dcls1, dcm0, dcms1;
  deviation_harmonics(alpha0, alpha_v, polar.stall_angle_rad, polar.lift_deviation_slope, pi_c,
                      half_pi_c, 0.5 * pi_c, dcl0, dcls1);
  deviation_harmonics(alpha0, alpha_v, polar.stall_angle_rad, polar.moment_deviation_slope, pi_c,
                      half_pi_c, 0.5 * pi_c, dcm0, dcms1);
  T al, bl, am, bm;
  stall_response(definition_.aero.stall, dcl0, dcls1, k, al, bl);
  stall_response(definition_.aero.stall, dcm0, dcms1, k, am, bm);
  // Back from the phase of alpha to sin/cos of k tau ((2.65)-(2.66)).
  const T cs = alpha_s / alpha_v, cc = alpha_c / alpha_v;
  const T cl2_s = al * cs - bl * cc, cl2_c = al * cc + bl * cs;
  const T cm2_s = am * cs - bm * cc, cm2_c = am * cc + bm * cs;

  const Eigen::Vector2d& hl = system_.stall_lift_vector();
  const Eigen::Vector2d& hm = system_.stall_moment_vector();
  const Eigen::Vector2d& g_int = system_.static_aero_forcing();
  const Eigen::Matrix2d& gt = system_.static_aero_stiffness();
  Eigen::Matrix<T, 2, 2> zr, zi;
  structural_impedance(system_, k, b_over_u, zr, zi);
  for (int i = 0; i < 2; ++i) {
    // Mean: (K - A_s) q0 = g theta_R + int H CL2_0 + 2 int Theta CM2_0, with Cz2_0 = -dCz0.
    T mean = -g_int[i] * definition_.root_angle_rad + hl[i] * dcl0 + hm[i] * dcm0;
    T f_sin = -hl[i] * cl2_s - hm[i] * cm2_s;
    T f_cos = -hl[i] * cl2_c - hm[i] * cm2_c;
    for (int j = 0; j < 2; ++j) {
      mean += (s.stiffness_omega(i, j) * b_over_u * b_over_u - gt(i, j)) * q0[j];
      // (Zr + i Zi)(qc - i qs): cosine part Zr qc + Zi qs, sine part Zr qs - Zi qc.
      f_sin += zr(i, j) * qs[j] - zi(i, j) * qc[j];
      f_cos += zr(i, j) * qc[j] + zi(i, j) * qs[j];
    }
    f[static_cast<std::size_t>(i)] = mean;
    f[static_cast<std::size_t>(2 + 2 * i)] = f_sin;
    f[static_cast<std::size_t>(3 + 2 * i)] = f_cos;
  }
}

std::array<double, 6> ReportHarmonicBalance::residual(const Hb1State& x, bool listing_constants) const {
  const std::array<double, 8> v = {x.q10, x.q20, x.q1s, x.q1c, x.q2s, x.q2c, x.reduced_frequency,
                                   x.torsional_reduced_frequency};
  std::array<double, 6> f{};
  evaluate(v, listing_constants, f);
  return f;
}

void ReportHarmonicBalance::describe(Hb1Result& r) const {
  const Hb1State& x = r.state;
  r.speed_m_s = x.torsional_reduced_frequency > 0 ? omega_a_ * semi_chord_ / x.torsional_reduced_frequency : 0.0;
  r.frequency_hz = r.speed_m_s * x.reduced_frequency / (2.0 * std::numbers::pi * semi_chord_);
  const StructuralModel& s = system_.structure();
  const Eigen::Vector2d q0(x.q10, x.q20), qs(x.q1s, x.q2s), qc(x.q1c, x.q2c);
  const double k = x.reduced_frequency;
  const double as = s.theta_reference.dot(qs) + k * s.h_reference.dot(qc);
  const double ac = s.theta_reference.dot(qc) - k * s.h_reference.dot(qs);
  r.alpha_mean_deg = (definition_.root_angle_rad + s.theta_reference.dot(q0)) * kDegPerRad;
  r.alpha_amplitude_deg = std::hypot(as, ac) * kDegPerRad;
  r.sanity = hb_sanity(r.speed_m_s, r.alpha_mean_deg, divergence_speed_m_s_, alpha_limit_rad_ * kDegPerRad);
}

Hb1Result ReportHarmonicBalance::solve(std::array<double, 8> v, const std::array<int, 6>& unknowns,
                                       const HarmonicBalanceOptions& options) const {
  Hb1Result result;
  auto finish = [&](HbTermination t, std::string why) {
    result.termination = t;
    result.message = std::move(why);
    result.state = Hb1State{v[kQ10], v[kQ20], v[kQ1s], v[kQ1c], v[kQ2s], v[kQ2c], v[kK], v[kKa]};
    describe(result);
    return result;
  };
  std::string why;
  if (!options.IsValid(&why)) return finish(HbTermination::kInvalidOptions, why);

  // The six unknowns x are slots of the eight harmonic quantities; the other two are fixed.
  auto with = [&](const Eigen::VectorXd& x) {
    std::array<double, 8> w = v;
    for (int j = 0; j < 6; ++j) w[static_cast<std::size_t>(unknowns[j])] = x[j];
    return w;
  };
  DampedNewtonProblem problem;
  problem.residual = [&](const Eigen::VectorXd& x, Eigen::VectorXd& f) {
    std::array<double, 6> r{};
    evaluate(with(x), options.listing_constants, r);
    f = Eigen::Map<const Eigen::Matrix<double, 6, 1>>(r.data());
    return true;
  };
  problem.jacobian = [&](const Eigen::VectorXd& x, Eigen::MatrixXd& jac) {
    // Exact Jacobian by complex step: F(x + i h e_j) = F(x) + i h J e_j + O(h^2).
    const std::array<double, 8> at = with(x);
    jac.resize(6, 6);
    for (int j = 0; j < 6; ++j) {
      std::array<Complex, 8> w;
      for (int m = 0; m < 8; ++m) w[static_cast<std::size_t>(m)] = at[static_cast<std::size_t>(m)];
      const double h = 1e-30 * std::max(1.0, std::abs(at[static_cast<std::size_t>(unknowns[j])]));
      w[static_cast<std::size_t>(unknowns[j])] += Complex(0.0, h);
      std::array<Complex, 6> fc;
      evaluate(w, options.listing_constants, fc);
      for (int i = 0; i < 6; ++i) jac(i, j) = fc[static_cast<std::size_t>(i)].imag() / h;
    }
    return true;
  };
  Eigen::VectorXd x(6);
  for (int j = 0; j < 6; ++j) x[j] = v[static_cast<std::size_t>(unknowns[j])];
  const DampedNewtonSummary summary = solve_damped_newton(newton_options(options), problem, x);
  v = with(x);
  result.iterations = summary.iterations;
  result.residual_norm = summary.residual_norm;
  result.step_norm = summary.step_norm;
  if (!summary.converged()) return finish(hb_termination(summary.termination), summary.message);
  if (v[kK] <= 0.0 || v[kKa] <= 0.0) {
    return finish(HbTermination::kNonphysical,
                  fmt::format("converged to a nonphysical solution (k = {:.6g}, ka = {:.6g})", v[kK], v[kKa]));
  }
  if (std::abs(v[kQ2s]) + std::abs(v[kQ1s]) + std::abs(v[kQ1c]) < 1e-9) {
    return finish(HbTermination::kTrivialSolution,
                  "converged to the trivial solution: the static equilibrium, no oscillation");
  }
  return finish(HbTermination::kConverged, summary.message);
}

namespace {
std::array<double, 8> as_vector(const Hb1State& g) {
  return {g.q10, g.q20, g.q1s, g.q1c, g.q2s, 0.0, g.reduced_frequency, g.torsional_reduced_frequency};
}
}  // namespace

Hb1Result ReportHarmonicBalance::solve_amplitude(double q2s, const Hb1State& guess,
                                                 const HarmonicBalanceOptions& options) const {
  if (!std::isfinite(q2s) || q2s == 0.0) {
    Hb1Result r;
    r.message = fmt::format("the prescribed torsion amplitude q2s = {} must be finite and non-zero", q2s);
    return r;
  }
  std::array<double, 8> v = as_vector(guess);
  v[kQ2s] = q2s;
  return solve(v, {kQ10, kQ20, kQ1s, kQ1c, kKa, kK}, options);
}

Hb1Result ReportHarmonicBalance::solve_speed(double speed_m_s, const Hb1State& guess,
                                             const HarmonicBalanceOptions& options) const {
  if (!std::isfinite(speed_m_s) || speed_m_s <= 0.0) {
    Hb1Result r;
    r.message = fmt::format("the speed {} m/s must be positive", speed_m_s);
    return r;
  }
  std::array<double, 8> v = as_vector(guess);
  v[kKa] = omega_a_ * semi_chord_ / speed_m_s;
  return solve(v, {kQ10, kQ20, kQ1s, kQ1c, kQ2s, kK}, options);
}

std::vector<Hb1Result> ReportHarmonicBalance::sweep_amplitudes(double from, double to, int count,
                                                               const Hb1State& guess,
                                                               const HarmonicBalanceOptions& options) const {
  std::vector<Hb1Result> out;
  if (std::string why; !options.IsValid(&why)) {
    Hb1Result refusal;
    refusal.termination = HbTermination::kInvalidOptions;
    refusal.message = why;
    return std::vector<Hb1Result>(static_cast<std::size_t>(std::max(count, 0)), refusal);
  }
  Hb1State start = guess;
  double done = from;  // amplitude of the last converged point (or the guess's)
  for (int i = 0; i < count; ++i) {
    const double target = count == 1 ? from : from + (to - from) * i / (count - 1);
    double at = done;
    Hb1Result r = approach(target, at, start, options);
    if (r.converged()) {
      done = target;
    } else {
      r.message += fmt::format(" (amplitude q2s = {:.6g} not reached from {:.6g} with 8 step halvings)", target, at);
    }
    out.push_back(r);
  }
  return out;
}

Hb1Result ReportHarmonicBalance::approach(double target, double& at, Hb1State& start,
                                          const HarmonicBalanceOptions& options) const {
  // Approach the target from the last converged amplitude, halving the step on failure.
  double step = target - at;
  Hb1Result r;
  for (int halvings = 0; halvings <= 8;) {
    const double next = (std::abs(target - at) <= std::abs(step)) ? target : at + step;
    r = solve_amplitude(next, start, options);
    if (r.converged()) {
      start = r.state;
      at = next;
      if (next == target) break;
    } else {
      step *= 0.5;
      ++halvings;
    }
    if (step == 0.0) break;
  }
  return r;
}

Hb1Result ReportHarmonicBalance::hopf_point_guess(double amplitude) const {
  Hb1Result r;
  const double ub = omega_a_ * semi_chord_;
  const double alpha_max = 0.5 * std::numbers::pi;
  // The equilibrium's linearisation at speed u, or why there is none: y' = f(y) differenced
  // about the steady state in its own region (the deviation is linear there).
  struct Linearisation {
    bool found = false;
    Eigen::Vector2d q = Eigen::Vector2d::Zero();
    Eigen::VectorXcd eigenvalues;
    Eigen::MatrixXcd eigenvectors;
  };
  auto linearise = [&](double u, bool vectors) {
    Linearisation l;
    AeroelasticSystem system(definition_, u);
    const StaticEquilibrium eq = solve_static_equilibrium(system, alpha_max);
    if (!eq.found()) return l;
    const std::vector<double> y0 = system.steady_state(eq.q);
    const std::size_t n = y0.size();
    Eigen::MatrixXd jac(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
    std::vector<double> y = y0, fp(n), fm(n);
    for (std::size_t j = 0; j < n; ++j) {
      // Central differences: the right-hand side is polynomial in the state within a region
      // (r's quadratic in the deviation), so the error is h^2 times its third derivatives.
      const double h = 1e-6 * std::max(1.0, std::abs(y0[j]));
      y[j] = y0[j] + h;
      system.rhs(0.0, y, fp);
      y[j] = y0[j] - h;
      system.rhs(0.0, y, fm);
      y[j] = y0[j];
      for (std::size_t i = 0; i < n; ++i) {
        jac(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = (fp[i] - fm[i]) / (2.0 * h);
      }
    }
    const Eigen::EigenSolver<Eigen::MatrixXd> eig(jac, vectors);
    l.found = true;
    l.q = eq.q;
    l.eigenvalues = eig.eigenvalues();
    if (vectors) l.eigenvectors = eig.eigenvectors();
    return l;
  };
  // Oscillatory roots (per tau): Im > 1e-9, counted once per pair.
  auto unstable_count = [](const Eigen::VectorXcd& lambda) {
    int count = 0;
    for (const Complex& z : lambda) count += z.imag() > 1e-9 && z.real() > 0.0 ? 1 : 0;
    return count;
  };
  // The oscillatory root nearest the imaginary axis (relative to its size), or -1.
  auto nearest_axis = [](const Eigen::VectorXcd& lambda) {
    Eigen::Index best = -1;
    for (Eigen::Index i = 0; i < lambda.size(); ++i) {
      if (lambda[i].imag() > 1e-9 &&
          (best < 0 || std::abs(lambda[i].real()) / std::abs(lambda[i]) < std::abs(lambda[best].real()) / std::abs(lambda[best]))) {
        best = i;
      }
    }
    return best;
  };
  // The first speed at which one more oscillatory root is unstable than at the start of the
  // search. A jump of the linearisation where the equilibrium changes polar region (at the stall
  // onset) can do that too, with no root on the axis: the search then goes on above it.
  double low = 0.02 * ub;
  const double high = 40.0 * ub;
  std::string why = "no oscillatory root of the equilibrium's linearisation crosses the imaginary axis";
  for (int searches = 0; searches < 8 && low < high; ++searches) {
    const Linearisation at_low = linearise(low, false);
    if (!at_low.found) {
      why = fmt::format("no static equilibrium at {:.6g} m/s", low);
      break;
    }
    const int baseline = unstable_count(at_low.eigenvalues);
    const BracketingResult crossing = find_first_crossing(
        [&](double u) {
          const Linearisation l = linearise(u, false);
          if (!l.found) return std::numeric_limits<double>::quiet_NaN();
          return unstable_count(l.eigenvalues) - baseline - 0.5;
        },
        low, high, flutter_scan_options({.samples = 400}, low, high));
    if (!crossing.found()) {
      why = crossing.termination == BracketingTermination::kNonFiniteValue
                ? fmt::format("no static equilibrium at {:.6g} m/s, and no Hopf point below", crossing.x_failed)
                : why;
      break;
    }
    const Linearisation l = linearise(crossing.high, true);
    const Eigen::Index best = nearest_axis(l.eigenvalues);
    // On the axis to the bisection's tolerance (the root's real part is O(tolerance |lambda|)).
    if (best < 0 || std::abs(l.eigenvalues[best].real()) > 1e-6 * std::abs(l.eigenvalues[best])) {
      why = fmt::format("the equilibrium changes polar region at {:.6g} m/s, where no root is on the axis",
                        crossing.root);
      low = crossing.high;
      continue;
    }
    const double u = crossing.root;
    const Complex lambda = l.eigenvalues[best];
    // q = Re(V e^{ik tau}): scale V so that Q2 = q2c - i q2s = -i amplitude.
    const Eigen::VectorXcd v = l.eigenvectors.col(best) * (Complex(0.0, -amplitude) / l.eigenvectors(1, best));
    r.state.q10 = l.q[0];
    r.state.q20 = l.q[1];
    r.state.q1c = v[0].real();
    r.state.q1s = -v[0].imag();
    r.state.q2s = amplitude;
    r.state.reduced_frequency = lambda.imag();
    r.state.torsional_reduced_frequency = ub / u;
    r.termination = HbTermination::kConverged;
    describe(r);
    r.message = fmt::format("Hopf point of the static equilibrium: {:.6g} m/s, {:.6g} Hz", u, r.frequency_hz);
    return r;
  }
  r.message = "no Hopf point of the static equilibrium: " + why;
  return r;
}

Hb1Result ReportHarmonicBalance::solve_amplitude_from_hopf_point(double q2s, const HarmonicBalanceOptions& options) const {
  if (std::string why; !options.IsValid(&why)) {
    Hb1Result refusal;
    refusal.termination = HbTermination::kInvalidOptions;
    refusal.message = why;
    return refusal;
  }
  const Hb1Result unit = hopf_point_guess(1.0);
  if (!unit.converged() || !std::isfinite(q2s) || q2s == 0.0) {
    // No Hopf point (or an amplitude solve_amplitude refuses): the cold start from the
    // unstalled flutter point, as before.
    const Hb1Result guess = linear_flutter_guess(q2s);
    if (!guess.converged()) return guess;
    Hb1Result r = solve_amplitude(q2s, guess.state, options);
    if (!unit.converged()) r.message += fmt::format(" (started cold from the linear flutter point: {})", unit.message);
    return r;
  }
  // Within half the margin from the mean alpha to the nearest stall angle (+-alpha_s) alpha
  // stays in one polar region, where HB-1 is the linearisation: the Hopf mode solves it.
  const double stall_deg = definition_.aero.polar.stall_angle_rad * kDegPerRad;
  const double margin_deg = std::min(std::abs(unit.alpha_mean_deg - stall_deg), std::abs(unit.alpha_mean_deg + stall_deg));
  const double per_unit = unit.alpha_amplitude_deg;
  const double linear_reach = per_unit > 0.0 ? 0.5 * margin_deg / per_unit : std::abs(q2s);
  double at = std::copysign(std::min(std::abs(q2s), std::max(linear_reach, 1e-6 * std::abs(q2s))), q2s);
  Hb1State start = hopf_point_guess(at).state;
  Hb1Result r = solve_amplitude(at, start, options);
  if (!r.converged()) {
    r.message += fmt::format(" (at q2s = {:.6g} from the Hopf point)", at);
    return r;
  }
  start = r.state;
  int steps = 1;
  while (at != q2s) {
    const double next = std::abs(q2s) <= kHopfContinuationRatio * std::abs(at) ? q2s : kHopfContinuationRatio * at;
    r = approach(next, at, start, options);
    ++steps;
    if (!r.converged()) {
      r.message += fmt::format(" (amplitude q2s = {:.6g} not reached from {:.6g} on the branch from the Hopf point)", next, at);
      return r;
    }
  }
  r.message += steps == 1 ? fmt::format(" (started at the Hopf point, {:.6g} m/s)", unit.speed_m_s)
                          : fmt::format(" (continued in amplitude from the Hopf point at {:.6g} m/s in {} steps)",
                                        unit.speed_m_s, steps);
  return r;
}

Hb1Result ReportHarmonicBalance::linear_flutter_guess(double amplitude) const {
  Hb1Result r;
  const double ub = omega_a_ * semi_chord_;
  const FlutterSearch flutter = find_flutter_speed(definition_, 0.02 * ub, 40.0 * ub, {.samples = 400});
  if (!flutter.found()) {
    r.message = "no linear flutter point to start from: " + flutter.message;
    return r;
  }
  AeroelasticSystem at(definition_, flutter.speed_m_s);
  const Eigen::Index n = static_cast<Eigen::Index>(at.index_cl2());
  const Eigen::EigenSolver<Eigen::MatrixXd> eig(at.linear_state_matrix().topLeftCorner(n, n));
  const double omega_tau = 2.0 * std::numbers::pi * flutter.frequency_hz * at.seconds_per_tau();
  Eigen::Index best = 0;
  for (Eigen::Index i = 1; i < eig.eigenvalues().size(); ++i) {
    if (std::abs(eig.eigenvalues()[i] - Complex(0.0, omega_tau)) <
        std::abs(eig.eigenvalues()[best] - Complex(0.0, omega_tau))) {
      best = i;
    }
  }
  // q = Re(V e^{ik tau}): scale V so that Q2 = q2c - i q2s = -i amplitude.
  const Eigen::VectorXcd v = eig.eigenvectors().col(best) * (Complex(0.0, -amplitude) / eig.eigenvectors()(1, best));
  const StaticEquilibrium eq = solve_static_equilibrium(at, definition_.aero.polar.stall_angle_rad * 4.0);
  r.state.q10 = eq.q[0];
  r.state.q20 = eq.q[1];
  r.state.q1c = v[0].real();
  r.state.q1s = -v[0].imag();
  r.state.q2s = amplitude;
  r.state.reduced_frequency = omega_tau;
  r.state.torsional_reduced_frequency = omega_a_ * semi_chord_ / flutter.speed_m_s;
  r.termination = HbTermination::kConverged;
  r.message = fmt::format("linear flutter point: {:.6g} m/s, {:.6g} Hz", flutter.speed_m_s, flutter.frequency_hz);
  describe(r);
  return r;
}

Hb1State hb1_state_of_cycle(const LimitCycle& cycle) {
  // x = c cos(psi) + s sin(psi) = A sin(psi + delta), delta = atan2(c, s). With the origin moved
  // to psi' = psi + delta2, q2 = A2 sin(psi') and q1 = A1 sin(psi' + delta1 - delta2).
  const double d1 = std::atan2(cycle.q1.cosine, cycle.q1.sine);
  const double d2 = std::atan2(cycle.q2.cosine, cycle.q2.sine);
  Hb1State x;
  x.q10 = cycle.q1.mean;
  x.q20 = cycle.q2.mean;
  x.q1s = cycle.q1.first_harmonic * std::cos(d1 - d2);
  x.q1c = cycle.q1.first_harmonic * std::sin(d1 - d2);
  x.q2s = cycle.q2.first_harmonic;
  x.q2c = 0.0;
  x.reduced_frequency = cycle.reduced_frequency;
  return x;
}

Hb1State ReportHarmonicBalance::state_from_limit_cycle(const LimitCycle& cycle, double speed_m_s) const {
  Hb1State x = hb1_state_of_cycle(cycle);
  x.torsional_reduced_frequency = omega_a_ * semi_chord_ / speed_m_s;
  return x;
}

std::string Hb1Result::BriefReport() const {
  return fmt::format("HB-1 {}: {}", to_string(termination), message);
}

std::string Hb1Result::FullReport() const {
  std::string s = fmt::format("Termination       {} ({})\n", to_string(termination), message);
  s += fmt::format("Iterations        {}, residual {:.3e}, last step {:.3e}\n", iterations, residual_norm, step_norm);
  if (converged()) {
    s += fmt::format("Speed             {:.6g} m/s, frequency {:.6g} Hz\n", speed_m_s, frequency_hz);
    s += fmt::format("k, ka             {:.6g}, {:.6g}\n", state.reduced_frequency, state.torsional_reduced_frequency);
    s += fmt::format("q10, q20          {:.6g}, {:.6g}\n", state.q10, state.q20);
    s += fmt::format("q1s, q1c, q2s     {:.6g}, {:.6g}, {:.6g}\n", state.q1s, state.q1c, state.q2s);
    s += fmt::format("alpha_ref         mean {:.6g} deg, amplitude {:.6g} deg\n", alpha_mean_deg, alpha_amplitude_deg);
  }
  return s;
}

}  // namespace stallflutter
