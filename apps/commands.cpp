#include "commands.hpp"

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <charconv>
#include <climits>
#include <string_view>
#include <system_error>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "analysis_commands.hpp"
#include "case_file.hpp"
#include "command_context.hpp"
#include "command_support.hpp"
#include "crosscheck_command.hpp"
#include "identification_commands.hpp"
#include "stability/floquet.hpp"
#include "simulation/time_simulation.hpp"
#include "json_output.hpp"
#include "modes_command.hpp"
#include "study_command.hpp"
#include "output_files.hpp"
#include "plots.hpp"
#include "strip_simulate.hpp"
#include "sweep_command.hpp"

#ifndef STALLFLUTTER_VERSION
#define STALLFLUTTER_VERSION "0.1.0"  // project(VERSION) in CMakeLists.txt
#endif

namespace stallflutter {

namespace {

// ------------------------------------------------------------------------------------------
// simulate

struct SimulateArguments {
  CaseInput input;
  PositiveOption speed{"--speed", "m/s"};
  PositiveOption duration{"--duration", "s"};
  bool no_early_stop = false;
  bool json = false;
  bool allow_unstable_aero = false;
  std::string integrator = "cvode";
  std::string out;
  std::string plot;
  std::string stations_out;
  std::string stations_at = "end";
};

int run_simulate(const SimulateArguments& a) {
  const std::optional<double> duration = a.duration.get();
  const Case c = a.input.load();
  const double speed = run_speed(c, a.speed);
  check_outputs({{"CASE", a.input.path}}, {{"--out", a.out}, {"--plot", a.plot}, {"--stations-out", a.stations_out}});
  if (!a.stations_out.empty() && !c.strip) {
    throw UsageError(fmt::format("--stations-out '{}': {} has no span stations (strip theory: aero.spanwise = \"strip\")",
                                 a.stations_out, a.input.path));
  }
  if (!a.plot.empty()) check_plot_target("--plot", a.plot);

  // The plot draws the history too.
  SimulationOptions options = simulate_options(c, speed, duration, a.no_early_stop, a.allow_unstable_aero,
                                               a.integrator, !a.out.empty() || !a.plot.empty());
  const StationsRequest stations = parse_stations_at(a.stations_out, a.stations_at, options.duration_s);
  if (c.strip) return run_strip_simulate(c, speed, options, a.out, a.plot, stations, a.json);
  check_run_or_refuse(c, speed, a.speed.given(), duration.has_value(), options);
  ProgressLine progress;
  options.progress = progress.callback();
  const SimulationSummary summary = simulate(c.model, speed, c.disturbance, options);
  progress.clear();

  // Every outcome but "failed" is a result, diverged included; a failure leaves no file.
  refuse_failed_run(summary);
  // The plot first: if gnuplot fails, no CSV is left behind either.
  if (!a.plot.empty()) {
    plot_time_history(a.plot, summary.history,
                      fmt::format("{} at {:.6g} m/s: {}", c.model.name.empty() ? c.source_path : c.model.name,
                                  speed, to_string(summary.outcome)));
  }
  if (!a.out.empty()) {
    write_file_atomically(a.out, [&](std::ostream& os) { write_history_csv(os, summary.history); });
  }
  // Every limit cycle is reported with its stability (Floquet multipliers of the settled cycle).
  std::optional<FloquetResult> stability;
  if (summary.outcome == Outcome::kLimitCycle) stability = floquet_multipliers(c.model, speed, summary.cycle);
  if (a.json) {
    command_output() << simulation_json(summary, stability ? &*stability : nullptr).dump(2) << '\n';
  } else {
    command_output() << summary.FullReport();
    if (stability) command_output() << stability_line(*stability) << '\n';
  }
  return kExitOk;
}

Command add_simulate(CLI::App& app) {
  auto args = std::make_shared<SimulateArguments>();
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      "Time-domain simulation at one speed from the disturbed static equilibrium, until the "
      "motion decays, settles into a limit cycle, diverges or the time runs out");
  args->input.add_to(*cmd);
  args->speed.add_to(*cmd, "Airspeed; default flow.speed_m_s of the case");
  args->duration.add_to(*cmd, "Simulated time; default simulation.duration_s of the case");
  cmd->add_flag("--no-early-stop", args->no_early_stop,
                "Run for the whole duration even once the motion has decayed or settled");
  add_output_option(*cmd, "--out", args->out, "Write the time history to this CSV file ('-': standard output)",
                    "FILE.csv");
  add_output_option(*cmd, "--plot", args->plot,
                    "Draw the time history (alpha, q1) and the phase portrait (q1, dq1/dt) with "
                    "gnuplot into this PNG or SVG file",
                    "FILE.png|FILE.svg");
  add_output_option(*cmd, "--stations-out", args->stations_out,
                    "Strip theory: write alpha, CL, CM and the stalled flag of every station (at the end of the "
                    "run, or as --stations-at says), with its alpha amplitude, to this CSV file",
                    "FILE.csv");
  cmd->add_option("--stations-at", args->stations_at,
                  "When --stations-out samples the span: end (default), cycle (every history row of the settled "
                  "cycle's last period), or comma-separated times in s (each at the nearest history row)")
      ->type_name("end|cycle|T1,T2,...");
  cmd->add_flag("--json", args->json, "Print the summary as one JSON object");
  cmd->add_flag("--allow-unstable-aero", args->allow_unstable_aero,
                "Run an ONERA stall set whose stall oscillator is not damped by itself");
  cmd->add_option("--integrator", args->integrator,
                  "Time integrator: cvode (SUNDIALS CVODE, the reference), dopri5 or fehlberg78 "
                  "(Boost.Odeint Runge-Kutta pairs with dense output, faster)")
      ->check(CLI::IsMember({"cvode", "dopri5", "fehlberg78"}))
      ->type_name("NAME");
  return {cmd, [args] { return run_simulate(*args); }};
}

/// Levenshtein distance, for "did you mean".
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

/// The first argument when it is meant as a subcommand but is none: "unknown subcommand ..."
/// with the nearest name (CLI11 alone says "A subcommand is required"); empty if it is one.
std::string unknown_subcommand(const CLI::App& app, int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-' || argv[1][0] == '\0') return {};
  const std::string_view given = argv[1];
  std::vector<std::string> names;
  std::string nearest;
  std::size_t best = std::string::npos;
  for (const CLI::App* sub : app.get_subcommands({})) {
    if (sub->get_name() == given) return {};
    names.push_back(sub->get_name());
    if (const std::size_t d = edit_distance(given, sub->get_name()); d < best) {
      best = d;
      nearest = sub->get_name();
    }
  }
  const std::string suggestion = best <= 2 ? fmt::format("; did you mean '{}'?", nearest) : std::string(".");
  return fmt::format("unknown subcommand '{}'{} The subcommands are: {}", given, suggestion, fmt::join(names, ", "));
}

/// CLI11's "Could not convert: --threads = 3000000000" for an integer beyond the range of an
/// int, said as such; any other message unchanged.
std::string parse_error_text(const CLI::Error& e) {
  std::string text = e.what();
  if (e.get_name() != "ConversionError") return text;
  const std::size_t eq = text.rfind(" = ");
  const std::string_view prefix = "Could not convert: ";
  if (eq == std::string::npos || !text.starts_with(prefix)) return text;
  const std::string value = text.substr(eq + 3);
  long long n = 0;
  const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), n);
  const bool integer = end == value.data() + value.size() && !value.empty();
  if (!integer || (ec != std::errc::result_out_of_range && n >= INT_MIN && n <= INT_MAX)) return text;
  return fmt::format("{} {}: the integer is out of range (an integer option takes {} to {})",
                     text.substr(prefix.size(), eq - prefix.size()), value, INT_MIN, INT_MAX);
}

