#pragma once
/// @file
/// The linear (unstalled) stability of a case as `linear` reports it, in the library so that
/// the command line, the uncertainty studies and the Python module get the same numbers: the
/// flutter point from the eigenvalues (the model's lag) and from p-k (Theodorsen's C(k)) over
/// a speed range, the static divergence speed and the static stall onset. No I/O.

#include <numbers>
#include <string>

#include "model/linear_stability.hpp"
#include "model/model_definition.hpp"
#include "model/pk_method.hpp"
#include "model/static_equilibrium.hpp"
#include "model/strip_structure.hpp"

namespace stallflutter {

/// A flutter point found by a search over a speed range (or why there is none).
struct FlutterPoint {
  bool found = false;
  double speed_m_s = 0.0;
  double frequency_hz = 0.0;
  std::string message;  ///< one sentence: the point, or why there is none

  /// From a FlutterSearch or a PkFlutter, which name these fields alike.
  template <class Search>
  static FlutterPoint from(const Search& s) {
    return {s.found(), s.speed_m_s, s.frequency_hz, s.message};
  }
};

/// The linear (unstalled) stability of a case, as the `linear` command computes it.
struct LinearAnalysis {
  FlutterPoint eigenvalue;  ///< from the eigenvalues of the state matrix (the model's lag)
  FlutterPoint pk;          ///< from the p-k method with Theodorsen's C(k)
  double divergence_speed_m_s = 0.0;  ///< infinite if there is none
  StallOnset stall_onset;
  double semi_chord_m = 1.0;
  double torsion_frequency_rad_s = 1.0;
  /// Strip theory: its modes and stations (0: the two-mode model, whose output has neither).
  int strip_modes = 0, strip_stations = 0;

  /// U / (b omega_alpha).
  [[nodiscard]] double nondimensional_speed(double speed_m_s) const {
    return speed_m_s / (semi_chord_m * torsion_frequency_rad_s);
  }
  /// k = omega b / U.
  [[nodiscard]] double reduced_frequency(double speed_m_s, double frequency_hz) const {
    return 2.0 * std::numbers::pi * frequency_hz * semi_chord_m / speed_m_s;
  }
};

/// The searches' speed range and samples.
struct LinearAnalysisOptions {
  double speed_low_m_s = 0.0;   ///< > 0
  double speed_high_m_s = 0.0;  ///< > speed_low_m_s, finite
  /// Scan samples of the eigenvalue search; each p-k sample iterates every branch, so it
  /// gets half as many by default.
  int eigenvalue_samples = 400;
  int pk_samples = 200;
  /// The p-k search too (the costliest part); without it LinearAnalysis::pk is not found,
  /// its message saying so.
  bool pk = true;

  /// 0 < low < high, both finite; samples >= 2. *why names the field.
  [[nodiscard]] bool IsValid(std::string* why) const;
};

/// The range `linear` searches by default: from 0.02 b omega_alpha (0.1 with strip theory:
/// below it the higher modes' reduced frequencies reach about 100, beyond which their p-k
/// iteration may not converge; Goland 3 + 3 at 0.02) to 40 b omega_alpha, the range the HB's
/// linear starting point searches.
LinearAnalysisOptions default_linear_analysis_options(const ModelDefinition& definition, bool strip_theory);

/// The two-mode model's linear analysis. Invalid options: every part not found, its message
/// the refusal.
LinearAnalysis analyse_linear(const ModelDefinition& definition, const LinearAnalysisOptions& options);
/// Strip theory (n modes, N stations) on `structure` (strip_structure_of(definition)): the same
/// searches; the stall onset where the largest static angle over the stations reaches the stall
/// angle.
LinearAnalysis analyse_linear(const ModelDefinition& definition, const StripStructure& structure,
                              const LinearAnalysisOptions& options);

}  // namespace stallflutter
