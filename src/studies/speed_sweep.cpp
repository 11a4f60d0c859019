#include "studies/speed_sweep.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <utility>

#include <fmt/format.h>

#include "model/aeroelastic_system.hpp"
#include "model/static_equilibrium.hpp"
#include "numerics/option_checks.hpp"
#include "numerics/parallel_indices.hpp"
#include "studies/strip_simulation.hpp"

namespace stallflutter {

namespace {

/// An end state a run can go on from: the integration ran and did not end at a bound.
bool usable_end_state(const SimulationSummary& s) {
  return !s.final_state.empty() && (s.outcome == Outcome::kDecayed || s.outcome == Outcome::kLimitCycle ||
                                    s.outcome == Outcome::kUnsettled);
}

}  // namespace

bool SweepOptions::IsValid(std::string* why) const {
  if (threads < 0) {
    return refuse(why, fmt::format("SweepOptions::threads = {} must be >= 0 (0: the hardware's)", threads));
  }
  if (!std::isfinite(max_step_s) || max_step_s < 0.0) {
    return refuse(why, fmt::format("SweepOptions::max_step_s = {} must be finite and >= 0 s (0: no bound)", max_step_s));
  }
  if (max_speeds < 1) return refuse(why, fmt::format("SweepOptions::max_speeds = {} must be >= 1", max_speeds));
  return true;
}

const char* to_string(SweepTermination termination) {
  switch (termination) {
    case SweepTermination::kCompleted: return "completed";
    case SweepTermination::kInvalidOptions: return "invalid_options";
  }
  return "unknown";
}

std::string SpeedSweepResult::BriefReport() const {
  if (!usable()) return fmt::format("Speed sweep: {}: {}", to_string(termination), message);
  std::size_t cycles = 0;
  for (const SweepPoint& p : points) cycles += p.summary.outcome == Outcome::kLimitCycle ? 1 : 0;
  return fmt::format("Speed sweep: {}: {} runs, {} limit cycles", to_string(termination), points.size(), cycles);
}

SimulationSummary simulate_continued(const ModelDefinition& definition, double speed_m_s,
                                     const SimulationSummary& previous, const Disturbance& disturbance,
                                     const SimulationOptions& options, bool* continued) {
  AeroelasticSystem system(definition, speed_m_s);
  if (!usable_end_state(previous) || previous.final_state.size() != system.state_size() ||
      !(previous.speed_m_s > 0.0)) {
    if (continued != nullptr) *continued = false;
    return simulate(definition, speed_m_s, disturbance, options);
  }
  if (continued != nullptr) *continued = true;
  SimulationSummary diverged;
  const StaticEquilibrium equilibrium = starting_equilibrium(system, definition, options, diverged);
  if (!equilibrium.found()) return diverged;
  // The state is in tau = U t / b: displacements, lag states and stall parts carry over as they
  // are, derivatives per tau scale with b / U, so that the physical rates (per second) do.
  std::vector<double> y0 = previous.final_state;
  const double rate_scale = previous.speed_m_s / speed_m_s;
  for (const std::size_t i : {system.index_rate(0), system.index_rate(1), system.index_cl2() + 1,
                              system.index_cm2() + 1}) {
    y0[i] *= rate_scale;
  }
  system.set_regions_from_state(0.0, y0);
  SimulationSummary summary = simulate_from_state(system, std::move(y0), equilibrium.q, options);
  summary.equilibrium = equilibrium;
  return summary;
}

SpeedSweepResult run_speed_sweep(const std::vector<double>& speeds, const SweepOptions& sweep, const SweepRun& run) {
  SpeedSweepResult result;
  if (std::string why; !sweep.IsValid(&why)) {
    result.termination = SweepTermination::kInvalidOptions;
    result.message = why;
    return result;
  }
  if (speeds.size() > sweep.max_speeds) {
    result.termination = SweepTermination::kInvalidOptions;
    result.message = fmt::format("{} speeds exceed SweepOptions::max_speeds = {}", speeds.size(), sweep.max_speeds);
    return result;
  }
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [start] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  const std::size_t total = speeds.size();
  result.message = fmt::format("{} speeds run", total);
  std::vector<SweepPoint>& points = result.points;
  points.resize(total);

  if (sweep.continue_from_previous || worker_count(sweep.threads, total) == 1) {
    for (std::size_t i = 0; i < total; ++i) {
      SweepPoint& p = points[i];
      p.speed_m_s = speeds[i];
      run(p, sweep.continue_from_previous && i > 0 ? &points[i - 1] : nullptr);
      if (sweep.progress) sweep.progress(i + 1, total, elapsed());
    }
    return result;
  }

  // A pool of workers taking the next speed until none is left; each writes only its own
  // points, so the order and the results do not depend on the scheduling.
  std::size_t done = 0;
  for_each_index_in_parallel(
      total, worker_count(sweep.threads, total),
      [&](std::size_t i) {
        points[i].speed_m_s = speeds[i];
        run(points[i], nullptr);
      },
      [&](std::size_t) {
        ++done;
        if (sweep.progress) sweep.progress(done, total, elapsed());
      });
  return result;
}

SpeedSweepResult sweep_time_domain(const ModelDefinition& definition, const std::vector<double>& speeds,
                                   const Disturbance& disturbance, const SimulationOptions& options,
                                   const SweepOptions& sweep) {
  SimulationOptions run_options = options;
  run_options.progress = {};  // called from the workers otherwise; the sweep reports its own
  auto options_at = [&](double speed_m_s) {
    SimulationOptions o = run_options;
    if (sweep.max_step_s > 0.0) o.cvode.max_step = sweep.max_step_s * speed_m_s / definition.semi_chord_m();
    return o;
  };
  return run_speed_sweep(speeds, sweep, [&](SweepPoint& p, const SweepPoint* previous) {
    if (previous != nullptr) {
      p.summary = simulate_continued(definition, p.speed_m_s, previous->summary, disturbance, options_at(p.speed_m_s),
                                     &p.continued);
    } else {
      p.summary = simulate(definition, p.speed_m_s, disturbance, options_at(p.speed_m_s));
    }
    if (sweep.stability && p.summary.outcome == Outcome::kLimitCycle) {
      p.stability = floquet_multipliers(definition, p.speed_m_s, p.summary.cycle);
    }
  });
}

SpeedSweepResult sweep_time_domain(const ModelDefinition& definition, const StripStructure& structure,
                                   const std::vector<double>& speeds, const Disturbance& disturbance,
                                   const SimulationOptions& options, const SweepOptions& sweep) {
  SimulationOptions run_options = options;
  run_options.progress = {};
  return run_speed_sweep(speeds, sweep, [&](SweepPoint& p, const SweepPoint* previous) {
    SimulationOptions o = run_options;
    if (sweep.max_step_s > 0.0) o.cvode.max_step = sweep.max_step_s * p.speed_m_s / structure.semi_chord_m;
    StripRunOptions strip;
    strip.stability = sweep.stability;
    if (previous != nullptr && usable_end_state(previous->summary) && previous->summary.speed_m_s > 0.0) {
      strip.start_state = previous->summary.final_state;
      strip.start_state_speed_m_s = previous->summary.speed_m_s;
    }
    StripRun run = simulate_strip(definition, structure, p.speed_m_s, disturbance, o, strip);
    p.continued = run.started() && !strip.start_state.empty();
    p.summary = std::move(run.summary);
    if (!run.started()) {
      p.summary.outcome = Outcome::kFailed;
      p.summary.termination = run.message;
    }
    // The histories the strip run records for its amplitudes are not the sweep's.
    p.summary.history = {};
    p.summary.history_states = {};
    p.stability = std::move(run.stability);
  });
}

}  // namespace stallflutter