/// The command line's parser with every subcommand; `app` is stallflutter's.
std::vector<Command> add_subcommands(CLI::App& app) {
  // Before the subcommands are added: they copy it.
  app.failure_message([](const CLI::App*, const CLI::Error& e) {
    return fmt::format("error: {}\nRun with --help for more information.\n", parse_error_text(e));
  });
  app.set_version_flag("--version", std::string("stallflutter ") + STALLFLUTTER_VERSION);
  app.require_subcommand(1);
  return {add_simulate(app), add_hb(app),      add_linear(app),  add_static(app),
          add_crosscheck(app), add_sweep(app), add_loop(app),    add_fourier(app),
          add_fit(app),       add_modes(app),  add_study(app)};
}

constexpr const char* kProgramDescription =
    "stallflutter: nonlinear stall-flutter analysis of a wing with ONERA dynamic stall";

}  // namespace

int run_subcommand(const std::vector<std::string>& arguments) {
  CLI::App app{kProgramDescription, "stallflutter"};
  const std::vector<Command> commands = add_subcommands(app);
  std::vector<std::string> reversed(arguments.rbegin(), arguments.rend());  // CLI11 takes them so
  try {
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return kExitOk;  // --help, --version
    throw UsageError(parse_error_text(e));
  }
  for (const Command& command : commands) {
    if (command.parser->parsed()) return command.run();
  }
  throw UsageError(arguments.empty() ? std::string("no subcommand given")
                                     : fmt::format("unknown subcommand '{}'", arguments.front()));
}

int run_command_line(int argc, char** argv) {
  CLI::App app{kProgramDescription, "stallflutter"};
  const std::vector<Command> commands = add_subcommands(app);

  if (const std::string unknown = unknown_subcommand(app, argc, argv); !unknown.empty()) {
    std::cerr << "error: " << unknown << "\nRun with --help for more information.\n";
    return kExitBadInput;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version arrive here with exit code 0; every real parse error maps to 2.
    return app.exit(e) == 0 ? kExitOk : kExitBadInput;
  }
  for (const Command& command : commands) {
    if (command.parser->parsed()) return run_reporting_failures(command.run);
  }
  return kExitBadInput;  // unreachable: require_subcommand(1)
}

}  // namespace stallflutter
