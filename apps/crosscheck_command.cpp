#include "crosscheck_command.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <cstddef>
#include <iostream>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "case_file.hpp"
#include "command_context.hpp"
#include "command_support.hpp"
#include "studies/crosscheck.hpp"
#include "studies/strip_harmonic.hpp"
#include "harmonic/report_harmonic_balance.hpp"
#include "simulation/time_simulation.hpp"
#include "json_output.hpp"
#include "numerics/angles.hpp"

namespace stallflutter {
namespace {

struct CrosscheckArguments {
  CaseInput input;
  PositiveOption speed{"--speed", "m/s"};
  int harmonics = 8;
  bool json = false;
  bool allow_unstable_aero = false;
  FileOption out;
};

/// How a row's methods are compared with the time domain.
enum class Difference {
  kRelative,  ///< (method - td) / td, shown in per cent: frequencies and amplitudes
  kAbsolute,  ///< method - td in the row's unit: means
  kPhase,     ///< method - td in degrees, wrapped to (-180, 180]: phases
};

/// The three methods, in the order of the table's columns.
enum Method : std::size_t { kTimeDomain = 0, kHbN = 1, kHb1 = 2, kMethods = 3 };

/// One row of the side-by-side table (and of the CSV).
struct Row {
  std::string label;     ///< the text table's, with its unit
  std::string quantity;  ///< the CSV's
  std::string unit;      ///< the CSV's: "Hz", "deg", or "1" (dimensionless)
  Difference difference = Difference::kRelative;
  std::array<std::optional<double>, kMethods> values;  ///< empty: the method has no value
};


/// method - time domain as the row compares them; empty if either value is missing.
std::optional<double> difference(const Row& row, Method method) {
  const std::optional<double>& td = row.values[kTimeDomain];
  const std::optional<double>& m = row.values[method];
  if (!td || !m) return std::nullopt;
  switch (row.difference) {
    case Difference::kRelative:
      return (*m - *td) / *td;
    case Difference::kAbsolute:
      return *m - *td;
    case Difference::kPhase:
      return wrap_deg(*m - *td);
  }
  return std::nullopt;
}

/// The rows: frequency, reduced frequency, then mean and first two harmonics of q1, q2 and
/// alpha. HB-1 has one harmonic: its second-harmonic cells are empty, as are all the cells of
/// a method that is unavailable.
std::vector<Row> crosscheck_rows(const CrosscheckResult& r) {
  const std::array<const CycleDescription*, kMethods> methods = {&r.time_domain, &r.hb,
                                                                 &r.hb_report};
  const std::array<bool, kMethods> second_harmonic = {true, true, false};
  std::vector<Row> rows;
  auto add = [&](std::string label, std::string quantity, std::string unit, Difference kind,
                 bool needs_second, auto value_of) {
    Row row{std::move(label), std::move(quantity), std::move(unit), kind, {}};
    for (std::size_t m = 0; m < kMethods; ++m) {
      if (methods[m]->available && (!needs_second || second_harmonic[m])) {
        row.values[m] = value_of(*methods[m]);
      }
    }
    rows.push_back(std::move(row));
  };
  add("frequency (Hz)", "frequency", "Hz", Difference::kRelative, false,
      [](const CycleDescription& d) { return d.frequency_hz; });
  add("reduced frequency", "reduced_frequency", "1", Difference::kRelative, false,
      [](const CycleDescription& d) { return d.reduced_frequency; });

  struct Signal {
    const char* name;
    const char* unit;  // the CSV's
    const char* suffix;  // the text label's unit of the signal's values
    HarmonicSummary CycleDescription::*member;
  };
  const std::array<Signal, 3> signals = {Signal{"q1", "1", "", &CycleDescription::q1},
                                         Signal{"q2", "1", "", &CycleDescription::q2},
                                         Signal{"alpha", "deg", " (deg)", &CycleDescription::alpha_deg}};
  for (const Signal& s : signals) {
    const std::string name = s.name;
    const HarmonicSummary CycleDescription::*member = s.member;
    add(name + " mean" + s.suffix, name + "_mean", s.unit, Difference::kAbsolute, false,
        [member](const CycleDescription& d) { return (d.*member).mean; });
    add(name + " amplitude 1" + s.suffix, name + "_amplitude1", s.unit, Difference::kRelative,
        false, [member](const CycleDescription& d) { return (d.*member).amplitude1; });
    add(name + " phase 1 (deg)", name + "_phase1", "deg", Difference::kPhase, false,
        [member](const CycleDescription& d) { return (d.*member).phase1_deg; });
    add(name + " amplitude 2" + s.suffix, name + "_amplitude2", s.unit, Difference::kRelative,
        true, [member](const CycleDescription& d) { return (d.*member).amplitude2; });
    add(name + " phase 2 (deg)", name + "_phase2", "deg", Difference::kPhase, true,
        [member](const CycleDescription& d) { return (d.*member).phase2_deg; });
  }
  return rows;
}

std::string value_cell(const std::optional<double>& v) {
  return v ? fmt::format("{:.6g}", *v) : std::string("-");
}

std::string difference_cell(const Row& row, Method method) {
  const std::optional<double> d = difference(row, method);
  if (!d) return "-";
  if (row.difference == Difference::kRelative) return fmt::format("{:+.3g} %", 100.0 * *d);
  return fmt::format("{:+.3g}", *d);
}

/// The side-by-side table of `rows`, then an empty line.
std::string table_text(const std::vector<Row>& rows, int harmonics) {
  const std::string hbn_header = fmt::format("HB-N (N={})", harmonics);
  std::string s = fmt::format("{:<24} {:>14} {:>14} {:>14} {:>12} {:>12}\n", "quantity", "time domain",
                              hbn_header, "HB-1 (report)", "HB-N - TD", "HB-1 - TD");
  for (const Row& row : rows) {
    s += fmt::format("{:<24} {:>14} {:>14} {:>14} {:>12} {:>12}\n", row.label,
                     value_cell(row.values[kTimeDomain]), value_cell(row.values[kHbN]),
                     value_cell(row.values[kHb1]), difference_cell(row, kHbN),
                     difference_cell(row, kHb1));
  }
  s += '\n';
  return s;
}

/// Why each method that has no description of the cycle has none.
CrosscheckMessages crosscheck_messages(const CrosscheckResult& r, bool break_point_polar) {
  CrosscheckMessages m;
  if (!r.hb.available) {
    m.hb = fmt::format("{}: {}", to_string(r.hbn.termination), r.hbn.message);
  }
  if (!r.hb_report.available) {
    m.hb_report = break_point_polar
                      ? fmt::format("{}: {}", to_string(r.hb1.termination), r.hb1.message)
                      : std::string("not applicable: the report's HB-1 needs the break-point polar "
                                    "(aero.polar.kind = \"break_point\") and no polynomial spring");
  }
  return m;
}

std::string crosscheck_report(const CrosscheckResult& r, const CrosscheckMessages& messages,
                              int harmonics) {
  const std::vector<Row> rows = crosscheck_rows(r);
  std::string s = fmt::format(
      "Cross-check at {:.6g} m/s: the settled time-domain cycle (TD) against HB-N and the "
      "report's HB-1\n",
      r.td.speed_m_s);
  s += "Phases: x_n = amplitude_n sin(n psi + phase_n), psi the phase of q2's first harmonic.\n"
       "Differences (method - TD): relative, in %, for frequencies and amplitudes; absolute, in "
       "the row's unit, for means and phases.\n\n";
  s += table_text(rows, harmonics);
  if (r.hb.available) {
    s += fmt::format("HB-{}: {} in {} iterations, residual {:.3g}\n", r.hbn.solution.harmonics,
                     to_string(r.hbn.termination), r.hbn.iterations, r.hbn.residual_norm);
  } else {
    s += fmt::format("HB-N: {}\n", messages.hb);
  }
  if (r.hb_report.available) {
    s += fmt::format("HB-1: {} in {} iterations, residual {:.3g}\n", to_string(r.hb1.termination),
                     r.hb1.iterations, r.hb1.residual_norm);
  } else {
    s += fmt::format("HB-1: {}\n", messages.hb_report);
  }
  const SettledSamples& samples = r.td.cycle.samples;
  const std::size_t per_period =
      samples.periods > 0 ? samples.q2.size() / static_cast<std::size_t>(samples.periods) : 0;
  s += fmt::format("Transformed: {} settled periods of {} samples each\n", samples.periods,
                   per_period);
  s += fmt::format("TD leakage: {:.3g} (q2 energy outside its first two harmonics / all of it)\n",
                   r.td_leakage);
  s += fmt::format("Time domain: {} cycles, {} steps, {:.3g} s wall time\n", r.td.cycles,
                   r.td.steps, r.td.wall_time_s);
  if (r.stability) s += stability_line(*r.stability) + '\n';
  return s;
}

constexpr const char* kCrosscheckCsvHeader = "quantity,unit,time_domain,hb,hb_report";

void write_rows_csv(std::ostream& os, const std::vector<Row>& rows) {
  os << kCrosscheckCsvHeader << '\n';
  auto cell = [](const std::optional<double>& v) { return v ? csv_number(*v) : std::string(); };
  for (const Row& row : rows) {
    write_csv_row(os, {row.quantity, row.unit, cell(row.values[kTimeDomain]), cell(row.values[kHbN]),
                       cell(row.values[kHb1])});
  }
}

// ---- Strip theory (aero.spanwise = "strip"): the settled cycle against HB-N, every mode. ----

constexpr const char* kNoReportHbOnStrips =
    "not applicable: the report's HB-1 is a two-mode, one-station method (strip theory runs HB-N)";

/// The strip rows: frequency, reduced frequency, every mode's mean and first-harmonic amplitude,
/// the monitor station's alpha amplitude. HB-1's cells are all empty.
std::vector<Row> strip_crosscheck_rows(const StripCrosscheckResult& r) {
  std::vector<Row> rows;
  auto add = [&](std::string label, std::string quantity, std::string unit, Difference kind, double td,
                 double hb) {
    Row row{std::move(label), std::move(quantity), std::move(unit), kind, {}};
    row.values[kTimeDomain] = td;
    if (r.hb_available) row.values[kHbN] = hb;
    rows.push_back(std::move(row));
  };
  const StripRun& run = r.hbn.run;
  const double hb_omega = r.hb_available ? r.hbn.final().solution.omega : 0.0;
  add("frequency (Hz)", "frequency", "Hz", Difference::kRelative, r.td_frequency_hz, r.hb_frequency_hz);
  add("reduced frequency", "reduced_frequency", "1", Difference::kRelative, run.summary.cycle.reduced_frequency,
      hb_omega);
  for (std::size_t k = 0; k < r.td_modal_amplitudes.size(); ++k) {
    const std::string name = fmt::format("q{}", k + 1);
    add(name + " mean", name + "_mean", "1", Difference::kAbsolute, r.td_modal_means[k],
        r.hb_available ? r.hb_modal_means[k] : 0.0);
    add(name + " amplitude 1", name + "_amplitude1", "1", Difference::kRelative, r.td_modal_amplitudes[k],
        r.hb_available ? r.hb_modal_amplitudes[k] : 0.0);
  }
  add("alpha monitor ampl. 1", "alpha_monitor_amplitude1", "deg", Difference::kRelative,
      r.td_monitor_alpha_amplitude_deg, r.hb_monitor_alpha_amplitude_deg);
  return rows;
}

std::string strip_crosscheck_report(const StripCrosscheckResult& r, int harmonics) {
  const StripRun& run = r.hbn.run;
  std::string s = fmt::format(
      "Cross-check at {:.6g} m/s: the settled time-domain cycle (TD) against HB-N and the "
      "report's HB-1\n",
      run.summary.speed_m_s);
  s += fmt::format("Strip theory: {} modes, {} stations; alpha monitor: station {} (xi = {:.6g}), deg\n", run.modes,
                   run.stations, r.monitor_station + 1, run.xi[r.monitor_station]);
  s += "Differences (method - TD): relative, in %, for frequencies and amplitudes; absolute, in "
       "the row's unit, for means.\n\n";
  s += table_text(strip_crosscheck_rows(r), harmonics);
  if (r.hb_available) {
    const StripHbnResult& hb = r.hbn.final();
    s += fmt::format("HB-{}: {} in {} iterations, residual {:.3g}\n", hb.solution.harmonics, to_string(hb.termination),
                     hb.iterations, hb.residual_norm);
  } else {
    s += fmt::format("HB-N: {}\n", r.message);
  }
  s += fmt::format("HB-1: {}\n", kNoReportHbOnStrips);
  s += fmt::format("Transformed: {} settled period of {} samples\n", r.hbn.samples.periods, r.hbn.samples.q.rows());
  s += fmt::format("Time domain: {} cycles, {} steps, {:.3g} s wall time\n", run.summary.cycles, run.summary.steps,
                   run.summary.wall_time_s);
  if (run.stability) s += stability_line(*run.stability) + '\n';
  return s;
}

/// As crosscheck_json, with per-mode arrays: td and hb {frequency_hz, reduced_frequency,
/// modal_means, modal_amplitudes, monitor_alpha_amplitude_deg, ...}; relative_difference.hb
/// {frequency, q2_amplitude, modal_amplitudes, worst_modal_amplitude, monitor_alpha_amplitude}.
nlohmann::ordered_json strip_crosscheck_json(const StripCrosscheckResult& r) {
  using nlohmann::ordered_json;
  const StripRun& run = r.hbn.run;
  ordered_json td;
  td["available"] = true;
  td["frequency_hz"] = r.td_frequency_hz;
  td["reduced_frequency"] = run.summary.cycle.reduced_frequency;
  td["modal_means"] = r.td_modal_means;
  td["modal_amplitudes"] = r.td_modal_amplitudes;
  td["monitor_alpha_amplitude_deg"] = r.td_monitor_alpha_amplitude_deg;
  td["speed_m_s"] = run.summary.speed_m_s;
  td["cycles"] = run.summary.cycles;
  td["steps"] = run.summary.steps;
  td["periods"] = r.hbn.samples.periods;
  td["samples_per_period"] = r.hbn.samples.q.rows();
  td["wall_time_s"] = run.summary.wall_time_s;
  td["stability"] = run.stability ? stability_json(*run.stability) : ordered_json();
  ordered_json hb = nullptr;
  ordered_json difference = nullptr;
  if (r.hb_available) {
    const StripHbnResult& x = r.hbn.final();
    hb["available"] = true;
    hb["frequency_hz"] = r.hb_frequency_hz;
    hb["reduced_frequency"] = x.solution.omega;
    hb["modal_means"] = r.hb_modal_means;
    hb["modal_amplitudes"] = r.hb_modal_amplitudes;
    hb["monitor_alpha_amplitude_deg"] = r.hb_monitor_alpha_amplitude_deg;
    hb["harmonics"] = x.solution.harmonics;
    hb["iterations"] = x.iterations;
    hb["termination"] = to_string(x.termination);
    hb["residual_norm"] = finite_or_null(x.residual_norm);
    difference["frequency"] = r.frequency_difference;
    difference["q2_amplitude"] = r.modal_amplitude_differences.size() > 1 ? r.modal_amplitude_differences[1] : 0.0;
    difference["modal_amplitudes"] = r.modal_amplitude_differences;
    difference["worst_modal_amplitude"] = r.worst_modal_amplitude_difference;
    difference["monitor_alpha_amplitude"] = r.monitor_alpha_amplitude_difference;
  }
  ordered_json j;
  j["strip_modes"] = run.modes;
  j["strip_stations"] = run.stations;
  j["monitor_station_xi"] = run.xi[r.monitor_station];
  j["td"] = std::move(td);
  j["hb"] = std::move(hb);
  j["hb_message"] = r.hb_available ? ordered_json() : ordered_json(r.message);
  j["hb_report"] = nullptr;
  j["hb_report_message"] = kNoReportHbOnStrips;
  j["relative_difference"] = {{"hb", std::move(difference)}, {"hb_report", nullptr}};
  return j;
}

int report_strip_crosscheck(const CrosscheckArguments& a, const Case& c, const StripCrosscheckResult& result) {
  const StripRun& run = result.hbn.run;
  if (!run.started() && result.termination != CrosscheckTermination::kInvalidOptions) {
    // As `simulate` (simulate_strip_case): a disturbance the strip run does not take is bad input.
    if (run.status == StripRunStatus::kInadmissibleAero) throw SolverFailure("simulation failed: " + run.message);
    throw UsageError(fmt::format("{}: {}", c.source_path, run.message));
  }
  if (result.termination == CrosscheckTermination::kInvalidOptions) throw UsageError(result.message);
  if (!result.usable()) throw SolverFailure(result.message);
  a.out.write([&](std::ostream& os) { write_rows_csv(os, strip_crosscheck_rows(result)); });
  if (a.json) {
    print_json(strip_crosscheck_json(result));
  } else {
    command_output() << strip_crosscheck_report(result, a.harmonics);
  }
  return kExitOk;
}

int run_crosscheck_command(const CrosscheckArguments& a) {
  check_harmonics(a.harmonics);
  const Case c = a.input.load();
  const double speed = run_speed(c, a.speed);
  check_speeds(c, a.speed.given() ? fmt::format("{} {}", a.speed.flag, speed) : "flow.speed_m_s in " + c.source_path,
               {speed});
  check_outputs({{"CASE", a.input.path}}, {a.out.named()});

  CrosscheckOptions options;
  options.harmonics = a.harmonics;
  options.simulation = simulation_options_at(c, speed);
  options.simulation.allow_unstable_aero = a.allow_unstable_aero;
  ProgressLine progress;
  options.simulation.progress = progress.callback();
  if (c.strip) {
    const StripCrosscheckResult result = run_strip_crosscheck(c.model, *c.strip, speed, c.disturbance, options);
    progress.clear();
    return report_strip_crosscheck(a, c, result);
  }
  const CrosscheckResult result = run_crosscheck(c.model, speed, c.disturbance, options);
  progress.clear();

  // No limit cycle: nothing to compare. A method that did not converge is not a failure: the
  // time domain and whatever did converge are still a result.
  if (result.termination == CrosscheckTermination::kInvalidOptions) throw UsageError(result.message);
  if (!result.usable()) throw SolverFailure(result.message);
  const CrosscheckMessages messages =
      crosscheck_messages(result, c.model.aero.polar.kind == PolarDefinition::Kind::kBreakPoint &&
                                      !c.model.nonlinear_structure());
  a.out.write([&](std::ostream& os) { write_rows_csv(os, crosscheck_rows(result)); });
  if (a.json) {
    print_json(crosscheck_json(result, messages));
  } else {
    command_output() << crosscheck_report(result, messages, a.harmonics);
  }
  return kExitOk;
}

}  // namespace

Command add_crosscheck(CLI::App& app) {
  auto args = std::make_shared<CrosscheckArguments>();
  CLI::App* cmd = app.add_subcommand(
      "crosscheck",
      "The settled time-domain limit cycle at one speed, transformed, side by side with HB-N "
      "(the same model, N harmonics) and the report's HB-1, both started from it");
  args->input.add_to(*cmd);
  args->speed.add_to(*cmd, "Airspeed; default flow.speed_m_s of the case");
  cmd->add_option("--harmonics", args->harmonics,
                  fmt::format("N of HB-N (integer, {} to {})", kMinHarmonics, kMaxHarmonics))
      ->capture_default_str();
  cmd->add_flag("--json", args->json, "Print the result as one JSON object");
  args->out.add_to(*cmd, "Write the table (one row per quantity, one column per method) to this CSV file");
  cmd->add_flag("--allow-unstable-aero", args->allow_unstable_aero,
                "Run an ONERA stall set whose stall oscillator is not damped by itself");
  return {cmd, [args] { return run_crosscheck_command(*args); }};
}

}  // namespace stallflutter
