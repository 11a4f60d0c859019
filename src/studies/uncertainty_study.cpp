#include "studies/uncertainty_study.hpp"

#include <fmt/format.h>

#include <cmath>
#include <map>

#include "numerics/option_checks.hpp"
#include "numerics/parallel_indices.hpp"
#include "studies/linear_analysis.hpp"
#include "studies/speed_sweep.hpp"

namespace stallflutter {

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
  if (!analyses.lco_speeds_m_s.empty()) {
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
