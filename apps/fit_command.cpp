#include "identification_commands.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <stdexcept>
#include <cstddef>
#include <iostream>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "case_file.hpp"
#include "case_writer.hpp"
#include "command_context.hpp"
#include "command_support.hpp"
#include "fit_loops.hpp"
#include "fit_output.hpp"
#include "json_output.hpp"
#include "identification/loop_fourier.hpp"
#include "identification/onera_fit.hpp"
#include "identification/prescribed_motion.hpp"
#include "loop_file.hpp"
#include "numerics/angles.hpp"
#include "output_files.hpp"
#include "plots.hpp"

namespace stallflutter {
namespace {

struct FitArguments {
  CaseInput input;
  std::vector<std::string> loops;
  std::string fit_list;
  bool admissible = false;
  std::string admissible_range = "loops";
  std::string model = "time-domain";
  double weight_cm = 0.0;
  std::vector<std::string> motions;
  PositiveOption frequency{"--reduced-frequency", "k = omega b / U"};
  int max_iterations = 100;
  double condition_limit = 1e8;
  bool json = false;
  bool progress = false;
  FileOption out{"--out", "FILE.toml", {}};
  FileOption loops_out{"--loops-out", "FILE.csv", {}};
  std::string plot;
};

/// The fit's progress on stderr. With --progress, plain lines for a log: the first iteration's
/// at once, then at most one a second. Without it, when stderr is a terminal, one updating line
/// (ProgressLine), cleared when the fit ends; otherwise nothing.
class FitProgressPrinter {
 public:
  explicit FitProgressPrinter(bool lines) : lines_(lines) {}

  /// The callback for FitOptions::progress (empty when nothing is shown).
  std::function<void(const FitProgress&)> callback() {
    if (!lines_ && !line_.enabled()) return {};
    return [this](const FitProgress& p) { show(p); };
  }
  void clear() { line_.clear(); }

 private:
  void show(const FitProgress& p) {
    const std::string text = fmt::format("fit: iteration {}, cost {:.6g} (start {:.6g}), {} loop evaluations, {:.1f} s",
                                         p.iteration, p.cost, p.initial_cost, p.model_evaluations, p.elapsed_s);
    if (!lines_) {
      line_.show_text("  " + text);
      return;
    }
    if (shown_ && p.elapsed_s < last_s_ + 1.0) return;
    shown_ = true;
    last_s_ = p.elapsed_s;
    std::fprintf(stderr, "%s\n", text.c_str());
    std::fflush(stderr);
  }

