#pragma once
/// @file
/// The stall-flutter LCO branch in airspeed: HB-N continued by pseudo-arclength (folds
/// followed), each point's stability from the Floquet multipliers of the periodic orbit found
/// by shooting from the HB state. Also the branch's start from a settled time-domain cycle,
/// and the branch continued both ways from one solution: the pieces the bifurcation study, the
/// cross-check and the validation share.

#include <functional>
#include <string>
#include <vector>

#include "stability/continuation.hpp"
#include "harmonic/harmonic_balance_n.hpp"
#include "model/model_definition.hpp"
#include "simulation/limit_cycle.hpp"

namespace stallflutter {

struct LcoBranchOptions {
  int harmonics = 8;  ///< N of HB-N, >= 1
  ContinuationOptions continuation;  ///< steps in scaled arclength, the speed in m/s
  bool stability = true;  ///< Floquet at every point (shooting from the HB state)
  /// The branch ends where q2's first harmonic falls below this (the cycle has shrunk to the
  /// static equilibrium: the onset). Dimensionless (modal), finite, >= 0.
  double minimum_q2_amplitude = 1e-6;
  /// A point whose |mean alpha_ref| exceeds this is flagged (LcoBranchPoint::sanity), as the
  /// time domain would call it diverged: SimulationOptions::alpha_limit_rad in degrees; in (0, 90].
  double alpha_limit_deg = 45.0;
  /// The arclength scales of q1's and q2's Fourier coefficients (modal units; the stall parts,
  /// the frequency and the speed in 1 m/s keep scale 1), each > 0 and finite: typical amplitudes
  /// of the branch. With amplitudes far below 1 (a rig's cycles of a few degrees), steps of the
  /// continuation's max_step in modal units would stride across the branch near a fold.
  double q1_scale = 1.0, q2_scale = 1.0;

  [[nodiscard]] bool IsValid(std::string* why) const;
};

enum class LcoBranchTermination {
  kOnset,           ///< the amplitude vanished: the last point is the static equilibrium
  kEnded,           ///< the continuation ended otherwise (a speed bound, the point limit, ...)
  kInvalidOptions,  ///< LcoBranchOptions::IsValid, or HbnOptions::IsValid of the HB-N they make, refused: no point
};
/// "onset", "ended", "invalid_options".
const char* to_string(LcoBranchTermination termination);

struct LcoBranchPoint {
  double speed_m_s = 0.0;
  double frequency_hz = 0.0;
  double q2_amplitude = 0.0;  ///< first harmonic
  double alpha_mean_deg = 0.0, alpha_amplitude_deg = 0.0;
  bool stability_known = false;
  bool stable = false;
  double largest_multiplier = 0.0;  ///< modulus of the largest nontrivial Floquet multiplier
  /// Beyond the static divergence speed, or a mean alpha past LcoBranchOptions::alpha_limit_deg:
  /// the point solves HB-N but lies outside the model's validity (flags, not a failure).
  HbSanity sanity;
  HbnSolution solution;  ///< the HB-N state (e.g. to correct at another speed or N)
};

struct LcoBranch {
  std::vector<LcoBranchPoint> points;
  std::vector<double> fold_speeds_m_s;
  /// Where the amplitude vanishes (the stall-flutter onset), if the branch got there:
  /// extrapolated quadratically in speed from the last three points with an amplitude.
  bool onset_found = false;
  double onset_speed_m_s = 0.0;
  LcoBranchTermination termination = LcoBranchTermination::kEnded;
  std::string message;  ///< one sentence: where and why the continuation ended

  [[nodiscard]] bool usable() const { return termination != LcoBranchTermination::kInvalidOptions; }
  /// One line: the termination, the points, the onset and the folds.
  [[nodiscard]] std::string BriefReport() const;
};

/// A branch continued both ways from one solution.
struct LcoBranchPair {
  LcoBranch down, up;
  /// In branch order, low end to high end: `down` reversed, then `up` without its first point
  /// (the start, which `down` already has).
  std::vector<LcoBranchPoint> points;
};

/// The part of an LCO branch's continuation that the two-mode and the strip branch share: y =
/// (HB-N unknowns, U in m/s) continued by continue_branch, with the phase mode's sine coefficient
/// b1 at y[sine_slot] (its cosine slot carries omega, so |b1| is its first harmonic). The branch
/// stops where |b1| falls below minimum_amplitude or b1 changes sign (the onset: through zero
/// amplitude the branch goes on as its mirror image, b1 -> -b1, the same cycles half a period
/// later); the mirror image's points are left out (`kept`), a turning point between the last
/// point kept and the mirror image (the Hopf point, U(A) even in A) is no fold, and the onset is
/// extrapolated from the last three points with an amplitude (the speed quadratic in |b1|).
/// Runs `down` then `up`, or `up` on a second thread while `down` runs when threads > 1 (an
/// exception of either is rethrown after both ended).
void run_both_ways(const std::function<void()>& down, const std::function<void()>& up, int threads);

struct AmplitudeBranch {
  ContinuationResult continuation;
  std::size_t kept = 0;  ///< continuation.points' first `kept` are the branch
  std::vector<double> fold_speeds_m_s;
  bool onset = false;  ///< the amplitude vanished (LcoBranchTermination::kOnset)
  bool onset_found = false;
  double onset_speed_m_s = 0.0;
};
AmplitudeBranch continue_amplitude_branch(const BranchResidual& residual, const Eigen::VectorXd& y0,
                                          const Eigen::VectorXd& scale, double direction,
                                          ContinuationOptions continuation, const BranchStability& stability,
                                          Eigen::Index sine_slot, double minimum_amplitude);

/// Continues from an HB-N solution at `speed_m_s` towards higher (direction > 0) or lower speeds.
LcoBranch continue_lco_branch(const ModelDefinition& definition, double speed_m_s, const HbnSolution& start,
                              double direction, const LcoBranchOptions& options);

/// continue_lco_branch down (direction -1) and up (+1) from `start`, on two threads when
/// `threads` > 1 (the results do not depend on it). A refusal of the options is in both parts.
LcoBranchPair continue_lco_branch_both_ways(const ModelDefinition& definition, double speed_m_s,
                                            const HbnSolution& start, const LcoBranchOptions& options,
                                            int threads = 1);

/// HB-N (`harmonics` >= 1) at the speed of a settled time-domain cycle: from all the harmonics
/// of its samples; failing that, if `retry_from_first_harmonics`, from its means and first
/// harmonics; failing that by steps in N (1, 2, 4, ..., N), each from the last, from its first
/// harmonics. The result is the last solve's (at N unless a step failed).
HbnResult solve_hbn_from_cycle(const ModelDefinition& definition, double speed_m_s, const LimitCycle& cycle,
                               int harmonics, bool retry_from_first_harmonics = false);

}  // namespace stallflutter
