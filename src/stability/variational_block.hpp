#pragma once
/// @file
/// The one kernel of the Floquet computations (internal to stability/): the flow of a
/// piecewise-smooth system y' = f(t, y) together with its linearisation applied to a block of
/// k directions V (n x k), integrated region by region over a duration:
///     y' = f(t, y),   V' = J(t, y) V,   V(t0) = V0,
/// with the saltation V += (f_plus - f_minus) (grad_g^T V) / (grad_g . f_minus + dg/dt) at every
/// located crossing of a switching surface, the region switched there and the integrator
/// restarted. V0 = I gives the full monodromy matrix (stability/floquet.hpp); one or a few
/// directions give the monodromy's products with them (stability/floquet_krylov.hpp).
///
/// The directions may live on a subset A of the states (BlockSettings::active_states, m of them):
/// V is then m x k, V' = J_AA V, which is the whole linearisation where the states left out are
/// passive (PiecewiseOdeSystem::passive_states: J_AP = 0, and no switching gradient has a
/// component on them), since the monodromy is block-triangular in them.
///
/// State layout: z = (y[0..n), V column-major [n .. n + m k)). J V is formed either from the
/// coordinate central-difference Jacobian (2n evaluations of f per evaluation of the augmented
/// field: the reference, written for V0 = I) or column by column as the directional central
/// difference J v = (f(y + h v) - f(y - h v)) / (2h) (2k evaluations), with
/// h = jacobian_step (1 + max_i |y_i|) / max_i |v_i|: the largest component of the perturbation
/// h v is the coordinate form's step at the largest component of y, so that the rounding error
/// (eps |f| / h) and the truncation error (h^2 |f'''|) are balanced as in the coordinate form.

#include <Eigen/Dense>
#include <span>
#include <string>
#include <vector>

#include "numerics/integration_tolerances.hpp"
#include "numerics/piecewise_ode_system.hpp"
#include "stability/floquet.hpp"

namespace stallflutter::variational {

/// How V' = J V is formed.
enum class JacobianForm {
  kCoordinate,   ///< J by coordinate central differences, then J V (any k; cheapest for k = n)
  kDirectional,  ///< J v_j by a directional central difference per column (cheapest for k << n)
};

/// The integrator of the augmented system.
enum class Backend {
  kCvode,       ///< CVODE (Adams), the reference
  kDopri5,      ///< Boost.Odeint Dormand-Prince 5(4)
  kFehlberg78,  ///< Boost.Odeint Runge-Kutta-Fehlberg 7(8)
};

struct BlockSettings {
  IntegrationTolerances tolerances{1e-10, 1e-12};  ///< on y and V alike
  double jacobian_step = 1e-7;
  long max_internal_steps = 100000;
  int max_crossings = 100000;
  JacobianForm form = JacobianForm::kCoordinate;
  Backend backend = Backend::kCvode;
  /// J V from the system's closed-form Jacobian (PiecewiseOdeSystem::jacobian: one call and a
  /// product instead of 2n or 2k evaluations of f) where it has one; `form` otherwise. The
  /// callers pass their options' closed_form_jacobian (on by default).
  bool closed_form_jacobian = false;
  /// The states the directions live on, by increasing index (the rows of V); empty: all n.
  std::vector<std::size_t> active_states;
};

/// The integrated flow: y(t0 + duration) and V(t0 + duration), or why not.
struct BlockFlow {
  MonodromyTermination termination = MonodromyTermination::kInvalidInput;
  std::string message;
  std::vector<double> final_state;  ///< y(t0 + duration)
  Eigen::MatrixXd block;            ///< V(t0 + duration), m x k (m = n without active_states)
  int crossings = 0;
  long steps = 0;
  long rhs_evaluations = 0;         ///< of the augmented system
  /// Of f itself: 1 + 2n or 1 + 2k per augmented evaluation, 1 with the closed-form Jacobian
  /// (whose own evaluation, about as costly as a few of f's, is not counted).
  long system_rhs_evaluations = 0;
};

/// Integrates (y, V) from (t0, y0, v0) (v0: m x k) to exactly t0 + duration, starting in the system's current
/// region (left in the region at the end). The inputs are checked by the callers; `label` starts
/// the failure messages (e.g. "monodromy").
BlockFlow integrate_block(PiecewiseOdeSystem& system, std::span<const double> y0, const Eigen::MatrixXd& v0,
                          double t0, double duration, const BlockSettings& settings, const char* label);

}  // namespace stallflutter::variational
