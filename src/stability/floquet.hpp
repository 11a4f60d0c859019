#pragma once
/// @file
/// Floquet multipliers of a periodic orbit of a piecewise-smooth ODE, in particular of a settled
/// limit cycle of `AeroelasticSystem` (the ONERA model with a piecewise-linear static deviation).
///
/// The monodromy matrix Phi(T) = d y(t0 + T) / d y(t0) is integrated with CVODE from the
/// variational equations Phi' = J(y) Phi together with y (an augmented system of n + n^2
/// states), region by region: inside a region the right-hand side is smooth (its region index
/// held fixed) and J is its central-difference Jacobian. At every located crossing of a
/// switching surface g(t, y) = 0 the saltation matrix
///     S = I + (f_plus - f_minus) grad_g^T / (grad_g . f_minus + dg/dt)
/// (f_minus: the field before switching the region, f_plus: after) is applied to Phi, the region
/// is switched and CVODE restarts. The flow map is never differenced across a kink.
///
/// The multipliers are the eigenvalues of Phi(T). For an autonomous system one of them is 1 (the
/// phase direction, f(y0) -> f(y(T)) = f(y0)): how close the computed one is to 1 measures the
/// accuracy of the whole computation (tolerances, orbit closure, period).

#include <Eigen/Dense>
#include <complex>
#include <span>
#include <string>
#include <vector>

#include "model/aeroelastic_system.hpp"
#include "model/model_definition.hpp"
#include "model/strip_aeroelastic_system.hpp"
#include "numerics/integration_tolerances.hpp"
#include "numerics/piecewise_ode_system.hpp"
#include "stability/floquet_krylov.hpp"

namespace stallflutter {

struct LimitCycle;

struct MonodromyOptions {
  IntegrationTolerances tolerances{1e-10, 1e-12};  ///< CVODE, on y and Phi alike
  double jacobian_step = 1e-7;        ///< central differences of f: step jacobian_step (1 + |y_i|), in (0, 1)
  long max_internal_steps = 100000;   ///< between two crossings (CVODE's mxstep), >= 1
  int max_crossings = 100000;         ///< over the whole duration, >= 0
  /// J from the system's closed-form Jacobian where it has one (PiecewiseOdeSystem::jacobian),
  /// else central differences of f. The differences' rounding, eps |f| / (jacobian_step |y|),
  /// is about 2e-9 of J: on the report's wing it moves the multiplier nearest the unit circle
  /// by 1e-8, which the closed form does not.
  bool closed_form_jacobian = true;

  [[nodiscard]] bool IsValid(std::string* why) const;
};

enum class MonodromyTermination {
  kComputed,           ///< Phi(t0 + duration) is there
  kCrossingFailed,     ///< no saltation matrix at a crossing: f rejected the state, or a grazing crossing
  kCrossingLimit,      ///< more than MonodromyOptions::max_crossings crossings
  kIntegrationFailed,  ///< CVODE could not start, restart or reach the end (message: why)
  kNonFiniteMatrix,    ///< the integrated Phi is not finite
  kInvalidInput,       ///< a state of the wrong size, a non-finite start or a non-positive duration
  kInvalidOptions,     ///< MonodromyOptions::IsValid refused them
};
/// "computed", "crossing_failed", "crossing_limit", "integration_failed", "non_finite_matrix",
/// "invalid_input", "invalid_options".
const char* to_string(MonodromyTermination termination);

struct Monodromy {
  MonodromyTermination termination = MonodromyTermination::kInvalidInput;
  std::string message;              ///< one sentence: why it ended
  Eigen::MatrixXd matrix;           ///< Phi(t0 + duration), saltations included
  std::vector<double> final_state;  ///< y(t0 + duration)
  int crossings = 0;                ///< switching-surface crossings (saltations applied)
  long steps = 0;
  long rhs_evaluations = 0;         ///< of the augmented system
  long system_rhs_evaluations = 0;  ///< of the system's own f: 2n + 1 per augmented evaluation

