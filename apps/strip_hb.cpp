#include "strip_hb.hpp"

#include <fmt/format.h>

#include <iostream>
#include <ostream>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "command_context.hpp"
#include "json_output.hpp"
#include "strip_simulate.hpp"
#include "studies/strip_harmonic.hpp"

namespace stallflutter {

namespace {

nlohmann::ordered_json strip_hb_json(const StripHbnResult& r, const Eigen::VectorXd& xi, double td_frequency_hz) {
  nlohmann::ordered_json j;
  j["converged"] = r.converged();
  j["termination"] = to_string(r.termination);
  j["message"] = r.message;
  j["harmonics"] = r.solution.harmonics;
  j["iterations"] = r.iterations;
  j["residual_norm"] = finite_or_null(r.residual_norm);
  const bool ok = r.converged();
  auto value = [&](double x) { return ok ? nlohmann::ordered_json(x) : nlohmann::ordered_json(); };
  auto array = [&](const std::vector<double>& x) { return ok ? nlohmann::ordered_json(x) : nlohmann::ordered_json(); };
  j["speed_m_s"] = r.speed_m_s;
  j["frequency_hz"] = value(r.frequency_hz);
  j["reduced_frequency"] = value(r.solution.omega);
  j["strip_modes"] = r.solution.q.size();
  j["strip_stations"] = r.solution.cl2.size();
  j["phase_mode"] = r.solution.phase_mode + 1;
  j["q1_amplitude"] = value(r.modal_amplitudes.empty() ? 0.0 : r.modal_amplitudes[0]);
  j["q2_amplitude"] = value(r.modal_amplitudes.size() < 2 ? 0.0 : r.modal_amplitudes[1]);
  std::vector<double> means;
  for (const FourierCoefficients& q : r.solution.q) means.push_back(q[0]);
  j["modal_means"] = array(means);
  j["modal_amplitudes"] = array(r.modal_amplitudes);
  j["stations_xi"] = std::vector<double>(xi.data(), xi.data() + xi.size());
  j["station_alpha_means_deg"] = array(r.station_alpha_mean_deg);
  j["station_alpha_amplitudes_deg"] = array(r.station_alpha_amplitude_deg);
  j["tip_alpha_amplitude_deg"] = value(r.tip_alpha_amplitude_deg);
  j["monitor_station_xi"] = xi[r.monitor_station];
  j["monitor_alpha_amplitude_deg"] = value(r.monitor_alpha_amplitude_deg);
  j["time_domain_frequency_hz"] = td_frequency_hz;
  return j;
}

}  // namespace

int run_strip_hb(const Case& c, const StripHbRequest& request, const FileOption& out) {
  SimulationOptions options = simulation_options_at(c, request.speed_m_s);
  options.allow_unstable_aero = request.allow_unstable_aero;
  ProgressLine progress;
  options.progress = progress.callback();
  StripRun run = simulate_strip_case(c, request.speed_m_s, options);
  progress.clear();
  StripHbnClimbOptions climb_options;
  climb_options.harmonics = request.harmonics;
  climb_options.max_iterations = request.max_iterations;
  const StripHbnClimb climb =
      strip_hbn_from_run(c.model, *c.strip, request.speed_m_s, std::move(run), options, climb_options);
  switch (climb.termination) {
    case StripHbnClimbTermination::kConverged: break;
    case StripHbnClimbTermination::kInvalidOptions: throw UsageError(climb.message);
    case StripHbnClimbTermination::kNoLimitCycle: throw SolverFailure(climb.message);
    case StripHbnClimbTermination::kNotConverged: throw SolverFailure("harmonic balance failed: " + climb.message);
  }
  const StripStructure& structure = *c.strip;
  const StripHbnResult& result = climb.final();
  out.write([&](std::ostream& os) {
    os << "station,xi,alpha_mean_deg,alpha_amplitude_deg\n";
    for (int s = 0; s < structure.station_count(); ++s) {
      write_csv_row(os, {std::to_string(s + 1), csv_number(structure.xi[s]),
                         csv_number(result.station_alpha_mean_deg[static_cast<std::size_t>(s)]),
                         csv_number(result.station_alpha_amplitude_deg[static_cast<std::size_t>(s)])});
    }
  });
  if (request.json) {
    print_json(strip_hb_json(result, structure.xi, climb.run.summary.cycle.frequency_hz));
  } else {
    command_output() << result.FullReport();
    command_output() << fmt::format("Time domain       frequency {:.8g} Hz (the starting cycle)\n", climb.run.summary.cycle.frequency_hz);
  }
  return kExitOk;
}

}  // namespace stallflutter