  bool lines_;
  ProgressLine line_;
  bool shown_ = false;
  double last_s_ = 0.0;
};

int run_fit(const FitArguments& a) {
  FitOptions options;
  options.fitted = parse_fit_list(a.fit_list);
  if (a.model == "time-domain") {
    options.model = LoopModel::kTimeDomain;
  } else if (a.model == "report") {
    options.model = LoopModel::kReport;
  } else {
    throw UsageError(fmt::format("--model {}: must be time-domain or report", a.model));
  }
  if (a.admissible_range != "loops" && a.admissible_range != "simulation") {
    throw UsageError(fmt::format("--admissible-range {}: must be loops or simulation", a.admissible_range));
  }
  if (!std::isfinite(a.weight_cm) || a.weight_cm < 0.0) {
    throw UsageError(fmt::format("--weight-cm {}: must be a finite number >= 0", a.weight_cm));
  }
  if (a.max_iterations < 1) throw UsageError(fmt::format("--max-iterations {}: must be an integer >= 1", a.max_iterations));
  if (!std::isfinite(a.condition_limit) || a.condition_limit <= 1.0) {
    throw UsageError(fmt::format("--condition-limit {}: must be a finite number > 1", a.condition_limit));
  }
  std::vector<MotionOption> motions;
  for (const std::string& text : a.motions) {
    MotionOption m = parse_motion_option(text);
    if (std::none_of(a.loops.begin(), a.loops.end(), [&](const std::string& l) { return same_file(l, m.file); })) {
      throw UsageError(fmt::format("--motion {}: '{}' is not one of the loop files given", text, m.file));
    }
    if (std::any_of(motions.begin(), motions.end(), [&](const MotionOption& o) { return same_file(o.file, m.file); })) {
      throw UsageError(fmt::format("--motion {}: a second --motion for '{}'", text, m.file));
    }
    motions.push_back(std::move(m));
  }
  const std::optional<double> default_k = a.frequency.get();
  const Case c = a.input.load();
  if (options.model == LoopModel::kReport) require_break_point_polar(c, kReportModelNeeds);
  std::vector<NamedPath> inputs{{"CASE", a.input.path}};
  for (const std::string& loop : a.loops) inputs.push_back({"LOOP", loop});
  check_outputs(inputs, {a.out.named(), a.loops_out.named(), {"--plot", a.plot}});
  if (!a.plot.empty()) check_plot_target("--plot", a.plot);
  std::vector<PreparedLoop> prepared;
  std::vector<LoopObservation> observations;
  for (const std::string& path : a.loops) {
    prepared.push_back(prepare_loop(path, motions, default_k));
    observations.push_back(prepared.back().observation);
  }
  options.admissible = a.admissible;
  options.weight_cm = a.weight_cm;
  options.max_iterations = a.max_iterations;
  options.condition_limit = a.condition_limit;
  const double simulate_dc_max = stall_deviation_reach(c.model.aero, c.simulation.alpha_limit_rad);
  if (a.admissible && a.admissible_range == "simulation") options.admissible_dc_max = simulate_dc_max;

  FitProgressPrinter progress(a.progress);
  options.progress = progress.callback();
  const FitSummary s = fit_stall_coefficients(c.model.aero, observations, options);
  progress.clear();
  if (s.termination == FitTermination::kInvalidInput || s.termination == FitTermination::kInvalidOptions) {
    throw UsageError("fit: " + s.message);
  }
  if (s.termination == FitTermination::kFailure) throw SolverFailure("fit failed: " + s.message);

  std::string simulate_check;
  if (s.converged()) {
    ModelDefinition fitted = c.model;
    fitted.aero.stall = s.coefficients;
    simulate_check = check_admissibility(fitted, c.simulation);
    const std::string header = fitted_case_header(c, a.input.overrides, s, prepared);
    // The plot first: if gnuplot fails, no result file is left behind either.
    if (!a.plot.empty()) plot_fitted_loops(a.plot, fit_plot(c, s, prepared));
    if (a.out.given()) {
      const StallFitCovariance fit = stall_fit_of(s);
      const std::string text = case_text_with_stall(c, a.input.overrides, s.coefficients, a.out.path, header, &fit);
      a.out.write([&](std::ostream& os) { os << text; });
    }
    // The file must give back the fitted set exactly (read back where it is a regular file, not
    // standard output or a device).
    if (a.out.given() && std::filesystem::is_regular_file(a.out.path)) {
      Case back;
      try {
        back = load_case(a.out.path);
      } catch (const CaseError& e) {
        throw std::runtime_error(fmt::format("the fitted case file does not load: {}", e.what()));
      }
      if (to_array(back.model.aero.stall) != to_array(s.coefficients)) {
        throw std::runtime_error("the fitted case file does not give back the fitted coefficients");
      }
    }
    a.loops_out.write([&](std::ostream& os) {
      const bool moment = s.moment_points > 0;
      os << "# stallflutter fit: measured and fitted loads at the measured points\n";
      std::string sets;
      for (const std::string& o : a.input.overrides) sets += " --set " + o;
      os << fmt::format("# case {}{}\n", c.source_path, sets);
      os << fmt::format("# {} model{}: {}; RMS CL residual {:.6g}\n", to_string(s.model),
                        s.admissible ? fmt::format(", admissible over |dC| <= {:.6g}", s.dc_max) : "",
                        fitted_coefficients_text(s), s.rms_cl);
      for (std::size_t l = 0; l < prepared.size(); ++l) {
        os << fmt::format("# loop {}: {} (motion: {}; phase from {})\n", l + 1, prepared[l].file.name,
                          prepared[l].motion_source, prepared[l].phase_source);
      }
      os << "alpha_deg,cl_measured,cl_fitted,phase_deg,loop" << (moment ? ",cm_measured,cm_fitted" : "") << '\n';
      for (std::size_t l = 0; l < prepared.size(); ++l) {
        const PreparedLoop& p = prepared[l];
        for (std::size_t i = 0; i < p.file.rows(); ++i) {
          std::vector<std::string> row = {csv_number(p.file.alpha_deg[i]), csv_number(p.observation.cl[i]),
                                          csv_number(s.loops[l].cl[i]), csv_number(p.observation.phase_rad[i] * kDegPerRad),
                                          std::to_string(l + 1)};
          if (moment) {
            const bool has = !p.observation.cm.empty();
            row.push_back(has ? csv_number(p.observation.cm[i]) : std::string());
            row.push_back(has ? csv_number(s.loops[l].cm[i]) : std::string());
          }
          write_csv_row(os, row);
        }
      }
    });
  }

  if (a.json) {
    print_json(fit_json(s, prepared, simulate_check, simulate_dc_max));
  } else {
    command_output() << s.FullReport();
    for (const PreparedLoop& p : prepared) {
      command_output() << fmt::format("  {}: motion {}; phase from {}\n", p.file.name, p.motion_source, p.phase_source);
    }
    if (s.converged()) {
      command_output() << fmt::format("\nsimulate          the fitted set is {}admissible over |dCz| <= {:.4g} (the case's "
                               "alpha limit){}\n",
                               simulate_check.empty() ? "" : "not ", simulate_dc_max,
                               simulate_check.empty() ? "" : ": simulate refuses it unless --allow-unstable-aero");
      if (a.out.given()) command_output() << fmt::format("Written           {}\n", a.out.path);
      if (a.loops_out.given()) command_output() << fmt::format("Written           {}\n", a.loops_out.path);
    }
  }
  if (!s.converged()) {
    throw SolverFailure(fmt::format("fit {}: {}", to_string(s.termination), s.message));
  }
  return kExitOk;
}

}  // namespace

Command add_fit(CLI::App& app) {
  auto args = std::make_shared<FitArguments>();
  CLI::App* cmd = app.add_subcommand(
      "fit",
      "Fit the ONERA stall coefficients r10 ... r32 to one or more loop files (Levenberg-Marquardt, "
      "exact Jacobian), with standard errors, correlations and an identifiability analysis");
  args->input.add_to(*cmd);
  cmd->add_option("loops", args->loops, "Loop files (CSV: alpha_deg, cl, optionally cm, phase_deg)")
      ->required()
      ->type_name("LOOP.csv ...");
  cmd->add_option("--fit", args->fit_list, "The coefficients to fit, e.g. r10,r12 (default all six)")
      ->type_name("LIST");
  cmd->add_flag("--admissible", args->admissible,
                "Fit exp-parametrised end values so that r1 > 0 and r2 > 0 on the deviation range by construction");
  cmd->add_option("--admissible-range", args->admissible_range,
                  "The range of --admissible: loops (the deviation the loops reach) or simulation (up to the "
                  "case's alpha limit, as simulate checks)")
      ->capture_default_str();
  cmd->add_option("--model", args->model,
                  "time-domain (the instantaneous law simulate integrates) or report (the report's FIT closed "
                  "form: r's frozen at each loop's mean deviation dC0, r3 = (r30 + r32 dC0^2) r20)")
      ->capture_default_str();
  cmd->add_option("--weight-cm", args->weight_cm, "Weight of the moment residuals (0: lift only)")->capture_default_str();
  cmd->add_option("--motion", args->motions,
                  "The motion of a loop file: FILE:A0:AV:K, alpha = A0 + AV sin(phi) deg about the quarter "
                  "chord, reduced frequency K (repeatable)")
      ->type_name("FILE:A0:AV:K")
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  args->frequency.add_to(*cmd,
                         "Reduced frequency of the loops without --motion or a motion line (their mean and "
                         "amplitude from alpha's range)");
  cmd->add_option("--max-iterations", args->max_iterations, "Levenberg-Marquardt iterations (>= 1)")->capture_default_str();
  cmd->add_option("--condition-limit", args->condition_limit,
                  "Largest condition number of the column-scaled Jacobian for a determined fit")
      ->capture_default_str();
  cmd->add_flag("--json", args->json, "Print the result as one JSON object");
  cmd->add_flag("--progress", args->progress,
                "Print the iteration and cost to stderr at most once a second (without it: an updating line "
                "when stderr is a terminal)");
  args->out.add_to(*cmd, "Write the case with the fitted [aero.stall] (a complete case file for simulate)");
  args->loops_out.add_to(*cmd, "Write the measured and fitted loads at the measured points (CSV)");
  add_output_option(*cmd, "--plot", args->plot,
                    "Draw the measured points and the fitted loops (CL, and CM if fitted, against alpha) with "
                    "gnuplot into this PNG or SVG file",
                    "FILE.png|FILE.svg");
  return {cmd, [args] { return run_fit(*args); }};
}

}  // namespace stallflutter
