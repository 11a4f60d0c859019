#pragma once
/// @file
/// An uncertainty study (issue 14): the base case with some inputs drawn from distributions
/// (studies/sampling.hpp), the same analyses on every sample, the outputs per sample. No I/O:
/// the caller builds each sample's case (the case reader applies the inputs as `--set` does)
/// and writes each sample as it is handed back.
///
/// Samples are handed back in index order whatever the threads, so that a study's output is
/// the same, byte for byte, however it runs. A sample whose case is refused (an inadmissible
/// draw) or whose analysis fails is a sample with its reason, not a missing row.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "model/model_definition.hpp"
#include "model/strip_structure.hpp"
#include "simulation/time_simulation.hpp"
#include "studies/bifurcation_study.hpp"
#include "studies/sampling.hpp"

namespace stallflutter {

/// What one sample runs on: a case as the case reader gives it.
struct StudyCase {
  ModelDefinition model;
  std::shared_ptr<const StripStructure> strip;  ///< strip theory: its structure; null otherwise
  Disturbance disturbance;
  SimulationOptions simulation;  ///< the case's run options (cvode.max_step from max_step_s)
  double max_step_s = 0.0;       ///< simulation.max_step_s of the case (0: no bound)
};

/// Builds sample inputs' case: the base case with input j set to inputs[j] (a NaN input is not
/// set: the base case's value stays). False (with *why, one sentence naming the key and the
/// value) when the case is refused.
using StudyCaseBuilder = std::function<bool(const std::vector<double>& inputs, StudyCase* study_case, std::string* why)>;

/// Where the LCO amplitude and frequency at lco_speeds_m_s come from.
enum class LcoMethod {
  kTimeDomain,  ///< a time-domain run at each speed (sweep's)
  kHbn,         ///< the sample's HB-N branch (sweep --method hb's), solved at each speed
};
/// "time_domain", "hbn".
const char* to_string(LcoMethod method);

/// What every sample computes.
struct StudyAnalyses {
  /// The linear analysis (studies/linear_analysis.hpp, the `linear` command's): the flutter
  /// speed and frequency from the eigenvalues, the divergence speed, the static stall onset.
  bool linear = true;
  /// The speeds (m/s, > 0) at which the limit cycle is asked for: its outcome, its alpha
  /// amplitude (first harmonic, deg, at the reference or monitor station) and frequency (Hz).
  /// Their range [min, max] is also the range of the HB-N branch (lco_method kHbn, stability_loss).
  std::vector<double> lco_speeds_m_s;
  /// kTimeDomain (default): a run at each speed from the disturbed equilibrium, as `sweep`'s.
  /// kHbn: the sample's LCO branch (the `sweep --method hb` study over the speeds' range, HB-N
  /// with `harmonics` harmonics, Floquet at every point; studies/bifurcation_study.hpp and
  /// strip_sweep.hpp). At a speed U the branch's segment between two consecutive points that
  /// bracket U is taken, a segment of two stable points first, else the first in branch order
  /// (low end to high end); two-mode: HB-N solved at U from the nearer point's solution (exact
  /// HB-N, outcome "failed" if Newton does not converge); strip: the two points' amplitude and
  /// frequency interpolated linearly in speed (its points carry no HB-N state; its steps, at
  /// most a fortieth of the range, keep the error below 1e-4 of the amplitude). The branch's
  /// range is the speeds' widened by two of its largest steps at each end, so that a segment
  /// brackets the ends. Outcome "limit_cycle", or "no_cycle" when no segment brackets U,
  /// "no_branch" when the branch had no start, "failed" when HB-N did not converge at U.
  LcoMethod lco_method = LcoMethod::kTimeDomain;
  int harmonics = 8;  ///< N of HB-N (kHbn, stability_loss), >= 1; sweep's default
  /// The Floquet stability of each limit cycle (1 stable, 0 not). kHbn: the verdict of the
  /// segment's branch point nearer to U (Floquet at every branch point: on a strip case the
  /// costliest part of a sample). On by default, as in `sweep` and `crosscheck`.
  bool stability = true;
  /// The output stability_lost_speed_m_s (stability_lost_speed below) of the sample's HB-N
  /// branch over the speeds' range (at least two speeds).
  bool stability_loss = false;

