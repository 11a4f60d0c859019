#include "studies/uncertainty_study.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <utility>

#include "harmonic/harmonic_balance_n.hpp"
#include "numerics/option_checks.hpp"
#include "numerics/parallel_indices.hpp"
#include "studies/linear_analysis.hpp"
#include "studies/speed_sweep.hpp"
#include "studies/strip_sweep.hpp"

namespace stallflutter {
namespace {

/// A branch point whose first harmonic of q2 is below this is the static equilibrium where the
/// branch ended (LcoBranchOptions::minimum_q2_amplitude's default), not a cycle.
constexpr double kVanishedAmplitude = 1e-6;

/// Speeds this close (relative to the range's top, at least 1 m/s) are the same speed.
double speed_slack(double to_m_s) { return 1e-9 * std::max(1.0, to_m_s); }

/// The speeds' range of the analyses.
std::pair<double, double> speed_range(const std::vector<double>& speeds) {
  const auto [lo, hi] = std::minmax_element(speeds.begin(), speeds.end());
  return {*lo, *hi};
}

/// The sample's HB-N branch over the speeds' range: the `sweep --method hb` study of its case
/// (two-mode or strip) with one thread; empty if the study refused its options.
std::optional<BifurcationAngle> sample_branch(const StudyCase& c, const StudyAnalyses& analyses) {
  const auto [from, to] = speed_range(analyses.lco_speeds_m_s);
  // The continuation stops at the first step out of its range, short of the range's ends: the
  // range is widened by two of its largest steps (set_branch_steps) so that a segment brackets
  // the lowest and the highest speed.
  const double pad = 2.0 * std::clamp((to - from) / 40.0, 0.01, 0.25);
  BifurcationStudyOptions o;
  o.speed_min_m_s = std::max(from - pad, 0.5 * from);
  o.speed_max_m_s = to + pad;
  o.speed_count = std::max<int>(2, static_cast<int>(analyses.lco_speeds_m_s.size()));
  o.method = BifurcationMethod::kHarmonicBalance;
  o.harmonics = analyses.harmonics;
  o.simulation = c.simulation;
  o.simulation.record_history = false;
  o.disturbance = c.disturbance;
  o.sweep.threads = 1;  // the samples are the parallel loop
  o.sweep.max_step_s = c.max_step_s;
  BifurcationStudy study = c.strip ? strip_sweep_study(c.model, *c.strip, o) : run_bifurcation_study(c.model, o);
  if (study.termination == BifurcationTermination::kInvalidOptions || study.angles.empty()) return std::nullopt;
  return std::move(study.angles.front());
}

/// The cycle of the branch at speed u (StudyAnalyses::lco_method's kHbn).
struct BranchAtSpeed {
  std::string outcome;
  double alpha_amplitude_deg = NAN, frequency_hz = NAN, stable = NAN;
};

BranchAtSpeed branch_at_speed(const StudyCase& c, const std::optional<BifurcationAngle>& a, double u, int harmonics) {
  BranchAtSpeed r;
  if (!a) {
    r.outcome = "failed";
    return r;
  }
  if (a->termination == BifurcationTermination::kNoStart || !a->branch.requested) {
    r.outcome = "no_branch";
    return r;
  }
  const std::vector<LcoBranchPoint>& p = a->branch.points;
  const double slack = speed_slack(u);
  // The segment [i, i + 1] that brackets u: of two stable points first, else the first.
  std::optional<std::size_t> first, stable;
  for (std::size_t i = 0; i + 1 < p.size(); ++i) {
    const double lo = std::min(p[i].speed_m_s, p[i + 1].speed_m_s), hi = std::max(p[i].speed_m_s, p[i + 1].speed_m_s);
    if (!(u >= lo - slack && u <= hi + slack)) continue;
    if (!first) first = i;
    const auto is_stable = [](const LcoBranchPoint& q) { return q.stability_known && q.stable; };
    if (!stable && is_stable(p[i]) && is_stable(p[i + 1])) stable = i;
  }
  const LcoBranchPoint* p0 = nullptr;
  const LcoBranchPoint* p1 = nullptr;
  if (const std::optional<std::size_t> i = stable ? stable : first) {
    p0 = &p[*i];
    p1 = &p[*i + 1];
  }
  if (p0 == nullptr) {
    r.outcome = "no_cycle";
    return r;
  }
  const LcoBranchPoint& nearer = std::abs(p0->speed_m_s - u) <= std::abs(p1->speed_m_s - u) ? *p0 : *p1;
  r.stable = nearer.stability_known ? (nearer.stable ? 1.0 : 0.0) : NAN;
  if (c.strip) {
    // Strip points carry no HB-N state: the segment interpolated linearly in speed.
    const double du = p1->speed_m_s - p0->speed_m_s;
    const double t = du != 0.0 ? std::clamp((u - p0->speed_m_s) / du, 0.0, 1.0) : 0.0;
    r.alpha_amplitude_deg = p0->alpha_amplitude_deg + t * (p1->alpha_amplitude_deg - p0->alpha_amplitude_deg);
    r.frequency_hz = p0->frequency_hz + t * (p1->frequency_hz - p0->frequency_hz);
    r.outcome = to_string(Outcome::kLimitCycle);
    return r;
  }
  HbnOptions options;
  options.harmonics = harmonics;
  const HbnResult solved = HarmonicBalanceN(c.model, u, options).solve(nearer.solution);
  if (!solved.converged()) {
    r.outcome = "failed";
    r.stable = NAN;
    return r;
  }
  r.alpha_amplitude_deg = solved.alpha_amplitude_deg;
  r.frequency_hz = solved.frequency_hz;
  r.outcome = to_string(Outcome::kLimitCycle);
  return r;
}

}  // namespace

const char* to_string(LcoMethod method) {
  switch (method) {
    case LcoMethod::kTimeDomain: return "time_domain";
    case LcoMethod::kHbn: return "hbn";
  }
  return "unknown";
}

double stability_lost_speed(const BifurcationBranch& branch, double from_m_s, double to_m_s) {
  const double slack = speed_slack(to_m_s);
  double lowest = NAN;
  for (const LcoBranch* half : {&branch.down, &branch.up}) {
    std::vector<const LcoBranchPoint*> p;
    for (const LcoBranchPoint& q : half->points) {
      if (q.speed_m_s >= from_m_s - slack && q.speed_m_s <= to_m_s + slack && q.q2_amplitude >= kVanishedAmplitude &&
          q.stability_known) {
        p.push_back(&q);
      }
    }
    // The direction in speed of the segment [i, i + 1] (+1 or -1; 0 if there is none).
    const auto direction = [&p](std::size_t i) {
      return i + 1 < p.size() ? std::copysign(1.0, p[i + 1]->speed_m_s - p[i]->speed_m_s) : 0.0;
    };
    for (std::size_t k = 0; k + 1 < p.size(); ++k) {
      if (!p[k]->stable || p[k + 1]->stable) continue;
      const double u0 = p[k]->speed_m_s, u1 = p[k + 1]->speed_m_s;
      const double d = direction(k);
      const bool turns = (k > 0 && direction(k - 1) != d) || (k + 2 < p.size() && direction(k + 1) != d);
      double u = NAN;
      if (turns && !half->fold_speeds_m_s.empty()) {
        const double middle = 0.5 * (u0 + u1);
        u = *std::min_element(half->fold_speeds_m_s.begin(), half->fold_speeds_m_s.end(),
                              [middle](double a, double b) { return std::abs(a - middle) < std::abs(b - middle); });
      } else {
        const double m0 = p[k]->largest_multiplier - 1.0, m1 = p[k + 1]->largest_multiplier - 1.0;
        const double t = m1 != m0 ? std::clamp(m0 / (m0 - m1), 0.0, 1.0) : 0.5;
        u = u0 + t * (u1 - u0);
      }
      if (std::isfinite(u) && !(u >= lowest)) lowest = u;
    }
  }
  return lowest;
}

std::vector<std::string> study_output_names(const StudyAnalyses& a) {
  std::vector<std::string> names;
  if (a.linear) {
    names = {"flutter_speed_m_s", "flutter_frequency_hz", "divergence_speed_m_s", "stall_onset_speed_m_s"};
  }
  for (double u : a.lco_speeds_m_s) {
    names.push_back(fmt::format("alpha_amplitude_deg_at_{:g}", u));
    names.push_back(fmt::format("frequency_hz_at_{:g}", u));
    if (a.stability) names.push_back(fmt::format("stable_at_{:g}", u));
  }
  if (a.stability_loss) names.emplace_back("stability_lost_speed_m_s");
  return names;
}

bool UncertaintyStudyOptions::IsValid(std::string* why) const {
  if (!sampling.IsValid(why)) return false;
  if (threads < 0) {
    return refuse(why, fmt::format("UncertaintyStudyOptions::threads = {} must be >= 0 (0: the hardware's)", threads));
  }
  for (double u : analyses.lco_speeds_m_s) {
    if (!(u > 0.0) || !std::isfinite(u)) {
      return refuse(why, fmt::format("UncertaintyStudyOptions::analyses.lco_speeds_m_s holds {}: every speed must be "
                                     "positive and finite",
                                     u));
    }
  }
  if (!analyses.linear && analyses.lco_speeds_m_s.empty()) {
    return refuse(why, "UncertaintyStudyOptions::analyses asks for nothing: set linear or give lco_speeds_m_s");
  }
  if (analyses.lco_method != LcoMethod::kTimeDomain && analyses.lco_method != LcoMethod::kHbn) {
    return refuse(why, fmt::format("UncertaintyStudyOptions::analyses.lco_method = {} must be kTimeDomain or kHbn",
                                   static_cast<int>(analyses.lco_method)));
  }
  if (analyses.harmonics < 1) {
    return refuse(why, fmt::format("UncertaintyStudyOptions::analyses.harmonics = {} must be >= 1", analyses.harmonics));
  }
  if (analyses.stability_loss && analyses.lco_speeds_m_s.size() < 2) {
    return refuse(why, "UncertaintyStudyOptions::analyses.stability_loss needs two lco_speeds_m_s or more: their range "
                       "is the branch's");
  }
  return true;
}

const char* to_string(StudyTermination termination) {
  switch (termination) {
    case StudyTermination::kCompleted: return "completed";
    case StudyTermination::kStopped: return "stopped";
    case StudyTermination::kInvalidOptions: return "invalid_options";
  }
  return "unknown";
}

std::string UncertaintyStudyResult::BriefReport() const {
  return fmt::format("Uncertainty study {}: {} ({} samples run)", to_string(termination), message, samples_run);
}

namespace {

// check_admissibility of the case's aerodynamics (on the default two-mode structure, as the
// strip run asks it: the stall oscillator depends on the aerodynamics alone).
std::string stall_admissibility(const StudyCase& c) {
  ModelDefinition aero_only;
  aero_only.aero = c.model.aero;
  aero_only.aero.spanwise = SpanwiseKind::kReferenceStation;
  return check_admissibility(aero_only, c.simulation);
}

// A sample's draw rejected by one of the correlated groups, or -1 (and *why empty).
int rejecting_group(const std::vector<double>& x, const SampleInputs& inputs, const StudyCaseBuilder& build,
                    std::string* why) {
  for (std::size_t g = 0; g < inputs.groups().size(); ++g) {
    if (std::string reason = rejected_draw_reason(x, inputs.groups()[g], build); !reason.empty()) {
      *why = fmt::format("{}: draw rejected: {}", inputs.groups()[g].name, reason);
      return static_cast<int>(g);
    }
  }
  return -1;
}

}  // namespace

std::string rejected_draw_reason(const std::vector<double>& inputs, const SampleInputs::Group& group,
                                 const StudyCaseBuilder& build) {
  std::vector<double> alone(inputs.size(), NAN);
  for (std::size_t j = group.first; j < group.first + group.size && j < inputs.size(); ++j) alone[j] = inputs[j];
  StudyCase c;
  if (std::string why; !build(alone, &c, &why)) return why;
  return stall_admissibility(c);
}

StudySample evaluate_study_sample(long i, const SampleDesign& design, const SampleInputs& inputs,
                                  const StudyCaseBuilder& build, const StudyAnalyses& analyses) {
  StudySample s;
  s.index = i;
  s.inputs = sample_inputs(design, inputs, i);
  s.outputs.assign(study_output_names(analyses).size(), NAN);
  StudyCase c;
  std::string why;
  const bool built = build(s.inputs, &c, &why);
  if (!inputs.groups().empty() && (!built || !stall_admissibility(c).empty())) {
    if (std::string reason; (s.rejected_group = rejecting_group(s.inputs, inputs, build, &reason)) >= 0) {
      s.message = reason;
      s.outcomes.assign(analyses.lco_speeds_m_s.size(), "rejected");
      return s;
    }
  }
  if (!built) {
    s.message = why;
    s.outcomes.assign(analyses.lco_speeds_m_s.size(), "refused");
    return s;
  }
  s.ok = true;
  std::size_t k = 0;
  auto finite_or_nan = [](double v) { return std::isfinite(v) ? v : NAN; };
  if (analyses.linear) {
    LinearAnalysisOptions options = default_linear_analysis_options(c.model, c.strip != nullptr);
    options.pk = false;  // not an output: the eigenvalues' flutter point is the model's
    const LinearAnalysis a = c.strip ? analyse_linear(c.model, *c.strip, options) : analyse_linear(c.model, options);
    s.outputs[k++] = a.eigenvalue.found ? a.eigenvalue.speed_m_s : NAN;
    s.outputs[k++] = a.eigenvalue.found ? a.eigenvalue.frequency_hz : NAN;
    s.outputs[k++] = finite_or_nan(a.divergence_speed_m_s);  // none: NaN, as no flutter point
    s.outputs[k++] = a.stall_onset.found() ? a.stall_onset.speed_m_s : NAN;
  }
  if (!analyses.lco_speeds_m_s.empty() && analyses.lco_method == LcoMethod::kTimeDomain) {
    SweepOptions sweep;
    sweep.threads = 1;  // the samples are the parallel loop
    sweep.stability = analyses.stability;
    sweep.max_step_s = c.max_step_s;
    SimulationOptions run = c.simulation;
    run.record_history = false;
    const SpeedSweepResult r =
        c.strip ? sweep_time_domain(c.model, *c.strip, analyses.lco_speeds_m_s, c.disturbance, run, sweep)
                : sweep_time_domain(c.model, analyses.lco_speeds_m_s, c.disturbance, run, sweep);
    for (std::size_t u = 0; u < analyses.lco_speeds_m_s.size(); ++u) {
      const SweepPoint* p = r.usable() && u < r.points.size() ? &r.points[u] : nullptr;
      const bool cycle = p != nullptr && p->summary.outcome == Outcome::kLimitCycle;
      s.outcomes.push_back(p != nullptr ? to_string(p->summary.outcome) : "failed");
      s.outputs[k++] = cycle ? p->summary.cycle.alpha_deg.first_harmonic : NAN;
      s.outputs[k++] = cycle ? p->summary.cycle.frequency_hz : NAN;
      if (analyses.stability) {
        s.outputs[k++] = cycle && p->stability && p->stability->usable() ? (p->stability->stable ? 1.0 : 0.0) : NAN;
      }
    }
  }
  if (analyses.wants_branch()) {
    const std::optional<BifurcationAngle> branch = sample_branch(c, analyses);
    if (analyses.lco_method == LcoMethod::kHbn) {
      for (double u : analyses.lco_speeds_m_s) {
        const BranchAtSpeed b = branch_at_speed(c, branch, u, analyses.harmonics);
        s.outcomes.push_back(b.outcome);
        s.outputs[k++] = b.alpha_amplitude_deg;
        s.outputs[k++] = b.frequency_hz;
        if (analyses.stability) s.outputs[k++] = b.stable;
      }
    }
    if (analyses.stability_loss) {
      const auto [from, to] = speed_range(analyses.lco_speeds_m_s);
      s.outputs[k++] = branch ? stability_lost_speed(branch->branch, from, to) : NAN;
    }
  }
  return s;
}

UncertaintyStudyResult run_uncertainty_study(const UncertaintyStudyOptions& options,
                                             const SampleInputs& inputs, const StudyCaseBuilder& build,
                                             const std::function<bool(long)>& skip,
                                             const std::function<void(const StudySample&)>& emit) {
  UncertaintyStudyResult result;
  if (!options.IsValid(&result.message)) return result;
  if (!inputs.IsValid(&result.message)) return result;
  const SampleDesign design(inputs.dimension(), options.sampling);
  if (!design.usable()) {
    result.message = design.message();
    return result;
  }
  std::vector<long> todo;
  for (long i = 0; i < design.size(); ++i) {
    if (!skip || !skip(i)) todo.push_back(i);
  }
  // Completed samples wait here until every earlier one has been handed back.
  std::map<long, StudySample> waiting;
  std::size_t next_to_emit = 0;
  bool stopped = false;
  const auto completed = [&](StudySample s) {
    waiting.emplace(s.index, std::move(s));
    for (auto it = waiting.begin(); next_to_emit < todo.size() && it != waiting.end() && it->first == todo[next_to_emit];
         it = waiting.begin()) {
      const StudySample ready = std::move(it->second);
      waiting.erase(it);
      emit(ready);
      ++next_to_emit;
      ++result.samples_run;
    }
    stopped = stopped || (options.stop && options.stop());
    return !stopped;
  };
  const auto evaluate = [&](long i) { return evaluate_study_sample(i, design, inputs, build, options.analyses); };
  if (options.scheduler) {
    options.scheduler(todo, evaluate, completed);
  } else {
    std::vector<StudySample> finished(todo.size());
    for_each_index_in_parallel(
        todo.size(), worker_count(options.threads, todo.size()), [&](std::size_t k) { finished[k] = evaluate(todo[k]); },
        [&](std::size_t k) { completed(std::move(finished[k])); }, [&] { return stopped; });
  }
  if (stopped) {
    // The samples that finished after an unfinished earlier one are not handed back: the file
    // stays a prefix of the study (in index order), which --resume completes.
    result.termination = StudyTermination::kStopped;
    result.message = fmt::format("stopped after {} of {} samples", result.samples_run, todo.size());
    return result;
  }
  result.termination = StudyTermination::kCompleted;
  result.message = fmt::format("{} samples run ({} skipped)", result.samples_run,
                               static_cast<long>(design.size()) - static_cast<long>(todo.size()));
  return result;
}

}  // namespace stallflutter
