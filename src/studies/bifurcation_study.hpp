#pragma once
/// @file
/// The bifurcation study of a wing in airspeed, per root angle: the time-domain runs at a grid
/// of speeds (each limit cycle with its Floquet stability) and/or the HB-N limit-cycle branch
/// continued through the speed range, with its onset (where its amplitude vanishes) refined.
/// The numerical strategy of `stallflutter sweep`, without I/O.
///
/// The branch starts from the first settled time-domain cycles of the range (lowest speed
/// first, at most three tried): HB-N from the cycle's samples, by steps in N if Newton does not
/// make it in one go. Without such a cycle (a subcritical branch: all of it unstable, nothing
/// for the time domain to settle into) it starts at the linear flutter point: with a polynomial
/// spring, HB-N at a small amplitude with the speed unknown, from the flutter mode
/// (harmonic/hbn_at_amplitude.hpp); otherwise the report's HB-1 from the flutter mode at the
/// amplitude that takes alpha a quarter past the stall margin (it needs the break-point polar),
/// then HB-N from it. From its start the branch is continued down
/// and up by pseudo-arclength (steps of at most a fortieth of the range, 0.01 to 0.25 m/s),
/// Floquet stability at every point; where it ends at zero amplitude inside the range, a second,
/// finer continuation down (at least ten steps of at most 0.05 m/s, no stability) extrapolates
/// the onset. Speeds in m/s, angles in degrees.

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "model/linear_stability.hpp"
#include "model/model_definition.hpp"
#include "model/static_equilibrium.hpp"
#include "simulation/time_simulation.hpp"
#include "studies/lco_branch.hpp"
#include "studies/speed_sweep.hpp"

namespace stallflutter {

/// What a study is made of at each root angle.
enum class BifurcationMethod {
  kTimeDomain,       ///< the time-domain runs alone
  kHarmonicBalance,  ///< the HB-N branch alone (the time domain only to find its start)
  kBoth,
};
/// "td", "hb", "both".
const char* to_string(BifurcationMethod method);

/// A stage of the study, for a progress display.
enum class BifurcationStage { kTimeDomain, kBranch };

struct BifurcationStudyOptions {
  /// The time-domain speeds (m/s, > 0), evenly spaced from speed_min_m_s to speed_max_m_s
  /// (speed_count of them; 1: speed_min_m_s alone). The branch is continued over the same range.
  double speed_min_m_s = 0.0;
  double speed_max_m_s = 0.0;
  int speed_count = 1;
  /// Root angles in degrees, each in (-90, 90); empty: the definition's own.
  std::vector<double> root_angles_deg;
  BifurcationMethod method = BifurcationMethod::kTimeDomain;
  int harmonics = 8;  ///< N of the HB-N branch, >= 1
  /// With sweep.continue_from_previous: run the speeds from the highest down (the rows still
  /// come in increasing speed).
  bool descending = false;
  SimulationOptions simulation;  ///< every time-domain run's (its progress is not called)
  Disturbance disturbance;       ///< the runs start from the static equilibrium plus this
  /// Threads, continued runs, the max step in seconds and the runs' progress; its stability is
  /// set by the study (the rows' stability, wanted unless the method is kHarmonicBalance).
  SweepOptions sweep;
  /// Called as each stage begins, with its root angle (deg); may be empty.
  std::function<void(BifurcationStage stage, double root_angle_deg)> stage;

  /// The speeds as run (from speed_min_m_s up).
  [[nodiscard]] std::vector<double> speeds() const;
  [[nodiscard]] bool wants_time_domain() const { return method != BifurcationMethod::kHarmonicBalance; }
  [[nodiscard]] bool wants_branch() const { return method != BifurcationMethod::kTimeDomain; }

  [[nodiscard]] bool IsValid(std::string* why) const;
};

enum class BifurcationTermination {
  kBranch,          ///< a branch with cycles in the range (or none was asked for)
  kNoStart,         ///< no solution to start the branch from
  kNoCycleInRange,  ///< the branch has no cycle inside the speed range
  kInvalidOptions,  ///< BifurcationStudyOptions::IsValid refused: nothing was run
};
/// "branch", "no_start", "no_cycle_in_range", "invalid_options".
const char* to_string(BifurcationTermination termination);

/// The branch at one root angle.
struct BifurcationBranch {
  bool requested = false;
  std::optional<double> start_speed_m_s;  ///< the speed of the solution it started from
  std::string start;                      ///< which solution: a time-domain cycle, the flutter point
  LcoBranch down, up;
  std::vector<LcoBranchPoint> points;  ///< cycles inside the speed range, in branch order
  /// Where the branch's amplitude vanishes, if inside the range.
  std::optional<double> onset_speed_m_s;
};

/// One root angle of the study.
struct BifurcationAngle {
  double root_angle_deg = 0.0;
  StallOnset stall_onset;      ///< searched up to ten times the highest speed
  std::vector<SweepPoint> td;  ///< the time-domain runs, increasing speed; empty for kHarmonicBalance
  BifurcationBranch branch;
  BifurcationTermination termination = BifurcationTermination::kBranch;
  std::string message;  ///< one sentence: the branch's account, or why there is none

  /// A branch with cycles in the range, or none asked for.
  [[nodiscard]] bool usable() const { return termination == BifurcationTermination::kBranch; }
  [[nodiscard]] std::string BriefReport() const;
};

struct BifurcationStudy {
  BifurcationTermination termination = BifurcationTermination::kBranch;  ///< the first angle's that is not kBranch
  std::string message;
  /// Neither depends on the root angle: the linear system does not see it, nor does K - A_s.
  FlutterSearch flutter;
  double divergence_speed_m_s = 0.0;  ///< infinite if there is none
  std::vector<BifurcationAngle> angles;

  /// Every angle usable.
  [[nodiscard]] bool usable() const { return termination == BifurcationTermination::kBranch; }
  [[nodiscard]] std::string BriefReport() const;
};

BifurcationStudy run_bifurcation_study(const ModelDefinition& definition, const BifurcationStudyOptions& options);

/// The study's termination and message from its angles: "N root angles", or the first angle
/// that is not usable (its termination and BriefReport). Shared with the strip study.
void conclude_study(BifurcationStudy& study);

/// The continuation steps of a study's branch over [from_m_s, to_m_s]: at most a fortieth of
/// the range (0.01 to 0.25 m/s; a smooth curve, and points close enough for linear
/// interpolation between them to 1e-3 or so), the first at most 0.05, and the bound on points
/// that follows. Shared with the strip study.
void set_branch_steps(ContinuationOptions& continuation, double from_m_s, double to_m_s);

/// The angle's termination and message once its branch (if any) is known: the time-domain
/// runs alone, no cycle of the branch in [from_m_s, to_m_s] (kNoCycleInRange), or the points in
/// the range and how each end stopped. An angle that is not kBranch already keeps its own.
void account_for_branch(double from_m_s, double to_m_s, BifurcationAngle& a);

}  // namespace stallflutter
