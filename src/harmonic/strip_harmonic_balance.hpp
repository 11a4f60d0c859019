#pragma once
/// @file
/// HB-N of strip theory (issue 11; docs/model.md section 4.2): the harmonic balance of
/// StripAeroelasticSystem, n modes and N span stations with the ONERA stall at every station,
/// the same method as HarmonicBalanceN (harmonic_balance_n.hpp) with n modal unknowns and
/// 2 N_s stall unknowns.
///
/// Signals in the phase psi = omega tau (omega the reduced frequency, per tau = U t / b):
///     x(psi) = a0 + sum_{n=1..N} [a_n cos(n psi) + b_n sin(n psi)]   (FourierBasis).
/// Unknowns: the coefficients of q_1..q_n, then per station s those of CL2_s and CM2_s; the
/// cosine coefficient a_1 of the phase mode p is fixed at 0 and its slot carries omega.
/// Equations, with the phasor X = a - i b of harmonic n and nu = n omega:
///  - structure, harmonic by harmonic, exact (the linear aerodynamics is linear in the motion):
///        G(nu) Q_n = sum_s [W_L,s CL2_{s,n} + W_M,s CM2_{s,n}]  (+ the root-angle load at n = 0),
///        G(nu) = K - nu^2 M + i nu D - sum_s sum_{X = L, M} W_X,s^T [s1X rho_s (i nu Theta_s + nu^2 H_s)
///                - s2X rho_s^2 nu^2 Theta_s + s3X rho_s i nu Theta_s
///                + a0X C(i nu rho_s) ((1 + i nu rho_s) Theta_s - i nu H_s)],
///    W_L = diag(w rho) H, W_M = 2 diag(w rho^2) Theta, rho_s the chord ratio (station s sees the
///    reduced frequency rho_s nu), C(s) = lam2 + sum_k c_k / (s + p_k) the lag of the circulatory
///    lift (z_k = c_k w / (i nu rho_s + p_k));
///    StripAeroelasticSystem has no structural nonlinearity (no polynomial spring or freeplay);
///  - stall parts, by AFT at every station: at M uniform samples
///        R_s(psi_j) = rho_s^2 Cz2'' + rho_s r1 Cz2' + r2 (Cz2 + dCz(alpha_s)) + rho_s r3 dCz'(alpha_s) alpha_s'
///    (the oscillator in the station's own time tau / rho_s, rates per tau),
///    alpha_s = theta_R + Theta_s . q - H_s . q', r1, r2, r3 at the instantaneous dCz(alpha_s(psi_j))
///    on each sample's branch of the polar (the station's own kinks), projected onto the N harmonics.
/// The Jacobian is exact: per station, the pointwise derivatives of R_s as multiplication
/// operators (FourierBasis::multiplication_operator), O(N_s M N) work; the frequency column of
/// the structure rows from dG/dnu in closed form. Newton is solve_damped_newton (partial-pivoting
/// LU, up to 30 step halvings), as HarmonicBalanceN's.
/// A 2-mode strip structure whose stations all share one station's shapes (uniform_strip_structure)
/// is the reference-station model, and this solver is then HarmonicBalanceN (tested).

#include <Eigen/Dense>

#include <complex>
#include <functional>
#include <string>
#include <vector>

#include "harmonic/fourier_basis.hpp"
#include "harmonic/hill_exponent.hpp"
#include "harmonic/harmonic_balance_n.hpp"  // HbnOptions, FourierCoefficients
#include "harmonic/report_harmonic_balance.hpp"  // HbSolveStatus
#include "model/model_definition.hpp"
#include "model/strip_aeroelastic_system.hpp"
#include "model/strip_structure.hpp"
#include "simulation/limit_cycle.hpp"
#include "simulation/time_simulation.hpp"

namespace stallflutter {

struct StripHbnSolution {
  int harmonics = 0;
  int phase_mode = 0;  ///< the mode whose first cosine coefficient is 0 (0-based)
  double omega = 0.0;  ///< reduced frequency k = omega_phys b / U
  std::vector<FourierCoefficients> q;          ///< n modes
  std::vector<FourierCoefficients> cl2, cm2;   ///< N_s stations

  /// Zero-padded or truncated to n harmonics.
  [[nodiscard]] StripHbnSolution resized(int n) const;
};

struct StripHbnResult : HbSolveStatus {
  StripHbnSolution solution;
  double speed_m_s = 0.0;
  double frequency_hz = 0.0;
  std::vector<double> modal_amplitudes;             ///< first harmonic of each mode, hypot(a1, b1)
  std::vector<double> station_alpha_mean_deg;       ///< per station, root to tip
  std::vector<double> station_alpha_amplitude_deg;  ///< first harmonic per station
  int monitor_station = 0;                          ///< StripAeroelasticSystem::monitor_station
  double monitor_alpha_amplitude_deg = 0.0;
  double tip_alpha_amplitude_deg = 0.0;             ///< at the outermost station

