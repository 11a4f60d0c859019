#include "strip_simulate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <iterator>
#include <ostream>

#include "command_context.hpp"
#include "command_support.hpp"
#include "csv_text.hpp"
#include "json_output.hpp"
#include "output_files.hpp"
#include "plots.hpp"
#include "numerics/angles.hpp"

namespace stallflutter {

StripRun simulate_strip_case(const Case& c, double speed_m_s, SimulationOptions options, StripRunOptions run_options) {
  run_options.stability = true;
  StripRun run = simulate_strip(c.model, *c.strip, speed_m_s, c.disturbance, std::move(options), run_options);
  switch (run.status) {
    case StripRunStatus::kRan: break;
    case StripRunStatus::kImpulseDisturbance:
    case StripRunStatus::kSecondModeDisturbance:
    case StripRunStatus::kInvalidOptions: throw UsageError(fmt::format("{}: {}", c.source_path, run.message));
    case StripRunStatus::kInadmissibleAero: throw SolverFailure("simulation failed: " + run.message);
  }
  return run;
}

StationsRequest parse_stations_at(const std::string& path, const std::string& when, double duration_s) {
  StationsRequest r;
  r.path = path;
  if (when == "end") return r;
  if (path.empty()) throw UsageError(fmt::format("--stations-at '{}' needs --stations-out FILE.csv", when));
  if (when == "cycle") {
    r.settled_cycle = true;
    return r;
  }
  for (const CsvField& item : split_csv_fields(when)) {
    const std::optional<double> t = parse_double(item.text);
    if (!t || !(*t >= 0.0) || !(*t <= duration_s)) {
      throw UsageError(fmt::format("--stations-at '{}': '{}' is not allowed: end, cycle, or comma-separated times in "
                                   "[0, {}] s (the run's duration)",
                                   when, item.text, duration_s));
    }
    r.times_s.push_back(*t);
  }
  return r;
}

void write_strip_stations_csv(std::ostream& out, const StripRun& run, bool at_end) {
  const StripAmplitudes a = strip_amplitudes(run);
  out << "t_s,station,xi,y_m,alpha_deg,cl,cm,stalled,alpha_amplitude_deg\n";
  auto write = [&](double t_s, const std::vector<StripStationOutputs>& stations) {
    for (std::size_t i = 0; i < stations.size(); ++i) {
      const StripStationOutputs& o = stations[i];
      out << fmt::format("{:.12g},{},{:.12g},{:.12g},{:.12g},{:.12g},{:.12g},{},{:.12g}\n", t_s, i + 1, run.xi[i],
                         run.xi[i] * run.span_m, o.alpha * kDegPerRad, o.cl, o.cm, o.stalled ? 1 : 0,
                         a.station_alpha_deg[i]);
    }
  };
  if (at_end) {
    write(run.summary.end_time_s, run.final_stations);
    return;
  }
  for (const StripSnapshot& snap : run.snapshots) write(snap.t_s, snap.stations);
}

std::vector<std::string> strip_history_extra_names(const StripRun& run) {
  std::vector<std::string> names;
  for (int k = 3; k <= run.modes; ++k) names.push_back(fmt::format("q{}", k));
  for (int k = 3; k <= run.modes; ++k) names.push_back(fmt::format("q{}_rate_per_s", k));
  names.emplace_back("alpha_tip_deg");
  names.emplace_back("alpha_monitor_deg");
  return names;
}

void strip_history_extra_values(const StripRun& run, std::size_t row, std::vector<double>& values) {
  const std::vector<HistoryRow>& history = run.summary.history;
  const std::size_t n = static_cast<std::size_t>(run.modes);
  const std::size_t size = run.summary.history_states.size() / history.size();
  const HistoryRow& h = history[row];
  const double* y = run.summary.history_states.data() + row * size;
  auto z = [](double v) { return v + 0.0; };  // no "-0"
  values.clear();
  for (std::size_t k = 2; k < n; ++k) values.push_back(z(y[k]));
  // Rates per second: dq/dt = dq/dtau / (b / U); the first row (tau = 0) takes the ratio of the second.
  const double s_per_tau = h.tau > 0.0 ? h.t_s / h.tau : 0.0;
  const double per_tau = s_per_tau > 0.0 ? s_per_tau : history.size() > 1 ? history[1].t_s / history[1].tau : 1.0;
  for (std::size_t k = 2; k < n; ++k) values.push_back(z(y[n + k] / per_tau));
  const double* alpha = run.station_alpha_deg.data() + row * static_cast<std::size_t>(run.stations);
  values.push_back(z(alpha[run.tip_station]));
  values.push_back(z(alpha[run.monitor_station]));
}

void write_strip_history_csv(std::ostream& out, const StripRun& run) {
  out << kHistoryCsvHeader;
  for (const std::string& name : strip_history_extra_names(run)) out << ',' << name;
  out << '\n';
  std::string line;
  std::vector<double> extra;
  for (std::size_t r = 0; r < run.summary.history.size(); ++r) {
    line.clear();
    append_history_fields(line, run.summary.history[r]);
    strip_history_extra_values(run, r, extra);
    for (const double v : extra) fmt::format_to(std::back_inserter(line), ",{:.12g}", v);
    line += '\n';
    out.write(line.data(), static_cast<std::streamsize>(line.size()));
  }
}

StripAmplitudes strip_amplitudes(const StripRun& run) {
  const SimulationSummary& s = run.summary;
  StripAmplitudes a;
  a.modal.assign(static_cast<std::size_t>(run.modes), 0.0);
  a.station_alpha_deg.assign(static_cast<std::size_t>(run.stations), 0.0);
  const std::size_t rows = s.history.size();
  if (rows == 0) return a;
  const std::size_t size = s.history_states.size() / rows;
  const double window = s.outcome == Outcome::kLimitCycle ? s.cycle.period_s : 0.25 * s.end_time_s;
  const double from = s.history.back().t_s - window;
  auto half_range = [&](auto value) {
    double lo = INFINITY, hi = -INFINITY;
    for (std::size_t r = 0; r < rows; ++r) {
      if (s.history[r].t_s < from) continue;
      lo = std::min(lo, value(r));
      hi = std::max(hi, value(r));
    }
    return hi >= lo ? 0.5 * (hi - lo) : 0.0;
  };
  for (int k = 0; k < run.modes; ++k) a.modal[k] = half_range([&](std::size_t r) { return s.history_states[r * size + k]; });
  for (int i = 0; i < run.stations; ++i) {
    a.station_alpha_deg[i] = half_range([&](std::size_t r) { return run.station_alpha_deg[r * run.stations + i]; });
  }
  return a;
}

nlohmann::ordered_json strip_simulation_json(const StripRun& run) {
  nlohmann::ordered_json j = simulation_json(run.summary, run.stability ? &*run.stability : nullptr);
  const StripAmplitudes a = strip_amplitudes(run);
  j["strip_modes"] = run.modes;
  j["strip_stations"] = run.stations;
  j["stations_xi"] = std::vector<double>(run.xi.data(), run.xi.data() + run.xi.size());
  j["monitor_station_xi"] = run.xi[run.monitor_station];
  j["modal_amplitudes"] = a.modal;
  j["station_alpha_amplitudes_deg"] = a.station_alpha_deg;
  j["static_equilibrium"] = {{"found", run.equilibrium.found},
                             {"q", std::vector<double>(run.equilibrium.q.data(),
                                                       run.equilibrium.q.data() + run.equilibrium.q.size())},
                             {"message", run.equilibrium.message}};
  return j;
}

int run_strip_simulate(const Case& c, double speed_m_s, const SimulationOptions& options, const std::string& out,
                       const std::string& plot, const StationsRequest& stations, bool json) {
  check_speeds(c, fmt::format("the speed {} m/s (--speed or flow.speed_m_s)", speed_m_s), {speed_m_s});
  ProgressLine progress;
  SimulationOptions run_options = options;
  run_options.progress = progress.callback();
  StripRunOptions strip_options;
  strip_options.snapshot_times_s = stations.times_s;
  strip_options.snapshot_settled_cycle = stations.settled_cycle;
  const StripRun run = simulate_strip_case(c, speed_m_s, run_options, strip_options);
  progress.clear();
  const SimulationSummary& summary = run.summary;
  refuse_failed_run(summary);
  // Checked before anything is written: a refused request leaves no file.
  if (stations.settled_cycle && summary.outcome != Outcome::kLimitCycle) {
    throw SolverFailure(fmt::format("--stations-at cycle: the run ended {} ({}), not in a settled limit cycle; use "
                                    "--stations-at end or times in s",
                                    to_string(summary.outcome), summary.termination));
  }
  if (!plot.empty()) {
    plot_time_history(plot, summary.history,
                      fmt::format("{} at {:.6g} m/s: {}", c.model.name.empty() ? c.source_path : c.model.name,
                                  speed_m_s, to_string(summary.outcome)));
  }
  if (!out.empty()) write_file_atomically(out, [&](std::ostream& os) { write_strip_history_csv(os, run); });
  if (!stations.path.empty()) {
    write_file_atomically(stations.path, [&](std::ostream& os) { write_strip_stations_csv(os, run, stations.at_end()); });
    const std::size_t past_end = stations.times_s.size() - std::min(stations.times_s.size(), run.snapshots.size());
    if (past_end > 0) {
      std::cerr << fmt::format("note: --stations-at: {} of the times lie past the end of the run (t = {:.6g} s) and "
                               "are left out of {}\n",
                               past_end, summary.end_time_s, stations.path);
    }
  }
  if (json) {
    print_json(strip_simulation_json(run));
    return kExitOk;
  }
  const StripAmplitudes a = strip_amplitudes(run);
  std::string s = summary.FullReport();
  s += fmt::format("Strip theory      {} modes, {} stations; monitor station xi = {:.6g}, tip station xi = {:.6g}\n",
                   run.modes, run.stations, run.xi[run.monitor_station], run.xi[run.tip_station]);
  s += fmt::format("Modal amplitudes  {:.6g}\n", fmt::join(a.modal, ", "));
  s += fmt::format("Alpha amplitudes  {:.6g} deg (root to tip)\n", fmt::join(a.station_alpha_deg, ", "));
  if (run.stability) s += stability_line(*run.stability) + '\n';
  command_output() << s;
  return kExitOk;
}

}  // namespace stallflutter