  [[nodiscard]] bool usable() const { return termination == MonodromyTermination::kComputed; }
  [[nodiscard]] std::string BriefReport() const;  ///< one line: termination and message
};

/// Integrates y and Phi from (t0, y0), Phi(t0) = I, to exactly t0 + duration, starting in the
/// system's current region. Any PiecewiseOdeSystem (numerics/piecewise_ode_system.hpp): its
/// events are the switching surfaces g_k, cross() switches the region, switching_gradient()
/// gives grad g_k and dg_k/dt for the saltation matrix; generic, so that this code path is
/// checked on systems with closed-form answers.
Monodromy monodromy(PiecewiseOdeSystem& system, std::span<const double> y0, double t0,
                    double duration, const MonodromyOptions& options = {});

/// How floquet_multipliers computes the multipliers.
enum class FloquetMethod {
  kKrylov,         ///< the dominant ones by Arnoldi on the monodromy operator (floquet_krylov.hpp)
  kFullMonodromy,  ///< all of them, from the monodromy matrix (CVODE, n + n^2 states): the reference
};
/// "krylov", "full_monodromy".
const char* to_string(FloquetMethod method);

struct FloquetOptions {
  FloquetMethod method = FloquetMethod::kKrylov;
  IntegrationTolerances tolerances{1e-10, 1e-12};  ///< of the monodromy integration (kFullMonodromy)
  double stability_tolerance = 1e-6;  ///< stable: every nontrivial |mu| < 1 - stability_tolerance; in [0, 1)
  double jacobian_step = 1e-7;        ///< as MonodromyOptions::jacobian_step (kFullMonodromy)
  /// As MonodromyOptions::closed_form_jacobian (kFullMonodromy; kKrylov has its own in krylov).
  bool closed_form_jacobian = true;
  double start_tau = 0.0;             ///< tau of y0 (matters only with a gust; keep it over), finite
  long max_internal_steps = 100000;   ///< as MonodromyOptions::max_internal_steps (kFullMonodromy)
  /// Everything of kKrylov, its integration included (autonomous is always true here).
  DominantMultipliersOptions krylov;

  [[nodiscard]] bool IsValid(std::string* why) const;
};

enum class FloquetTermination {
  kComputed,           ///< the multipliers are there
  kIntegrationFailed,  ///< the monodromy integration stopped (message: why)
  kEigenvalueFailure,  ///< the eigenvalue iteration did not converge
  kNotConverged,       ///< kKrylov: the Ritz residuals stayed above the tolerance (no verdict)
  kInvalidInput,       ///< a state of the wrong size, a non-square or non-finite matrix, no samples
  kInvalidOptions,     ///< FloquetOptions::IsValid refused them
};
const char* to_string(FloquetTermination termination);

struct FloquetResult {
  FloquetTermination termination = FloquetTermination::kInvalidInput;
  std::string message;  ///< one sentence: the verdict, or why there is none
  /// Sorted by decreasing modulus: all n (kFullMonodromy), or the trivial one (its check q0 . M q0)
  /// and the converged dominant ones (kKrylov).
  std::vector<std::complex<double>> multipliers;
  std::complex<double> trivial;                   ///< the one nearest 1
  double largest_nontrivial_modulus = 0.0;
  bool stable = false;  ///< usable() and all nontrivial |mu| < 1 - stability_tolerance
  int kink_crossings = 0;
  Eigen::MatrixXd monodromy;  ///< Phi(T) (kFullMonodromy; empty with kKrylov)
  FloquetMethod method = FloquetMethod::kFullMonodromy;
  int products = 0;           ///< monodromy-vector products (kKrylov) or n (kFullMonodromy)
  long rhs_evaluations = 0;   ///< of the system's f (the cost)
  /// max_i |y_i(T) - y0_i| / max(1, max_i |y0_i|): how well y0 and period_tau close the orbit.
  double closure_error = 0.0;

