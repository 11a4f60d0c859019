#include "numerics/damped_newton.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "numerics/option_checks.hpp"

namespace stallflutter {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// max_i |v_i|, infinite when a component is not finite (a NaN must not hide behind a max).
double max_norm(const Eigen::VectorXd& v) {
  if (!v.allFinite()) return kInfinity;
  return v.size() == 0 ? 0.0 : v.cwiseAbs().maxCoeff();
}

// Below this size J is factored in storage on the stack.
constexpr Eigen::Index kSmall = 8;
using SmallMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kSmall, kSmall>;

// Factors J and writes the Newton step -J^-1 F (the sign applied after the solve: exactly the
// solve of -F). False when J counts as singular: its reciprocal condition estimate below
// min_rcond or, for a rank-revealing factorization, its rank deficient (neither tested when
// min_rcond is 0). `lu` is constructed from J: in place for the large systems (J is
// overwritten, no copy), on the stack for the small ones.
template <class Lu>
bool newton_step(const Lu& lu, Eigen::Index unknowns, const Eigen::VectorXd& f, double min_rcond, Eigen::VectorXd& step,
                 double& rcond) {
  if (min_rcond > 0.0) {
    rcond = lu.rcond();
    if (!(rcond >= min_rcond)) return false;
    if constexpr (requires { lu.rank(); }) {
      if (lu.rank() < unknowns) return false;
    }
  }
  step = -lu.solve(f);
  return true;
}

}  // namespace

bool DampedNewtonOptions::IsValid(std::string* why, const char* owner) const {
  if (max_iterations < 1) {
    return refuse(why, fmt::format("{}::max_iterations = {} must be at least 1", owner, max_iterations));
  }
  if (!(residual_tolerance > 0.0 && std::isfinite(residual_tolerance))) {
    return refuse(why, fmt::format("{}::residual_tolerance = {} must be positive and finite", owner,
                                   residual_tolerance));
  }
  if (!(step_tolerance > 0.0)) {
    return refuse(why, fmt::format("{}::step_tolerance = {} must be positive (or +infinity)", owner, step_tolerance));
  }
  if (std::isinf(step_tolerance) && convergence_test == ConvergenceTest::kBeforeStep) {
    return refuse(why, fmt::format("{}::step_tolerance = inf needs convergence_test = kAfterStep", owner));
  }
  if (max_halvings < 0) {
    return refuse(why, fmt::format("{}::max_halvings = {} must not be negative", owner, max_halvings));
  }
  if (!(sufficient_decrease >= 0.0 && sufficient_decrease < 1.0)) {
    return refuse(why, fmt::format("{}::sufficient_decrease = {} must lie in [0, 1)", owner, sufficient_decrease));
  }
  if (!(max_growth >= 1.0)) {
    return refuse(why, fmt::format("{}::max_growth = {} must be at least 1 (or +infinity)", owner, max_growth));
  }
  if (!(min_rcond >= 0.0 && min_rcond < 1.0)) {
    return refuse(why, fmt::format("{}::min_rcond = {} must lie in [0, 1)", owner, min_rcond));
  }
  if (factorization != Factorization::kPartialPivLu && factorization != Factorization::kFullPivLu) {
    return refuse(why, fmt::format("{}::factorization = {} is not a Factorization", owner,
                                   static_cast<int>(factorization)));
  }
  if (convergence_test != ConvergenceTest::kAfterStep && convergence_test != ConvergenceTest::kBeforeStep) {
    return refuse(why, fmt::format("{}::convergence_test = {} is not a ConvergenceTest", owner,
                                   static_cast<int>(convergence_test)));
  }
  return true;
}

const char* to_string(DampedNewtonTermination t) {
  switch (t) {
    case DampedNewtonTermination::kConverged: return "converged";
    case DampedNewtonTermination::kMaxIterations: return "max_iterations";
    case DampedNewtonTermination::kLineSearchFailed: return "line_search_failed";
    case DampedNewtonTermination::kDiverged: return "diverged";
    case DampedNewtonTermination::kSingularJacobian: return "singular_jacobian";
    case DampedNewtonTermination::kNonFiniteResidual: return "non_finite_residual";
    case DampedNewtonTermination::kEvaluationFailed: return "evaluation_failed";
    case DampedNewtonTermination::kInvalidOptions: return "invalid_options";
  }
  return "invalid_options";
}

std::string DampedNewtonSummary::BriefReport() const {
  return fmt::format("Newton {}: {}", to_string(termination), message);
}