  [[nodiscard]] std::string BriefReport() const;  ///< one line: HB-N, termination, message
  [[nodiscard]] std::string FullReport() const;
};

/// A settled strip cycle sampled uniformly over whole periods (all n modes), e.g. by
/// strip_cycle_samples: the start of HB-N.
struct StripCycleSamples {
  bool usable = false;
  std::string message;      ///< one sentence: what was sampled, or why nothing was
  double reduced_frequency = 0.0;
  int periods = 0;
  Eigen::MatrixXd q;        ///< samples x n: sample j at tau0 + j periods T / samples
};

/// Samples the settled cycle of `samples` (LimitCycle::samples of a strip run: state_at_tau0 in
/// the StripAeroelasticSystem layout, period_tau) at `count` uniform points of one period, by
/// integrating the system once more over one period from state_at_tau0 with `options`'
/// integrator and tolerances (simulate_from_state; the regions set from the state).
StripCycleSamples strip_cycle_samples(StripAeroelasticSystem& system, const SettledSamples& samples,
                                      const SimulationOptions& options, int count = 256);

class StripHarmonicBalance {
 public:
  /// `structure` must pass StripStructure::Validate and `aero` the aerodynamic rules of
  /// ModelDefinition::Validate (as StripAeroelasticSystem); speed > 0. With options that
  /// HbnOptions::IsValid refuses (HbnOptions::frozen_coefficients is refused too: the report's
  /// frozen law is a one-station idea), solve() returns kInvalidOptions with its sentence.
  StripHarmonicBalance(const StripStructure& structure, const AerodynamicsDefinition& aero, double root_angle_rad,
                       double speed_m_s, HbnOptions options);

  [[nodiscard]] bool valid(std::string* why = nullptr) const;

  [[nodiscard]] StripHbnResult solve(const StripHbnSolution& guess) const;

  /// Start from a settled cycle's samples: all N harmonics of every mode from their spectrum,
  /// the phase mode the one with the largest first harmonic unless `phase_mode` >= 0, its phase
  /// moved so that its first cosine coefficient vanishes; the stall parts solved given the motion.
  /// Empty (solve refuses it, kInvalidInput) if the samples resolve no harmonic.
  [[nodiscard]] StripHbnSolution guess_from_samples(const StripCycleSamples& samples, int phase_mode = -1) const;

  /// The unknown vector (the phase mode's a1 slot holds omega) and back.
  [[nodiscard]] Eigen::VectorXd pack_unknowns(const StripHbnSolution& x) const;
  [[nodiscard]] StripHbnSolution unpack_unknowns(const Eigen::VectorXd& v, int phase_mode) const;
  /// The residual at v (structure rows n W, then per station CL2 and CM2 rows), for tests.
  [[nodiscard]] Eigen::VectorXd residual(const Eigen::VectorXd& v, int phase_mode) const;
  /// The analytic Jacobian d r / d v.
  [[nodiscard]] Eigen::MatrixXd jacobian(const Eigen::VectorXd& v, int phase_mode) const;
  /// The residual with the airspeed an unknown, for continuation (continue_branch): y = (v, U),
  /// v as pack_unknowns packs it and U in m/s; f = residual(v) of the solver built at U (the
  /// stiffness K_omega (b/U)^2 and damping D_omega b/U of the structure rows follow y's U; the
  /// stall rows, in reduced time, do not depend on U). If `jacobian` is not null, dF/dy
  /// (size x (size + 1)): jacobian(v) at U, then the speed column in closed form,
  /// -(2 K(U) + i nu D(U)) Q_n / U in the structure rows and zero in the stall rows (exact).
  /// Empty when the solver is not valid().
  void residual_with_speed(const Eigen::VectorXd& y, int phase_mode, Eigen::VectorXd& f,
                           Eigen::MatrixXd* jacobian) const;

  /// Floquet exponents of the cycle of solution `x` (converged at this solver's speed, any
  /// harmonics: resized to this solver's) by Hill's method (hill_exponent.hpp, docs/model.md
  /// section 9a): Newton's method from each seed (lambda per tau; e.g. log(mu) / T of a
  /// time-domain multiplier, or the exponent at the previous point of a branch), converging to
  /// the exponent nearest it in Newton's sense. Every factorisation of A(lambda) eliminates the
  /// stall unknowns station by station (2 N_s blocks of W x W), then solves the n W structure
  /// rows: O(N_s W^3 + (n W)^3), against O((n + 2 N_s)^3 W^3) for A(lambda) as one matrix.
  [[nodiscard]] std::vector<HillExponent> hill_exponents(const StripHbnSolution& x,
                                                         const std::vector<std::complex<double>>& seeds,
                                                         const HillOptions& options = {}) const;
  /// The same at airspeed speed_m_s (> 0) instead of the solver's: the structure rows' K(U) and
  /// D(U) follow it, as in residual_with_speed (a branch's points, one solver for all).
  [[nodiscard]] std::vector<HillExponent> hill_exponents(const StripHbnSolution& x, double speed_m_s,
                                                         const std::vector<std::complex<double>>& seeds,
                                                         const HillOptions& options = {}) const;

