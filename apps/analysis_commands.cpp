#include "analysis_commands.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <iostream>
#include <memory>
#include <numbers>
#include <optional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "case_file.hpp"
#include "command_context.hpp"
#include "harmonic/report_harmonic_balance.hpp"
#include "simulation/time_simulation.hpp"
#include "json_output.hpp"
#include "model/aeroelastic_system.hpp"
#include "model/linear_stability.hpp"
#include "model/pk_method.hpp"
#include "model/static_equilibrium.hpp"
#include "model/strip_aeroelastic_system.hpp"
#include "numerics/angles.hpp"
#include "strip_hb.hpp"

namespace stallflutter {
namespace {


// ------------------------------------------------------------------------------------------
// hb

struct HbArguments {
  CaseInput input;
  PositiveOption amplitude{"--amplitude", "q2s, the torsion coordinate's sine amplitude"};
  RangeOption amplitudes{"--amplitudes"};
  PositiveOption speed{"--speed", "m/s"};
  bool json = false;
  bool listing_constants = false;
  bool allow_unstable_aero = false;
  int max_iterations = 50;
  std::string method = "hb1";  // hb1: the report's HB-1; hbn: HB-N on a strip case
  int harmonics = 8;
  FileOption out;
};

void require_one_mode(const HbArguments& a) {
  const int modes = int{a.amplitude.given()} + int{a.amplitudes.given()} + int{a.speed.given()};
  if (modes != 1) {
    throw UsageError(fmt::format(
        "give exactly one of --amplitude Q2S, --amplitudes A:B:N and --speed U ({} given)", modes));
  }
}

/// A cold start from the eigenvalue flutter point, where the Hopf point cannot be used.
Hb1State linear_guess(const ReportHarmonicBalance& hb, double amplitude) {
  const Hb1Result guess = hb.linear_flutter_guess(amplitude);
  if (!guess.converged()) throw SolverFailure("no starting point: " + guess.message);
  return guess.state;
}

/// The speed-prescribed solve starts from the time domain's settled cycle at that speed:
/// Newton needs a point near the stalled cycle, which the linear flutter point is not.
Hb1State limit_cycle_guess(const Case& c, const ReportHarmonicBalance& hb, double speed_m_s,
                           bool allow_unstable_aero) {
  SimulationOptions options = simulation_options_at(c, speed_m_s);
  options.record_history = false;
  options.allow_unstable_aero = allow_unstable_aero;
  ProgressLine progress;
  options.progress = progress.callback();
  const SimulationSummary summary = simulate(c.model, speed_m_s, c.disturbance, options);
  progress.clear();
  if (summary.outcome != Outcome::kLimitCycle) {
    throw SolverFailure(fmt::format(
        "no starting point for the harmonic balance at {:g} m/s: the time domain {}: {}; the "
        "report's HB needs a limit cycle to start from",
        speed_m_s, to_string(summary.outcome), summary.termination));
  }
  return hb.state_from_limit_cycle(summary.cycle, speed_m_s);
}

constexpr const char* kHbCsvHeader =
    "q2s,speed_m_s,frequency_hz,reduced_frequency,torsional_reduced_frequency,q10,q20,q1s,q1c,"
    "alpha_mean_deg,alpha_amplitude_deg,iterations,residual_norm,beyond_divergence,mean_alpha_past_limit";

/// The header and one row per converged result (a failed solve has no solution to write).
void write_hb_csv(std::ostream& os, const std::vector<Hb1Result>& results) {
  os << kHbCsvHeader << '\n';
  for (const Hb1Result& r : results) {
    if (!r.converged()) continue;
    const Hb1State& x = r.state;
    write_csv_row(os, {csv_number(x.q2s), csv_number(r.speed_m_s), csv_number(r.frequency_hz),
                       csv_number(x.reduced_frequency), csv_number(x.torsional_reduced_frequency),
                       csv_number(x.q10), csv_number(x.q20), csv_number(x.q1s), csv_number(x.q1c),
                       csv_number(r.alpha_mean_deg), csv_number(r.alpha_amplitude_deg),
                       std::to_string(r.iterations), csv_number(r.residual_norm),
                       r.sanity.beyond_divergence ? "1" : "0", r.sanity.mean_alpha_past_limit ? "1" : "0"});
  }
}

/// A sweep as a table, one line per prescribed amplitude; a failed point shows only why.
std::string sweep_table(const std::vector<double>& amplitudes, const std::vector<Hb1Result>& results) {
  std::string s = fmt::format("{:>10} {:>12} {:>12} {:>10} {:>10} {:>14} {:>14}  {}\n", "q2s",
                              "speed_m_s", "frequency_hz", "k", "ka", "alpha_mean_deg",
                              "alpha_ampl_deg", "termination");
  for (std::size_t i = 0; i < results.size(); ++i) {
    const Hb1Result& r = results[i];
    if (r.converged()) {
      s += fmt::format("{:>10.6g} {:>12.6g} {:>12.6g} {:>10.6g} {:>10.6g} {:>14.6g} {:>14.6g}  {}\n",
                       amplitudes[i], r.speed_m_s, r.frequency_hz, r.state.reduced_frequency,
                       r.state.torsional_reduced_frequency, r.alpha_mean_deg,
                       r.alpha_amplitude_deg, to_string(r.termination));
    } else {
      s += fmt::format("{:>10.6g} {:>12} {:>12} {:>10} {:>10} {:>14} {:>14}  {}\n", amplitudes[i],
                       "-", "-", "-", "-", "-", "-", to_string(r.termination));
    }
  }
  return s;
}

/// Which sweep points failed and why; empty if none did.
std::string sweep_failures(const std::vector<double>& amplitudes, const std::vector<Hb1Result>& results) {
  std::string failures;
  int failed = 0;
  for (std::size_t i = 0; i < results.size(); ++i) {
    if (results[i].converged()) continue;
    ++failed;
    failures += fmt::format("; q2s = {:.6g}: {}: {}", amplitudes[i],
                            to_string(results[i].termination), results[i].message);
  }
  if (failed == 0) return {};
  return fmt::format("harmonic balance failed at {} of {} amplitudes{}", failed, results.size(),
                     failures);
}

/// A converged solution outside the model's validity (HbSanity) is a warning on stderr.
void warn_if_outside(const Hb1Result& r, const std::string& which) {
  if (r.converged() && r.sanity.any()) {
    std::cerr << "warning: " << which << r.sanity.warning(r.speed_m_s, r.alpha_mean_deg) << '\n';
  }
}

/// A single solve: its result, or SolverFailure (and no file) if it did not converge.
int finish_single(const HbArguments& a, const Hb1Result& result) {
  if (!result.converged()) {
    throw SolverFailure(fmt::format("harmonic balance failed: {}: {}",
                                    to_string(result.termination), result.message));
  }
  warn_if_outside(result, "");
  a.out.write([&](std::ostream& os) { write_hb_csv(os, {result}); });
  if (a.json) {
    print_json(harmonic_balance_json(result));
  } else {
    command_output() << result.FullReport();
  }
  return kExitOk;
}

/// A sweep: the converged points are results even if others failed, so they are written and
/// printed; then any failure is reported (exit 3). A sweep without a single converged point
/// writes no file.
int finish_sweep(const HbArguments& a, const Range& range, const std::vector<Hb1Result>& results) {
  const std::vector<double> amplitudes = range.values();
  for (std::size_t i = 0; i < results.size(); ++i) {
    warn_if_outside(results[i], fmt::format("q2s = {:.6g}: ", amplitudes[i]));
  }
  if (std::any_of(results.begin(), results.end(), [](const Hb1Result& r) { return r.converged(); })) {
    a.out.write([&](std::ostream& os) { write_hb_csv(os, results); });
  }
  if (a.json) {
    nlohmann::ordered_json array = nlohmann::ordered_json::array();
    for (const Hb1Result& r : results) array.push_back(harmonic_balance_json(r));
    print_json(array);
  } else {
    command_output() << sweep_table(amplitudes, results);
  }
  if (const std::string failures = sweep_failures(amplitudes, results); !failures.empty()) {
    throw SolverFailure(failures);
  }
  return kExitOk;
}

int run_hb(const HbArguments& a) {
  require_one_mode(a);
  if (a.max_iterations < 1) {
    throw UsageError(fmt::format("--max-iterations {}: must be an integer >= 1", a.max_iterations));
  }
  const std::optional<double> amplitude = a.amplitude.get();
  const std::optional<Range> amplitudes = a.amplitudes.get();
  const std::optional<double> speed = a.speed.get();
  const Case c = a.input.load();
  if (a.method != "hb1" && a.method != "hbn") {
    throw UsageError(fmt::format("--method {}: must be hb1 (the report's HB-1, the default) or hbn (HB-N with AFT at "
                                 "every station of a strip-theory case)",
                                 a.method));
  }
  if (c.model.strip_theory()) {
    if (a.method != "hbn") {
      throw UsageError(fmt::format("{}: the report's HB-1 is a two-mode, one-station method and does not apply to "
                                   "strip theory (aero.spanwise = \"strip\", {} modes): use hb --method hbn --speed U "
                                   "(HB-N with AFT at every station)",
                                   c.source_path, c.strip->mode_count()));
    }
    if (!speed) {
      throw UsageError("hb --method hbn solves the cycle at a speed: give --speed U (--amplitude and --amplitudes "
                       "are the report's HB-1)");
    }
    if (a.listing_constants) {
      throw UsageError("--listing-constants: the FLUTTER listing's constants are the report's HB-1's; HB-N "
                       "(--method hbn) evaluates with exact pi");
    }
    check_harmonics(a.harmonics);
    check_outputs({{"CASE", a.input.path}}, {a.out.named()});
    check_speeds(c, fmt::format("{} {}", a.speed.flag, *speed), {*speed});
    return run_strip_hb(c, {.speed_m_s = *speed, .harmonics = a.harmonics, .max_iterations = a.max_iterations,
                            .allow_unstable_aero = a.allow_unstable_aero, .json = a.json},
                        a.out);
  }
  if (a.method == "hbn") {
    throw UsageError(fmt::format("{}: hb --method hbn runs strip-theory cases (aero.spanwise = \"strip\"); for the "
                                 "two-mode model HB-N runs in crosscheck and sweep --method hb",
                                 c.source_path));
  }
  require_break_point_polar(c, "the report's HB needs the break-point polar (aero.polar.kind = \"break_point\"), "
                                 "its describing functions are in closed form for it");
  if (c.model.nonlinear_structure()) {
    throw UsageError(fmt::format("{}: the structure has a polynomial spring or pitch freeplay, which the report's "
                                 "HB-1 does not model: use sweep --method hb or crosscheck (HB-N)", c.source_path));
  }
  check_outputs({{"CASE", a.input.path}}, {a.out.named()});

  const ReportHarmonicBalance hb(c.model, c.simulation.alpha_limit_rad);
  HarmonicBalanceOptions options;
  options.listing_constants = a.listing_constants;
  options.max_iterations = a.max_iterations;
  if (amplitude) return finish_single(a, hb.solve_amplitude_from_hopf_point(*amplitude, options));
  if (speed) {
    check_speeds(c, fmt::format("{} {}", a.speed.flag, *speed), {*speed});
    const Hb1State guess = limit_cycle_guess(c, hb, *speed, a.allow_unstable_aero);
    return finish_single(a, hb.solve_speed(*speed, guess, options));
  }
  // The sweep starts on the branch at its first amplitude, reached from the Hopf point.
  const Hb1Result first = hb.solve_amplitude_from_hopf_point(amplitudes->from, options);
  const Hb1State guess = first.converged() ? first.state : linear_guess(hb, amplitudes->from);
  return finish_sweep(
      a, *amplitudes,
      hb.sweep_amplitudes(amplitudes->from, amplitudes->to, amplitudes->count, guess, options));
}

}  // namespace

Command add_hb(CLI::App& app) {
  auto args = std::make_shared<HbArguments>();
  CLI::App* cmd = app.add_subcommand(
      "hb",
      "The report's first-harmonic harmonic balance (HB-1, break-point polar): the stall-flutter "
      "cycle at a prescribed torsion amplitude q2s, over a range of amplitudes, or at a speed; "
      "--method hbn --speed U: HB-N of a strip-theory case");
  args->input.add_to(*cmd);
  args->amplitude.add_to(*cmd, "Solve at this prescribed amplitude, from the linear flutter point");
  args->amplitudes.add_to(*cmd,
                          "Sweep N amplitudes from A to B (0 < A <= B), each solve started from "
                          "the previous one");
  args->speed.add_to(*cmd,
                     "Solve at this airspeed, started from the time domain's limit cycle there");
  cmd->add_flag("--json", args->json,
                "Print the result as one JSON object (a sweep: an array of them)");
  args->out.add_to(*cmd, "Write the converged points to this CSV file");
  cmd->add_flag("--listing-constants", args->listing_constants,
                "Evaluate with the FLUTTER listing's constants (PI = 3.14159, pi/2 = 1.571) to "
                "reproduce its output digit for digit");
  cmd->add_option("--max-iterations", args->max_iterations, "Newton iterations per solve (>= 1)")
      ->capture_default_str();
  cmd->add_flag("--allow-unstable-aero", args->allow_unstable_aero,
                "With --speed: run the starting simulation even with an ONERA stall set whose "
                "stall oscillator is not damped by itself (the report's sets are not)");
  cmd->add_option("--method", args->method,
                  "hb1 (the report's HB-1) or hbn (HB-N with AFT at every station; strip-theory cases, with --speed)")
      ->capture_default_str();
  cmd->add_option("--harmonics", args->harmonics,
                  fmt::format("With --method hbn: N of HB-N (integer, {} to {})", kMinHarmonics, kMaxHarmonics))
      ->capture_default_str();
  return {cmd, [args] { return run_hb(*args); }};
}

// ------------------------------------------------------------------------------------------
// linear

namespace {

struct LinearArguments {
  CaseInput input;
  bool json = false;
  std::string speed_range;
  CLI::Option* speed_range_option = nullptr;
};

std::string flutter_text(const FlutterPoint& f, const LinearAnalysis& a) {
  if (!f.found) return "none (" + f.message + ")";
  return fmt::format("{:.6g} m/s, U/(b omega_a) = {:.6g}, {:.6g} Hz, k = {:.6g}", f.speed_m_s,
                     a.nondimensional_speed(f.speed_m_s), f.frequency_hz,
                     a.reduced_frequency(f.speed_m_s, f.frequency_hz));
}

std::string linear_report(const LinearAnalysis& a, const Interval& range) {
  std::string s;
  if (a.strip_modes > 0) {
    s += fmt::format("Strip theory      {} modes, {} Gauss-Legendre stations\n", a.strip_modes, a.strip_stations);
  }
  s += fmt::format("Speed range       {:.6g} to {:.6g} m/s\n", range.low, range.high);
  s += fmt::format("Flutter           {}\n", flutter_text(a.eigenvalue, a));
  s += fmt::format("p-k flutter       {}\n", flutter_text(a.pk, a));
  s += fmt::format("Divergence        {}\n",
                   speed_text(std::isfinite(a.divergence_speed_m_s), a.divergence_speed_m_s));
  s += fmt::format("Stall onset       {}{}\n",
                   speed_text(a.stall_onset.found(), a.stall_onset.speed_m_s),
                   a.stall_onset.found() ? "" : " (" + a.stall_onset.message + ")");
  return s;
}

int run_linear(const LinearArguments& a) {
  std::optional<Interval> range;
  if (a.speed_range_option->count() > 0) range = parse_interval("--speed-range", a.speed_range);
  const Case c = a.input.load();
  // The default range is the one the HB's linear starting point searches, so `linear` and a
  // vanishing-amplitude `hb` name the same flutter point.
  LinearAnalysisOptions options = default_linear_analysis_options(c.model, c.strip != nullptr);
  if (range) {
    options.speed_low_m_s = range->low;
    options.speed_high_m_s = range->high;
  } else {
    range = Interval{options.speed_low_m_s, options.speed_high_m_s};
  }
  check_speeds(c, fmt::format("--speed-range {}:{}", range->low, range->high), {range->low, range->high});

  const LinearAnalysis analysis = c.strip ? analyse_linear(c.model, *c.strip, options) : analyse_linear(c.model, options);
  if (a.json) {
    print_json(linear_stability_json(analysis));
  } else {
    command_output() << linear_report(analysis, *range);
  }
  return kExitOk;  // no flutter point in the range is an answer too
}

}  // namespace

Command add_linear(CLI::App& app) {
  auto args = std::make_shared<LinearArguments>();
  CLI::App* cmd = app.add_subcommand(
      "linear",
      "Linear (unstalled) stability: the flutter speed from the eigenvalues and from the p-k "
      "method, the static divergence speed and the speed at which the static angle reaches stall");
  args->input.add_to(*cmd);
  cmd->add_flag("--json", args->json, "Print the result as one JSON object");
  args->speed_range_option =
      cmd->add_option("--speed-range", args->speed_range,
                      "Search the flutter point between A and B m/s (0 < A < B); default "
                      "0.02 to 40 b omega_alpha")
          ->type_name("A:B");
  return {cmd, [args] { return run_linear(*args); }};
}

}  // namespace stallflutter
