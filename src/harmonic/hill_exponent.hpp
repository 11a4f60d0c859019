#pragma once
/// @file
/// A Floquet exponent of an HB-N cycle by Hill's method (docs/model.md section 9a): the
/// perturbation e^(lambda tau) p(psi) of the cycle, p periodic in psi = omega tau, expanded in the
/// HB-N's own harmonics, so that every d/dtau of the linearised equations becomes
/// omega d/dpsi + lambda. The linearised HB-N equations are then A(lambda) P = 0, a nonlinear
/// eigenproblem in lambda (quadratic in the structure's and the stall oscillators' inertia,
/// rational in the circulatory lag, which the HB-N eliminates in the frequency domain).
///
/// lambda is per tau (tau = U t / b), T = 2 pi / omega the period in tau, the multiplier
/// mu = exp(lambda T). A Floquet exponent is defined modulo i omega (lambda + i m omega has the
/// same multiplier and the eigenvector shifted by m harmonics): the one returned is the one Newton
/// converges to, its multiplier the answer. Truncation to N harmonics makes the exponents whose
/// eigenvectors crowd the highest harmonics spurious: `highest_harmonic_share` says how much of
/// the eigenvector is there.

#include <complex>
#include <string>

namespace stallflutter {

struct HillOptions {
  /// Newton steps at most per exponent, >= 1.
  int max_iterations = 30;
  /// Converged when the Newton step |delta lambda| T <= tolerance: the multiplier is then
  /// stationary to about this, relatively (its truncation error is the HB-N's); in (0, 1).
  double tolerance = 1e-12;

  [[nodiscard]] bool IsValid(std::string* why) const;
};

enum class HillTermination {
  kConverged,      ///< Newton met the tolerance
  kNotConverged,   ///< max_iterations steps without meeting it
  kSingular,       ///< A(lambda) or the Newton denominator was singular or not finite
  kInvalidInput,   ///< a solution of the wrong size, a non-positive frequency, a non-finite seed
  kInvalidOptions, ///< HillOptions::IsValid refused them
};
/// "converged", "not_converged", "singular", "invalid_input", "invalid_options".
const char* to_string(HillTermination termination);

struct HillExponent {
  HillTermination termination = HillTermination::kInvalidInput;
  std::string message;  ///< one sentence: the exponent and multiplier, or why there are none
  std::complex<double> seed;
  std::complex<double> exponent;    ///< lambda, per tau
  std::complex<double> multiplier;  ///< exp(lambda T)
  int iterations = 0;               ///< Newton steps (one factorisation of A(lambda) each)
  /// |A(lambda) P| / |P| at the end, P the eigenvector (the equations as the HB-N writes them).
  double residual = 0.0;
  /// The share of |P|^2 in the highest harmonic: near 0 for a well resolved exponent.
  double highest_harmonic_share = 0.0;

  [[nodiscard]] bool converged() const { return termination == HillTermination::kConverged; }
  [[nodiscard]] std::string BriefReport() const;  ///< one line: termination and message
};

}  // namespace stallflutter
