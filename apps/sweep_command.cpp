#include "sweep_command.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstdio>
#include <functional>
#include <iostream>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <thread>
#include <utility>
#include <vector>

#include "case_file.hpp"
#include "command_context.hpp"
#include "csv_text.hpp"
#include "json_output.hpp"
#include "numerics/angles.hpp"
#include "output_files.hpp"
#include "plots.hpp"
#include "studies/bifurcation_study.hpp"
#include "studies/strip_sweep.hpp"
#include "sweep_output.hpp"

namespace stallflutter {
namespace {

struct SweepArguments {
  CaseInput input;
  RangeOption speeds{"--speeds"};
  std::string root_angles;
  CLI::Option* root_angles_option = nullptr;
  std::string method = "td";
  std::string integrator = "fehlberg78";
  int threads = 0;
  CLI::Option* threads_option = nullptr;
  bool continue_runs = false;
  bool descending = false;
  int harmonics = 8;
  bool allow_unstable_aero = false;
  bool json = false;
  int max_speeds = kDefaultMaxSpeeds;
  FileOption out;
  std::string plot;
};

// ------------------------------------------------------------------------------------------
// Options

/// "a,b,c": finite angles in degrees, -90 < a < 90, returned sorted without repeats.
std::vector<double> parse_root_angles(const std::string& text) {
  auto error = [&](std::string_view why) {
    return UsageError(fmt::format(
        "--root-angles-deg {}: {} (expected a comma-separated list of angles in degrees, each "
        "between -90 and 90, e.g. 6,7,8)",
        text, why));
  };
  std::vector<double> angles;
  for (const CsvField& field : split_csv_fields(text)) {
    if (field.text.empty()) throw error("an empty angle");
    const std::optional<double> value = parse_double(field.text);
    if (!value) throw error(fmt::format("'{}' is not a number", field.text));
    if (*value <= -90.0 || *value >= 90.0) throw error(fmt::format("'{}' is not between -90 and 90 deg", field.text));
    angles.push_back(*value);
  }
  std::sort(angles.begin(), angles.end());
  angles.erase(std::unique(angles.begin(), angles.end()), angles.end());
  return angles;
}

BifurcationMethod parse_method(const std::string& text) {
  for (const BifurcationMethod m :
       {BifurcationMethod::kTimeDomain, BifurcationMethod::kHarmonicBalance, BifurcationMethod::kBoth}) {
    if (text == to_string(m)) return m;
  }
  throw UsageError(fmt::format("--method {}: unknown method (expected td, hb or both)", text));
}

}  // namespace

BifurcationStudyOptions sweep_options(const SweepRequest& r) {
  const Range range = parse_range("--speeds", r.speeds);
  check_speed_count("--speeds", r.speeds, range.count, r.max_speeds);
  BifurcationStudyOptions options;
  options.method = parse_method(r.method);
  options.simulation.integrator = parse_integrator(r.integrator);
  if (r.root_angles_deg) options.root_angles_deg = parse_root_angles(*r.root_angles_deg);
  if (r.threads && *r.threads < 1) throw UsageError(fmt::format("--threads {}: must be an integer >= 1", *r.threads));
  check_harmonics(r.harmonics);
  if (r.descending && !r.continue_runs) {
    throw UsageError("--descending: only with --continue (independent runs do not depend on their order)");
  }
  options.speed_min_m_s = range.from;
  options.speed_max_m_s = range.to;
  options.speed_count = range.count;
  options.harmonics = r.harmonics;
  options.descending = r.descending;
  options.simulation.record_history = false;
  options.simulation.allow_unstable_aero = r.allow_unstable_aero;
  options.sweep.threads = r.threads ? *r.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  options.sweep.continue_from_previous = r.continue_runs;
  options.sweep.max_speeds = static_cast<std::size_t>(r.max_speeds);
  return options;
}

SweepReport run_sweep(const Case& c, BifurcationStudyOptions options) {
  // The case's run options, with the request's integrator and flags.
  SimulationOptions simulation = c.simulation;
  simulation.integrator = options.simulation.integrator;
  simulation.record_history = options.simulation.record_history;
  simulation.allow_unstable_aero = options.simulation.allow_unstable_aero;
  simulation.stop = options.simulation.stop ? options.simulation.stop : command_stop();
  options.simulation = simulation;
  options.disturbance = c.disturbance;
  options.sweep.max_step_s = c.max_step_s;
  BifurcationStudy study = c.strip ? strip_sweep_study(c.model, *c.strip, options) : run_bifurcation_study(c.model, options);
  if (study.termination == BifurcationTermination::kInvalidOptions) throw UsageError(study.message);
  return make_sweep_report(case_title(c), options, std::move(study));
}

namespace {

// ------------------------------------------------------------------------------------------
// Progress

/// One updating line on stderr with the runs done and an estimate of the time left, only when
/// stderr is a terminal (a sibling of ProgressLine, which shows the time of one run).
class SweepProgress {
 public:
  SweepProgress() : enabled_(::isatty(::fileno(stderr)) != 0) {}
  ~SweepProgress() { clear(); }
  SweepProgress(const SweepProgress&) = delete;
  SweepProgress& operator=(const SweepProgress&) = delete;

