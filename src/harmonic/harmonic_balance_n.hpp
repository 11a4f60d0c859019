#pragma once
/// @file
/// General harmonic balance (HB-N) of the same model the time domain integrates: N harmonics of
/// the modal coordinates and of the stall parts CL2, CM2; the instantaneous ONERA law and the
/// kinks of dCz evaluated by alternating frequency-time (AFT); the frequency as an unknown with
/// the phase fixed by q2's first cosine coefficient = 0 (the report's q2c = 0).
///
/// Signals, in the phase psi = omega tau of the cycle (omega = k, the reduced frequency):
///     x(psi) = a0 + sum_{n=1..N} [a_n cos(n psi) + b_n sin(n psi)].
/// Equations:
///  - structure, harmonic by harmonic, exact (the linear aerodynamics is linear):
///    Z(n omega) Q_n = int H CL2_n + 2 int Theta CM2_n (+ the root-angle load at n = 0);
///  - stall parts, by AFT: R(psi_j) = Cz2'' + r1 Cz2' + r2 (Cz2 + dCz) + r3 dCz' at M uniform
///    samples, with r1, r2, r3 at the instantaneous dCz(alpha_ref(psi_j)) (or, `frozen`, at its
///    cycle mean: the report's approximation), projected back onto the N harmonics;
///  - the restoring-force terms beyond the linear spring (polynomial springs, pitch freeplay's
///    K_22 (F(q2) - q2) on each sample's side of the gap), by AFT in the structure rows. A
///    polynomial is resolved exactly by M >= 3N + 1 samples (spectral convergence in N);
///    freeplay's corners make F'' a jump, so its harmonics decay like n^-2 and HB-N converges
///    algebraically in N, and its sampling error is O(M^-2): keep the default M = 128 N (or
///    larger), not the 3N + 1 a polynomial needs.
/// The Jacobian is exact (analytic through the AFT; the branch of dCz at each sample is that of
/// the current iterate, so it is the derivative of the discrete equations). Newton is
/// solve_damped_newton with partial-pivoting LU and up to 30 step halvings.
/// N = 1 with frozen coefficients is the report's method, except that the report evaluates the
/// harmonics of dCz in closed form and drops its higher harmonics from the stall ODE's forcing.

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "harmonic/fourier_basis.hpp"
#include "harmonic/report_harmonic_balance.hpp"
#include "simulation/limit_cycle.hpp"
#include "model/aeroelastic_system.hpp"
#include "model/model_definition.hpp"

namespace stallflutter {

struct HbnOptions {
  int harmonics = 5;                  ///< N, >= 1
  int samples = 0;                    ///< AFT samples per period M; 0: 128 N; else M >= 3 N + 1
  bool frozen_coefficients = false;   ///< r1, r2, r3 at the cycle-mean deviation (the report's)
  int max_iterations = 40;            ///< Newton steps, >= 1
  double residual_tolerance = 1e-10;  ///< on max |r_i| (nondimensional equations), > 0
  double step_tolerance = 1e-10;      ///< on max |dv_i| / (1 + max |v_i|), > 0 (+inf: the residual alone)

  [[nodiscard]] bool IsValid(std::string* why) const;
};

/// Fourier coefficients of one periodic signal: [a0, a1, b1, ..., aN, bN].
using FourierCoefficients = Eigen::VectorXd;

struct HbnSolution {
  int harmonics = 0;
  double omega = 0.0;  ///< reduced frequency k = omega_phys b / U (per tau)
  FourierCoefficients q1, q2, cl2, cm2;

  /// Zero-padded or truncated to n harmonics.
  [[nodiscard]] HbnSolution resized(int n) const;
  [[nodiscard]] double first_harmonic(const FourierCoefficients& x) const { return std::hypot(x[1], x[2]); }
};

struct HbnResult : HbSolveStatus {
  HbnSolution solution;
  double speed_m_s = 0.0;
  double frequency_hz = 0.0;
  double q1_amplitude = 0.0, q2_amplitude = 0.0;  ///< first harmonics
  double alpha_mean_deg = 0.0, alpha_amplitude_deg = 0.0;

  [[nodiscard]] std::string BriefReport() const;
  [[nodiscard]] std::string FullReport() const;
};

class HarmonicBalanceN {
 public:
  /// With options that HbnOptions::IsValid refuses, solve() returns kInvalidOptions with its
  /// sentence, and the other members return empty values.
  HarmonicBalanceN(const ModelDefinition& definition, double speed_m_s, HbnOptions options);

  /// False if constructed from invalid options (*why: the refusal).
  [[nodiscard]] bool valid(std::string* why = nullptr) const;

  [[nodiscard]] HbnResult solve(HbnSolution guess) const;

  /// Start from a settled time-domain cycle (means and first harmonics, phase shifted so that
  /// q2's cosine coefficient vanishes); the stall parts are solved for given that motion.
  [[nodiscard]] HbnSolution guess_from_limit_cycle(const LimitCycle& cycle) const;
  /// Start from the settled cycle's samples: all N harmonics of q1 and q2 from their spectrum
  /// (a much closer start than the first harmonics alone when N is large). Empty (which solve
  /// refuses, kInvalidInput) if the samples resolve no harmonic.
  [[nodiscard]] HbnSolution guess_from_samples(const SettledSamples& samples, double reduced_frequency) const;
  /// Start from a report HB-1 state.
  [[nodiscard]] HbnSolution guess_from_report(const Hb1State& state) const;

