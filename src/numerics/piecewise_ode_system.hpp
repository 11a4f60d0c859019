#pragma once
/// @file
/// A piecewise-smooth OdeSystem: its right-hand side is smooth inside a region (the region
/// index held fixed), and its events are the boundaries of the current region. Where one of
/// them crosses, the caller of the integrator switches the region (cross()) and restarts the
/// integrator there, so that no step straddles the kink. The static deviation dCz(alpha) of
/// the ONERA model is such a system: piecewise linear in alpha, one region between two nodes.

#include <cstddef>
#include <span>
#include <vector>

#include "numerics/ode_system.hpp"

namespace stallflutter {

class PiecewiseOdeSystem : public OdeSystem {
 public:
  /// Event `event` crossed zero at (t, y) in `direction` (+1 upwards, -1 downwards): switch
  /// to the region beyond it. The right-hand side changes, so the integrator must restart. The
  /// default switches nothing (a smooth system, or events that are only observed).
  virtual void cross(std::size_t /*event*/, int /*direction*/, double /*t*/, std::span<const double> /*y*/) {}

  /// Writes d g_k / d y of event function k into `gradient` and returns d g_k / d t: what the
  /// saltation matrix of a crossing needs (stability/floquet.hpp). The default differences
  /// events() centrally (step 1e-7 (1 + |y_i|), and 1e-7 (1 + |t|) in t); override it where the
  /// gradient is known.
  virtual double switching_gradient(double t, std::span<const double> y, std::size_t k, std::span<double> gradient);

  /// d f / d y at (t, y) with the region held, n x n column-major into `jacobian` (n^2 values),
  /// where the system has it in closed form: true. The default has none and returns false (the
  /// callers then difference f).
  virtual bool jacobian(double /*t*/, std::span<const double> /*y*/, std::span<double> /*jacobian*/) { return false; }

  /// A state that drives nothing (a lag kept only for an output): no other component of f and no
  /// event function depends on it, and its own derivative is rate * y_index plus terms in the
  /// other states, with `rate` constant (1/t).
  struct PassiveState {
    std::size_t index = 0;
    double rate = 0.0;
  };
  /// The passive states, by increasing index; the default: none. In them the monodromy matrix is
  /// block-triangular, so their multipliers over a period T are exp(rate T) and the others are
  /// those of the monodromy restricted to the remaining states, which the dominant-multiplier
  /// computation integrates alone (stability/floquet_krylov.hpp).
  [[nodiscard]] virtual std::vector<PassiveState> passive_states() const { return {}; }
};

}  // namespace stallflutter
