#include "json_output.hpp"
#include "command_context.hpp"
#include "numerics/angles.hpp"

#include <cmath>
#include <iostream>
#include <numbers>
#include <string>
#include <string_view>
#include <utility>

namespace stallflutter {

namespace {

using nlohmann::ordered_json;


/// `value` if `valid`, else null: a quantity that does not exist for this result.
template <class T>
ordered_json value_if(bool valid, const T& value) {
  return valid ? ordered_json(value) : ordered_json(nullptr);
}

/// The message of a search, null when it found what it looked for.
ordered_json message_unless(bool found, const std::string& message) {
  return value_if(!found, message);
}

/// A flutter point with its nondimensional speed and reduced frequency. The found/message keys
/// are prefixed with `tag_prefix` ("flutter_" at the top level, nothing inside "pk").
ordered_json flutter_json(const FlutterPoint& f, const LinearAnalysis& a, std::string_view tag_prefix) {
  const std::string prefix(tag_prefix);
  ordered_json j;
  j[prefix + "found"] = f.found;
  j["flutter_speed_m_s"] = value_if(f.found, f.speed_m_s);
  j["flutter_speed_nondimensional"] = value_if(f.found, a.nondimensional_speed(f.speed_m_s));
  j["flutter_frequency_hz"] = value_if(f.found, f.frequency_hz);
  j["flutter_reduced_frequency"] = value_if(f.found, a.reduced_frequency(f.speed_m_s, f.frequency_hz));
  j[prefix + "message"] = message_unless(f.found, f.message);
  return j;
}

ordered_json static_point_json(const StaticPoint& p) {
  ordered_json j;
  j["speed_m_s"] = p.speed_m_s;
  j.update(static_equilibrium_json(p.equilibrium));
  j["twist_deg"] = value_if(p.equilibrium.found(), p.twist_rad * kDegPerRad);
  j["message"] = message_unless(p.equilibrium.found(), p.equilibrium.message);
  return j;
}

/// Mean and first two harmonics of one signal; `second`: the method has a second harmonic.
ordered_json harmonic_summary_json(const HarmonicSummary& h, bool second) {
  return {{"mean", h.mean},
          {"amplitude1", h.amplitude1},
          {"phase1_deg", h.phase1_deg},
          {"amplitude2", value_if(second, h.amplitude2)},
          {"phase2_deg", value_if(second, h.phase2_deg)}};
}

/// One method's description of the cycle, the keys every method shares.
ordered_json cycle_description_json(const CycleDescription& d, bool second_harmonics) {
  ordered_json j;
  j["available"] = d.available;
  j["frequency_hz"] = d.frequency_hz;
  j["reduced_frequency"] = d.reduced_frequency;
  j["q1"] = harmonic_summary_json(d.q1, second_harmonics);
  j["q2"] = harmonic_summary_json(d.q2, second_harmonics);
  j["alpha_deg"] = harmonic_summary_json(d.alpha_deg, second_harmonics);
  return j;
}

ordered_json relative_difference_json(bool available, double frequency, double q2_amplitude) {
  if (!available) return nullptr;
  return {{"frequency", frequency}, {"q2_amplitude", q2_amplitude}};
}

}  // namespace

ordered_json crosscheck_json(const CrosscheckResult& r, const CrosscheckMessages& messages) {
  const SettledSamples& samples = r.td.cycle.samples;
  ordered_json td = cycle_description_json(r.time_domain, true);
  td["speed_m_s"] = r.td.speed_m_s;
  td["cycles"] = r.td.cycles;
  td["steps"] = r.td.steps;
  td["leakage"] = r.td_leakage;
  td["periods"] = samples.periods;
  td["samples_per_period"] =
      samples.periods > 0 ? static_cast<long>(samples.q2.size()) / samples.periods : 0L;
  td["wall_time_s"] = r.td.wall_time_s;
  td["stability"] = r.stability ? stability_json(*r.stability) : ordered_json();

  ordered_json hb = nullptr;
  if (r.hb.available) {
    hb = cycle_description_json(r.hb, true);
    hb["harmonics"] = r.hbn.solution.harmonics;
    hb["iterations"] = r.hbn.iterations;
    hb["termination"] = to_string(r.hbn.termination);
    hb["residual_norm"] = finite_or_null(r.hbn.residual_norm);
  }
  ordered_json hb_report = nullptr;
  if (r.hb_report.available) {
    hb_report = cycle_description_json(r.hb_report, false);
    hb_report["iterations"] = r.hb1.iterations;
    hb_report["termination"] = to_string(r.hb1.termination);
    hb_report["residual_norm"] = finite_or_null(r.hb1.residual_norm);
  }

  ordered_json j;
  j["td"] = std::move(td);
  j["hb"] = std::move(hb);
  j["hb_message"] = message_unless(r.hb.available, messages.hb);
  j["hb_report"] = std::move(hb_report);
  j["hb_report_message"] = message_unless(r.hb_report.available, messages.hb_report);
  j["relative_difference"] = {
      {"hb", relative_difference_json(r.hb.available, r.hb_frequency_difference,
                                      r.hb_q2_amplitude_difference)},
      {"hb_report", relative_difference_json(r.hb_report.available, r.report_frequency_difference,
                                             r.report_q2_amplitude_difference)}};
  return j;
}

ordered_json stability_json(const FloquetResult& f) {
  if (!f.usable()) return {{"ok", false}, {"message", f.message}};
  std::complex<double> largest = 0.0;
  for (const std::complex<double>& m : f.multipliers) {
    if (m != f.trivial && std::abs(m) > std::abs(largest)) largest = m;
  }
  return {{"ok", true},
          {"stable", f.stable},
          {"largest_multiplier_modulus", std::abs(largest)},
          {"largest_multiplier", {largest.real(), largest.imag()}},
          {"trivial_multiplier_error", std::abs(f.trivial - 1.0)}};
}

ordered_json simulation_json(const SimulationSummary& s, const FloquetResult* stability) {
  const bool cycle = s.outcome == Outcome::kLimitCycle;
  // The cycle fields only mean something for a limit cycle; null says so explicitly.
  auto if_cycle = [cycle](double v) { return value_if(cycle, v); };

  ordered_json j;
  j["outcome"] = to_string(s.outcome);
  j["termination"] = s.termination;
  j["speed_m_s"] = s.speed_m_s;
  j["frequency_hz"] = if_cycle(s.cycle.frequency_hz);
  j["reduced_frequency"] = if_cycle(s.cycle.reduced_frequency);
  j["period_s"] = if_cycle(s.cycle.period_s);
  auto statistic = [&](const std::string& name, const std::string& unit, const CycleStatistic& c) {
    j[name + "_mean" + unit] = if_cycle(c.mean);
    j[name + "_amplitude" + unit] = if_cycle(c.first_harmonic);
    j[name + "_half_range" + unit] = if_cycle(c.half_range);
  };
  statistic("q1", "", s.cycle.q1);
  statistic("q2", "", s.cycle.q2);
  statistic("alpha", "_deg", s.cycle.alpha_deg);
  statistic("cl", "", s.cycle.cl);
  statistic("cm", "", s.cycle.cm);
  j["cycles"] = s.cycles;
  j["steps"] = s.steps;
  j["rhs_evaluations"] = s.rhs_evaluations;
  j["rejected_steps"] = s.rejected_steps;
  j["restarts"] = s.restarts;
  j["wall_time_s"] = s.wall_time_s;
  j["end_time_s"] = s.end_time_s;
  j["event_time_s"] = s.event_time_s;
  j["static_equilibrium"] = static_equilibrium_json(s.equilibrium);
  j["stability"] = stability != nullptr ? stability_json(*stability) : ordered_json(nullptr);
  return j;
}

ordered_json finite_or_null(double value) { return value_if(std::isfinite(value), value); }

ordered_json json_value(const std::optional<double>& value) { return value_if(value.has_value(), value.value_or(0.0)); }

void print_json(const ordered_json& j) { command_output() << j.dump(2) << '\n'; }

ordered_json static_equilibrium_json(const StaticEquilibrium& e) {
  auto if_found = [&e](auto v) { return value_if(e.found(), v); };
  return {{"found", e.found()},
          {"alpha_deg", if_found(e.alpha_reference * kDegPerRad)},
          {"q1", if_found(e.q[0])},
          {"q2", if_found(e.q[1])},
          {"stalled", if_found(e.stalled)}};
}

ordered_json harmonic_balance_json(const Hb1Result& r) {
  // A failed solve's iterate is not an answer: its numbers are withheld, not printed as if
  // they were one.
  auto if_converged = [&r](double v) { return value_if(r.converged(), v); };
  const Hb1State& x = r.state;
  ordered_json j;
  j["converged"] = r.converged();
  j["termination"] = to_string(r.termination);
  j["message"] = r.message;
  j["iterations"] = r.iterations;
  j["residual_norm"] = finite_or_null(r.residual_norm);
  j["speed_m_s"] = if_converged(r.speed_m_s);
  j["frequency_hz"] = if_converged(r.frequency_hz);
  j["reduced_frequency"] = if_converged(x.reduced_frequency);
  j["torsional_reduced_frequency"] = if_converged(x.torsional_reduced_frequency);
  j["q10"] = if_converged(x.q10);
  j["q20"] = if_converged(x.q20);
  j["q1s"] = if_converged(x.q1s);
  j["q1c"] = if_converged(x.q1c);
  j["q2s"] = if_converged(x.q2s);
  j["alpha_mean_deg"] = if_converged(r.alpha_mean_deg);
  j["alpha_amplitude_deg"] = if_converged(r.alpha_amplitude_deg);
  j["beyond_divergence"] = r.converged() ? ordered_json(r.sanity.beyond_divergence) : ordered_json(nullptr);
  j["mean_alpha_past_limit"] = r.converged() ? ordered_json(r.sanity.mean_alpha_past_limit) : ordered_json(nullptr);
  return j;
}

ordered_json linear_stability_json(const LinearAnalysis& a) {
  ordered_json j = flutter_json(a.eigenvalue, a, "flutter_");
  j["divergence_speed_m_s"] = finite_or_null(a.divergence_speed_m_s);
  j["stall_onset_speed_m_s"] = value_if(a.stall_onset.found(), a.stall_onset.speed_m_s);
  j["pk"] = flutter_json(a.pk, a, "");
  if (a.strip_modes > 0) {
    j["strip_modes"] = a.strip_modes;
    j["strip_stations"] = a.strip_stations;
  }
  return j;
}

ordered_json static_sweep_json(const StaticSweep& sweep) {
  ordered_json points = ordered_json::array();
  for (const StaticPoint& p : sweep.points) points.push_back(static_point_json(p));
  ordered_json j;
  j["divergence_speed_m_s"] = finite_or_null(sweep.divergence_speed_m_s);
  j["stall_onset_speed_m_s"] = value_if(sweep.stall_onset.found(), sweep.stall_onset.speed_m_s);
  j["points"] = std::move(points);
  return j;
}

}  // namespace stallflutter
