#include "studies/strip_sweep.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <string>
#include <vector>

#include "model/linear_stability.hpp"
#include "model/strip_aeroelastic_system.hpp"
#include "numerics/angles.hpp"
#include "studies/speed_sweep.hpp"
#include "studies/strip_lco_branch.hpp"

namespace stallflutter {

namespace {
// `linear`'s default range on a strip case (apps/analysis_commands.cpp), in b omega_alpha.
constexpr double kStripFlutterLow = 0.1, kStripFlutterHigh = 40.0;
constexpr int kFlutterSamples = 400;
constexpr int kBranchStartCandidates = 3;  // as the two-mode study

// A strip branch's points as the two-mode study reports them: q2_amplitude is the second
// mode's, alpha the monitor station's; no HbnSolution.
LcoBranchPoint as_branch_point(const StripLcoBranchPoint& p, double divergence_m_s, double alpha_limit_deg) {
  LcoBranchPoint b;
  b.speed_m_s = p.speed_m_s;
  b.frequency_hz = p.frequency_hz;
  b.q2_amplitude = p.modal_amplitudes.size() > 1 ? p.modal_amplitudes[1] : 0.0;
  b.alpha_mean_deg = p.monitor_alpha_mean_deg;
  b.alpha_amplitude_deg = p.monitor_alpha_amplitude_deg;
  b.stability_known = p.stability_known;
  b.stable = p.stable;
  b.largest_multiplier = p.largest_multiplier;
  b.sanity = hb_sanity(p.speed_m_s, p.monitor_alpha_mean_deg, divergence_m_s, alpha_limit_deg);
  return b;
}

LcoBranch as_branch(const StripLcoBranch& s, double divergence_m_s, double alpha_limit_deg) {
  LcoBranch b;
  for (const StripLcoBranchPoint& p : s.points) b.points.push_back(as_branch_point(p, divergence_m_s, alpha_limit_deg));
  b.fold_speeds_m_s = s.fold_speeds_m_s;
  b.onset_found = s.onset_found;
  b.onset_speed_m_s = s.onset_speed_m_s;
  b.termination = s.termination;
  b.message = s.message;
  return b;
}

// HB-N at a settled cycle's speed: from its samples at N = 1, then padded N = 2, 4, ..., N.
StripHbnResult strip_hbn_from_cycle(const ModelDefinition& model, const StripStructure& structure, double speed,
                                    const SettledSamples& settled, const SimulationOptions& simulation,
                                    int harmonics) {
  StripAeroelasticSystem system(structure, model.aero, model.root_angle_rad, speed);
  const StripCycleSamples samples = strip_cycle_samples(system, settled, simulation);
  StripHbnResult r;
  if (!samples.usable) {
    r.message = samples.message;
    return r;
  }
  StripHbnSolution x;
  for (int n = 1; n <= harmonics; n = n < harmonics ? std::min(2 * n, harmonics) : n + 1) {
    HbnOptions o;
    o.harmonics = n;
    const StripHarmonicBalance hb(structure, model.aero, model.root_angle_rad, speed, o);
    r = hb.solve(n == 1 ? hb.guess_from_samples(samples) : x.resized(n));
    if (!r.converged()) break;
    x = r.solution;
  }
  return r;
}

// The strip HB-N branch through the first settled cycles of the range (at most three tried),
// continued down and up with Floquet at every point, as the two-mode study's steps; its
// cycles inside the range in a.branch.points, the onset that of the continuation down.
void strip_branch(const ModelDefinition& model, const StripStructure& structure, const std::vector<SweepPoint>& td,
                  const BifurcationStudyOptions& options, double divergence_m_s, BifurcationAngle& a) {
  BifurcationBranch& b = a.branch;
  b.requested = true;
  const double from = options.speed_min_m_s, to = options.speed_max_m_s;
  const double alpha_limit_deg = options.simulation.alpha_limit_rad * kDegPerRad;
  std::string tried;
  int candidates = 0;
  for (const SweepPoint& p : td) {
    if (p.summary.outcome != Outcome::kLimitCycle) continue;
    if (candidates++ == kBranchStartCandidates) break;
    const StripHbnResult start = strip_hbn_from_cycle(model, structure, p.speed_m_s, p.summary.cycle.samples,
                                                      options.simulation, options.harmonics);
    if (!start.converged()) {
      tried += fmt::format("{}HB-{} at {:.6g} m/s: {}: {}", tried.empty() ? "" : "; ", options.harmonics, p.speed_m_s,
                           to_string(start.termination), start.message);
      continue;
    }
    b.start_speed_m_s = p.speed_m_s;
    b.start = fmt::format("the time-domain cycle at {:.6g} m/s", p.speed_m_s);
    StripLcoBranchOptions o;
    o.harmonics = options.harmonics;
    o.stability = true;
    o.monitor_station = nearest_strip_station(structure, model.aero.strip_monitor_xi);
    set_branch_steps(o.continuation, from, to);
    o.continuation.parameter_min = from;
    o.continuation.parameter_max = to;
    const StripLcoBranchPair both =
        continue_strip_lco_branch_both_ways(model, structure, p.speed_m_s, start.solution, o, options.sweep.threads);
    b.down = as_branch(both.down, divergence_m_s, alpha_limit_deg);
    b.up = as_branch(both.up, divergence_m_s, alpha_limit_deg);
    if (both.down.onset_found) b.onset_speed_m_s = both.down.onset_speed_m_s;
    const double slack = 1e-9 * std::max(1.0, to);
    for (const StripLcoBranchPoint& q : both.points) {
      if (q.speed_m_s >= from - slack && q.speed_m_s <= to + slack &&
          q.modal_amplitudes[static_cast<std::size_t>(start.solution.phase_mode)] >= o.minimum_amplitude) {
        b.points.push_back(as_branch_point(q, divergence_m_s, alpha_limit_deg));
      }
    }
    return;
  }
  a.termination = BifurcationTermination::kNoStart;
  a.message = candidates == 0 ? fmt::format("no starting point: the time domain settled into no limit cycle between "
                                            "{:.6g} and {:.6g} m/s (a strip branch starts only from one)",
                                            from, to)
                              : "no starting point: HB-N did not converge from the time-domain cycles: " + tried;
}

}  // namespace

BifurcationStudy strip_sweep_study(const ModelDefinition& definition, const StripStructure& structure,
                                   const BifurcationStudyOptions& options) {
  BifurcationStudy study;
  if (std::string why; !options.IsValid(&why)) {
    study.termination = BifurcationTermination::kInvalidOptions;
    study.message = why;
    return study;
  }
  const double ub = definition.semi_chord_m() * definition.torsion_frequency_rad_s();
  study.flutter = find_flutter_speed(structure, definition.aero, kStripFlutterLow * ub, kStripFlutterHigh * ub,
                                     {.samples = kFlutterSamples});
  study.divergence_speed_m_s = divergence_speed(structure, definition.aero);

  std::vector<double> speeds = options.speeds();
  if (options.descending) std::reverse(speeds.begin(), speeds.end());
  const std::vector<double> angles = options.root_angles_deg.empty()
                                         ? std::vector<double>{definition.root_angle_rad * kDegPerRad}
                                         : options.root_angles_deg;
  for (const double angle : angles) {
    BifurcationAngle a;
    a.root_angle_deg = angle;
    ModelDefinition model = definition;
    model.root_angle_rad = angle / kDegPerRad;
    a.stall_onset = strip_stall_onset_speed(structure, model.aero, model.root_angle_rad, 10.0 * options.speed_max_m_s);
    SweepOptions sweep = options.sweep;
    sweep.stability = options.wants_time_domain();  // the rows' stability; the branch's start needs none
    if (!options.wants_time_domain()) sweep.continue_from_previous = false;
    if (options.stage) options.stage(BifurcationStage::kTimeDomain, angle);
    SpeedSweepResult td = sweep_time_domain(model, structure, speeds, options.disturbance, options.simulation, sweep);
    if (options.descending) std::reverse(td.points.begin(), td.points.end());  // increasing speed
    if (options.wants_branch()) {
      if (options.stage) options.stage(BifurcationStage::kBranch, angle);
      strip_branch(model, structure, td.points, options, study.divergence_speed_m_s, a);
    }
    if (options.wants_time_domain()) a.td = std::move(td.points);
    account_for_branch(options.speed_min_m_s, options.speed_max_m_s, a);
    study.angles.push_back(std::move(a));
  }
  conclude_study(study);
  return study;
}

}  // namespace stallflutter
