#include "harmonic/hbn_kernels.hpp"

#include <cmath>

namespace stallflutter {

DampedNewtonOptions hbn_newton_options(double residual_tolerance, double step_tolerance, int max_iterations) {
  return {.max_iterations = max_iterations,
          .residual_tolerance = residual_tolerance,
          .step_tolerance = step_tolerance,
          .max_halvings = 30,
          .factorization = DampedNewtonOptions::Factorization::kPartialPivLu,
          .min_rcond = 1e-15};
}

DampedNewtonSummary solve_hbn_subset(const DampedNewtonOptions& options,
                                     const std::function<void(const Eigen::VectorXd&, Eigen::VectorXd&)>& residual,
                                     const std::function<Eigen::MatrixXd(const Eigen::VectorXd&)>& jacobian,
                                     const std::vector<int>& active, Eigen::VectorXd& v) {
  const int m = static_cast<int>(active.size());
  // x: the active unknowns; the others stay at v's values.
  auto with = [&](const Eigen::VectorXd& x) {
    Eigen::VectorXd w = v;
    for (int c = 0; c < m; ++c) w[active[static_cast<std::size_t>(c)]] = x[c];
    return w;
  };
  DampedNewtonProblem problem;
  problem.residual = [&](const Eigen::VectorXd& x, Eigen::VectorXd& f) {
    Eigen::VectorXd r;
    residual(with(x), r);
    if (m == r.size()) {
      f.swap(r);
    } else {
      f = r.tail(m);
    }
    return true;
  };
  problem.jacobian = [&](const Eigen::VectorXd& x, Eigen::MatrixXd& jac) {
    // The exact Jacobian of the discrete equations, restricted to the active unknowns and rows.
    const Eigen::MatrixXd full = jacobian(with(x));
    jac.resize(m, m);
    for (int c = 0; c < m; ++c) jac.col(c) = full.col(active[static_cast<std::size_t>(c)]).tail(m);
    return true;
  };
  Eigen::VectorXd x(m);
  for (int c = 0; c < m; ++c) x[c] = v[active[static_cast<std::size_t>(c)]];
  const DampedNewtonSummary summary = solve_damped_newton(options, problem, x);
  v = with(x);
  return summary;
}

StallSampleDerivatives stall_sample_derivatives(const OneraStallCoefficients& st, double d, double sl, double cv,
                                                double omega, double c1, double alpha_rate) {
  const double d2 = d * d, root = st.r20 + st.r22 * d2;
  const double r1 = st.r10 + st.r12 * d2, r2 = root * root, r3c = st.r30 + st.r32 * d2, r3 = r3c * r2;
  const double dr1 = 2.0 * st.r12 * d, dr2 = 4.0 * st.r22 * d * root, dr3 = 2.0 * st.r32 * d * r2 + r3c * dr2;
  StallSampleDerivatives out;
  out.r1 = r1;
  out.r2 = r2;
  out.d_alpha = (dr1 * omega * c1 + dr2 * (cv + d) + r2 + dr3 * sl * alpha_rate) * sl;
  out.d_rate = r3 * sl;
  return out;
}

Eigen::VectorXd shifted_coefficients(const Eigen::VectorXd& coefficients, double shift) {
  Eigen::VectorXd c = coefficients;
  for (Eigen::Index n = 1; 2 * n < c.size(); ++n) {
    const double a = c[2 * n - 1], b = c[2 * n];
    const double cs = std::cos(static_cast<double>(n) * shift), sn = std::sin(static_cast<double>(n) * shift);
    c[2 * n - 1] = a * cs + b * sn;
    c[2 * n] = b * cs - a * sn;
  }
  return c;
}

double value_at_origin(const Eigen::VectorXd& c) {
  double v = c[0];
  for (Eigen::Index n = 1; 2 * n < c.size(); ++n) v += c[2 * n - 1];
  return v;
}

double rate_at_origin(const Eigen::VectorXd& c, double omega) {
  double v = 0.0;
  for (Eigen::Index n = 1; 2 * n < c.size(); ++n) v += static_cast<double>(n) * omega * c[2 * n];
  return v;
}

}  // namespace stallflutter
