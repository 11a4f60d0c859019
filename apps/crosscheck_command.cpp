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
#include "studies/crosscheck.hpp"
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
  const std::string hbn_header = fmt::format("HB-N (N={})", harmonics);
  s += fmt::format("{:<24} {:>14} {:>14} {:>14} {:>12} {:>12}\n", "quantity", "time domain",
                   hbn_header, "HB-1 (report)", "HB-N - TD", "HB-1 - TD");
  for (const Row& row : rows) {
    s += fmt::format("{:<24} {:>14} {:>14} {:>14} {:>12} {:>12}\n", row.label,
                     value_cell(row.values[kTimeDomain]), value_cell(row.values[kHbN]),
                     value_cell(row.values[kHb1]), difference_cell(row, kHbN),
                     difference_cell(row, kHb1));
  }
  s += '\n';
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
  return s;
}

constexpr const char* kCrosscheckCsvHeader = "quantity,unit,time_domain,hb,hb_report";

void write_crosscheck_csv(std::ostream& os, const CrosscheckResult& r) {
  os << kCrosscheckCsvHeader << '\n';
  auto cell = [](const std::optional<double>& v) { return v ? csv_number(*v) : std::string(); };
  for (const Row& row : crosscheck_rows(r)) {
    write_csv_row(os, {row.quantity, row.unit, cell(row.values[kTimeDomain]), cell(row.values[kHbN]),
                       cell(row.values[kHb1])});
  }
}

int run_crosscheck_command(const CrosscheckArguments& a) {
  check_harmonics(a.harmonics);
  const Case c = a.input.load();
  refuse_strip_theory(c, "crosscheck");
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
  const CrosscheckResult result = run_crosscheck(c.model, speed, c.disturbance, options);
  progress.clear();

  // No limit cycle: nothing to compare. A method that did not converge is not a failure: the
  // time domain and whatever did converge are still a result.
  if (result.termination == CrosscheckTermination::kInvalidOptions) throw UsageError(result.message);
  if (!result.usable()) throw SolverFailure(result.message);
  const CrosscheckMessages messages =
      crosscheck_messages(result, c.model.aero.polar.kind == PolarDefinition::Kind::kBreakPoint &&
                                      !c.model.nonlinear_structure());
  a.out.write([&](std::ostream& os) { write_crosscheck_csv(os, result); });
  if (a.json) {
    print_json(crosscheck_json(result, messages));
  } else {
    std::cout << crosscheck_report(result, messages, a.harmonics);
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
