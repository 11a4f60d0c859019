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

constexpr double kTwoPi = 2.0 * std::numbers::pi;

struct LoopArguments {
  CaseInput input;
  NumberOption mean{"--mean-deg", "deg"};
  PositiveOption amplitude{"--amplitude-deg", "deg"};
  PositiveOption frequency{"--reduced-frequency", "k = omega b / U"};
  int cycles = 6;
  int samples = 256;
  double pitch_axis = 0.25;
  double plunge_amplitude = 0.0;
  double plunge_phase_deg = 0.0;
  bool allow_unstable_aero = false;
  std::string model = "time-domain";
  FileOption out{"--out", "FILE.csv", {}};
  std::string plot;
};


std::string motion_line(double mean_deg, double amplitude_deg, double k, double axis, double plunge,
                        double plunge_phase_deg) {
  return fmt::format(
      "# motion: mean_deg={} amplitude_deg={} reduced_frequency={} pitch_axis={} plunge_amplitude={} "
      "plunge_phase_deg={}",
      mean_deg, amplitude_deg, k, axis, plunge, plunge_phase_deg);
}

int run_loop(const LoopArguments& a) {
  const std::optional<double> mean = a.mean.get();
  const double amplitude = *a.amplitude.get();
  const double k = *a.frequency.get();
  if (a.cycles < 1 || a.cycles > kMaxLoopCycles) {
    throw UsageError(fmt::format("--cycles {}: must be an integer from 1 to {}", a.cycles, kMaxLoopCycles));
  }
  if (a.samples < static_cast<int>(kMinimumLoopRows) || a.samples > kMaxLoopSamplesPerCycle) {
    throw UsageError(fmt::format("--samples {}: must be an integer from {} to {}", a.samples, kMinimumLoopRows,
                                 kMaxLoopSamplesPerCycle));
  }
  for (const auto& [flag, v] : {std::pair{"--pitch-axis", a.pitch_axis}, std::pair{"--plunge-amplitude", a.plunge_amplitude},
                                std::pair{"--plunge-phase-deg", a.plunge_phase_deg}}) {
    if (!std::isfinite(v)) throw UsageError(fmt::format("{} {}: must be a finite number", flag, v));
  }
  if (a.model != "time-domain" && a.model != "report") {
    throw UsageError(fmt::format("--model {}: must be time-domain or report", a.model));
  }
  const bool report = a.model == "report";
  const Case c = a.input.load();
  if (report) require_break_point_polar(c, kReportModelNeeds);
  check_outputs({{"CASE", a.input.path}}, {a.out.named(), {"--plot", a.plot}});
  if (!a.plot.empty()) check_plot_target("--plot", a.plot);

  PrescribedMotion motion;
  motion.theta_mean_rad = *mean * kRadPerDeg;
  motion.theta_amplitude_rad = amplitude * kRadPerDeg;
  motion.reduced_frequency = k;
  motion.pitch_axis = a.pitch_axis;
  motion.plunge_amplitude = a.plunge_amplitude;
  motion.plunge_phase_rad = a.plunge_phase_deg * kRadPerDeg;
  const AlphaHarmonic alpha = alpha_harmonic(motion);
  const double lo = alpha.mean - alpha.amplitude(), hi = alpha.mean + alpha.amplitude();
  const AerodynamicsDefinition& aero = c.model.aero;
  const double dc_max = stall_deviation_reach(aero, lo, hi);
  // The closed form is not integrated in time: an inadmissible set cannot blow it up.
  if (!report && !a.allow_unstable_aero && !aero.stall.is_self_damped(dc_max)) {
    throw SolverFailure("loop failed: " + inadmissible_stall_message(aero.stall, dc_max, lo, hi) +
                        ". Use an admissible set, or pass --allow-unstable-aero to compute it anyway");
  }

  LoopResult loop;
  if (report) {
    std::vector<double> phases;
    for (int i = 0; i < a.samples; ++i) phases.push_back(kTwoPi * i / a.samples);
    LoopEvaluationOptions ro;
    ro.model = LoopModel::kReport;
    ro.moment = true;
    const LoopEvaluation e = evaluate_loop(aero, motion, phases, ro);
    if (!e.usable()) throw SolverFailure("loop failed: " + e.message);
    PrescribedMotionSystem kinematics(aero, motion);
    for (std::size_t i = 0; i < phases.size(); ++i) {
      const double alpha_i = kinematics.motion_at(phases[i] / k).alpha;
      loop.samples.push_back({phases[i], alpha_i, e.cl[i], e.cm[i], e.cl[i] - e.cl2[i], e.cl2[i], e.cm[i] - e.cm2[i], e.cm2[i]});
    }
    loop.termination = LoopTermination::kSampled;
  } else {
    LoopOptions options;
    options.cycles = a.cycles;
    options.samples_per_cycle = a.samples;
    loop = compute_loop(aero, motion, options);
  }
  if (!loop.usable()) throw SolverFailure("loop failed: " + loop.message);
  for (const LoopSample& s : loop.samples) {
    if (!std::isfinite(s.cl) || !std::isfinite(s.cm)) {
      throw SolverFailure("loop failed: the loads are not finite (the stall oscillator grew without bound)");
    }
  }

  // How settled the last cycle is: the stall oscillators' Floquet multipliers over one cycle.
  LoopEvaluationOptions eo;
  eo.moment = true;
  const LoopEvaluation floquet = evaluate_loop(aero, motion, {}, eo);
  const double multiplier = std::max(floquet.lift_floquet, floquet.moment_floquet);
  const double transient = std::pow(multiplier, a.cycles - 1);
  std::string settled;
  if (report) {
    settled = "the report's closed form (mean, first and second harmonics, r's frozen at the mean dCz)";
  } else if (dc_max == 0.0) {
    settled = "the motion does not reach the stall: the stall parts are never excited (zero)";
  } else if (!floquet.usable()) {
    settled = "not determined: " + floquet.message;
  } else {
    settled = fmt::format("largest Floquet multiplier of the stall oscillators over a cycle {:.4g}: what is "
                          "left of the start after {} cycles ~ {:.3g}",
                          multiplier, a.cycles - 1, transient);
    if (!(transient < 1e-6)) {
      std::cerr << fmt::format(
          "warning: the last cycle is not settled (Floquet multiplier {:.4g}, {} cycles before it): {}\n",
          multiplier, a.cycles - 1,
          multiplier >= 1.0 ? "the stall oscillator is unstable, the loop grows from cycle to cycle"
                            : "increase --cycles");
    }
  }

  std::vector<double> phase, alpha_rad, cl, cm;
  for (const LoopSample& s : loop.samples) {
    phase.push_back(s.phase_rad);
    alpha_rad.push_back(s.alpha_rad);
    cl.push_back(s.cl);
    cm.push_back(s.cm);
  }
  // The plot first: if gnuplot fails, no loop file is left behind either.
  if (!a.plot.empty()) {
    HysteresisLoop drawn;
    drawn.label = fmt::format("k = {:.4g}, alpha = {:.4g} +- {:.4g} deg", k, alpha.mean * kDegPerRad,
                              alpha.amplitude() * kDegPerRad);
    for (const LoopSample& s : loop.samples) drawn.loads.alpha_deg.push_back(s.alpha_rad * kDegPerRad);
    drawn.loads.cl = cl;
    drawn.loads.cm = cm;
    HysteresisPlot plot;
    plot.title = report ? fmt::format("{}: ONERA loads in prescribed motion, the report's closed form", case_title(c))
                        : fmt::format("{}: ONERA loads in prescribed motion, the last of {} cycles (time domain)",
                                      case_title(c), a.cycles);
    plot.loops.push_back(std::move(drawn));
    plot.static_polar = static_polar_curve(aero, lo, hi);
    plot_hysteresis_loops(a.plot, plot);
  }

  a.out.write([&](std::ostream& os) {
    if (report) {
      os << fmt::format("# stallflutter loop --model report: the report's closed-form ONERA loads of {} in "
                        "prescribed motion, {} samples uniform in phase\n",
                        c.source_path, a.samples);
    } else {
      os << fmt::format("# stallflutter loop: ONERA loads of {} in prescribed motion, the last of {} cycles, "
                        "{} samples uniform in phase\n",
                        c.source_path, a.cycles, a.samples);
    }
    os << "# cl, cm about the quarter chord; 1 = linear part, 2 = stall part; phase_deg is the motion's "
          "phase phi, theta = mean + amplitude sin(phi)\n";
    os << motion_line(*mean, amplitude, k, a.pitch_axis, a.plunge_amplitude, a.plunge_phase_deg) << '\n';
    os << "phase_deg,alpha_deg,cl,cm,cl1,cl2,cm1,cm2\n";
    for (const LoopSample& s : loop.samples) {
      write_csv_row(os, {csv_number(s.phase_rad * kDegPerRad), csv_number(s.alpha_rad * kDegPerRad), csv_number(s.cl),
                         csv_number(s.cm), csv_number(s.cl1), csv_number(s.cl2), csv_number(s.cm1),
                         csv_number(s.cm2)});
    }
  });


  const HarmonicsFit hl = fit_loop_harmonics(phase, cl), hm = fit_loop_harmonics(phase, cm);
  command_output() << fmt::format("Loop              {}: pitch {} + {} sin(phi) deg about {} c{}, k = {}\n", c.source_path,
                           *mean, amplitude, a.pitch_axis,
                           a.plunge_amplitude != 0.0
                               ? fmt::format(", plunge {} b sin(phi + {} deg)", a.plunge_amplitude, a.plunge_phase_deg)
                               : std::string(),
                           k);
  command_output() << fmt::format("Angle of attack   {:.6g} to {:.6g} deg (mean {:.6g}, amplitude {:.6g})\n", lo * kDegPerRad,
                           hi * kDegPerRad, alpha.mean * kDegPerRad, alpha.amplitude() * kDegPerRad);
  command_output() << (report ? fmt::format("Samples           {}, uniform in phase (report model)\n", a.samples)
                       : fmt::format("Samples           {} of cycle {}, uniform in phase\n", a.samples, a.cycles));
  command_output() << fmt::format("Stall deviation   |dC| up to {:.6g} over the loop\n", dc_max);
  command_output() << fmt::format("Settled           {}\n", settled);
  auto range = [](const std::vector<double>& v) {
    return fmt::format("{:.6g} to {:.6g}", *std::min_element(v.begin(), v.end()), *std::max_element(v.begin(), v.end()));
  };
  auto line = [](const HarmonicsFit& f) {
    const LoopHarmonics& h = f.harmonics;
    return fmt::format("c0 {:.6g}, s1 {:.6g}, c1 {:.6g}, s2 {:.6g}, c2 {:.6g}", h.c0, h.s1, h.c1, h.s2, h.c2);
  };
  command_output() << fmt::format("CL                {}; {}\n", range(cl), line(hl));
  command_output() << fmt::format("CM                {}; {}\n", range(cm), line(hm));
  command_output() << fmt::format("Written           {}\n", a.out.path);
  return kExitOk;
}

}  // namespace