  [[nodiscard]] bool wants_branch() const { return lco_method == LcoMethod::kHbn || stability_loss; }
};

/// The output columns of the analyses, in the order of StudySample::outputs: flutter_speed_m_s,
/// flutter_frequency_hz, divergence_speed_m_s, stall_onset_speed_m_s (linear), then per speed U
/// alpha_amplitude_deg_at_U, frequency_hz_at_U (and stable_at_U), U as "{:g}", then
/// stability_lost_speed_m_s (stability_loss).
std::vector<std::string> study_output_names(const StudyAnalyses& analyses);

struct StudySample;

/// Where the samples run, when not on this process's threads (the command line's MPI driver,
/// apps/study_mpi.hpp): runs evaluate(i) (evaluate_study_sample on the study's design; safe to
/// call from any thread) for each of `indices`, anywhere, in any order, and hands each sample
/// to `completed` on the calling thread. Once completed has returned false, it starts no
/// further sample and returns when those under way have been handed back. An exception it
/// throws stops the study and is rethrown by run_uncertainty_study.
using StudySampleScheduler =
    std::function<void(const std::vector<long>& indices, const std::function<StudySample(long)>& evaluate,
                       const std::function<bool(StudySample)>& completed)>;

struct UncertaintyStudyOptions {
  SamplingOptions sampling;
  StudyAnalyses analyses;
  /// Workers (samples run in parallel, each on one thread); 0: the hardware's. Not used when a
  /// scheduler is given.
  int threads = 0;
  /// Empty (default): the samples run on `threads` threads of this process
  /// (numerics/parallel_indices.hpp). The samples and their order are the same either way.
  StudySampleScheduler scheduler;
  /// Called on the calling thread after each sample; true stops the study (the samples under
  /// way finish and are handed back): a signal handler's flag.
  std::function<bool()> stop;

  /// sampling.IsValid, threads >= 0, the speeds positive and finite, some output asked for,
  /// harmonics >= 1, two speeds or more for stability_loss.
  [[nodiscard]] bool IsValid(std::string* why) const;
};

/// One sample and what it gave. A failed output (no flutter in the range, no divergence, no
/// limit cycle at a speed) is NaN; the sample itself failed only when its case was refused.
struct StudySample {
  long index = 0;
  std::vector<double> inputs;
  bool ok = false;
  std::string message;                ///< empty if ok; else why (the case's refusal)
  std::vector<double> outputs;        ///< study_output_names order
  /// Per speed: to_string(Outcome) ("refused", "rejected" if !ok); with LcoMethod::kHbn
  /// "limit_cycle", "no_cycle", "no_branch" or "failed" (StudyAnalyses::lco_method).
  std::vector<std::string> outcomes;
  /// !ok because the draw of correlated group g (SampleInputs::groups()) is inadmissible: a
  /// *rejected* draw (rejected_draw_reason), not a refused sample; -1 otherwise.
  int rejected_group = -1;

  [[nodiscard]] bool rejected() const { return rejected_group >= 0; }
};

/// The lowest speed (m/s) at which `branch` loses its stability, searched over its two halves
/// from their common start outwards (branch.down, branch.up: the start first), over the points
/// with speeds in [from_m_s, to_m_s] whose cycle has not vanished (q2_amplitude >= 1e-6) and
/// whose stability is known: wherever a stable point is followed by an unstable one. The change
/// is located between the two: at the speed of the fold between them, if the speed turns back
/// within the three segments around the pair and the half reported a fold (the reported fold
/// speed nearest the pair), otherwise where |mu| - 1 (largest nontrivial Floquet multiplier)
/// vanishes, interpolated linearly in speed between them. NaN if no stable point is followed by
/// an unstable one (the branch stays stable over the range, or has no point in it).
double stability_lost_speed(const BifurcationBranch& branch, double from_m_s, double to_m_s);

/// Why the draw of a correlated group is inadmissible, empty if it is not. A sample whose case
/// is refused or whose stall set is inadmissible is tested group by group: group g's draw
/// alone on the base case (the other inputs NaN: not set); the first group whose case `build`
/// refuses, or whose ONERA set check_admissibility refuses (the stall oscillator not damped by
/// itself up to the case's alpha limit, as `simulate` decides), rejects the sample.
std::string rejected_draw_reason(const std::vector<double>& inputs, const SampleInputs::Group& group,
                                 const StudyCaseBuilder& build);

/// The sample's analyses on `design`'s point i (sample_inputs) through `build`. With
/// correlated groups, a draw one of them makes inadmissible is rejected (rejected_draw_reason)
/// and not analysed.
StudySample evaluate_study_sample(long i, const SampleDesign& design, const SampleInputs& inputs,
                                  const StudyCaseBuilder& build, const StudyAnalyses& analyses);

enum class StudyTermination {
  kCompleted,       ///< every sample not skipped was run and handed back
  kStopped,         ///< UncertaintyStudyOptions::stop asked to stop
  kInvalidOptions,  ///< IsValid, a distribution or the design refused: nothing ran
};
/// "completed", "stopped", "invalid_options".
const char* to_string(StudyTermination termination);

struct UncertaintyStudyResult {
  StudyTermination termination = StudyTermination::kInvalidOptions;
  std::string message;  ///< one sentence: why it ended
  long samples_run = 0;

  [[nodiscard]] bool usable() const { return termination == StudyTermination::kCompleted; }
  [[nodiscard]] std::string BriefReport() const;
};

/// Runs the samples of the design whose index `skip` does not name (empty: none; a resumed
/// study's samples already written), handing each to `emit` on the calling thread in index
/// order. An exception from build, the analyses or emit stops the study and is rethrown.
UncertaintyStudyResult run_uncertainty_study(const UncertaintyStudyOptions& options,
                                             const SampleInputs& inputs, const StudyCaseBuilder& build,
                                             const std::function<bool(long)>& skip,
                                             const std::function<void(const StudySample&)>& emit);

}  // namespace stallflutter