  /// The callback for SweepOptions::progress (empty when disabled): the runs of the stage.
  std::function<void(std::size_t, std::size_t, double)> callback() {
    if (!enabled_) return {};
    return [this](std::size_t done, std::size_t total, double elapsed_s) {
      const double left = done > 0 ? elapsed_s / static_cast<double>(done) * static_cast<double>(total - done) : 0.0;
      show(fmt::format("  {}: {} / {} runs, {:.1f} s, about {:.{}f} s left", what_, done, total, elapsed_s, left,
                       left < 10.0 ? 1 : 0));
    };
  }
  /// The callback for BifurcationStudyOptions::stage: what is being done.
  std::function<void(BifurcationStage, double)> stage(int harmonics) {
    return [this, harmonics](BifurcationStage stage, double angle_deg) {
      clear();
      if (stage == BifurcationStage::kTimeDomain) {
        what_ = fmt::format("time domain at {:g} deg", angle_deg);
      } else if (enabled_) {
        show(fmt::format("  HB-{} branch at {:g} deg: continuing in airspeed, Floquet at every point ...", harmonics,
                         angle_deg));
      }
    };
  }
  void clear() {
    if (width_ == 0) return;
    std::fprintf(stderr, "\r%*s\r", static_cast<int>(width_), "");
    std::fflush(stderr);
    width_ = 0;
  }

 private:
  void show(const std::string& line) {
    width_ = std::max(width_, line.size());
    std::fprintf(stderr, "\r%-*s", static_cast<int>(width_), line.c_str());
    std::fflush(stderr);
  }

  bool enabled_;
  std::size_t width_ = 0;
  std::string what_;
};

// ------------------------------------------------------------------------------------------
// The command

int run_sweep_command(const SweepArguments& a) {
  SweepRequest request;
  request.speeds = a.speeds.text;
  if (a.root_angles_option->count() > 0) request.root_angles_deg = a.root_angles;
  request.method = a.method;
  request.integrator = a.integrator;
  if (a.threads_option->count() > 0) request.threads = a.threads;
  request.continue_runs = a.continue_runs;
  request.descending = a.descending;
  request.harmonics = a.harmonics;
  request.allow_unstable_aero = a.allow_unstable_aero;
  request.max_speeds = a.max_speeds;
  BifurcationStudyOptions options = sweep_options(request);
  const Case c = a.input.load();
  check_outputs({{"CASE", a.input.path}}, {a.out.named(), {"--plot", a.plot}});
  if (!a.plot.empty()) check_plot_target("--plot", a.plot);

  SweepProgress progress;
  options.sweep.progress = progress.callback();
  options.stage = progress.stage(a.harmonics);
  const SweepReport result = run_sweep(c, std::move(options));
  progress.clear();

  const std::string failed = sweep_failures(result);
  const bool any_result = std::any_of(result.rows.begin(), result.rows.end(),
                                      [](const SweepRow& r) { return r.outcome != to_string(Outcome::kFailed); });
  if (any_result) {
    // The plot first: if gnuplot fails, no CSV is left behind either.
    if (!a.plot.empty()) plot_bifurcation(a.plot, bifurcation_plot(result));
    a.out.write([&](std::ostream& os) { write_sweep_csv(os, result); });
  }
  if (a.json) {
    print_json(sweep_json(result));
  } else {
    command_output() << sweep_text(result);
  }
  if (!failed.empty()) throw SolverFailure(failed);
  return kExitOk;
}

}  // namespace

Command add_sweep(CLI::App& app) {
  auto args = std::make_shared<SweepArguments>();
  CLI::App* cmd = app.add_subcommand(
      "sweep",
      "The wing over a range of airspeeds (and root angles): time-domain runs in parallel, each "
      "limit cycle with its Floquet stability, and/or the HB-N limit-cycle branch continued in "
      "airspeed; a table, CSV, JSON and a bifurcation diagram");
  args->input.add_to(*cmd);
  args->speeds.add_to(*cmd, "N speeds from A to B m/s (0 < A <= B)");
  args->speeds.option->required();
  args->root_angles_option =
      cmd->add_option("--root-angles-deg", args->root_angles,
                      "Root angles to sweep, comma-separated degrees (default: the case's "
                      "geometry.root_angle_deg)")
          ->type_name("A,B,...");
  cmd->add_option("--method", args->method,
                  "td: time-domain runs; hb: the HB-N branch continued in airspeed from a "
                  "time-domain cycle; both")
      ->capture_default_str()
      ->type_name("td|hb|both");
  cmd->add_option("--integrator", args->integrator,
                  "Time integrator: fehlberg78 (default for sweeps, the fastest), dopri5 or cvode")
      ->capture_default_str()
      ->type_name("NAME");
  args->threads_option = cmd->add_option("--threads", args->threads,
                                         "Worker threads for the time-domain runs (default: the "
                                         "hardware's, >= 1)")
                             ->type_name("N");
  cmd->add_flag("--continue", args->continue_runs,
                "Run the speeds one after the other, each from the previous run's end state (a "
                "quasi-static sweep; sequential)");
  cmd->add_flag("--descending", args->descending, "With --continue: sweep from B down to A");
  cmd->add_option("--harmonics", args->harmonics, "N of the HB-N branch, 1 to 64")->capture_default_str();
  cmd->add_flag("--allow-unstable-aero", args->allow_unstable_aero,
                "Run an ONERA stall set whose stall oscillator is not damped by itself");
  args->out.add_to(*cmd, "Write one row per run and branch point to this CSV file");
  add_output_option(*cmd, "--plot", args->plot, "Draw the bifurcation diagram with gnuplot into this PNG or SVG file",
                    "FILE.png|FILE.svg");
  cmd->add_flag("--json", args->json, "Print the result as one JSON object");
  cmd->add_option("--max-speeds", args->max_speeds, "Bound on the N of --speeds (the runs held in memory), >= 1")
      ->capture_default_str()
      ->check(CLI::PositiveNumber)
      ->type_name("N");
  return {cmd, [args] { return run_sweep_command(*args); }};
}

}  // namespace stallflutter
