#include "studies/bifurcation_study.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "harmonic/harmonic_balance_n.hpp"
#include "harmonic/hbn_at_amplitude.hpp"
#include "harmonic/report_harmonic_balance.hpp"
#include "model/static_deviation.hpp"
#include "numerics/angles.hpp"
#include "numerics/option_checks.hpp"

namespace stallflutter {
namespace {

/// Linear flutter is searched where `linear` searches it by default (0.02 ... 40 b omega_a).
constexpr double kFlutterSearchLow = 0.02, kFlutterSearchHigh = 40.0;
constexpr int kFlutterSamples = 400;
/// Time-domain limit cycles tried as the branch's starting point, lowest speed first.
constexpr int kBranchStartCandidates = 3;

/// The speed range of the study.
struct SpeedRange {
  double from, to;
};

/// The q2 amplitude a branch starts at from the Hopf point, and its scale in the continuation.
/// With a polynomial spring, where its nonlinear part is 10 % of its linear part,
/// max over pitch and plunge of |c2| A + |c3| A^2 = 0.1 (both modal amplitudes taken as A):
/// small enough that the branch is within Newton's reach of the flutter mode (U - U_H = O(A^2)),
/// large enough that the continuation's first steps, a quarter of A, keep clear of the
/// equilibrium (A = 0, which solves HB-N at every speed). Zero without a polynomial spring.
double start_amplitude(const TypicalSection& s) {
  double best = 0.0;
  for (const auto& [c2, c3] : {std::pair{s.pitch_c2_per_rad, s.pitch_c3_per_rad2}, std::pair{s.plunge_c2, s.plunge_c3}}) {
    const double a = std::abs(c2), b = std::abs(c3);
    if (a == 0.0 && b == 0.0) continue;
    // The positive root of b A^2 + a A - 0.1 = 0, written without cancellation.
    const double root = 0.2 / (a + std::sqrt(a * a + 0.4 * b));
    best = best == 0.0 ? root : std::min(best, root);
  }
  return best;
}

/// The branch's start at the linear flutter point, where a branch without a time-domain cycle
/// (a subcritical one: all of it unstable) leaves the equilibrium. With a polynomial spring the
/// nonlinearity acts at any amplitude: HB-N at a small q2 amplitude, the speed unknown, from the
/// flutter mode (harmonic/hbn_at_amplitude.hpp). Otherwise the stall is the nonlinearity, and it
/// acts only past the stall margin (below it the equilibrium at the flutter speed is neutral):
/// the report's HB-1 from the flutter mode at the amplitude that takes alpha a quarter past the
/// stall margin, then HB-N from it; that needs the break-point polar (HB-1's). `why` says why
/// there is no start.
std::optional<HbnResult> solve_at_flutter_point(const ModelDefinition& model, int harmonics, std::string& why) {
  HbnOptions options;
  options.harmonics = harmonics;
  if (model.typical_section().pitch_freeplay()) {
    why = "with pitch freeplay the branch starts only from a time-domain cycle (at the gap's flutter point the "
          "cycle's amplitude is the half-gap and its speed is not determined by the flutter mode)";
    return std::nullopt;
  }
  if (model.nonlinear_structure()) {
    const double ub = model.torsion_frequency_rad_s() * model.semi_chord_m();
    const HbnResult r = solve_hbn_from_hopf_point(model, kFlutterSearchLow * ub, kFlutterSearchHigh * ub,
                                                  start_amplitude(model.typical_section()), options);
    if (!r.converged()) {
      why = fmt::format("HB-{} near the Hopf point: {}", harmonics, r.message);
      return std::nullopt;
    }
    return r;
  }
  if (model.aero.polar.kind != PolarDefinition::Kind::kBreakPoint) {
    why = "without a structural nonlinearity, the start at the linear flutter point needs the report's HB-1, "
          "i.e. a break-point polar";
    return std::nullopt;
  }
  const ReportHarmonicBalance report(model);
  const Hb1Result unit = report.linear_flutter_guess(1.0);
  if (!unit.converged() || !(unit.alpha_amplitude_deg > 0.0)) {
    why = "no linear flutter point to start from: " + unit.message;
    return std::nullopt;
  }
  const double stall_deg = make_static_deviation(model.aero).stall_angle() * kDegPerRad;
  const double margin_deg = std::max(stall_deg - std::abs(unit.alpha_mean_deg), 0.1);
  const double q2s = 1.25 * margin_deg / unit.alpha_amplitude_deg;
  const Hb1Result hb1 = report.solve_amplitude(q2s, report.linear_flutter_guess(q2s).state, HarmonicBalanceOptions{});
  if (!hb1.converged()) {
    why = fmt::format("HB-1 from the linear flutter point at q2s = {:.4g}: {}", q2s, hb1.message);
    return std::nullopt;
  }
  const HarmonicBalanceN hbn(model, hb1.speed_m_s, options);
  const HbnResult r = hbn.solve(hbn.guess_from_report(hb1.state));
  if (!r.converged()) {
    why = fmt::format("HB-{} from HB-1 at {:.6g} m/s: {}", harmonics, hb1.speed_m_s, r.message);
    return std::nullopt;
  }
  return r;
}

/// Continues the branch through `start` (at `speed`) down and up, to the ends of the range
/// (both directions at once when there are threads for it), with Floquet stability at every
/// point; `parameter_max` may lie beyond the range when the start does. The first step is at
/// most `first_step_max` (scaled arclength).
void continue_through(const ModelDefinition& model, double speed, const HbnSolution& start, const SpeedRange& range,
                      double parameter_max, int harmonics, double alpha_limit_deg, int threads, BifurcationBranch& b,
                      double first_step_max = std::numeric_limits<double>::infinity()) {
  LcoBranchOptions o;
  o.harmonics = harmonics;
  o.alpha_limit_deg = alpha_limit_deg;
  o.stability = true;
  // A polynomial spring's cycles are measured against the amplitude at which it is 10 %
  // nonlinear, q1's in the start's proportion to q2.
  if (model.nonlinear_structure() && start_amplitude(model.typical_section()) > 0.0) {
    o.q2_scale = start_amplitude(model.typical_section());
    const double q1_per_q2 = start.first_harmonic(start.q1) / start.first_harmonic(start.q2);
    o.q1_scale = std::isfinite(q1_per_q2) && q1_per_q2 > 0.0 ? q1_per_q2 * o.q2_scale : o.q2_scale;
  }
  set_branch_steps(o.continuation, range.from, range.to);
  o.continuation.initial_step = std::min(o.continuation.initial_step, first_step_max);
  o.continuation.parameter_min = range.from;
  o.continuation.parameter_max = parameter_max;
  LcoBranchPair both = continue_lco_branch_both_ways(model, speed, start, o, threads);
  b.down = std::move(both.down);
  b.up = std::move(both.up);
  // Ended at zero amplitude (the onset) rather than at the range's end: once more down in fine
  // steps, at least ten to the end, so that the last three points with an amplitude are close
  // to it (the extrapolation is quadratic).
  if (b.down.termination == LcoBranchTermination::kOnset) {
    const double distance = std::abs(speed - b.down.points.back().speed_m_s);
    LcoBranchOptions fine = o;
    fine.stability = false;
    fine.continuation.max_step = std::clamp(distance / 10.0, 1e-4, 0.05);
    fine.continuation.initial_step = fine.continuation.max_step;
    fine.continuation.max_points = 100 + static_cast<int>(4.0 * distance / fine.continuation.max_step);
    const LcoBranch refined = continue_lco_branch(model, speed, start, -1.0, fine);
    if (refined.onset_found) {
      b.onset_speed_m_s = refined.onset_speed_m_s;
    } else if (b.down.onset_found) {
      b.onset_speed_m_s = b.down.onset_speed_m_s;
    }
  }
  // The cycles inside the range; a point whose amplitude has vanished is the static
  // equilibrium where the branch ended (its onset), not a cycle.
  const double slack = 1e-9 * std::max(1.0, range.to);
  for (const LcoBranchPoint& q : both.points) {
    if (q.speed_m_s >= range.from - slack && q.speed_m_s <= range.to + slack &&
        q.q2_amplitude >= o.minimum_q2_amplitude) {
      b.points.push_back(q);
    }
  }
}

/// The HB-N branch through the first time-domain limit cycles of the range; without one, from
/// the linear flutter point (the onset of a branch that has no stable cycle to find).
void continue_branch_from(const ModelDefinition& model, const std::vector<SweepPoint>& td, const SpeedRange& range,
                          int harmonics, double alpha_limit_deg, int threads, BifurcationAngle& a) {
  BifurcationBranch& b = a.branch;
  b.requested = true;
  std::string tried;
  int candidates = 0;
  for (const SweepPoint& p : td) {
    if (p.summary.outcome != Outcome::kLimitCycle) continue;
    if (candidates++ == kBranchStartCandidates) break;
    const HbnResult start = solve_hbn_from_cycle(model, p.speed_m_s, p.summary.cycle, harmonics);
    if (!start.converged()) {
      tried += fmt::format("{}HB-{} at {:.6g} m/s: {}: {}", tried.empty() ? "" : "; ", harmonics, p.speed_m_s,
                           to_string(start.termination), start.message);
      continue;
    }
    b.start_speed_m_s = p.speed_m_s;
    b.start = fmt::format("the time-domain cycle at {:.6g} m/s", p.speed_m_s);
    continue_through(model, p.speed_m_s, start.solution, range, range.to, harmonics, alpha_limit_deg, threads, b);
    return;
  }
  const std::string no_cycle =
      candidates == 0 ? fmt::format("the time domain settled into no limit cycle between {:.6g} and {:.6g} m/s",
                                    range.from, range.to)
                      : "HB-N did not converge from the time-domain cycles: " + tried;
  std::string why;
  const std::optional<HbnResult> flutter = solve_at_flutter_point(model, harmonics, why);
  if (!flutter) {
    a.termination = BifurcationTermination::kNoStart;
    a.message = fmt::format("no starting point: {}; {}", no_cycle, why);
    return;
  }
  b.start_speed_m_s = flutter->speed_m_s;
  b.start = fmt::format("the linear flutter point, {} (HB-{} at {:.6g} m/s, alpha amplitude {:.3g} deg), since {}",
                        model.nonlinear_structure() ? "at a small amplitude" : "past the stall margin", harmonics,
                        flutter->speed_m_s, flutter->alpha_amplitude_deg, no_cycle);
  // From the small amplitude of a polynomial spring's start (1 in the arclength's units), a
  // first step of a quarter of it: not onto the equilibrium.
  continue_through(model, flutter->speed_m_s, flutter->solution, range, std::max(range.to, flutter->speed_m_s + 1.0),
                   harmonics, alpha_limit_deg, threads, b,
                   model.nonlinear_structure() ? 0.25 : std::numeric_limits<double>::infinity());
  // The onset is the flutter point itself, which the branch's low-amplitude end approaches.
  b.onset_speed_m_s.reset();
  if (b.up.onset_found && b.up.onset_speed_m_s >= range.from && b.up.onset_speed_m_s <= range.to) {
    b.onset_speed_m_s = b.up.onset_speed_m_s;
  }
}


}  // namespace

const char* to_string(BifurcationMethod method) {
  switch (method) {
    case BifurcationMethod::kTimeDomain: return "td";
    case BifurcationMethod::kHarmonicBalance: return "hb";
    case BifurcationMethod::kBoth: return "both";
  }
  return "unknown";
}

const char* to_string(BifurcationTermination termination) {
  switch (termination) {
    case BifurcationTermination::kBranch: return "branch";
    case BifurcationTermination::kNoStart: return "no_start";
    case BifurcationTermination::kNoCycleInRange: return "no_cycle_in_range";
    case BifurcationTermination::kInvalidOptions: return "invalid_options";
  }
  return "unknown";
}

std::vector<double> BifurcationStudyOptions::speeds() const {
  std::vector<double> v;
  for (int i = 0; i < speed_count; ++i) {
    v.push_back(speed_count == 1 ? speed_min_m_s
                                 : speed_min_m_s + (speed_max_m_s - speed_min_m_s) * i / (speed_count - 1));
  }
  return v;
}

bool BifurcationStudyOptions::IsValid(std::string* why) const {
  if (!std::isfinite(speed_min_m_s) || !(speed_min_m_s > 0.0)) {
    return refuse(why, fmt::format("BifurcationStudyOptions::speed_min_m_s = {} must be finite and > 0 m/s",
                                   speed_min_m_s));
  }
  if (!std::isfinite(speed_max_m_s) || speed_max_m_s < speed_min_m_s) {
    return refuse(why, fmt::format("BifurcationStudyOptions::speed_max_m_s = {} must be finite and >= "
                                   "speed_min_m_s = {} m/s",
                                   speed_max_m_s, speed_min_m_s));
  }
  if (speed_count < 1) {
    return refuse(why, fmt::format("BifurcationStudyOptions::speed_count = {} must be >= 1", speed_count));
  }
  if (static_cast<std::size_t>(speed_count) > sweep.max_speeds) {  // before the speeds are made
    return refuse(why, fmt::format("BifurcationStudyOptions::speed_count = {} exceeds sweep.max_speeds = {}",
                                   speed_count, sweep.max_speeds));
  }
  for (const double angle : root_angles_deg) {
    if (!std::isfinite(angle) || angle <= -90.0 || angle >= 90.0) {
      return refuse(why, fmt::format("BifurcationStudyOptions::root_angles_deg holds {}: each must lie in (-90, 90) deg",
                                     angle));
    }
  }
  if (method != BifurcationMethod::kTimeDomain && method != BifurcationMethod::kHarmonicBalance &&
      method != BifurcationMethod::kBoth) {
    return refuse(why, fmt::format("BifurcationStudyOptions::method = {} must be kTimeDomain, kHarmonicBalance or kBoth",
                                   static_cast<int>(method)));
  }
  if (harmonics < 1) {
    return refuse(why, fmt::format("BifurcationStudyOptions::harmonics = {} must be >= 1", harmonics));
  }
  if (descending && !sweep.continue_from_previous) {
    return refuse(why, "BifurcationStudyOptions::descending = true needs sweep.continue_from_previous (independent "
                       "runs do not depend on their order)");
  }
  return sweep.IsValid(why);
}

std::string BifurcationAngle::BriefReport() const {
  return fmt::format("Bifurcation study at {:g} deg: {}: {}", root_angle_deg, to_string(termination), message);
}

std::string BifurcationStudy::BriefReport() const {
  return fmt::format("Bifurcation study: {}: {}", to_string(termination), message);
}

void set_branch_steps(ContinuationOptions& continuation, double from_m_s, double to_m_s) {
  const double step = std::clamp((to_m_s - from_m_s) / 40.0, 0.01, 0.25);
  continuation.max_step = step;
  continuation.initial_step = std::min(0.05, step);
  continuation.max_points = 100 + static_cast<int>(4.0 * (to_m_s - from_m_s) / step);
}

void account_for_branch(double from_m_s, double to_m_s, BifurcationAngle& a) {
  const BifurcationBranch& b = a.branch;
  if (a.termination != BifurcationTermination::kBranch) return;
  if (!b.requested) {
    a.message = fmt::format("{} time-domain runs, no branch asked for", a.td.size());
  } else if (b.points.empty()) {
    a.termination = BifurcationTermination::kNoCycleInRange;
    a.message = fmt::format("the branch from {} has no cycle between {:.6g} and {:.6g} m/s", b.start, from_m_s, to_m_s);
  } else {
    a.message = fmt::format("the branch from {}: {} points in the range; low end: {}; high end: {}", b.start,
                            b.points.size(), b.down.message, b.up.message);
  }
}

void conclude_study(BifurcationStudy& study) {
  study.message = fmt::format("{} root angles", study.angles.size());
  for (const BifurcationAngle& a : study.angles) {
    if (!a.usable()) {
      study.termination = a.termination;
      study.message = a.BriefReport();
      break;
    }
  }
}

BifurcationStudy run_bifurcation_study(const ModelDefinition& definition, const BifurcationStudyOptions& options) {
  BifurcationStudy study;
  if (std::string why; !options.IsValid(&why)) {
    study.termination = BifurcationTermination::kInvalidOptions;
    study.message = why;
    return study;
  }
  const SpeedRange range{options.speed_min_m_s, options.speed_max_m_s};
  const double ub = definition.semi_chord_m() * definition.torsion_frequency_rad_s();
  study.flutter = find_flutter_speed(definition, kFlutterSearchLow * ub, kFlutterSearchHigh * ub, {.samples = kFlutterSamples});
  study.divergence_speed_m_s = divergence_speed(definition);

  std::vector<double> speeds = options.speeds();
  if (options.descending) std::reverse(speeds.begin(), speeds.end());
  const std::vector<double> angles =
      options.root_angles_deg.empty() ? std::vector<double>{definition.root_angle_rad * kDegPerRad} : options.root_angles_deg;
  for (const double angle : angles) {
    BifurcationAngle a;
    a.root_angle_deg = angle;
    ModelDefinition model = definition;
    model.root_angle_rad = angle / kDegPerRad;
    // As `static` does: the onset may lie beyond the swept speeds (it stops at divergence).
    a.stall_onset = stall_onset_speed(model, 10.0 * range.to);

    SweepOptions sweep = options.sweep;
    sweep.stability = options.wants_time_domain();  // the rows' stability; the branch's start needs none
    if (!options.wants_time_domain()) sweep.continue_from_previous = false;
    if (options.stage) options.stage(BifurcationStage::kTimeDomain, angle);
    SpeedSweepResult td = sweep_time_domain(model, speeds, options.disturbance, options.simulation, sweep);
    if (options.descending) std::reverse(td.points.begin(), td.points.end());  // increasing speed

    if (options.wants_branch()) {
      if (options.stage) options.stage(BifurcationStage::kBranch, angle);
      continue_branch_from(model, td.points, range, options.harmonics, options.simulation.alpha_limit_rad * kDegPerRad,
                           options.sweep.threads, a);
    }
    if (options.wants_time_domain()) a.td = std::move(td.points);
    account_for_branch(range.from, range.to, a);
    study.angles.push_back(std::move(a));
  }
  conclude_study(study);
  return study;
}

}  // namespace stallflutter
