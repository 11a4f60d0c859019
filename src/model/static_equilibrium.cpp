#include "model/static_equilibrium.hpp"

#include "model/stall_onset_search.hpp"
#include "numerics/angles.hpp"
#include "numerics/bracketing.hpp"
#include "numerics/damped_newton.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <numbers>
#include <utility>
#include <vector>

namespace stallflutter {

const char* to_string(StaticEquilibriumTermination termination) {
  switch (termination) {
    case StaticEquilibriumTermination::kFound: return "found";
    case StaticEquilibriumTermination::kSingularStiffness: return "singular_stiffness";
    case StaticEquilibriumTermination::kNoEquilibrium: return "no_equilibrium";
    case StaticEquilibriumTermination::kInvalidInput: return "invalid_input";
    case StaticEquilibriumTermination::kBeyondAlphaLimit: return "beyond_alpha_limit";
  }
  return "unknown";
}

std::string StaticEquilibrium::BriefReport() const {
  return fmt::format("Static equilibrium: {}: {}", to_string(termination), message);
}

std::string StallOnset::BriefReport() const {
  return fmt::format("Stall onset: {}: {}", to_string(termination), message);
}

StaticEquilibrium solve_static_equilibrium(const AeroelasticSystem& system, double alpha_max) {
  StaticEquilibrium result;
  if (!(alpha_max > 0.0 && std::isfinite(alpha_max))) {
    result.message = fmt::format("the angle-of-attack bound alpha_max = {} rad must be positive and finite", alpha_max);
    return result;
  }
  const Eigen::Matrix2d s = system.stiffness() - system.static_aero_stiffness();
  const Eigen::FullPivLU<Eigen::Matrix2d> lu(s);
  if (!lu.isInvertible()) {
    result.termination = StaticEquilibriumTermination::kSingularStiffness;
    result.message = fmt::format("the static stiffness K - A_s is singular at {:.6g} m/s (the divergence speed)",
                                 system.speed_m_s());
    return result;
  }
  const Eigen::Vector2d& theta_ref = system.structure().theta_reference;
  const double theta_r = system.root_angle();
  // q(alpha) = q_rigid - q_lift dCL(alpha) - q_moment dCM(alpha).
  const Eigen::Vector2d q_rigid = lu.solve(system.static_aero_forcing() * theta_r);
  const Eigen::Vector2d q_lift = lu.solve(system.stall_lift_vector());
  const Eigen::Vector2d q_moment = lu.solve(system.stall_moment_vector());
  const StaticDeviation& dev = system.deviation();
  // Pitch freeplay moves K_22 (F(q2) - q2) e_2 to the right: q gains -q_gap d(q2), with
  // d = F - id piecewise linear (slope -1 in the gap, 0 beyond) and q2 = alpha - theta_R (the
  // section's Theta_ref = e_2). Its corners join dCz's nodes as breakpoints of the walk in alpha.
  const bool freeplay = system.structure().pitch_freeplay;
  const Freeplay& gap = system.structure().freeplay;
  const Eigen::Vector2d q_gap =
      freeplay ? Eigen::Vector2d(lu.solve(Eigen::Vector2d(0.0, system.stiffness()(1, 1)))) : Eigen::Vector2d::Zero();
  auto gap_excess = [&](double alpha, int fp) { return gap.force(alpha - theta_r, fp) - (alpha - theta_r); };
  std::vector<double> nodes = dev.nodes();
  if (freeplay) {
    nodes.push_back(theta_r + gap.lower);
    nodes.push_back(theta_r + gap.upper);
    std::sort(nodes.begin(), nodes.end());
  }
  const int last = static_cast<int>(nodes.size());
  // The dCz and freeplay regions of walk segment j (between nodes[j-1] and nodes[j]).
  auto regions_of = [&](int j) {
    const double a = last == 0 ? theta_r
                     : j == 0  ? nodes.front() - 1.0
                     : j == last ? nodes.back() + 1.0
                                 : 0.5 * (nodes[j - 1] + nodes[j]);
    return std::pair{dev.region(a), gap.region(a - theta_r)};
  };
  auto q_at = [&](double alpha, int j) {
    const auto [r, fp] = regions_of(j);
    Eigen::Vector2d q = q_rigid - q_lift * dev.lift(alpha, r) - q_moment * dev.moment(alpha, r);
    if (freeplay) q -= q_gap * gap_excess(alpha, fp);
    return q;
  };
  auto residual = [&](double alpha, int j) { return theta_r + theta_ref.dot(q_at(alpha, j)) - alpha; };
  int region = static_cast<int>(std::upper_bound(nodes.begin(), nodes.end(), theta_r) - nodes.begin());
  const double f0 = residual(theta_r, region);
  const int direction = f0 >= 0.0 ? 1 : -1;
  double alpha = theta_r;
  for (;;) {
    // The branch is linear: f(a) = f(alpha) + slope (a - alpha).
    const double f = residual(alpha, region);
    const auto [r, fp] = regions_of(region);
    double slope = -1.0 - theta_ref.dot(q_lift * dev.lift_slope(r) + q_moment * dev.moment_slope(r));
    if (freeplay) slope -= theta_ref.dot(q_gap) * (Freeplay::slope(fp) - 1.0);
    const double bound_in_direction = direction > 0 ? (region < last ? nodes[region] : alpha_max)
                                                    : (region > 0 ? nodes[region - 1] : -alpha_max);
    const double end = direction > 0 ? std::min(bound_in_direction, alpha_max)
                                     : std::max(bound_in_direction, -alpha_max);
    if (slope != 0.0) {
      const double root = alpha - f / slope;
      if ((root - alpha) * direction >= 0.0 && (end - root) * direction >= 0.0) {
        alpha = root;
        break;
      }
    } else if (f == 0.0) {
      // f vanishes on the whole segment (a free pitch in the gap with no aerodynamic pitch
      // stiffness): every alpha there is an equilibrium; the walk keeps the one it reached.
      result.neutral_segment = true;
      break;
    }
    const bool at_limit = std::abs(end) >= alpha_max;
    const bool past_nodes = direction > 0 ? region >= last : region <= 0;
    if (at_limit || past_nodes) {
      result.termination = StaticEquilibriumTermination::kNoEquilibrium;
      result.message = fmt::format(
          "no static equilibrium with |alpha| <= {:.4g} deg at {:.6g} m/s: the wing twists past "
          "the divergence bound",
          alpha_max * kDegPerRad, system.speed_m_s());
      return result;
    }
    alpha = end;
    region += direction;
  }
  result.termination = StaticEquilibriumTermination::kFound;
  result.alpha_reference = alpha;
  result.q = q_at(alpha, region);
  if (system.structure().nonlinear_stiffness) {
    // A polynomial spring: damped Newton on q from the linear spring's equilibrium, on
    //   F(q) = (K - A_s) q + (b/U)^2 f_nl(q) - g theta_R + h_L dCL(alpha) + h_M dCM(alpha),
    // the branch of dCz taken at each iterate's alpha = theta_R + Theta_ref . q.
    const double bu2 = system.stiffness()(1, 1) / system.structure().stiffness_omega(1, 1);
    auto alpha_of = [&](const Eigen::VectorXd& q) { return theta_r + theta_ref.dot(q.head<2>()); };
    DampedNewtonProblem problem;
    problem.residual = [&](const Eigen::VectorXd& q, Eigen::VectorXd& f) {
      const double a = alpha_of(q);
      const int reg = dev.region(a);
      f = s * q + bu2 * system.structure().nonlinear_restoring_omega(q.head<2>()) +
          (freeplay ? system.stiffness()(1, 1) * (gap.force(q[1]) - q[1]) : 0.0) * Eigen::Vector2d::UnitY() -
          system.static_aero_forcing() * theta_r + system.stall_lift_vector() * dev.lift(a, reg) +
          system.stall_moment_vector() * dev.moment(a, reg);
      return true;
    };
    problem.jacobian = [&](const Eigen::VectorXd& q, Eigen::MatrixXd& j) {
      const int reg = dev.region(alpha_of(q));
      j = s;
      j.diagonal() += bu2 * system.structure().nonlinear_restoring_slope_omega(q.head<2>());
      if (freeplay) j(1, 1) += system.stiffness()(1, 1) * (Freeplay::slope(gap.region(q[1])) - 1.0);
      j += (system.stall_lift_vector() * dev.lift_slope(reg) + system.stall_moment_vector() * dev.moment_slope(reg)) *
           theta_ref.transpose();
      return true;
    };
    DampedNewtonOptions newton;
    newton.residual_tolerance = 1e-13 * std::max(1.0, s.cwiseAbs().maxCoeff());
    newton.step_tolerance = 1e-12;
    Eigen::VectorXd q = result.q;
    const DampedNewtonSummary summary = solve_damped_newton(newton, problem, q);
    if (!summary.converged()) {
      result.termination = StaticEquilibriumTermination::kNoEquilibrium;
      result.message = fmt::format("no static equilibrium found with the polynomial spring at {:.6g} m/s: {}",
                                   system.speed_m_s(), summary.message);
      return result;
    }
    result.q = q.head<2>();
    alpha = alpha_of(q);
    result.alpha_reference = alpha;
  }
  result.stalled = std::abs(alpha) > dev.stall_angle();
  if (freeplay) {
    const double theta = result.q[1];
    result.freeplay_region = gap.region(theta);
    // A corner to rounding: F has no derivative there, and the linearisation is one-sided.
    result.on_freeplay_corner = gap.on_corner(theta, 1e-12 * std::max(1.0, std::abs(theta)));
  }
  // The walk starts at the root angle, so this happens only when that is past the bound.
  if (std::abs(alpha) > alpha_max) {
    result.termination = StaticEquilibriumTermination::kBeyondAlphaLimit;
    result.message = fmt::format("the equilibrium alpha_ref = {:.6g} deg at {:.6g} m/s lies beyond the bound "
                                 "|alpha| <= {:.4g} deg (the root angle {:.6g} deg is already past it)",
                                 alpha * kDegPerRad, system.speed_m_s(), alpha_max * kDegPerRad, theta_r * kDegPerRad);
    return result;
  }
  result.message = fmt::format("alpha_ref = {:.6g} deg at {:.6g} m/s ({})", alpha * kDegPerRad, system.speed_m_s(),
                               result.stalled ? "stalled" : "below the stall angle");
  if (freeplay) {
    static constexpr const char* kWhere[] = {"below the freeplay gap", "inside the freeplay gap",
                                             "above the freeplay gap"};
    result.message += fmt::format(", pitch {:.6g} deg {}{}", result.q[1] * kDegPerRad,
                                  result.on_freeplay_corner ? "on a corner of the freeplay gap (F has no derivative "
                                                              "there: a linearisation is one-sided)"
                                                            : kWhere[result.freeplay_region],
                                  result.neutral_segment ? " (neutral: any pitch in the gap is an equilibrium)" : "");
  }
  return result;
}

double divergence_speed(const ModelDefinition& definition) {
  // A_s and K_omega do not depend on U; build the system at any speed to get them.
  const AeroelasticSystem system(definition, 1.0);
  const Eigen::Matrix2d k_omega = system.structure().stiffness_omega;
  const Eigen::Matrix2d m = k_omega.inverse() * system.static_aero_stiffness();
  // det(K_omega (b/U)^2 - A_s) = 0  <=>  (b/U)^2 is an eigenvalue of K_omega^-1 A_s.
  const Eigen::EigenSolver<Eigen::Matrix2d> eig(m);
  double lambda_max = 0.0;
  for (int i = 0; i < 2; ++i) {
    const std::complex<double> l = eig.eigenvalues()[i];
    if (std::abs(l.imag()) <= 1e-12 * std::abs(l) && l.real() > lambda_max) lambda_max = l.real();
  }
  if (lambda_max <= 0.0) return std::numeric_limits<double>::infinity();
  return definition.semi_chord_m() / std::sqrt(lambda_max);
}

StallOnset stall_onset_speed(const ModelDefinition& definition, double speed_max_m_s,
                             const BracketingOptions& options) {
  const double stall = make_static_deviation(definition.aero).stall_angle();
  const double top = std::min(speed_max_m_s, divergence_speed(definition));
  // |alpha_ref| - stall at speed u, or +1 (past) where no equilibrium exists.
  auto excess = [&](double u) {
    const AeroelasticSystem system(definition, u);
    const StaticEquilibrium eq = solve_static_equilibrium(system, 0.5 * std::numbers::pi);
    return eq.found() ? std::abs(eq.alpha_reference) - stall : 1.0;
  };
  return search_stall_onset(excess, definition.root_angle_rad, stall, top, options, "the static angle of attack");
}


StallOnset search_stall_onset(const std::function<double(double)>& excess, double root_angle_rad,
                              double stall_angle_rad, double top_m_s, const BracketingOptions& options,
                              const char* where) {
  StallOnset out;
  if (std::abs(root_angle_rad) >= stall_angle_rad) {
    out.termination = BracketingTermination::kPositiveAtLow;  // stalled at every speed: no onset
    out.message = "the root angle is already beyond the stall angle: stalled at every speed, no onset speed";
    return out;
  }
  const BracketingResult crossing = find_first_crossing(excess, 1e-3 * top_m_s, 0.999 * top_m_s, options);
  out.termination = crossing.termination;
  switch (crossing.termination) {
    case BracketingTermination::kFound:
      out.speed_m_s = crossing.root;
      out.message = fmt::format("{} reaches the stall angle at {:.6g} m/s", where, out.speed_m_s);
      return out;
    case BracketingTermination::kPositiveAtLow:
      out.message = fmt::format("{} is past the stall angle already at {:.6g} m/s, the lower end of the scan", where,
                                crossing.x_failed);
      return out;
    case BracketingTermination::kNoSignChange:
      out.message = fmt::format("{} stays below the stall angle up to {:.6g} m/s", where, top_m_s);
      return out;
    default:
      out.message = fmt::format("the stall-onset search failed: {}", crossing.message);
      return out;
  }
}

}  // namespace stallflutter
