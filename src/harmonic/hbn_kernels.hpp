#pragma once
/// @file
/// Pieces shared by the HB-N solvers (HarmonicBalanceN of the two-mode model, StripHarmonicBalance
/// of strip theory): their Newton on a subset of the unknowns, the pointwise derivatives of the
/// AFT stall residual at one sample, and the time shift of Fourier coefficients.

#include <Eigen/Dense>

#include <functional>
#include <vector>

#include "harmonic/fourier_basis.hpp"
#include "model/onera_coefficients.hpp"
#include "numerics/damped_newton.hpp"

namespace stallflutter {

/// HB-N's Newton settings: partial-pivoting LU (the systems grow with N), up to 30 step halvings,
/// the given tolerances and iterations.
DampedNewtonOptions hbn_newton_options(double residual_tolerance, double step_tolerance, int max_iterations);

/// Damped Newton on the unknowns `active` of v (the others held at v's values): all rows when
/// every unknown is active, else the last |active| rows, whose unknowns are the last ones (the
/// stall equations given the motion). `residual(v, r)` and `jacobian(v)` are of the whole system.
/// v is updated with the last iterate.
DampedNewtonSummary solve_hbn_subset(const DampedNewtonOptions& options,
                                     const std::function<void(const Eigen::VectorXd&, Eigen::VectorXd&)>& residual,
                                     const std::function<Eigen::MatrixXd(const Eigen::VectorXd&)>& jacobian,
                                     const std::vector<int>& active, Eigen::VectorXd& v);

/// The pointwise derivatives of one AFT sample of the stall residual
///     R = Cz2'' + r1 Cz2' + r2 (Cz2 + dCz) + r3 s alpha',
/// r1, r2, r3 at the sample's deviation d = dCz(alpha) on a branch of slope s, Cz2' = omega
/// dCz2/dpsi: r1, r2 (the factors of Cz2' and Cz2), dR/dalpha and dR/dalpha'.
struct StallSampleDerivatives {
  double r1 = 0.0, r2 = 0.0, d_alpha = 0.0, d_rate = 0.0;
};
StallSampleDerivatives stall_sample_derivatives(const OneraStallCoefficients& stall, double deviation, double slope,
                                                double cz2, double omega, double cz2_per_psi, double alpha_rate);

/// The coefficients of x(psi + shift): harmonic n turned by n shift.
Eigen::VectorXd shifted_coefficients(const Eigen::VectorXd& coefficients, double shift);
/// x(0) and its tau-rate omega dx/dpsi at psi = 0 (omega the reduced frequency).
double value_at_origin(const Eigen::VectorXd& coefficients);
double rate_at_origin(const Eigen::VectorXd& coefficients, double omega);

}  // namespace stallflutter
