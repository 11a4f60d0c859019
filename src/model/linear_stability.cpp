#include "model/linear_stability.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <fmt/format.h>
#include <limits>
#include <numbers>

#include "model/aeroelastic_system.hpp"
#include "model/static_equilibrium.hpp"
#include "model/strip_aeroelastic_system.hpp"
#include "numerics/bracketing.hpp"

namespace stallflutter {

namespace {

// The roots of the unstalled state matrix's top-left n x n block. Below stall the stall
// oscillators are driven by nothing: the matrix is block-triangular and their roots
// (-r1/2 +- sqrt(r1^2/4 - r2)) separate from the aeroelastic ones, which this block holds.
std::vector<LinearRoot> roots_of(const Eigen::MatrixXd& state_matrix, Eigen::Index n, double seconds_per_tau) {
  const Eigen::EigenSolver<Eigen::MatrixXd> eig(state_matrix.topLeftCorner(n, n), false);
  std::vector<LinearRoot> roots;
  const double per_tau_to_per_s = 1.0 / seconds_per_tau;
  for (Eigen::Index i = 0; i < eig.eigenvalues().size(); ++i) {
    LinearRoot r;
    r.eigenvalue_per_s = eig.eigenvalues()[i] * per_tau_to_per_s;
    r.frequency_hz = r.eigenvalue_per_s.imag() / (2.0 * std::numbers::pi);
    const double magnitude = std::abs(r.eigenvalue_per_s);
    r.damping_ratio = magnitude > 0.0 ? -r.eigenvalue_per_s.real() / magnitude : 0.0;
    roots.push_back(r);
  }
  std::sort(roots.begin(), roots.end(), [](const LinearRoot& a, const LinearRoot& b) {
    return a.eigenvalue_per_s.real() > b.eigenvalue_per_s.real();
  });
  return roots;
}

LinearRoot least_damped_of(const std::vector<LinearRoot>& roots, double min_frequency_hz) {
  LinearRoot best;
  best.eigenvalue_per_s = {-std::numeric_limits<double>::infinity(), 0.0};
  for (const LinearRoot& r : roots) {
    if (r.frequency_hz > min_frequency_hz && r.eigenvalue_per_s.real() > best.eigenvalue_per_s.real()) best = r;
  }
  return best;
}

FlutterSearch flutter_search(const std::function<LinearRoot(double)>& least_damped, double low_m_s, double high_m_s,
                             const BracketingOptions& options);

}  // namespace

Eigen::Vector2d linearisation_point(AeroelasticSystem& system) {
  if (!system.pitch_freeplay() && !system.structure().nonlinear_stiffness) return Eigen::Vector2d::Zero();
  // About the static equilibrium: the tangent stiffness of a polynomial spring there, or the
  // pitch stiffness of the freeplay region it lies in (on a corner, Freeplay::region's side:
  // the gap at the lower corner, the spring at the upper).
  const StaticEquilibrium eq = solve_static_equilibrium(system, 0.5 * std::numbers::pi);
  const Eigen::Vector2d q0 = eq.found() ? eq.q : Eigen::Vector2d::Zero();
  if (system.pitch_freeplay()) system.set_freeplay_region(system.structure().freeplay.region(q0[1]));
  return q0;
}

Eigen::MatrixXd linear_state_matrix_about_equilibrium(AeroelasticSystem& system) {
  const Eigen::Vector2d q0 = linearisation_point(system);
  return system.linear_state_matrix(q0);
}

std::vector<LinearRoot> linear_roots(const ModelDefinition& definition, double speed_m_s) {
  AeroelasticSystem system(definition, speed_m_s);
  return roots_of(linear_state_matrix_about_equilibrium(system), static_cast<Eigen::Index>(system.index_cl2()),
                  system.seconds_per_tau());
}

LinearRoot least_damped_oscillatory_root(const ModelDefinition& definition, double speed_m_s,
                                         double min_frequency_hz) {
  return least_damped_of(linear_roots(definition, speed_m_s), min_frequency_hz);
}

std::vector<LinearRoot> linear_roots(const StripStructure& structure, const AerodynamicsDefinition& aero,
                                     double speed_m_s) {
  const StripAeroelasticSystem system(structure, aero, 0.0, speed_m_s);
  return roots_of(system.linear_state_matrix(), static_cast<Eigen::Index>(system.index_cl2(0)),
                  system.seconds_per_tau());
}

LinearRoot least_damped_oscillatory_root(const StripStructure& structure, const AerodynamicsDefinition& aero,
                                         double speed_m_s, double min_frequency_hz) {
  return least_damped_of(linear_roots(structure, aero, speed_m_s), min_frequency_hz);
}

double divergence_speed(const StripStructure& structure, const AerodynamicsDefinition& aero) {
  // G = sum_s w_s (a0L rho_s H_s + 2 a0M rho_s^2 Theta_s) Theta_s^T (docs/model.md section 4.1).
  const Eigen::MatrixXd g =
      (aero.lift.a0 * strip_lift_weights(structure) + aero.moment.a0 * strip_moment_weights(structure)).transpose() *
      structure.theta;
  const Eigen::FullPivLU<Eigen::MatrixXd> k(structure.stiffness_omega);
  if (!k.isInvertible()) return std::numeric_limits<double>::quiet_NaN();
  const Eigen::VectorXcd nu = Eigen::EigenSolver<Eigen::MatrixXd>(k.solve(g), false).eigenvalues();
  double largest = 0.0;
  for (const std::complex<double> v : nu) {
    if (std::abs(v.imag()) <= 1e-12 * std::abs(v) && v.real() > largest) largest = v.real();
  }
  return largest > 0.0 ? structure.semi_chord_m / std::sqrt(largest) : std::numeric_limits<double>::infinity();
}

FlutterSearch find_flutter_speed(const StripStructure& structure, const AerodynamicsDefinition& aero,
                                 double low_m_s, double high_m_s, const BracketingOptions& options) {
  return flutter_search([&](double u) { return least_damped_oscillatory_root(structure, aero, u); }, low_m_s,
                        high_m_s, options);
}

std::string FlutterSearch::BriefReport() const {
  return fmt::format("Flutter search: {}: {}", to_string(termination), message);
}

BracketingOptions flutter_scan_options(BracketingOptions options, double low_m_s, double high_m_s) {
  options.grid = BracketingOptions::Grid::kGeometric;
  if (low_m_s > 0.0 && high_m_s > low_m_s && std::isfinite(high_m_s)) {
    const double intervals = std::ceil(kFlutterScanIntervalsPerDecade * std::log10(high_m_s / low_m_s));
    // At most 616 decades between positive doubles: the count fits an int.
    options.samples = std::max(options.samples, static_cast<int>(intervals));
  }
  return options;  // an invalid interval is refused by the bracketing itself
}

FlutterSearch find_flutter_speed(const ModelDefinition& definition, double low_m_s, double high_m_s,
                                 const BracketingOptions& options) {
  return flutter_search([&](double u) { return least_damped_oscillatory_root(definition, u); }, low_m_s, high_m_s,
                        options);
}

namespace {
FlutterSearch flutter_search(const std::function<LinearRoot(double)>& least_damped, double low_m_s, double high_m_s,
                             const BracketingOptions& options) {
  FlutterSearch out;
  const BracketingResult crossing = find_first_crossing(
      [&](double u) { return least_damped(u).eigenvalue_per_s.real(); }, low_m_s, high_m_s,
      flutter_scan_options(options, low_m_s, high_m_s));
  out.termination = crossing.termination;
  switch (crossing.termination) {
    case BracketingTermination::kFound:
      out.speed_m_s = crossing.root;
      out.frequency_hz = least_damped(out.speed_m_s).frequency_hz;
      out.message = fmt::format("flutter at {:.6g} m/s, {:.6g} Hz", out.speed_m_s, out.frequency_hz);
      return out;
    case BracketingTermination::kPositiveAtLow:
      out.message = fmt::format("the system is already unstable at the lower bound {:.6g} m/s", low_m_s);
      return out;
    case BracketingTermination::kNoSignChange:
      out.message = fmt::format("no flutter between {:.6g} and {:.6g} m/s", low_m_s, high_m_s);
      return out;
    default:
      out.message = fmt::format("the flutter search failed: {}", crossing.message);
      return out;
  }
}

}  // namespace
}  // namespace stallflutter
