#include "studies/strip_simulation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <span>

#include "numerics/angles.hpp"
#include "numerics/option_checks.hpp"

namespace stallflutter {

bool StripRunOptions::IsValid(std::string* why) const {
  if (!floquet.IsValid(why)) return false;
  if (!start_state.empty()) {
    if (!std::all_of(start_state.begin(), start_state.end(), [](double v) { return std::isfinite(v); })) {
      return refuse(why, "StripRunOptions::start_state must be finite");
    }
    if (!(start_state_speed_m_s > 0.0) || !std::isfinite(start_state_speed_m_s)) {
      return refuse(why, fmt::format("StripRunOptions::start_state_speed_m_s = {} must be positive and finite with "
                                     "a start_state",
                                     start_state_speed_m_s));
    }
  }
  for (double t : snapshot_times_s) {
    if (!(t >= 0.0) || !std::isfinite(t)) {
      return refuse(why, fmt::format("StripRunOptions::snapshot_times_s holds {} s: every time must be finite and >= 0", t));
    }
  }
  return true;
}

const char* to_string(StripRunStatus status) {
  switch (status) {
    case StripRunStatus::kRan: return "ran";
    case StripRunStatus::kImpulseDisturbance: return "impulse_disturbance";
    case StripRunStatus::kSecondModeDisturbance: return "second_mode_disturbance";
    case StripRunStatus::kInadmissibleAero: return "inadmissible_aero";
    case StripRunStatus::kInvalidOptions: return "invalid_options";
  }
  return "unknown";
}

StripRun simulate_strip(const ModelDefinition& definition, const StripStructure& structure, double speed_m_s,
                        const Disturbance& d, SimulationOptions options, const StripRunOptions& run_options) {
  StripRun run;
  auto refused = [&](StripRunStatus status, std::string why) {
    run.status = status;
    run.message = std::move(why);
    run.summary.speed_m_s = speed_m_s;
    run.summary.termination = run.message;  // outcome kFailed: the run did not start
    return run;
  };
  if (std::string why; !run_options.IsValid(&why)) return refused(StripRunStatus::kInvalidOptions, why);
  const bool continued = !run_options.start_state.empty();
  if (!continued && d.impulse_q_rate_per_s.squaredNorm() > 0.0) {
    return refused(StripRunStatus::kImpulseDisturbance,
                   "disturbance.impulse_q1_rate_per_s / impulse_q2_rate_per_s: an impulse is not supported with strip "
                   "theory (aero.spanwise = \"strip\") yet; use the initial rates disturbance.q1_rate_per_s, "
                   "q2_rate_per_s");
  }
  const int n = structure.mode_count();
  if (!continued && n < 2 && (d.q[1] != 0.0 || d.q_rate_per_s[1] != 0.0)) {
    return refused(StripRunStatus::kSecondModeDisturbance,
                   "disturbance.q2 / q2_rate_per_s: the strip structure has 1 mode");
  }
  // The stall oscillator's admissibility depends on the aerodynamics alone: asked of the
  // aerodynamics on the default (two-mode) structure.
  if (!options.allow_unstable_aero) {
    ModelDefinition aero_only;
    aero_only.aero = definition.aero;
    aero_only.aero.spanwise = SpanwiseKind::kReferenceStation;
    if (std::string why = check_admissibility(aero_only, options); !why.empty()) {
      return refused(StripRunStatus::kInadmissibleAero, why);
    }
  }
  options.record_history = true;
  run.modes = n;
  run.stations = structure.station_count();
  run.xi = structure.xi;
  run.tip_station = run.stations - 1;
  run.monitor_station = nearest_strip_station(structure, definition.aero.strip_monitor_xi);

  StripAeroelasticSystem system(structure, definition.aero, definition.root_angle_rad, speed_m_s);
  if (continued && run_options.start_state.size() != system.state_size()) {
    return refused(StripRunStatus::kInvalidOptions,
                   fmt::format("StripRunOptions::start_state has {} components, the strip system {}",
                               run_options.start_state.size(), system.state_size()));
  }
  if (!continued) system.set_gust(d.gust);
  system.set_monitor_station(static_cast<std::size_t>(run.monitor_station));
  run.equilibrium.q = Eigen::VectorXd::Zero(n);
  run.equilibrium.found = true;
  run.equilibrium.message = "the undeformed wing (simulation.start = \"undeformed\")";
  if (options.start_from_equilibrium) {
    run.equilibrium = strip_static_equilibrium(system, Eigen::VectorXd::Zero(n));
    if (!run.equilibrium.found) {
      run.summary.speed_m_s = speed_m_s;
      run.summary.outcome = Outcome::kDiverged;
      run.summary.termination = "statically diverged: no static equilibrium of strip theory: " + run.equilibrium.message;
      return run;
    }
  }
  const double s_per_tau = system.seconds_per_tau();
  std::vector<double> y0;
  std::vector<double> break_points;
  if (continued) {
    // The state is in tau = U t / b: displacements and lag states carry over, derivatives per
    // tau scale with b / U so that the physical rates do.
    y0 = run_options.start_state;
    const double rate_scale = run_options.start_state_speed_m_s / speed_m_s;
    for (int k = 0; k < n; ++k) y0[system.index_rate(static_cast<std::size_t>(k))] *= rate_scale;
    for (int s = 0; s < run.stations; ++s) {
      y0[system.index_cl2(static_cast<std::size_t>(s)) + 1] *= rate_scale;
      y0[system.index_cm2(static_cast<std::size_t>(s)) + 1] *= rate_scale;
    }
  } else {
    y0 = system.steady_state(run.equilibrium.q);
    for (int i = 0; i < std::min(n, 2); ++i) {
      y0[system.index_q(i)] += d.q[i];
      y0[system.index_rate(i)] += d.q_rate_per_s[i] * s_per_tau;
    }
    if (d.gust.duration_s > 0.0 && d.gust.peak_velocity_m_s != 0.0) {
      break_points = {d.gust.start_s, d.gust.start_s + d.gust.duration_s};
    }
  }
  system.set_regions_from_state(0.0, y0);
  run.summary = simulate_from_state(system, std::move(y0), run.equilibrium.q, options, break_points);

  // Every station's alpha at every history row.
  const std::size_t size = system.state_size(), rows = run.summary.history.size();
  run.station_alpha_deg.resize(rows * static_cast<std::size_t>(run.stations));
  for (std::size_t r = 0; r < rows && run.summary.history_states.size() == rows * size; ++r) {
    const std::span<const double> y(run.summary.history_states.data() + r * size, size);
    const std::span<double> alpha(run.station_alpha_deg.data() + r * run.stations, run.stations);
    system.station_alphas(run.summary.history[r].tau, y, alpha);
    for (double& a : alpha) a *= kDegPerRad;
  }
  run.span_m = structure.span_m;
  if (rows > 0 && run.summary.history_states.size() == rows * size) {
    auto snapshot_of_row = [&](std::size_t r) {
      StripSnapshot snap;
      snap.t_s = run.summary.history[r].t_s;
      const double tau = run.summary.history[r].tau;
      const std::span<const double> y(run.summary.history_states.data() + r * size, size);
      system.set_regions_from_state(tau, y);
      snap.stations.resize(static_cast<std::size_t>(run.stations));
      system.station_outputs(tau, y, snap.stations);
      run.snapshots.push_back(std::move(snap));
    };
    const double t_last = run.summary.history.back().t_s;
    for (double t : run_options.snapshot_times_s) {
      if (t > t_last) continue;
      // The rows are ascending in time: the nearest is the first at or after t, or the one before.
      const auto after = std::lower_bound(run.summary.history.begin(), run.summary.history.end(), t,
                                          [](const HistoryRow& h, double time) { return h.t_s < time; });
      std::size_t r = static_cast<std::size_t>(after - run.summary.history.begin());
      if (r > 0 && (r == rows || t - run.summary.history[r - 1].t_s <= run.summary.history[r].t_s - t)) --r;
      snapshot_of_row(r);
    }
    if (run_options.snapshot_settled_cycle && run.summary.outcome == Outcome::kLimitCycle) {
      const double from = t_last - run.summary.cycle.period_s;
      for (std::size_t r = 0; r < rows; ++r) {
        if (run.summary.history[r].t_s >= from) snapshot_of_row(r);  // the rows strip amplitudes use
      }
    }
  }
  if (!run.summary.final_state.empty()) {
    const double tau_end = run.summary.end_time_s / s_per_tau;
    system.set_regions_from_state(tau_end, run.summary.final_state);
    run.final_stations.resize(static_cast<std::size_t>(run.stations));
    system.station_outputs(tau_end, run.summary.final_state, run.final_stations);
  }
  // The settled cycle's stability, on the run's own system (its gust, if any, long over).
  if (run_options.stability && run.summary.outcome == Outcome::kLimitCycle) {
    const SettledSamples& samples = run.summary.cycle.samples;
    if (samples.state_at_tau0.empty() || !(samples.period_tau > 0.0)) {
      FloquetResult none;
      none.message = "floquet_multipliers: the limit cycle carries no settled samples (not a settled run?)";
      run.stability = none;
    } else {
      FloquetOptions floquet = run_options.floquet;
      floquet.start_tau = samples.tau0;
      run.stability = floquet_multipliers(system, samples.state_at_tau0, samples.period_tau, floquet);
    }
  }
  return run;
}

}  // namespace stallflutter