  /// Fourier coefficients of alpha_s at every station (linear in the modal ones: exact).
  [[nodiscard]] std::vector<FourierCoefficients> alpha_coefficients(const StripHbnSolution& x) const;

  /// The full time-domain state (StripAeroelasticSystem layout, rates per tau) at phase psi of a
  /// solution: modes and rates, every station's lag states' periodic response to its downwash,
  /// the stall parts and their rates. A point on (near) the periodic orbit.
  [[nodiscard]] std::vector<double> state_at_phase(const StripHbnSolution& x, double psi) const;

  /// The station whose alpha amplitude the result reports as the monitor's (default the last).
  void set_monitor_station(int station) { system_.set_monitor_station(static_cast<std::size_t>(station)); }

  [[nodiscard]] int modes() const { return n_modes_; }
  [[nodiscard]] int stations() const { return n_stations_; }
  [[nodiscard]] int sample_count() const { return basis_.samples; }
  [[nodiscard]] const StripAeroelasticSystem& system() const { return system_; }

 private:
  // The speed's parts of the structure rows, per tau: K_omega (b/U)^2 and D_omega b/U.
  struct SpeedTerms {
    Eigen::MatrixXd stiffness, damping;
  };
  [[nodiscard]] SpeedTerms speed_terms(double speed_m_s) const;
  void evaluate(const Eigen::VectorXd& v, int phase_mode, const SpeedTerms& speed, Eigen::VectorXd& r) const;
  [[nodiscard]] Eigen::MatrixXd jacobian_at(const Eigen::VectorXd& v, int phase_mode, const SpeedTerms& speed) const;
  // The complex matrix G(nu) of the structure rows and its derivative in nu.
  void impedance(double nu, const SpeedTerms& speed, Eigen::MatrixXcd& g, Eigen::MatrixXcd* dg) const;
  // G at a complex Laplace variable s per tau (G(nu) = G(s = i nu)) and dG/ds.
  void impedance_at(std::complex<double> s, const SpeedTerms& speed, Eigen::MatrixXcd& g, Eigen::MatrixXcd* dg) const;
  // The stall residual's pointwise derivatives at the AFT samples of solution v, per station s
  // and load (0 lift, 1 moment), as their mean products with the harmonics up to 2N ((4N + 1) x 5,
  // columns kStall*: rho r1, r2, dR/dalpha, rho dR/dalpha', dR/domega), handed to `use`. The
  // derivatives jump where alpha_s crosses a node, so sampled they are the exact derivatives of
  // the sampled residual (Newton's Jacobian) but only O(1/M) means of the continuous ones. For
  // `hill_operator` a sample whose cell holds a crossing weights its two branches by the cell's
  // shares (the crossing from alpha linear between samples), O(1/M^2), and dR/domega is left 0.
  enum StallColumn { kStallR1, kStallR2, kStallAlpha, kStallRate, kStallOmega };
  void for_each_stall_linearisation(const Eigen::VectorXd& v, int phase_mode, bool hill_operator,
                                    const std::function<void(Eigen::Index, int, const Eigen::MatrixXd&)>& use) const;
  [[nodiscard]] Eigen::MatrixXd modal_matrix(const Eigen::VectorXd& v, int phase_mode) const;  // W x n
  StripHbnResult newton(Eigen::VectorXd v, int phase_mode, const std::vector<int>& active, int max_iterations) const;
  [[nodiscard]] StripHbnSolution with_stall_parts(StripHbnSolution x) const;
  void describe(StripHbnResult& r) const;

  StripAeroelasticSystem system_;
  OneraLoadCoefficients lift_, moment_;
  LagModel lag_;
  OneraStallCoefficients stall_;
  HbnOptions options_;
  double root_angle_ = 0.0;
  bool valid_ = false;
  std::string invalid_why_;
  int n_ = 0, width_ = 0, n_modes_ = 0, n_stations_ = 0;
  FourierBasis basis_;
  // Constant parts of G(nu), X = lift (0), moment (1): the noncirculatory W_X^T diag(rho) Theta,
  // W_X^T diag(rho) H, W_X^T diag(rho^2) Theta (n x n), the circulatory ones per chord ratio; the
  // stall loads per unit CL2_s, CM2_s (n x N_s); the chord ratios; the root angle's load per radian (n).
  Eigen::MatrixXd rate_theta_[2], rate_h_[2], acceleration_theta_[2], lift_weight_t_, moment_weight_t_;
  std::vector<StripCirculationGroup> circulation_;
  Eigen::VectorXd rho_;
  SpeedTerms speed_terms_;  // at the construction speed
  Eigen::VectorXd root_load_;
};

}  // namespace stallflutter
