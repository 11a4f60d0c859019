#pragma once
/// @file
/// Linear (unstalled) stability: eigenvalues of the state matrix versus airspeed, the flutter
/// speed where the least-damped oscillatory root crosses into the right half-plane.

#include <complex>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "model/model_definition.hpp"
#include "model/strip_structure.hpp"
#include "numerics/bracketing.hpp"

namespace stallflutter {

class AeroelasticSystem;

/// One root of the linearised system at an airspeed.
struct LinearRoot {
  std::complex<double> eigenvalue_per_s;  ///< physical: exp(lambda t)
  double frequency_hz = 0.0;              ///< Im(lambda) / 2 pi
  double damping_ratio = 0.0;             ///< -Re(lambda) / |lambda|
};

/// The aeroelastic roots (structure and lags) of the unstalled state matrix at `speed_m_s`,
/// sorted by decreasing real part. The decoupled roots of the stall oscillators are left out.
/// With a structural nonlinearity they are those about the static equilibrium: a polynomial
/// spring's tangent stiffness there (a root angle twists the section), pitch freeplay's
/// stiffness of the region it lies in (none inside the gap; on a corner, Freeplay::region's
/// side, and solve_static_equilibrium's message says it lies on the corner).
std::vector<LinearRoot> linear_roots(const ModelDefinition& definition, double speed_m_s);

/// Where linear_roots and p-k linearise a structural nonlinearity: the static equilibrium's
/// modal displacement (zero if there is none, or without a structural nonlinearity, which the
/// equilibrium does not enter); sets the freeplay region of `system` to the equilibrium's.
Eigen::Vector2d linearisation_point(AeroelasticSystem& system);

/// The unstalled state matrix of `system` about linearisation_point(system).
Eigen::MatrixXd linear_state_matrix_about_equilibrium(AeroelasticSystem& system);

/// The least-damped root with a frequency above `min_frequency_hz`.
LinearRoot least_damped_oscillatory_root(const ModelDefinition& definition, double speed_m_s,
                                         double min_frequency_hz = 1e-6);

/// The first flutter point of a speed range. The termination is the bracketing search's
/// (numerics/bracketing.hpp): kFound; kPositiveAtLow, already unstable at the lower bound;
/// kNoSignChange, no flutter in the range; the others, the search itself failed.
struct FlutterSearch {
  BracketingTermination termination = BracketingTermination::kInvalidOptions;
  std::string message;      ///< one sentence: the flutter point, or why there is none
  double speed_m_s = 0.0;   ///< if found()
  double frequency_hz = 0.0;

  [[nodiscard]] bool found() const { return termination == BracketingTermination::kFound; }
  [[nodiscard]] std::string BriefReport() const;  ///< one line: termination and message
};

/// The flutter searches (find_flutter_speed, pk_flutter) scan a geometric grid in speed, i.e.
/// uniform in log U and in log reduced velocity, so that their resolution does not depend on the
/// width of the range: at least this many intervals per decade, each step at most
/// 10^(1/100) - 1 = 2.3 % of the speed (a uniform grid of 400 on 1 to 1e5 m/s stepped 250 m/s and
/// missed a flutter hump from 22.8 to 90 m/s).
inline constexpr int kFlutterScanIntervalsPerDecade = 100;

/// `options` with the flutter searches' grid on [low, high] (0 < low < high): geometric, with
/// max(options.samples, ceil(kFlutterScanIntervalsPerDecade log10(high / low))) intervals.
BracketingOptions flutter_scan_options(BracketingOptions options, double low_m_s, double high_m_s);

/// Scans [low, high] on flutter_scan_options' grid for the first speed at which the growth rate
/// of the least-damped oscillatory root turns positive, then bisects to
/// `options.relative_tolerance` (numerics/bracketing.hpp).
FlutterSearch find_flutter_speed(const ModelDefinition& definition, double low_m_s, double high_m_s,
                                 const BracketingOptions& options = {});

/// The same for strip theory with n modes (model/strip_aeroelastic_system.hpp): the roots of the
/// structure and the station lags (the stall oscillators, undriven below stall, left out), and
/// the first flutter point. `structure` must pass StripStructure::Validate.
std::vector<LinearRoot> linear_roots(const StripStructure& structure, const AerodynamicsDefinition& aero,
                                     double speed_m_s);
LinearRoot least_damped_oscillatory_root(const StripStructure& structure, const AerodynamicsDefinition& aero,
                                         double speed_m_s, double min_frequency_hz = 1e-6);
FlutterSearch find_flutter_speed(const StripStructure& structure, const AerodynamicsDefinition& aero,
                                 double low_m_s, double high_m_s, const BracketingOptions& options = {});

/// Linear static divergence speed of strip theory (m/s): the lowest U at which
/// K_omega (b/U)^2 - G is singular, G = sum_s w_s (a0L H_s + 2 a0M Theta_s) Theta_s^T the static
/// aerodynamic stiffness (the lag's C(0) = 1): U = b / sqrt(nu) for the largest real positive
/// eigenvalue nu of K_omega^-1 G. +infinity when there is none (no divergence), NaN if K_omega is
/// singular.
double divergence_speed(const StripStructure& structure, const AerodynamicsDefinition& aero);

}  // namespace stallflutter
