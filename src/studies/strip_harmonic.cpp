#include "studies/strip_harmonic.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "numerics/angles.hpp"
#include "numerics/option_checks.hpp"

namespace stallflutter {

bool StripHbnClimbOptions::IsValid(std::string* why) const {
  if (harmonics < 1) return refuse(why, fmt::format("StripHbnClimbOptions::harmonics = {} must be >= 1", harmonics));
  if (max_iterations < 1) {
    return refuse(why, fmt::format("StripHbnClimbOptions::max_iterations = {} must be >= 1", max_iterations));
  }
  if (cycle_samples < 8 || cycle_samples < 2 * (harmonics + 1)) {
    return refuse(why, fmt::format("StripHbnClimbOptions::cycle_samples = {} must be >= 8 and >= 2 (harmonics + 1) = {}",
                                   cycle_samples, 2 * (harmonics + 1)));
  }
  return run.IsValid(why);
}

const char* to_string(StripHbnClimbTermination termination) {
  switch (termination) {
    case StripHbnClimbTermination::kConverged: return "converged";
    case StripHbnClimbTermination::kNoLimitCycle: return "no_limit_cycle";
    case StripHbnClimbTermination::kNotConverged: return "not_converged";
    case StripHbnClimbTermination::kInvalidOptions: return "invalid_options";
  }
  return "unknown";
}

std::string StripHbnClimb::BriefReport() const {
  return fmt::format("Strip HB-N from the time domain: {}: {}", to_string(termination), message);
}

StripHbnClimb strip_hbn_from_time_domain(const ModelDefinition& definition, const StripStructure& structure,
                                         double speed_m_s, const Disturbance& disturbance,
                                         const SimulationOptions& simulation, const StripHbnClimbOptions& options) {
  if (std::string why; !options.IsValid(&why)) {
    StripHbnClimb out;
    out.message = why;
    return out;
  }
  StripRun run = simulate_strip(definition, structure, speed_m_s, disturbance, simulation, options.run);
  return strip_hbn_from_run(definition, structure, speed_m_s, std::move(run), simulation, options);
}

StripHbnClimb strip_hbn_from_run(const ModelDefinition& definition, const StripStructure& structure, double speed_m_s,
                                 StripRun run, const SimulationOptions& simulation,
                                 const StripHbnClimbOptions& options) {
  StripHbnClimb out;
  out.run = std::move(run);
  if (std::string why; !options.IsValid(&why)) {
    out.message = why;
    return out;
  }
  out.termination = StripHbnClimbTermination::kNoLimitCycle;
  if (!out.run.started()) {
    out.message = fmt::format("no starting point for the harmonic balance at {:g} m/s: the time domain did not start: {}",
                              speed_m_s, out.run.message);
    return out;
  }
  const SimulationSummary& summary = out.run.summary;
  if (summary.outcome != Outcome::kLimitCycle) {
    out.message = fmt::format("no starting point for the harmonic balance at {:g} m/s: the time domain {}: {}; "
                              "HB-N starts from a settled limit cycle",
                              speed_m_s, to_string(summary.outcome), summary.termination);
    return out;
  }
  StripAeroelasticSystem system(structure, definition.aero, definition.root_angle_rad, speed_m_s);
  SimulationOptions sampling = simulation;
  sampling.progress = {};
  out.samples = strip_cycle_samples(system, summary.cycle.samples, sampling, options.cycle_samples);
  if (!out.samples.usable) {
    out.message = "no starting point for the harmonic balance: " + out.samples.message;
    return out;
  }

  // Climb N = 1, 2, 4, ... to the asked harmonics: each start is the last solution, padded.
  std::vector<int> ladder;
  for (int n = 1; n < options.harmonics; n *= 2) ladder.push_back(n);
  ladder.push_back(options.harmonics);
  for (std::size_t i = 0; i < ladder.size(); ++i) {
    HbnOptions hbn;
    hbn.harmonics = ladder[i];
    hbn.max_iterations = options.max_iterations;
    StripHarmonicBalance hb(structure, definition.aero, definition.root_angle_rad, speed_m_s, hbn);
    if (std::string why; !hb.valid(&why)) {
      out.termination = StripHbnClimbTermination::kInvalidOptions;
      out.message = why;
      return out;
    }
    hb.set_monitor_station(out.run.monitor_station);
    const StripHbnSolution start = i == 0 ? hb.guess_from_samples(out.samples) : out.climb.back().solution.resized(ladder[i]);
    out.climb.push_back(hb.solve(start));
    if (!out.climb.back().converged()) {
      out.termination = StripHbnClimbTermination::kNotConverged;
      out.message = fmt::format("{}: {}", out.climb.back().BriefReport(),
                                i == 0 ? std::string("from the time domain's cycle")
                                       : fmt::format("from the converged HB-{}", ladder[i - 1]));
      return out;
    }
  }
  out.termination = StripHbnClimbTermination::kConverged;
  out.message = fmt::format("HB-{} converged, climbing from HB-1 in {} rungs", options.harmonics, ladder.size());
  return out;
}

namespace {

double relative(double value, double reference) { return (value - reference) / reference; }

}  // namespace

std::string StripCrosscheckResult::BriefReport() const {
  if (!usable()) return fmt::format("Strip cross-check: {}: {}", to_string(termination), message);
  if (!hb_available) {
    return fmt::format("Strip cross-check: {} at {:.6g} m/s: HB-N unavailable: {}", to_string(termination),
                       hbn.run.summary.speed_m_s, message);
  }
  return fmt::format("Strip cross-check: {} at {:.6g} m/s: HB-{} {:+.2e} in frequency, {:+.2e} in the worst modal "
                     "amplitude, {:+.2e} in the monitor station's alpha amplitude",
                     to_string(termination), hbn.run.summary.speed_m_s, hbn.final().solution.harmonics,
                     frequency_difference, worst_modal_amplitude_difference, monitor_alpha_amplitude_difference);
}

StripCrosscheckResult run_strip_crosscheck(const ModelDefinition& definition, const StripStructure& structure,
                                           double speed_m_s, const Disturbance& disturbance,
                                           const CrosscheckOptions& options) {
  StripCrosscheckResult out;
  if (std::string why; !options.IsValid(&why)) {
    out.message = why;
    return out;
  }
  const SimulationOptions sim = crosscheck_simulation_options(options.simulation);
  StripHbnClimbOptions climb;
  climb.harmonics = options.harmonics;
  climb.max_iterations = HbnOptions{}.max_iterations;
  climb.cycle_samples = std::max(sim.harmonic_samples, 2 * (options.harmonics + 1));
  climb.run.stability = options.stability;
  if (std::string why; !climb.IsValid(&why)) {
    out.message = why;
    return out;
  }
  out.hbn = strip_hbn_from_time_domain(definition, structure, speed_m_s, disturbance, sim, climb);
  out.termination = CrosscheckTermination::kNoLimitCycle;
  if (out.hbn.termination == StripHbnClimbTermination::kNoLimitCycle) {
    const SimulationSummary& td = out.hbn.run.summary;
    out.message = out.hbn.run.started() && td.outcome != Outcome::kLimitCycle
                      ? fmt::format("no limit cycle at {:.6g} m/s to cross-check: the time domain {} ({})", speed_m_s,
                                    to_string(td.outcome), td.termination)
                      : out.hbn.message;
    return out;
  }
  if (out.hbn.termination == StripHbnClimbTermination::kInvalidOptions) {
    out.termination = CrosscheckTermination::kInvalidOptions;
    out.message = out.hbn.message;
    return out;
  }

  // The time domain's description: its samples' Fourier coefficients to N harmonics (the
  // guess of HB-N at N, before any solve), and the monitor station's alpha from them.
  HbnOptions hbn_options;
  hbn_options.harmonics = options.harmonics;
  StripHarmonicBalance hb(structure, definition.aero, definition.root_angle_rad, speed_m_s, hbn_options);
  out.monitor_station = out.hbn.run.monitor_station;
  const StripHbnSolution td = hb.guess_from_samples(out.hbn.samples);
  if (td.q.empty()) {
    out.message = fmt::format("the limit cycle at {:.6g} m/s cannot be described: its samples resolve no harmonic",
                              speed_m_s);
    return out;
  }
  out.td_frequency_hz = out.hbn.run.summary.cycle.frequency_hz;
  for (const FourierCoefficients& q : td.q) {
    out.td_modal_means.push_back(q[0]);
    out.td_modal_amplitudes.push_back(std::hypot(q[1], q[2]));
  }
  const FourierCoefficients alpha = hb.alpha_coefficients(td)[static_cast<std::size_t>(out.monitor_station)];
  out.td_monitor_alpha_amplitude_deg = std::hypot(alpha[1], alpha[2]) * kDegPerRad;
  out.termination = CrosscheckTermination::kCompared;
  if (!out.hbn.converged()) {
    out.message = "HB-N did not converge: " + out.hbn.message;
    return out;
  }
  const StripHbnResult& r = out.hbn.final();
  out.hb_available = true;
  out.hb_frequency_hz = r.frequency_hz;
  out.hb_monitor_alpha_amplitude_deg = r.monitor_alpha_amplitude_deg;
  out.hb_modal_amplitudes = r.modal_amplitudes;
  for (const FourierCoefficients& q : r.solution.q) out.hb_modal_means.push_back(q[0]);
  out.frequency_difference = relative(out.hb_frequency_hz, out.td_frequency_hz);
  out.monitor_alpha_amplitude_difference =
      relative(out.hb_monitor_alpha_amplitude_deg, out.td_monitor_alpha_amplitude_deg);
  for (std::size_t k = 0; k < out.hb_modal_amplitudes.size(); ++k) {
    out.modal_amplitude_differences.push_back(relative(out.hb_modal_amplitudes[k], out.td_modal_amplitudes[k]));
    if (std::abs(out.modal_amplitude_differences.back()) > std::abs(out.worst_modal_amplitude_difference)) {
      out.worst_modal_amplitude_difference = out.modal_amplitude_differences.back();
    }
  }
  return out;
}

}  // namespace stallflutter
