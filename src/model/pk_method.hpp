#pragma once
/// @file
/// The classical p-k flutter method with the exact Theodorsen function: an independent check of
/// the eigenvalue flutter boundary, whose lag is a rational approximation of C(k).
///
/// In the Laplace variable p of tau, [p^2 (M - A_a) + p (D - A_nc - C(k) G_D) + K - C(k) A_s] q = 0
/// (apparent mass A_a and noncirculatory rate terms A_nc exact in p; the circulatory part with
/// Theodorsen's C(k) at k = Im p, the p-k approximation), iterated per branch until k = Im p.

#include <complex>
#include <functional>
#include <string>
#include <vector>

#include "model/model_definition.hpp"
#include "model/strip_structure.hpp"
#include "numerics/bracketing.hpp"

namespace stallflutter {

/// One root of the p-k iteration at one speed: a plain flag, not a solver result (pk_flutter
/// turns a branch that does not converge into its termination).
struct PkRoot {
  std::complex<double> p;  ///< per unit tau; physical eigenvalue p U / b
  bool converged = false;  ///< the iteration reached k = Im p
};

/// The circulation function C(k) for k >= 0 used by the method: Theodorsen's by default; any
/// other (e.g. a rational lag) makes p-k exact at the flutter point, where p = i k.
using CirculationFunction = std::function<std::complex<double>(double)>;

/// The two structural branches of the two-mode model at a speed, each iterated from `start` (per tau) or, if empty,
/// from the in-vacuo frequencies.
std::vector<PkRoot> pk_roots(const ModelDefinition& definition, double speed_m_s,
                             const std::vector<std::complex<double>>& start = {},
                             const CirculationFunction& circulation = {});

/// The first p-k flutter point of a speed range. The termination is the bracketing search's
/// (numerics/bracketing.hpp): kFound; kPositiveAtLow, a branch already unstable at the lower
/// bound; kNoSignChange, no flutter in the range (zero-frequency crossings are not flutter);
/// kNonFiniteValue, the p-k iteration did not converge at a speed; the others, the search
/// itself failed.
struct PkFlutter {
  BracketingTermination termination = BracketingTermination::kInvalidOptions;
  std::string message;      ///< one sentence: the flutter point, or why there is none
  double speed_m_s = 0.0;   ///< if found()
  double frequency_hz = 0.0;
  double reduced_frequency = 0.0;

  [[nodiscard]] bool found() const { return termination == BracketingTermination::kFound; }
  [[nodiscard]] std::string BriefReport() const;  ///< one line: termination and message
};

/// Scans [low, high] (flutter_scan_options' geometric grid, model/linear_stability.hpp) for the
/// first oscillatory branch (Im p > 1e-9) whose damping Re(p) turns positive, then bisects on
/// that branch's damping (numerics/bracketing.hpp), each speed's p-k iteration starting from the
/// roots at the last stable speed. Where the branch is a real root it counts as not fluttering;
/// a crossing whose branch is a real root on its stable side (a root unstable since the
/// divergence gaining a frequency, or a real root through zero) is not flutter: kNoSignChange,
/// with a message that says so. The default tolerance is 1e-10.
PkFlutter pk_flutter(const ModelDefinition& definition, double low_m_s, double high_m_s,
                     const BracketingOptions& options = {.relative_tolerance = 1e-10},
                     const CirculationFunction& circulation = {});

/// The same for strip theory with n modes (docs/model.md section 4.1): the n structural branches,
/// from the coupled in-vacuo frequencies unless `start` has n roots, and the first flutter point.
/// `structure` must pass StripStructure::Validate.
std::vector<PkRoot> pk_roots(const StripStructure& structure, const AerodynamicsDefinition& aero, double speed_m_s,
                             const std::vector<std::complex<double>>& start = {},
                             const CirculationFunction& circulation = {});
PkFlutter pk_flutter(const StripStructure& structure, const AerodynamicsDefinition& aero, double low_m_s,
                     double high_m_s, const BracketingOptions& options = {.relative_tolerance = 1e-10},
                     const CirculationFunction& circulation = {});

}  // namespace stallflutter