Command add_loop(CLI::App& app) {
  auto args = std::make_shared<LoopArguments>();
  CLI::App* cmd = app.add_subcommand(
      "loop",
      "The ONERA loads of the case's aerofoil in prescribed sinusoidal pitch (and plunge) after the "
      "transient: a hysteresis loop file (phase_deg, alpha_deg, cl, cm, cl1, cl2, cm1, cm2)");
  args->input.add_to(*cmd);
  args->mean.add_to(*cmd, "Mean pitch angle");
  args->mean.option->required();
  args->amplitude.add_to(*cmd, "Pitch amplitude");
  args->amplitude.option->required();
  args->frequency.add_to(*cmd, "Reduced frequency");
  args->frequency.option->required();
  cmd->add_option("--cycles", args->cycles, "Cycles integrated from rest; the last is sampled (>= 1)")->capture_default_str();
  cmd->add_option("--samples", args->samples, "Samples of the last cycle, uniform in phase (>= 8)")->capture_default_str();
  cmd->add_option("--pitch-axis", args->pitch_axis, "Pitch axis, chords aft of the leading edge")->capture_default_str();
  cmd->add_option("--plunge-amplitude", args->plunge_amplitude, "Plunge amplitude h / b at the pitch axis (up)")
      ->capture_default_str();
  cmd->add_option("--plunge-phase-deg", args->plunge_phase_deg, "Phase of the plunge ahead of the pitch (deg)")
      ->capture_default_str();
  cmd->add_flag("--allow-unstable-aero", args->allow_unstable_aero,
                "Compute an ONERA stall set whose stall oscillator is not damped by itself (the report's sets)");
  cmd->add_option("--model", args->model,
                  "time-domain (compute_loop: the instantaneous law, integrated) or report (the report's "
                  "frozen-coefficient closed form; break-point polar)")
      ->capture_default_str();
  add_output_option(*cmd, "--out", args->out.path, "The loop file to write ('-': standard output)", "FILE.csv")
      ->required();
  add_output_option(*cmd, "--plot", args->plot,
                    "Draw the loop (CL and CM against alpha, with the static polar) with gnuplot into this PNG "
                    "or SVG file",
                    "FILE.png|FILE.svg");
  return {cmd, [args] { return run_loop(*args); }};
}

}  // namespace stallflutter