  [[nodiscard]] bool usable() const { return termination == FloquetTermination::kComputed; }
  [[nodiscard]] std::string BriefReport() const;  ///< one line: termination and message
};

/// The multipliers of the monodromy matrix, sorted by decreasing modulus (then decreasing
/// imaginary part); with the trivial one (nearest 1) and the stability verdict.
FloquetResult classify_multipliers(const Eigen::MatrixXd& monodromy_matrix, double stability_tolerance);

/// Floquet multipliers of the periodic orbit of `system` through y0 (a state on the cycle, e.g.
/// LimitCycle::samples.state_at_tau0) with period period_tau. The regions of the static deviation
/// (and of pitch freeplay) are set from y0 here (AeroelasticSystem::set_regions_from_state); the
/// switching surfaces are the node events kEventNodeBelow / kEventNodeAbove, with the gradient of
/// alpha_ref, which is linear in y, and with freeplay its corner events (gradient e_{q2}; the field
/// is continuous there, so their saltation is the identity); the others are ignored. The system must be autonomous over the period
/// (no gust acting). On return the system's region is the one at the end of the period.
FloquetResult floquet_multipliers(AeroelasticSystem& system, std::vector<double> y0, double period_tau,
                                  const FloquetOptions& options = {});

/// The same for strip theory (issue 11): the regions of every station set from y0
/// (StripAeroelasticSystem::set_regions_from_state), the switching surfaces the 2 N node events
/// (alpha_s - node, their gradient exact: Theta_s on q, -H_s on q'), the section and limit
/// events ignored; one code path with the two-mode overload (the method, the options, the
/// result alike). On return the regions are those at the end of the period.
FloquetResult floquet_multipliers(StripAeroelasticSystem& system, std::vector<double> y0, double period_tau,
                                  const FloquetOptions& options = {});

/// A periodic orbit of `AeroelasticSystem` found by shooting, stable or not (an unstable cycle is
/// never settled into by the time domain).
struct PeriodicOrbitOptions {
  FloquetOptions floquet;          ///< tolerances of each shooting integration, and of the verdict
  int max_iterations = 30;         ///< Newton steps (one integration each), >= 1
  double tolerance = 1e-9;         ///< on the closure (PeriodicOrbit::closure_error), > 0
  int section_mode = 0;            ///< phase condition: q'_mode = 0 at y0 (a maximum of q_mode); 0 or 1 (strip: < modes)

  [[nodiscard]] bool IsValid(std::string* why) const;
};

enum class PeriodicOrbitTermination {
  kConverged,
  kMaxIterations,      ///< max_iterations steps without closing the orbit
  kDiverged,           ///< a step doubled the closure (or more)
  kSingularSystem,     ///< the shooting matrix [Phi - I, f; e_phase^T, 0] is singular
  kIntegrationFailed,  ///< a shot failed, or the period became non-positive (message: why)
  kMultipliersFailed,  ///< closed, but its monodromy matrix gave no multipliers
  kInvalidInput,       ///< a state of the wrong size or a non-positive period guess
  kInvalidOptions,     ///< PeriodicOrbitOptions::IsValid refused them
};
const char* to_string(PeriodicOrbitTermination termination);

struct PeriodicOrbit {
  PeriodicOrbitTermination termination = PeriodicOrbitTermination::kInvalidInput;
  std::string message;  ///< one sentence: why it ended
  std::vector<double> state;  ///< y0 on the orbit, with q'_section_mode = 0
  double period_tau = 0.0;
  int iterations = 0;
  /// max(max_i |y_i(T) - y0_i|, |q'_mode(y0)|) / max(1, max_i |y0_i|), at the returned state
  double closure_error = 0.0;
  FloquetResult floquet;       ///< multipliers of the orbit through `state`

  [[nodiscard]] bool converged() const { return termination == PeriodicOrbitTermination::kConverged; }
  [[nodiscard]] std::string BriefReport() const;  ///< one line: termination and message
};

/// Newton (solve_damped_newton) on the shooting equations y(T; y0) - y0 = 0 with the phase
/// condition q'_mode(y0) = 0; each evaluation integrates the monodromy matrix, which is the
/// Jacobian's block, and the last one gives the multipliers. Start from a nearby orbit (e.g. a
/// settled cycle at a nearby speed: the state is nondimensional in tau). Undamped steps (full
/// pivoting), converged on the closure alone; fails when a step doubles the closure.
PeriodicOrbit find_periodic_orbit(AeroelasticSystem& system, std::vector<double> y_guess,
                                  double period_guess, const PeriodicOrbitOptions& options = {});

/// The same for strip theory: the phase condition on the rate of mode section_mode (which must
/// be one of the structure's modes, else kInvalidOptions), the switching surfaces those of the
/// strip floquet_multipliers; each shot integrates the full monodromy (n + n^2 states).
PeriodicOrbit find_periodic_orbit(StripAeroelasticSystem& system, std::vector<double> y_guess,
                                  double period_guess, const PeriodicOrbitOptions& options = {});

/// The same for a limit cycle that `simulate(definition, speed_m_s, ...)` settled into, from
/// its samples (state_at_tau0, period_tau; start_tau is set to samples.tau0).
FloquetResult floquet_multipliers(const ModelDefinition& definition, double speed_m_s,
                                  const LimitCycle& cycle, FloquetOptions options = {});

}  // namespace stallflutter
