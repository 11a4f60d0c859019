// simulate, linear and sweep from Python: the commands' runs (apps/), their JSON (apps/json_output.hpp)
// as text for the package to parse, the history as numpy arrays. The GIL is released around
// the library's solves only.
#include <fmt/format.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "bindings.hpp"
#include "command_support.hpp"
#include "json_output.hpp"
#include "output_files.hpp"
#include "simulation/time_simulation.hpp"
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
py::dict history_arrays(const std::vector<HistoryRow>& rows) {
  static const std::vector<std::string> names = history_column_names();
  static_assert(std::size(kHistoryColumns) == 13, "kHistoryCsvHeader has 13 columns");
  py::dict columns;
  for (std::size_t k = 0; k < names.size() && k < std::size(kHistoryColumns); ++k) {
    py::array_t<double> column(static_cast<py::ssize_t>(rows.size()));
    double* out = column.mutable_data();
    for (std::size_t i = 0; i < rows.size(); ++i) out[i] = rows[i].*kHistoryColumns[k];
    columns[py::str(names[k])] = std::move(column);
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

/// `simulate`: the run and its options as the command makes them (apps/commands.cpp), the
/// result as (its --json text, its history arrays).
py::tuple simulate_case(const LoadedCase& loaded, std::optional<double> speed_m_s, std::optional<double> duration_s,
                        bool no_early_stop, bool allow_unstable_aero, const std::string& integrator, bool history) {
  const Case& c = loaded.value;
  speed_m_s = positive_or_refuse(speed_m_s, "--speed", "m/s");
  duration_s = positive_or_refuse(duration_s, "--duration", "s");
  const double speed = speed_m_s ? *speed_m_s : run_speed(c, PositiveOption{"--speed", "m/s"});

  SimulationOptions options =
      simulate_options(c, speed, duration_s, no_early_stop, allow_unstable_aero, integrator, history);

  std::string json;
  SimulationSummary summary;
  if (c.strip) {
    check_speeds(c, fmt::format("the speed {} m/s (--speed or flow.speed_m_s)", speed), {speed});
    StripRun run;
    {
      py::gil_scoped_release release;
      run = simulate_strip_case(c, speed, options);
    }
    refuse_failed_run(run.summary);
    json = strip_simulation_json(run).dump(2);
    summary = std::move(run.summary);
  } else {
    check_run_or_refuse(c, speed, speed_m_s.has_value(), duration_s.has_value(), options);
    std::optional<FloquetResult> stability;
    {
      py::gil_scoped_release release;
      summary = simulate(c.model, speed, c.disturbance, options);
      if (summary.outcome == Outcome::kLimitCycle) stability = floquet_multipliers(c.model, speed, summary.cycle);
    }
    refuse_failed_run(summary);
    json = simulation_json(summary, stability ? &*stability : nullptr).dump(2);
  }
  return py::make_tuple(json, history_arrays(summary.history));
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

/// `sweep`: the command's request and run (apps/sweep_command.hpp); its --json text. Failed runs
/// are SolverFailure with the command's message, as its exit code 3.
std::string sweep_case(const LoadedCase& loaded, const SweepRequest& request) {
  BifurcationStudyOptions options = sweep_options(request);
  SweepReport report;
  {
    py::gil_scoped_release release;
    report = run_sweep(loaded.value, std::move(options));
  }
  if (const std::string failed = sweep_failures(report); !failed.empty()) throw SolverFailure(failed);
  return sweep_json(report).dump(2);
}

}  // namespace

void bind_analyses(py::module_& m) {
  m.def("simulate", &simulate_case, py::arg("case"), py::arg("speed_m_s"), py::arg("duration_s"),
        py::arg("no_early_stop"), py::arg("allow_unstable_aero"), py::arg("integrator"), py::arg("history"),
        "The simulate command's run: (its --json text, {history column: float64 array}).");
  m.def("linear", &linear_case, py::arg("case"), py::arg("speed_range"),
        "The linear command's analysis: its --json text.");
  m.def(
      "sweep",
      [](const LoadedCase& c, std::string speeds, std::optional<std::string> root_angles_deg, std::string method,
         std::string integrator, std::optional<int> threads, bool continue_runs, bool descending, int harmonics,
         bool allow_unstable_aero, int max_speeds) {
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
        return sweep_case(c, r);
      },
      py::arg("case"), py::arg("speeds"), py::arg("root_angles_deg"), py::arg("method"), py::arg("integrator"),
      py::arg("threads"), py::arg("continue_runs"), py::arg("descending"), py::arg("harmonics"),
      py::arg("allow_unstable_aero"), py::arg("max_speeds"),
      "The sweep command's study, its options as the command line's texts and values: its --json text.");
}

}  // namespace stallflutter::python
