#pragma once
/// @file
/// The LCO branch of strip theory in airspeed (issue 11; docs/model.md section 4.2): the HB-N of
/// StripHarmonicBalance continued by pseudo-arclength in y = (pack_unknowns' v, U in m/s),
/// through folds, with StripHarmonicBalance::residual_with_speed (K(U), D(U) follow U; the
/// stall rows are in reduced time). The stop at the onset, the mirror image left out, the fold
/// filter and the onset extrapolation are continue_amplitude_branch's (lco_branch.hpp), on the
/// phase mode's sine coefficient b1 (its first harmonic, the cosine slot carrying omega).
///
/// Arclength scales: every mode's Fourier coefficients in modal_scale (modal units), the
/// frequency, the stall parts and the speed (1 m/s) in 1. Optionally each point's stability
/// (StripBranchStability): by Hill's method on the point's HB-N solution (the default), or
/// from floquet_multipliers of the StripAeroelasticSystem at the point's speed through the HB-N
/// state at phase 0 over the HB-N period (strip_floquet_defaults: the dominant multiplier by
/// Krylov; the HB state closes the orbit only to the truncation error, which
/// FloquetResult::closure_error reports). No I/O.

#include <string>
#include <vector>

#include "harmonic/strip_harmonic_balance.hpp"
#include "model/model_definition.hpp"
#include "model/strip_structure.hpp"
#include "stability/continuation.hpp"
#include "stability/floquet.hpp"
#include "studies/lco_branch.hpp"  // LcoBranchTermination

namespace stallflutter {

/// How a strip branch point's stability is computed.
enum class StripBranchStability {
  /// Hill's method on the point's HB-N solution (StripHarmonicBalance::hill_exponents; docs/model.md
  /// 9a), each exponent by Newton from the previous point's: the time domain's dominant
  /// multipliers at the branch's first point (and after a point where Newton failed) seed it.
  /// It tracks the exponents so seeded: the largest nontrivial of the first point, `floquet.krylov.count`
  /// of them; a point where one comes within 1e-3 of 1 (a fold, or a slide onto the trivial
  /// exponent) is the time domain's too. About 3 ms a point at HB-8 with 2 + 2 modes and 16
  /// stations (bench/floquet_bench.cpp).
  kHill,
  /// floquet_multipliers through the HB-N state at phase 0, at every point (about 70 ms a point).
  kTimeDomain,
};
/// "hill", "time_domain".
const char* to_string(StripBranchStability method);

struct StripLcoBranchOptions {
  int harmonics = 8;  ///< N of HB-N, >= 1
  int samples = 0;    ///< AFT samples per period (HbnOptions::samples; 0: 128 N)
  ContinuationOptions continuation;  ///< steps in scaled arclength, the speed in m/s
  /// Floquet at every point (stability_method): off by default.
  bool stability = false;
  StripBranchStability stability_method = StripBranchStability::kHill;
  /// kTimeDomain's analysis at every point, kHill's at its first point and wherever Hill's
  /// Newton does not converge (the defaults of a strip run unless set: strip_floquet_defaults).
  FloquetOptions floquet;
  HillOptions hill;  ///< kHill's Newton
  /// The branch ends where the phase mode's first harmonic falls below this (the onset).
  /// Modal units, finite, >= 0.
  double minimum_amplitude = 1e-6;
  /// The arclength scale of every mode's Fourier coefficients (modal units), > 0 and finite:
  /// a typical amplitude of the branch (LcoBranchOptions::q1_scale's reason).
  double modal_scale = 1.0;
  /// The station whose alpha the points report (0-based); -1: the outermost. < stations.
  int monitor_station = -1;

  StripLcoBranchOptions();
  [[nodiscard]] bool IsValid(std::string* why) const;
};

struct StripLcoBranchPoint {
  double speed_m_s = 0.0;
  double frequency_hz = 0.0;
  std::vector<double> modal_amplitudes;  ///< first harmonic of every mode, hypot(a1, b1)
  double monitor_alpha_mean_deg = 0.0, monitor_alpha_amplitude_deg = 0.0;  ///< first harmonic
  bool stability_known = false;
  bool stable = false;
  double largest_multiplier = 0.0;  ///< modulus of the largest nontrivial Floquet multiplier
  StripHbnSolution solution;        ///< the HB-N state at this speed
};

struct StripLcoBranch {
  std::vector<StripLcoBranchPoint> points;
  std::vector<double> fold_speeds_m_s;
  bool onset_found = false;  ///< as LcoBranch: extrapolated where the amplitude vanishes
  double onset_speed_m_s = 0.0;
  int monitor_station = 0;
  LcoBranchTermination termination = LcoBranchTermination::kEnded;
  std::string message;  ///< one sentence: where and why the continuation ended

  [[nodiscard]] bool usable() const { return termination != LcoBranchTermination::kInvalidOptions; }
  [[nodiscard]] std::string BriefReport() const;  ///< one line: termination, points, onset, folds
};

/// Continues from `start` (a converged StripHbnSolution at speed_m_s, N = options.harmonics or
/// resized to it) towards higher (direction > 0) or lower speeds. The strip case is `structure`
/// (strip_structure_of(definition)) with definition's aerodynamics and root angle.
StripLcoBranch continue_strip_lco_branch(const ModelDefinition& definition, const StripStructure& structure,
                                         double speed_m_s, const StripHbnSolution& start, double direction,
                                         const StripLcoBranchOptions& options);

struct StripLcoBranchPair {
  StripLcoBranch down, up;
  /// Low end to high end: `down` reversed, then `up` without its first point.
  std::vector<StripLcoBranchPoint> points;
};

/// continue_strip_lco_branch down and up from `start`, on two threads when `threads` > 1 (the
/// results do not depend on it).
StripLcoBranchPair continue_strip_lco_branch_both_ways(const ModelDefinition& definition,
                                                       const StripStructure& structure, double speed_m_s,
                                                       const StripHbnSolution& start,
                                                       const StripLcoBranchOptions& options, int threads = 1);

}  // namespace stallflutter
