#pragma once
/// @file
/// Static aeroelastic equilibrium with stall (the report's DIVERGENCE program, generalised) and
/// the linear static divergence speed.
///
/// At rest, q' = 0, the lags are steady (C(0) = 1) and Cz2 = -dCz, so the modal equations read
///     (K(U) - A_s) q = g theta_R - h_L dCL(alpha_ref) - h_M dCM(alpha_ref),
/// alpha_ref = theta_R + Theta_ref . q. Since dCz is piecewise linear in the scalar alpha_ref,
/// the problem reduces to one piecewise-linear equation in alpha_ref, solved exactly branch by
/// branch, starting from the rigid incidence and moving the way the twist pushes. With a
/// polynomial spring (StructuralModel::nonlinear_stiffness) that solution starts a damped Newton
/// iteration on q with the term (b/U)^2 f_nl(q) added on the left (docs/model.md, section 6).
/// Pitch freeplay adds K_22 (F(q2) - q2), piecewise linear in q2 = alpha_ref - theta_R: its two
/// corners become breakpoints of the same walk, so that the solution's freeplay region is the
/// one its equations were solved in (the equilibrium says which, and whether on a corner).

#include <Eigen/Dense>
#include <string>

#include "model/aeroelastic_system.hpp"
#include "numerics/bracketing.hpp"

namespace stallflutter {

enum class StaticEquilibriumTermination {
  kFound,              ///< the equilibrium, with |alpha_ref| <= alpha_max
  kSingularStiffness,  ///< K - A_s is singular: the speed is the divergence speed
  kNoEquilibrium,      ///< none with |alpha_ref| <= alpha_max: the twist runs past the bound
  kInvalidInput,       ///< alpha_max is not positive and finite
  /// An equilibrium exists but |alpha_ref| > alpha_max (the root angle is already past the
  /// bound): q and alpha_reference are filled in, found() is false.
  kBeyondAlphaLimit,
};
/// "found", "singular_stiffness", "no_equilibrium", "invalid_input", "beyond_alpha_limit".
const char* to_string(StaticEquilibriumTermination termination);

struct StaticEquilibrium {
  StaticEquilibriumTermination termination = StaticEquilibriumTermination::kInvalidInput;
  std::string message;          ///< one sentence: the equilibrium, or why there is none
  Eigen::Vector2d q = Eigen::Vector2d::Zero();  ///< if found()
  double alpha_reference = 0.0; ///< rad
  bool stalled = false;         ///< alpha_reference beyond the stall angle
  /// Pitch freeplay only: the region of the equilibrium's pitch q2 (0 below the gap, 1 inside,
  /// 2 above: Freeplay::region), whether it lies on a corner (to 1e-12 relative), and whether
  /// the residual vanishes on a whole segment (free pitch in the gap with no aerodynamic pitch
  /// stiffness: the equilibrium is not unique, the one nearest the rigid incidence is given).
  int freeplay_region = 1;
  bool on_freeplay_corner = false;
  bool neutral_segment = false;

  [[nodiscard]] bool found() const { return termination == StaticEquilibriumTermination::kFound; }
  [[nodiscard]] std::string BriefReport() const;  ///< one line: termination and message
};

/// Solves the static equilibrium of `system` (its speed, root angle) with |alpha_ref| <= alpha_max
/// (rad, > 0 and finite).
StaticEquilibrium solve_static_equilibrium(const AeroelasticSystem& system, double alpha_max);

/// Linear static divergence speed (m/s): the lowest U at which K(U) - A_s is singular, from the
/// eigenvalues of K_omega^-1 A_s (A_s does not depend on U). Infinity if there is none.
double divergence_speed(const ModelDefinition& definition);

/// The stall-onset speed. The termination is the bracketing search's (numerics/bracketing.hpp):
/// kFound; kPositiveAtLow, past the stall angle at the lower end of the scan (or the root angle
/// already beyond the stall angle: stalled at every speed, no onset speed); kNoSignChange, below it up to the top of the
/// scan; the others, the search itself failed.
struct StallOnset {
  BracketingTermination termination = BracketingTermination::kInvalidOptions;
  std::string message;     ///< one sentence: the onset, or why there is none
  double speed_m_s = 0.0;  ///< where the static alpha_ref reaches the stall angle, if found()

  [[nodiscard]] bool found() const { return termination == BracketingTermination::kFound; }
  [[nodiscard]] std::string BriefReport() const;  ///< one line: termination and message
};

/// The speed at which the static equilibrium's angle of attack reaches the stall angle (where
/// stall flutter can start with zero amplitude): a scan of [1e-3, 0.999] times the divergence
/// speed (or `speed_max_m_s`, if lower) on `options.samples` intervals, then bisection to
/// `options.relative_tolerance` (numerics/bracketing.hpp). The default scan has 400 intervals.
StallOnset stall_onset_speed(const ModelDefinition& definition, double speed_max_m_s,
                             const BracketingOptions& options = {.samples = 400});

}  // namespace stallflutter
