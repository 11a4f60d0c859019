#include "model/pk_method.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <numbers>
#include <vector>

#include "model/aeroelastic_system.hpp"
#include "model/lag_model.hpp"
#include "model/linear_stability.hpp"
#include "model/modal_model.hpp"
#include "numerics/bracketing.hpp"

namespace stallflutter {

namespace {
using Complex = std::complex<double>;

// C at |k|, conjugated for negative k; Theodorsen's by default, with C(0) = 1.
Complex circulation_at(double k, const CirculationFunction& circulation) {
  const double a = std::abs(k);
  Complex c;
  if (circulation) {
    c = circulation(a);
  } else {
    c = a < 1e-9 ? Complex(1.0) : theodorsen(a);
  }
  return k >= 0 ? c : std::conj(c);
}

// The circulatory part of stations of one chord ratio rho: C(rho k) (G_D p + A_s) q.
template <class Matrix>
struct PkCirculation {
  double chord_ratio = 1.0;
  Matrix damping;    // G_D
  Matrix stiffness;  // A_s
};

// The frequency-domain matrices of [p^2 (M - A_a) + p (D - A_nc - sum C G_D) + K - sum C A_s] q = 0,
// fixed-size for the two-mode model, dynamic for strip theory's n modes.
template <class Matrix>
struct PkMatrices {
  Matrix mass;       // M - A_a
  Matrix damping;    // D - A_nc
  Matrix stiffness;  // K
  std::vector<PkCirculation<Matrix>> circulation;  // one per chord ratio (the two-mode model: one, 1)
};

PkMatrices<Eigen::Matrix2d> matrices_of(const AeroelasticSystem& s) {
  // A_v holds the lag's direct part times G_D; the rest is noncirculatory.
  const Eigen::Matrix2d a_nc = s.aero_rate_matrix() - s.lag().direct * s.lag_rate_input();
  return {s.structure().mass - s.apparent_mass(), s.structural_damping() - a_nc, s.stiffness(),
          {{1.0, s.lag_rate_input(), s.static_aero_stiffness()}}};
}

// docs/model.md section 4.1 in the frequency domain: with W_L = diag(w rho) H,
// W_M = diag(2 w rho^2) Theta, A_a = sum_z W_z' (-s1z diag(rho) H + s2z diag(rho^2) Theta),
// A_nc = sum_z (s1z + s3z) W_z' diag(rho) Theta, and per chord ratio rho_g (g = a0L W_L + a0M W_M
// over its stations) G_D = g' (rho_g Theta - H), A_s = g' Theta, which see C(rho_g k).
PkMatrices<Eigen::MatrixXd> matrices_of(const StripStructure& st, const AerodynamicsDefinition& aero, double speed_m_s) {
  const OneraLoadCoefficients& l = aero.lift;
  const OneraLoadCoefficients& m = aero.moment;
  const Eigen::MatrixXd rho_theta = st.chord_ratios().asDiagonal() * st.theta;
  const Eigen::MatrixXd a_nc = ((l.s1 + l.s3) * strip_lift_weights(st).transpose() +
                                (m.s1 + m.s3) * strip_moment_weights(st).transpose()) *
                               rho_theta;
  const double b_over_u = st.semi_chord_m / speed_m_s;
  PkMatrices<Eigen::MatrixXd> out{st.mass - strip_apparent_mass(st, l, m), st.damping_omega * b_over_u - a_nc,
                                  st.stiffness_omega * (b_over_u * b_over_u), {}};
  for (const StripCirculationGroup& g : strip_circulation_groups(st, l.a0, m.a0)) {
    out.circulation.push_back({g.chord_ratio, g.chord_ratio * g.on_theta - g.on_h, g.on_theta});
  }
  return out;
}

// Roots of the quadratic eigenproblem at fixed k (companion form).
template <class Matrix>
Eigen::VectorXcd roots_at(const PkMatrices<Matrix>& s, double k, const CirculationFunction& circulation) {
  constexpr int kRows = Matrix::RowsAtCompileTime;
  constexpr int kCompanion = kRows == Eigen::Dynamic ? Eigen::Dynamic : 2 * kRows;
  using ComplexMatrix = Eigen::Matrix<Complex, kRows, kRows>;
  const Eigen::Index n = s.mass.rows();
  ComplexMatrix d = s.damping.template cast<Complex>();
  ComplexMatrix kk = s.stiffness.template cast<Complex>();
  for (const PkCirculation<Matrix>& g : s.circulation) {
    // Stations of semi-chord rho b see the reduced frequency rho k.
    const Complex c = circulation_at(g.chord_ratio * k, circulation);
    d -= c * g.damping.template cast<Complex>();
    kk -= c * g.stiffness.template cast<Complex>();
  }
  const ComplexMatrix m_inv = s.mass.inverse().template cast<Complex>();
  Eigen::Matrix<Complex, kCompanion, kCompanion> companion = Eigen::Matrix<Complex, kCompanion, kCompanion>::Zero(2 * n, 2 * n);
  companion.topRightCorner(n, n).setIdentity();
  companion.bottomLeftCorner(n, n) = -m_inv * kk;
  companion.bottomRightCorner(n, n) = -m_inv * d;
  return Eigen::ComplexEigenSolver<Eigen::Matrix<Complex, kCompanion, kCompanion>>(companion, false).eigenvalues();
}

// The root of the fixed-k problem that continues the branch through `near`.
template <class Matrix>
Complex branch_root(const PkMatrices<Matrix>& s, double k, Complex near, const CirculationFunction& circulation) {
  const Eigen::VectorXcd roots = roots_at(s, k, circulation);
  Eigen::Index best = 0;
  for (Eigen::Index i = 1; i < roots.size(); ++i) {
    if (std::abs(roots[i] - near) < std::abs(roots[best] - near)) best = i;
  }
  return roots[best];
}

// p-k matching of one branch from p0: k = Im p(k), solved by the secant method on
// F(k) = Im p(k) - k (the plain fixed-point iteration k <- Im p diverges where |dIm p/dk| > 1).
template <class Matrix>
PkRoot iterate(const PkMatrices<Matrix>& s, Complex p0, const CirculationFunction& circulation) {
  PkRoot r{p0, false};
  double k0 = p0.imag();
  Complex p_k0 = branch_root(s, k0, p0, circulation);
  double f0 = p_k0.imag() - k0;
  double k1 = p_k0.imag();
  Complex p_k1 = branch_root(s, k1, p_k0, circulation);
  double f1 = p_k1.imag() - k1;
  for (int it = 0; it < 100; ++it) {
    if (std::abs(f1) <= 1e-13 * std::max(1.0, std::abs(p_k1))) {
      r.p = p_k1;
      r.converged = true;
      return r;
    }
    const double denominator = f1 - f0;
    const double k2 = denominator != 0.0 ? k1 - f1 * (k1 - k0) / denominator : p_k1.imag();
    k0 = k1;
    f0 = f1;
    p_k0 = p_k1;
    k1 = k2;
    p_k1 = branch_root(s, k1, p_k0, circulation);
    f1 = p_k1.imag() - k1;
  }
  r.p = p_k1;
  return r;
}

using RootsAt = std::function<std::vector<PkRoot>(double speed_m_s, const std::vector<Complex>& start)>;
PkFlutter pk_flutter_of(const RootsAt& pk_roots_at, double semi_chord_m, double low_m_s, double high_m_s,
                        const BracketingOptions& options);
}  // namespace

std::vector<PkRoot> pk_roots(const ModelDefinition& definition, double speed_m_s,
                             const std::vector<Complex>& start, const CirculationFunction& circulation) {
  AeroelasticSystem s(definition, speed_m_s);
  PkMatrices<Eigen::Matrix2d> matrices = matrices_of(s);
  // A structural nonlinearity linearised where the eigenvalues linearise it (linear_roots).
  if (definition.nonlinear_structure()) matrices.stiffness = s.tangent_stiffness(linearisation_point(s));
  std::vector<PkRoot> out;
  for (int i = 0; i < 2; ++i) {
    const Complex p0 = start.size() == 2
                           ? start[static_cast<std::size_t>(i)]
                           : Complex(0.0, s.structure().natural_frequencies_rad_s[i] * s.seconds_per_tau());
    out.push_back(iterate(matrices, p0, circulation));
  }
  return out;
}

std::vector<PkRoot> pk_roots(const StripStructure& structure, const AerodynamicsDefinition& aero, double speed_m_s,
                             const std::vector<Complex>& start, const CirculationFunction& circulation) {
  const PkMatrices<Eigen::MatrixXd> matrices = matrices_of(structure, aero, speed_m_s);
  const auto n = static_cast<std::size_t>(structure.mode_count());
  const Eigen::VectorXd in_vacuo = undamped_natural_frequencies_rad_s(structure.mass, structure.stiffness_omega);
  std::vector<PkRoot> out;
  for (std::size_t i = 0; i < n; ++i) {
    const Complex p0 = start.size() == n ? start[i]
                                         : Complex(0.0, in_vacuo[static_cast<Eigen::Index>(i)] *
                                                            structure.semi_chord_m / speed_m_s);
    out.push_back(iterate(matrices, p0, circulation));
  }
  return out;
}

std::string PkFlutter::BriefReport() const {
  return fmt::format("p-k flutter: {}: {}", to_string(termination), message);
}

PkFlutter pk_flutter(const ModelDefinition& definition, double low_m_s, double high_m_s,
                     const BracketingOptions& options, const CirculationFunction& circulation) {
  return pk_flutter_of([&](double u, const std::vector<Complex>& start) {
    return pk_roots(definition, u, start, circulation);
  }, definition.semi_chord_m(), low_m_s, high_m_s, options);
}

PkFlutter pk_flutter(const StripStructure& structure, const AerodynamicsDefinition& aero, double low_m_s,
                     double high_m_s, const BracketingOptions& options, const CirculationFunction& circulation) {
  return pk_flutter_of([&](double u, const std::vector<Complex>& start) {
    return pk_roots(structure, aero, u, start, circulation);
  }, structure.semi_chord_m, low_m_s, high_m_s, options);
}

namespace {
PkFlutter pk_flutter_of(const RootsAt& pk_roots_at, double semi_chord_m, double low_m_s, double high_m_s,
                        const BracketingOptions& options) {
  PkFlutter f;
  // Every branch is tracked in speed from the last point on the stable side (the lower end of
  // the bracket); p per tau scales with b / U, so carry omega = p U / b.
  const double b = semi_chord_m;
  std::vector<Complex> omega;  // physical, per second; empty: start from the in-vacuo frequencies
  int branch = -1;             // the branch that turned unstable, once the scan found it
  Complex p_unstable;          // its root at the upper end of the bracket
  double not_converged_at = 0.0;
  // A branch with Im p at most this (per tau) is a real root: its damping crossing zero is the
  // static divergence, not flutter.
  constexpr double kOscillatory = 1e-9;
  // During the scan: the largest damping Re(p) of an oscillatory branch (positive for the
  // first branch, in order, that turns unstable); then that branch's damping, or -inf where it
  // is a real root (no oscillation, so no flutter there).
  auto damping = [&](double u) {
    std::vector<Complex> start;
    for (const Complex& w : omega) start.push_back(w * b / u);
    const std::vector<PkRoot> roots = pk_roots_at(u, start);
    double value = -std::numeric_limits<double>::infinity();
    if (branch >= 0) {
      const Complex p = roots[static_cast<std::size_t>(branch)].p;
      if (p.imag() > kOscillatory) value = p.real();
    } else {
      for (std::size_t i = 0; i < roots.size() && value <= 0.0; ++i) {
        if (!roots[i].converged) {
          not_converged_at = u;
          return std::numeric_limits<double>::quiet_NaN();
        }
        if (roots[i].p.imag() > kOscillatory) {
          value = std::max(value, roots[i].p.real());
          if (value > 0.0) branch = static_cast<int>(i);
        }
      }
    }
    if (value > 0.0) {
      p_unstable = roots[static_cast<std::size_t>(branch)].p;
    } else {
      omega.clear();
      for (const PkRoot& r : roots) omega.push_back(r.p * u / b);
    }
    return value;
  };
  const BracketingResult crossing =
      find_first_crossing(damping, low_m_s, high_m_s, flutter_scan_options(options, low_m_s, high_m_s));
  f.termination = crossing.termination;
  switch (crossing.termination) {
    case BracketingTermination::kFound: {
      // Flutter is an oscillatory root whose damping goes through zero: the branch must
      // oscillate on the stable side too. If it is a real root there, the crossing is where a
      // real root, unstable since the divergence, gains a frequency: not a flutter point.
      const double k_below = omega.empty() ? 0.0 : omega[static_cast<std::size_t>(branch)].imag() * b / crossing.low;
      if (!(k_below > kOscillatory)) {
        f.termination = BracketingTermination::kNoSignChange;
        f.message = fmt::format(
            "no p-k flutter between {:.6g} and {:.6g} m/s: the p-k branch that turns unstable at "
            "{:.6g} m/s is a real root below it (k = {:.3g}: divergence, not flutter)",
            low_m_s, high_m_s, crossing.root, k_below);
        return f;
      }
      f.speed_m_s = crossing.root;
      f.reduced_frequency = p_unstable.imag();
      f.frequency_hz = p_unstable.imag() * f.speed_m_s / (2.0 * std::numbers::pi * b);
      f.message = fmt::format("p-k flutter at {:.6g} m/s, {:.6g} Hz (k = {:.6g})", f.speed_m_s, f.frequency_hz,
                              f.reduced_frequency);
      return f;
    }
    case BracketingTermination::kNonFiniteValue:
      f.message = fmt::format("the p-k iteration did not converge at {:.6g} m/s", not_converged_at);
      return f;
    case BracketingTermination::kPositiveAtLow:
      f.message = fmt::format("a p-k branch is already unstable at the lower bound {:.6g} m/s", low_m_s);
      return f;
    case BracketingTermination::kNoSignChange:
      f.message = fmt::format("no p-k flutter between {:.6g} and {:.6g} m/s", low_m_s, high_m_s);
      return f;
    default:
      f.message = fmt::format("the p-k flutter search failed: {}", crossing.message);
      return f;
  }
}

}  // namespace
}  // namespace stallflutter
