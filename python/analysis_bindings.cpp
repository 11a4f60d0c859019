// The analyses from Python: simulate, linear, sweep and floquet bound to the commands' runs
// (apps/), every other command through run_subcommand (apps/commands.hpp) in a command context
// (apps/command_context.hpp); their JSON (apps/json_output.hpp) as text for the package to parse,
// the history and the multipliers as numpy arrays. Every solve runs interruptibly
// (solve_monitor.hpp), without the GIL.
#include <fmt/format.h>
#include <pybind11/complex.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <complex>
#include <cstddef>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "bindings.hpp"
#include "command_context.hpp"
#include "command_support.hpp"
#include "commands.hpp"
#include "json_output.hpp"
#include "output_files.hpp"
#include "simulation/time_simulation.hpp"
#include "solve_monitor.hpp"
#include "stability/floquet.hpp"
#include "studies/linear_analysis.hpp"
#include "strip_simulate.hpp"
#include "sweep_command.hpp"
#include "sweep_output.hpp"

namespace py = pybind11;

namespace stallflutter::python {

namespace {

/// The columns of kHistoryCsvHeader, in its order (append_history_fields writes them so).
constexpr double HistoryRow::*kHistoryColumns[] = {
    &HistoryRow::t_s,           &HistoryRow::tau,       &HistoryRow::q1,        &HistoryRow::q2,
    &HistoryRow::q1_rate_per_s, &HistoryRow::q2_rate_per_s, &HistoryRow::h_m,   &HistoryRow::theta_deg,
    &HistoryRow::alpha_deg,     &HistoryRow::cl,        &HistoryRow::cm,        &HistoryRow::cl2,
    &HistoryRow::cm2};

std::vector<std::string> history_column_names() {
  std::vector<std::string> names;
  const std::string_view header = kHistoryCsvHeader;
  for (std::size_t start = 0;;) {
    const std::size_t comma = header.find(',', start);
    names.emplace_back(header.substr(start, comma - start));
    if (comma == std::string_view::npos) return names;
    start = comma + 1;
  }
}

/// One float64 array per history column, keyed by the CSV header's names; each column copied
/// once from the rows. Needs the GIL.
py::dict history_arrays(const std::vector<HistoryRow>& rows, const std::vector<std::string>& extra_names,
                        const std::vector<double>& extra_values) {
  static const std::vector<std::string> names = history_column_names();
  static_assert(std::size(kHistoryColumns) == 13, "kHistoryCsvHeader has 13 columns");
  py::dict columns;
  for (std::size_t k = 0; k < names.size() && k < std::size(kHistoryColumns); ++k) {
    py::array_t<double> column(static_cast<py::ssize_t>(rows.size()));
    double* out = column.mutable_data();
    for (std::size_t i = 0; i < rows.size(); ++i) out[i] = rows[i].*kHistoryColumns[k];
    columns[py::str(names[k])] = std::move(column);
  }
  for (std::size_t k = 0; k < extra_names.size(); ++k) {
    py::array_t<double> column(static_cast<py::ssize_t>(rows.size()));
    double* out = column.mutable_data();
    for (std::size_t i = 0; i < rows.size(); ++i) out[i] = extra_values[i * extra_names.size() + k];
    columns[py::str(extra_names[k])] = std::move(column);
  }
  return columns;
}

/// An optional number given for the command-line option `flag`: finite and > 0, refused in the
/// words of that option otherwise (NumberOptionOf<true>::get).
std::optional<double> positive_or_refuse(const std::optional<double>& value, std::string_view flag,
                                         std::string_view unit) {
  if (value && (!std::isfinite(*value) || *value <= 0.0)) {
    throw UsageError(fmt::format("{} {}: must be a finite number > 0 ({})", flag, *value, unit));
  }
  return value;
}

/// A simulate run and what the module hands back of it: the summary, the cycle's Floquet
/// analysis (a limit cycle only) and the command's --json text (simulation_json, or
/// strip_simulation_json for a strip case).
struct SimulateRun {
  SimulationSummary summary;
  std::optional<FloquetResult> stability;
  std::string json;
  /// A strip run's history columns after the two-mode ones (strip_history_extra_names) and
  /// their values, row-major.
  std::vector<std::string> extra_names;
  std::vector<double> extra_values;
};

/// `simulate`'s run, as the command makes it (apps/commands.cpp), interruptibly; `method` is the
/// Floquet method of the cycle's stability. Refuses a failed run as the command does.
SimulateRun simulate_run(const LoadedCase& loaded, std::optional<double> speed_m_s, std::optional<double> duration_s,
                         bool no_early_stop, bool allow_unstable_aero, const std::string& integrator, bool history,
                         FloquetMethod method, const py::object& progress) {
  const Case& c = loaded.value;
  speed_m_s = positive_or_refuse(speed_m_s, "--speed", "m/s");
  duration_s = positive_or_refuse(duration_s, "--duration", "s");
  const double speed = speed_m_s ? *speed_m_s : run_speed(c, PositiveOption{"--speed", "m/s"});

  SimulationOptions options =
      simulate_options(c, speed, duration_s, no_early_stop, allow_unstable_aero, integrator, history);
  if (c.strip) {
    check_speeds(c, fmt::format("the speed {} m/s (--speed or flow.speed_m_s)", speed), {speed});
  } else {
    check_run_or_refuse(c, speed, speed_m_s.has_value(), duration_s.has_value(), options);
  }
  SimulateRun run = run_interruptibly<SimulateRun>(
      [&](SolveControl& control) {
        SimulationOptions o = options;
        o.stop = control.stop_flag();
        o.progress = control.simulation_progress();
        SimulateRun r;
        if (c.strip) {
          StripRunOptions strip_options;
          strip_options.floquet.method = method;
          StripRun strip = simulate_strip_case(c, speed, o, strip_options);
          refuse_failed_run(strip.summary);
          r.json = strip_simulation_json(strip).dump(2);
          if (history && !strip.summary.history.empty()) {
            r.extra_names = strip_history_extra_names(strip);
            std::vector<double> row;
            for (std::size_t i = 0; i < strip.summary.history.size(); ++i) {
              strip_history_extra_values(strip, i, row);
              r.extra_values.insert(r.extra_values.end(), row.begin(), row.end());
            }
          }
          r.stability = std::move(strip.stability);
          r.summary = std::move(strip.summary);
          return r;
        }
        r.summary = simulate(c.model, speed, c.disturbance, o);
        refuse_failed_run(r.summary);
        if (r.summary.outcome == Outcome::kLimitCycle) {
          FloquetOptions floquet;
          floquet.method = method;
          r.stability = floquet_multipliers(c.model, speed, r.summary.cycle, floquet);
        }
        r.json = simulation_json(r.summary, r.stability ? &*r.stability : nullptr).dump(2);
        return r;
      },
      progress);
  return run;
}

/// `simulate`: (its --json text, its history arrays).
py::tuple simulate_case(const LoadedCase& loaded, std::optional<double> speed_m_s, std::optional<double> duration_s,
                        bool no_early_stop, bool allow_unstable_aero, const std::string& integrator, bool history,
                        const py::object& progress) {
  const SimulateRun run = simulate_run(loaded, speed_m_s, duration_s, no_early_stop, allow_unstable_aero, integrator,
                                       history, FloquetMethod::kKrylov, progress);
  return py::make_tuple(run.json, history_arrays(run.summary.history, run.extra_names, run.extra_values));
}

/// The Floquet analysis as a dict: its termination, message, verdict and multipliers (complex
/// array, decreasing modulus), the monodromy matrix with the full method (else None).
py::dict floquet_fields(const FloquetResult& f) {
  py::dict d;
  d["termination"] = to_string(f.termination);
  d["message"] = f.message;
  d["ok"] = f.usable();
  d["stable"] = f.stable;
  d["method"] = to_string(f.method);
  py::array_t<std::complex<double>> multipliers(static_cast<py::ssize_t>(f.multipliers.size()));
  std::copy(f.multipliers.begin(), f.multipliers.end(), multipliers.mutable_data());
  d["multipliers"] = std::move(multipliers);
  d["trivial_multiplier"] = f.trivial;
  d["largest_nontrivial_modulus"] = f.largest_nontrivial_modulus;
  d["kink_crossings"] = f.kink_crossings;
  d["products"] = f.products;
  d["rhs_evaluations"] = f.rhs_evaluations;
  d["closure_error"] = f.closure_error;
  if (f.monodromy.size() > 0) {
    py::array_t<double> m({f.monodromy.rows(), f.monodromy.cols()});
    for (Eigen::Index i = 0; i < f.monodromy.rows(); ++i) {
      for (Eigen::Index j = 0; j < f.monodromy.cols(); ++j) m.mutable_at(i, j) = f.monodromy(i, j);
    }
    d["monodromy"] = std::move(m);
  } else {
    d["monodromy"] = py::none();
  }
  return d;
}

/// `floquet`: the settled cycle's simulate run (no history) and its Floquet analysis by
/// `method` ("krylov" or "full_monodromy"): (the simulate --json text, the analysis or None
/// when the run did not settle into a cycle).
py::tuple floquet_case(const LoadedCase& loaded, std::optional<double> speed_m_s, std::optional<double> duration_s,
                       bool allow_unstable_aero, const std::string& integrator, const std::string& method,
                       const py::object& progress) {
  FloquetMethod kind = FloquetMethod::kKrylov;
  if (method == "full_monodromy") {
    kind = FloquetMethod::kFullMonodromy;
  } else if (method != "krylov") {
    throw UsageError(fmt::format("method '{}': unknown Floquet method (expected krylov or full_monodromy)", method));
  }
  const SimulateRun run =
      simulate_run(loaded, speed_m_s, duration_s, false, allow_unstable_aero, integrator, false, kind, progress);
  return py::make_tuple(run.json, run.stability ? py::object(floquet_fields(*run.stability)) : py::object(py::none()));
}

/// `linear`: the command's analysis (studies/linear_analysis.hpp) on the --speed-range text as
/// the command parses it (default default_linear_analysis_options' range), checked as it is.
std::string linear_case(const LoadedCase& loaded, const std::optional<std::string>& speed_range) {
  const Case& c = loaded.value;
  LinearAnalysisOptions options = default_linear_analysis_options(c.model, c.strip != nullptr);
  if (speed_range) {
    const Interval range = parse_interval("--speed-range", *speed_range);
    options.speed_low_m_s = range.low;
    options.speed_high_m_s = range.high;
  }
  const double low = options.speed_low_m_s, high = options.speed_high_m_s;
  check_speeds(c, fmt::format("--speed-range {}:{}", low, high), {low, high});
  LinearAnalysis analysis;
  {
    py::gil_scoped_release release;
    analysis = c.strip ? analyse_linear(c.model, *c.strip, options) : analyse_linear(c.model, options);
  }
  return linear_stability_json(analysis).dump(2);
}

/// `sweep`: the command's request and run (apps/sweep_command.hpp), interruptibly; its --json
/// text. Failed runs are SolverFailure with the command's message, as its exit code 3.
std::string sweep_case(const LoadedCase& loaded, const SweepRequest& request, const py::object& progress) {
  const BifurcationStudyOptions options = sweep_options(request);
  const SweepReport report = run_interruptibly<SweepReport>(
      [&](SolveControl& control) {
        BifurcationStudyOptions o = options;
        o.simulation.stop = control.stop_flag();
        o.sweep.progress = control.sweep_progress();
        return run_sweep(loaded.value, std::move(o));
      },
      progress);
  if (const std::string failed = sweep_failures(report); !failed.empty()) throw SolverFailure(failed);
  return sweep_json(report).dump(2);
}

/// Any subcommand through run_subcommand, interruptibly, on `loaded` (if given: its case, not
/// its file read again) with its report captured: the text it prints (--json: its JSON).
std::string command_text(const LoadedCase* loaded, const std::vector<std::string>& arguments,
                         const py::object& progress) {
  return run_interruptibly<std::string>(
      [&](SolveControl& control) {
        std::ostringstream output;
        CommandContext context;
        context.output = &output;
        context.case_override = loaded != nullptr ? &loaded->value : nullptr;
        context.stop = control.stop_flag();
        context.progress = control.simulation_progress();
        const ScopedCommandContext scope(context);
        run_subcommand(arguments);
        return output.str();
      },
      progress);
}

}  // namespace

void bind_analyses(py::module_& m) {
  m.def("simulate", &simulate_case, py::arg("case"), py::arg("speed_m_s"), py::arg("duration_s"),
        py::arg("no_early_stop"), py::arg("allow_unstable_aero"), py::arg("integrator"), py::arg("history"),
        py::arg("progress"), "The simulate command's run: (its --json text, {history column: float64 array}).");
  m.def("floquet", &floquet_case, py::arg("case"), py::arg("speed_m_s"), py::arg("duration_s"),
        py::arg("allow_unstable_aero"), py::arg("integrator"), py::arg("method"), py::arg("progress"),
        "simulate's run and the settled cycle's Floquet analysis: (its --json text, dict or None).");
  m.def("linear", &linear_case, py::arg("case"), py::arg("speed_range"),
        "The linear command's analysis: its --json text.");
  m.def(
      "sweep",
      [](const LoadedCase& c, std::string speeds, std::optional<std::string> root_angles_deg, std::string method,
         std::string integrator, std::optional<int> threads, bool continue_runs, bool descending, int harmonics,
         bool allow_unstable_aero, int max_speeds, const py::object& progress) {
        SweepRequest r;
        r.speeds = std::move(speeds);
        r.root_angles_deg = std::move(root_angles_deg);
        r.method = std::move(method);
        r.integrator = std::move(integrator);
        r.threads = threads;
        r.continue_runs = continue_runs;
        r.descending = descending;
        r.harmonics = harmonics;
        r.allow_unstable_aero = allow_unstable_aero;
        r.max_speeds = max_speeds;
        return sweep_case(c, r, progress);
      },
      py::arg("case"), py::arg("speeds"), py::arg("root_angles_deg"), py::arg("method"), py::arg("integrator"),
      py::arg("threads"), py::arg("continue_runs"), py::arg("descending"), py::arg("harmonics"),
      py::arg("allow_unstable_aero"), py::arg("max_speeds"), py::arg("progress"),
      "The sweep command's study, its options as the command line's texts and values: its --json text.");
  m.def("command", &command_text, py::arg("case"), py::arg("arguments"), py::arg("progress"),
        "Runs the subcommand `arguments` (as after the program name) on `case` (or None: the files named in "
        "the arguments), its failures raised (ValueError, SolverError): the text it prints.");
}

}  // namespace stallflutter::python
