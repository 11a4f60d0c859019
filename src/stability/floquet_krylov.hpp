#pragma once
/// @file
/// The dominant Floquet multipliers of a periodic orbit of a piecewise-smooth ODE without the
/// monodromy matrix: a Krylov (Arnoldi) iteration on the monodromy operator M = d y(t0 + T) / d y(t0),
/// whose product with a direction v is one forward sensitivity integration over the period
/// (2n unknowns: y and v, v' = J(y) v with J v a directional central difference of f, and the
/// saltation v += (f+ - f-) (grad_g . v) / (grad_g . f- + dg/dt) at every kink crossing; the
/// kernel is stability/variational_block.hpp, shared with the full monodromy of floquet.hpp).
///
/// The multipliers: Rayleigh-Ritz on an orthonormal basis V of a growing space, the phase
/// direction q0 = f(t0, y0) / |f(t0, y0)| first (autonomous), then Arnoldi vectors (the image of
/// the newest vector, orthogonalised twice against V). Every product W = M V is kept, so that
/// the Ritz values are the eigenvalues of H = V^T W and for a Ritz pair (mu, x = V s), |s| = 1,
/// the residual |M x - mu x| = |W s - mu V s| is computed, not estimated. The trivial multiplier
/// is the Ritz value nearest 1 (as classify_multipliers picks it); q0 makes it converge at once.
/// (Projecting q0 out, M = [1, a^T; 0, B] on (q0, q0-perp), is exact only on a closed orbit:
/// on a settled cycle, closed to 1e-7, it moved the multipliers by 1e-7.) The first integration
/// carries q0 and the start vector together: k directions in one integration cost 1 + 2k
/// evaluations of f per step instead of 3k.
///
/// Convergence: the `count` largest nontrivial Ritz values (with the conjugate of the last when
/// it is complex) have residuals <= residual_tolerance, or V spans the whole space (then
/// V^T M V is M in another basis). A system of at most one_pass_up_to states is done in one
/// integration of all n directions (V = I). The directions leave out the system's passive
/// states (PiecewiseOdeSystem::passive_states, e.g. the two-mode wing's reference-station lags):
/// the monodromy is block-triangular in them, so their multipliers are exp(rate T), exact, and
/// the others are those of the monodromy on the remaining m states (V, n and the dimension are
/// then those m). Not converged within max_dimension is a termination, never a guess.

#include <complex>
#include <functional>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "numerics/integration_tolerances.hpp"
#include "numerics/piecewise_ode_system.hpp"

namespace stallflutter {

/// The integrator of the sensitivity integrations.
enum class SensitivityBackend {
  kAuto,        ///< Boost.Odeint fehlberg78 (the sweep's backend: 1/3 of dopri5's evaluations at 1e-9)
  kCvode,       ///< SUNDIALS CVODE (Adams), as the full monodromy
  kDopri5,      ///< Boost.Odeint Dormand-Prince 5(4)
  kFehlberg78,  ///< Boost.Odeint Runge-Kutta-Fehlberg 7(8)
};
/// "auto", "cvode", "dopri5", "fehlberg78".
const char* to_string(SensitivityBackend backend);

struct DominantMultipliersOptions {
  int count = 2;             ///< nontrivial multipliers wanted, the largest in modulus, >= 1
  int max_dimension = 20;    ///< bound on the basis vectors besides the phase direction, >= count
  /// |B x - mu x| of every wanted Ritz pair (x of unit norm) at convergence, in (0, 1): the
  /// multipliers are then within about this of exact ones (times their condition number).
  double residual_tolerance = 1e-9;
  /// A system of at most this many states is done in one integration of all n directions
  /// (V = I: the monodromy matrix itself, 1 + 2n evaluations of f per step, where Arnoldi could
  /// need up to n products at 3 each, one integration per product); >= 0.
  int one_pass_up_to = 20;
  /// Of each sensitivity integration, on y and v alike. 1e-9: on the report's wing the largest
  /// nontrivial |mu| is then within 3e-9 of the full monodromy's at 1e-10 (CVODE).
  IntegrationTolerances tolerances{1e-9, 1e-11};
  double jacobian_step = 1e-7;        ///< J v: step jacobian_step (1 + max|y_i|) / max|v_i|, in (0, 1)
  /// J v from the system's closed-form Jacobian where it has one (PiecewiseOdeSystem::jacobian;
  /// the two-mode AeroelasticSystem's: one call and a product per step, not 2n evaluations of
  /// f); false: always the central differences of f.
  bool closed_form_jacobian = true;
  long max_internal_steps = 100000;   ///< between two crossings, >= 1
  int max_crossings = 100000;         ///< over one period, >= 0
  SensitivityBackend backend = SensitivityBackend::kAuto;
  /// An autonomous orbit: f(t0, y0) is the first basis vector and the Ritz value nearest 1 is the
  /// trivial multiplier. false for a non-autonomous system or an equilibrium (f(y0) = 0), whose
  /// multipliers are all nontrivial.
  bool autonomous = true;