DampedNewtonSummary solve_damped_newton(const DampedNewtonOptions& options, const DampedNewtonProblem& problem,
                                        Eigen::VectorXd& x) {
  using Termination = DampedNewtonTermination;
  DampedNewtonSummary s;
  double last_step = kInfinity;  // no step yet: only an infinite step_tolerance accepts the start
  double previous_norm = kInfinity;
  auto finish = [&](Termination t, std::string why) {
    s.termination = t;
    s.message = std::move(why);
    return s;
  };
  std::string why;
  if (!options.IsValid(&why)) return finish(Termination::kInvalidOptions, why);
  if (!problem.residual || !problem.jacobian) {
    return finish(Termination::kInvalidOptions, "DampedNewtonProblem needs both a residual and a jacobian");
  }
  const bool scaled = problem.scale.size() > 0;
  if (scaled && (problem.scale.size() != x.size() || !(problem.scale.array() > 0.0).all() ||
                 !problem.scale.allFinite())) {
    return finish(Termination::kInvalidOptions,
                  fmt::format("DampedNewtonProblem::scale has {} components for {} unknowns; all must be "
                              "positive and finite",
                              problem.scale.size(), x.size()));
  }
  auto norm_of = [&](const Eigen::VectorXd& at, const Eigen::VectorXd& f) {
    return problem.residual_norm ? problem.residual_norm(at, f) : max_norm(f);
  };
  const bool before_step = options.convergence_test == DampedNewtonOptions::ConvergenceTest::kBeforeStep;

  Eigen::VectorXd f, f_trial, trial, step;
  Eigen::MatrixXd jacobian;
  if (!problem.residual(x, f)) {
    return finish(Termination::kEvaluationFailed, "the residual could not be evaluated at the start");
  }
  for (int it = 0;; ++it) {
    s.iterations = it;
    s.residual_norm = norm_of(x, f);
    if (!std::isfinite(s.residual_norm)) {
      return finish(Termination::kNonFiniteResidual, "the residual is not finite at the current iterate");
    }
    if (!before_step && s.residual_norm <= options.residual_tolerance && last_step <= options.step_tolerance) {
      return finish(Termination::kConverged, fmt::format("converged in {} iterations: residual {:.3e}, step {:.3e}",
                                                         it, s.residual_norm, s.step_norm));
    }
    if (it >= options.max_iterations) {
      return finish(Termination::kMaxIterations,
                    fmt::format("Newton did not converge in {} iterations (residual {:.3e}, last step {:.3e})",
                                options.max_iterations, s.residual_norm, s.step_norm));
    }
    if (std::isfinite(options.max_growth) && s.residual_norm > 0.0 &&
        !(s.residual_norm < options.max_growth * previous_norm)) {
      return finish(Termination::kDiverged,
                    fmt::format("the residual grew from {:.3e} to {:.3e} in step {} (max_growth {})", previous_norm,
                                s.residual_norm, it, options.max_growth));
    }
    previous_norm = s.residual_norm;
    if (!problem.jacobian(x, jacobian)) {
      return finish(Termination::kEvaluationFailed,
                    fmt::format("the Jacobian could not be evaluated at iteration {}", it));
    }
    if (jacobian.rows() != x.size() || jacobian.cols() != x.size() || f.size() != x.size()) {
      return finish(Termination::kEvaluationFailed,
                    fmt::format("the system is not square: {} residuals, a {} x {} Jacobian, {} unknowns", f.size(),
                                jacobian.rows(), jacobian.cols(), x.size()));
    }
    // dz = -J^-1 F; systems of up to 8 unknowns are factored without heap allocation, and those
    // of HB-1's 6 with a fixed size, which Eigen unrolls (the dynamic small matrix made an HB-1
    // solve 5 % slower, measured with callgrind and bench/harmonic_bench).
    const bool full = options.factorization == DampedNewtonOptions::Factorization::kFullPivLu;
    const bool small = jacobian.rows() <= kSmall;
    const Eigen::Index n = x.size();
    const double rc = options.min_rcond;
    using InPlace = Eigen::Ref<Eigen::MatrixXd>;
    using Six = Eigen::Matrix<double, 6, 6>;
    const bool regular =
        full ? (n == 6  ? newton_step(Eigen::FullPivLU<Six>(Six(jacobian)), n, f, rc, step, s.rcond)
                : small ? newton_step(Eigen::FullPivLU<SmallMatrix>(SmallMatrix(jacobian)), n, f, rc, step, s.rcond)
                        : newton_step(Eigen::FullPivLU<InPlace>(jacobian), n, f, rc, step, s.rcond))
             : (n == 6  ? newton_step(Eigen::PartialPivLU<Six>(Six(jacobian)), n, f, rc, step, s.rcond)
                : small ? newton_step(Eigen::PartialPivLU<SmallMatrix>(SmallMatrix(jacobian)), n, f, rc, step, s.rcond)
                        : newton_step(Eigen::PartialPivLU<InPlace>(jacobian), n, f, rc, step, s.rcond));
    if (!regular) {
      return finish(Termination::kSingularJacobian,
                    fmt::format("the Jacobian is singular (reciprocal condition {:.2e}) at iteration {}", s.rcond, it));
    }
    if (!step.allFinite()) {
      return finish(Termination::kSingularJacobian,
                    fmt::format("the Newton step is not finite at iteration {}: the Jacobian is singular or "
                                "not finite",
                                it));
    }
    last_step = step.cwiseAbs().maxCoeff();
    if (options.relative_step) last_step /= 1.0 + (x.size() == 0 ? 0.0 : x.cwiseAbs().maxCoeff());
    s.step_norm = last_step;
    if (scaled) step = (step.array() * problem.scale.array()).matrix();
    if (before_step && s.residual_norm <= options.residual_tolerance && s.step_norm <= options.step_tolerance) {
      x += step;
      s.iterations = it + 1;
      return finish(Termination::kConverged, fmt::format("converged in {} iterations: residual {:.3e}, step {:.3e}",
                                                         it + 1, s.residual_norm, s.step_norm));
    }
    // Backtracking: the first lambda = 2^-h that passes the acceptance test.
    double lambda = 1.0;
    for (int halvings = 0;; ++halvings) {
      trial = x + lambda * step;
      if (!problem.residual(trial, f_trial)) {
        return finish(Termination::kEvaluationFailed,
                      fmt::format("the residual could not be evaluated at iteration {}", it));
      }
      if (!options.line_search || s.residual_norm <= options.residual_tolerance) break;
      const double norm = norm_of(trial, f_trial);
      if (std::isfinite(norm) && norm < (1.0 - options.sufficient_decrease * lambda) * s.residual_norm) break;
      if (halvings == options.max_halvings) {
        return finish(Termination::kLineSearchFailed,
                      fmt::format("the line search found no decrease of the residual {:.3e} along the Newton "
                                  "direction at iteration {}",
                                  s.residual_norm, it));
      }
      lambda *= 0.5;
    }
    x.swap(trial);
    f.swap(f_trial);
  }
}

}  // namespace stallflutter