  /// The residual (structure then stall equations), for tests.
  [[nodiscard]] Eigen::VectorXd residual(const HbnSolution& x) const;

  /// For continuation in airspeed: y = (the unknown vector of pack_unknowns, U in m/s); f the
  /// 4 (2N + 1) residuals; the exact Jacobian d f / d y (4 (2N + 1) x (4 (2N + 1) + 1)) if asked.
  void residual_with_speed(const Eigen::VectorXd& y, Eigen::VectorXd& f, Eigen::MatrixXd* jacobian) const;
  /// The unknown vector: the coefficients of q1, q2, CL2, CM2, with q2's a1 slot holding omega.
  [[nodiscard]] Eigen::VectorXd pack_unknowns(const HbnSolution& x) const;
  [[nodiscard]] HbnSolution unpack_unknowns(const Eigen::VectorXd& v) const;
  /// The Jacobian d r / d v of pack_unknowns' v (4 W x 4 W) for b / U: analytic through the AFT (the
  /// pointwise derivatives of the stall residual, sampled, as multiplication operators built
  /// from their mean products with the harmonics up to 2N: O(M N) work, not O(M W^2)); the
  /// frequency column's structure rows by a complex step of the structure residual alone. The
  /// frozen-coefficient variant couples every sample through the mean deviation; it is
  /// differentiated by complex step column by column instead.
  [[nodiscard]] Eigen::MatrixXd jacobian(const Eigen::VectorXd& v, double b_over_u) const;
  /// The same Jacobian by complex steps through the whole residual, column by column: exact to
  /// rounding, 4 W complex evaluations (the frozen law's Jacobian; a reference for tests).
  [[nodiscard]] Eigen::MatrixXd complex_step_jacobian(const Eigen::VectorXd& v, double b_over_u) const;


  /// The Fourier coefficients of alpha_ref at the solution (linear in the modal ones: exact).
  [[nodiscard]] FourierCoefficients alpha_coefficients(const HbnSolution& x) const;
  /// Samples of alpha_ref over one period at the solution (for reports and tests).
  [[nodiscard]] std::vector<double> alpha_samples(const HbnSolution& x) const;

  [[nodiscard]] int sample_count() const { return samples_; }

  /// The full time-domain state (AeroelasticSystem layout) at phase psi of a solution: modal
  /// coordinates and rates, the lag states' periodic response to the motion, the stall parts.
  /// A point on (near) the periodic orbit, e.g. to start shooting or Floquet from.
  [[nodiscard]] std::vector<double> state_at_phase(const HbnSolution& x, double psi) const;
  /// The phase of the maximum of q_mode over the cycle (where q_mode' = 0, as on the time
  /// domain's Poincare section).
  [[nodiscard]] double phase_of_maximum(const HbnSolution& x, int mode) const;

 private:
  template <class T>
  void evaluate(const Eigen::Matrix<T, Eigen::Dynamic, 1>& unknowns, Eigen::Matrix<T, Eigen::Dynamic, 1>& r) const;
  /// The structure rows of the residual (2 (2N + 1)), for any scalar (complex steps in omega, b / U).
  template <class T, class V>
  void structure_residual(const V& unknowns, const T& omega, const T& b_over_u,
                          Eigen::Matrix<T, Eigen::Dynamic, 1>& r) const;
  /// The Galerkin matrix of multiplying by a sampled function d, P diag(d) E0 (2N + 1 square),
  /// from d's mean products with the harmonics up to 2N, products_ d.
  [[nodiscard]] Eigen::MatrixXd multiplication_operator(const Eigen::VectorXd& means) const;
  template <class T>
  void evaluate_at(const Eigen::Matrix<T, Eigen::Dynamic, 1>& unknowns, const T& b_over_u,
                   Eigen::Matrix<T, Eigen::Dynamic, 1>& r) const;
  [[nodiscard]] Eigen::VectorXd pack(const HbnSolution& x) const;
  [[nodiscard]] HbnSolution with_stall_parts(HbnSolution x) const;  // solves CL2, CM2 for the motion
  [[nodiscard]] HbnSolution unpack(const Eigen::VectorXd& v) const;
  HbnResult newton(Eigen::VectorXd v, const std::vector<int>& active, int max_iterations) const;
  void describe(HbnResult& r) const;

  ModelDefinition definition_;
  AeroelasticSystem system_;
  HbnOptions options_;
  bool valid_ = false;
  std::string invalid_why_;
  int n_ = 0, width_ = 0, samples_ = 0;
  Eigen::MatrixXd e0_, e1_, e2_, projection_;  // basis samples (value, d/dpsi, d2/dpsi2), DFT
  Eigen::MatrixXd products_;                   // mean products with cos, sin of order <= 2N
  Eigen::MatrixXd d1_, d2_;                    // d/dpsi and d2/dpsi2 on the coefficients
  FourierBasis basis_;                         // the above, and multiplication_operator
  Eigen::MatrixXcd e0c_, e1c_, e2c_, projection_c_;  // the same, complex, for the complex step
  template <class T>
  [[nodiscard]] const Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>& basis(int which) const;
};

}  // namespace stallflutter