  [[nodiscard]] bool IsValid(std::string* why) const;
};

enum class DominantMultipliersTermination {
  kConverged,          ///< the wanted multipliers are there, to the residual tolerance
  kNotConverged,       ///< max_dimension products without reaching it (no verdict)
  kIntegrationFailed,  ///< a sensitivity integration stopped (message: why)
  kEigenvalueFailure,  ///< the eigenvalue iteration of the Hessenberg matrix did not converge
  kInvalidInput,       ///< a state of the wrong size, a non-finite start, a non-positive period, f(y0) = 0
  kInvalidOptions,     ///< DominantMultipliersOptions::IsValid refused them
};
/// "converged", "not_converged", "integration_failed", "eigenvalue_failure", "invalid_input",
/// "invalid_options".
const char* to_string(DominantMultipliersTermination termination);

struct DominantMultipliers {
  DominantMultipliersTermination termination = DominantMultipliersTermination::kInvalidInput;
  std::string message;  ///< one sentence: why it ended
  /// Every Ritz value of the last Krylov space, by decreasing modulus (then decreasing imaginary
  /// part), with its residual; the first `wanted` are the converged ones on kConverged.
  std::vector<std::complex<double>> multipliers;
  std::vector<double> residuals;
  int wanted = 0;  ///< count, with the conjugate partner of the last one if that is complex
  /// The Ritz value nearest 1 (autonomous; NaN otherwise): 1 up to the accuracy of the
  /// computation (tolerances, orbit closure, period), as classify_multipliers' trivial one.
  std::complex<double> trivial{std::numeric_limits<double>::quiet_NaN(), 0.0};
  double trivial_residual = 0.0;
  std::vector<double> final_state;  ///< y(t0 + period) of the first integration
  int dimension = 0;                ///< of the Krylov space
  int products = 0;                 ///< monodromy-vector products (the trivial check's included)
  int integrations = 0;             ///< sensitivity integrations over the period
  long rhs_evaluations = 0;         ///< of the system's f, over all integrations
  long steps = 0;
  int crossings = 0;                ///< switching-surface crossings of one period

  [[nodiscard]] bool converged() const { return termination == DominantMultipliersTermination::kConverged; }
  [[nodiscard]] bool usable() const { return converged(); }
  [[nodiscard]] std::string BriefReport() const;  ///< one line: termination and message
};

/// The dominant nontrivial Floquet multipliers of the orbit through (t0, y0) with the given
/// period, of any PiecewiseOdeSystem (its events the switching surfaces, as for `monodromy`).
/// Every integration starts in the system's region at call time: `reset_region` (if given) is
/// called before each one to put it back there (e.g. set the region from y0); without it the
/// region at the end of a period is taken as the start's, true on a closed orbit that does not
/// start on a switching surface.
DominantMultipliers dominant_multipliers(PiecewiseOdeSystem& system, std::span<const double> y0, double t0,
                                         double period, const DominantMultipliersOptions& options = {},
                                         const std::function<void()>& reset_region = {});

}  // namespace stallflutter
