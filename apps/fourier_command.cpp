#include "identification_commands.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "case_file.hpp"
#include "command_context.hpp"
#include "json_output.hpp"
#include "identification/loop_fourier.hpp"
#include "identification/loop_physics.hpp"
#include "identification/onera_fit.hpp"
#include "identification/prescribed_motion.hpp"
#include "loop_file.hpp"
#include "numerics/angles.hpp"
#include "output_files.hpp"
#include "plots.hpp"

namespace stallflutter {
namespace {

using Json = nlohmann::ordered_json;

constexpr double kTwoPi = 2.0 * std::numbers::pi;

Json harmonics_json(const LoopHarmonics& h) {
  return Json{{"c0", h.c0}, {"s1", h.s1}, {"c1", h.c1}, {"s2", h.s2}, {"c2", h.c2}, {"rms_residual", h.rms_residual}};
}

struct FourierArguments {
  std::string loop;
  NumberOption mean{"--mean-deg", "deg"};
  PositiveOption amplitude{"--amplitude-deg", "deg"};
  bool row_phase = false;
  bool json = false;
};

int run_fourier(const FourierArguments& a) {
  const std::optional<double> mean = a.mean.get();
  const std::optional<double> amplitude = a.amplitude.get();
  if (mean.has_value() != amplitude.has_value()) {
    throw UsageError("give both --mean-deg and --amplitude-deg, or neither (then they are estimated from "
                     "alpha's range)");
  }
  if (a.row_phase && mean) {
    throw UsageError("--row-phase takes the phase from the row index: it uses no --mean-deg, --amplitude-deg");
  }
  const LoopFile loop = read_loop_file(a.loop);
  const std::size_t n = loop.rows();
  if (mean) check_loop_motion(loop, *mean, *amplitude, fmt::format("--mean-deg {} --amplitude-deg {}", *mean, *amplitude));

  std::string source;
  double alpha0 = 0.0, alphav = 0.0;
  std::vector<double> phase(n);
  if (a.row_phase) {
    source = "row";
    for (std::size_t i = 0; i < n; ++i) phase[i] = kTwoPi * static_cast<double>(i) / static_cast<double>(n);
  } else if (!loop.phase_deg.empty()) {
    source = "phase_deg";
    for (std::size_t i = 0; i < n; ++i) phase[i] = loop.phase_deg[i] * kRadPerDeg;
  } else {
    source = mean ? "alpha" : "alpha_range";
    alpha0 = mean ? *mean : 0.5 * (loop.alpha_min() + loop.alpha_max());
    alphav = mean ? *amplitude : 0.5 * (loop.alpha_max() - loop.alpha_min());
    phase = phases_from_alpha(loop.alpha_deg, alpha0, alphav);
  }

  std::vector<std::pair<std::string, LoopHarmonics>> results;
  auto analyse = [&](const std::string& column, const std::vector<double>& values) {
    if (a.row_phase) {
      results.emplace_back(column, report_fourier(values));
      return;
    }
    const HarmonicsFit fit = fit_loop_harmonics(phase, values);
    if (!fit.usable()) throw SolverFailure(fmt::format("{}: {}: {}", loop.name, column, fit.message));
    results.emplace_back(column, fit.harmonics);
  };
  analyse("alpha_deg", loop.alpha_deg);
  for (const LoopColumn& column : loop.loads) analyse(column.name, column.values);

  if (a.json) {
    Json j;
    j["file"] = loop.name;
    j["rows"] = n;
    j["phase_source"] = source;
    j["mean_deg"] = source.starts_with("alpha") ? Json(alpha0) : Json(nullptr);
    j["amplitude_deg"] = source.starts_with("alpha") ? Json(alphav) : Json(nullptr);
    Json columns = Json::object();
    for (const auto& [name, h] : results) columns[name] = harmonics_json(h);
    j["harmonics"] = columns;
    print_json(j);
    return kExitOk;
  }
  std::string how;
  if (source == "row") {
    how = "the row index, psi_i = 2 pi i / n from the first row (the report's FOURIER sums)";
  } else if (source == "phase_deg") {
    how = "the phase_deg column";
  } else {
    how = fmt::format("alpha, alpha = {:.6g} + {:.6g} sin(phi) deg ({}), upstroke from the lowest to the highest alpha",
                      alpha0, alphav, mean ? "given" : "estimated from alpha's range");
  }
  command_output() << fmt::format("Loop      {}: {} rows; phase from {}\n", loop.name, n, how);
  command_output() << fmt::format("{:<10} {:>13} {:>13} {:>13} {:>13} {:>13} {:>13}\n", "column", "c0", "s1", "c1", "s2", "c2",
                           "rms beyond");
  for (const auto& [name, h] : results) {
    command_output() << fmt::format("{:<10} {:>13.6g} {:>13.6g} {:>13.6g} {:>13.6g} {:>13.6g} {:>13.4g}\n", name, h.c0, h.s1,
                             h.c1, h.s2, h.c2, h.rms_residual);
  }
  return kExitOk;
}

}  // namespace

Command add_fourier(CLI::App& app) {
  auto args = std::make_shared<FourierArguments>();
  CLI::App* cmd = app.add_subcommand(
      "fourier",
      "Mean, first and second harmonics of each load of a loop file in the motion's phase (least "
      "squares: any number of samples, unevenly spaced): the report's FOURIER program generalised");
  cmd->add_option("loop", args->loop, "Loop file (CSV: alpha_deg, cl, optionally cm, phase_deg, ...)")
      ->required()
      ->type_name("LOOP.csv");
  args->mean.add_to(*cmd, "Mean angle of attack of the motion; default the middle of alpha's range");
  args->amplitude.add_to(*cmd, "Amplitude of the angle of attack; default half alpha's range");
  cmd->add_flag("--row-phase", args->row_phase,
                "The report's FOURIER: the row index as the phase (2 pi i / n from the first row), its sums");
  cmd->add_flag("--json", args->json, "Print the result as one JSON object");
  return {cmd, [args] { return run_fourier(*args); }};
}

}  // namespace stallflutter
