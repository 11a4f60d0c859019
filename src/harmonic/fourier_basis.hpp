#pragma once
/// @file
/// The truncated Fourier basis of the harmonic balances (HB-N of the two-mode model and of
/// strip theory) and its alternating frequency-time (AFT) operators.
///
/// A periodic signal in the phase psi of the cycle is held by W = 2N + 1 coefficients
///     x(psi) = a0 + sum_{n=1..N} [a_n cos(n psi) + b_n sin(n psi)],   [a0, a1, b1, ..., aN, bN].
/// At M uniform samples psi_j = 2 pi j / M:
///  - e0, e1, e2 (M x W) sample the value, d/dpsi and d^2/dpsi^2 of a coefficient vector;
///  - projection (W x M) is the trapezoidal DFT back onto the N harmonics (P E0 = I for M > 2N);
///  - products ((4N + 1) x M) gives a sampled function's mean products with cos(m psi), sin(m psi),
///    m <= 2N, from which multiplication_operator builds P diag(d) E0 exactly;
///  - d1, d2 (W x W) differentiate coefficients: a cos(n psi) + b sin(n psi) -> (n b, -n a).

#include <Eigen/Dense>

namespace stallflutter {

struct FourierBasis {
  int harmonics = 0, width = 0, samples = 0;  ///< N, W = 2N + 1, M
  Eigen::MatrixXd e0, e1, e2, projection, products, d1, d2;

  /// The basis of N >= 1 harmonics at M > 2N samples.
  FourierBasis(int harmonics, int samples);
  FourierBasis() = default;

  /// The Galerkin matrix of multiplying by a sampled function d, P diag(d) E0 (W x W), from d's
  /// mean products with the harmonics up to 2N (`means` = products * d).
  [[nodiscard]] Eigen::MatrixXd multiplication_operator(const Eigen::VectorXd& means) const;
  /// t d1 and t d2 for a W-column t, in O(W^2) (the same values as the dense products): column 2k
  /// of t d1 is k times t's column 2k - 1, column 2k - 1 is -k times its column 2k; d2 = -k^2 on both.
  [[nodiscard]] static Eigen::MatrixXd times_d1(const Eigen::MatrixXd& t);
  [[nodiscard]] static Eigen::MatrixXd times_d2(const Eigen::MatrixXd& t);
};

}  // namespace stallflutter
