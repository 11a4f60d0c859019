#include "strip_hb.hpp"

#include <fmt/format.h>

#include <iostream>
#include <ostream>
#include <vector>

#include <nlohmann/json.hpp>

#include "json_output.hpp"
#include "strip_simulate.hpp"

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
  const StripRun run = simulate_strip_case(c, request.speed_m_s, options);
  progress.clear();
  if (run.summary.outcome != Outcome::kLimitCycle) {
    throw SolverFailure(fmt::format("no starting point for the harmonic balance at {:g} m/s: the time domain {}: {}; "
                                    "HB-N starts from a settled limit cycle",
                                    request.speed_m_s, to_string(run.summary.outcome), run.summary.termination));
  }
  const StripStructure& structure = *c.strip;
  StripAeroelasticSystem system(structure, c.model.aero, c.model.root_angle_rad, request.speed_m_s);
  options.progress = {};
  const StripCycleSamples samples = strip_cycle_samples(system, run.summary.cycle.samples, options, 256);
  if (!samples.usable) throw SolverFailure("no starting point for the harmonic balance: " + samples.message);

  // Climb N = 1, 2, 4, ... to the asked harmonics: each start is the last solution, padded.
  std::vector<int> ladder;
  for (int n = 1; n < request.harmonics; n *= 2) ladder.push_back(n);
  ladder.push_back(request.harmonics);
  StripHbnResult result;
  for (std::size_t i = 0; i < ladder.size(); ++i) {
    HbnOptions hbn;
    hbn.harmonics = ladder[i];
    hbn.max_iterations = request.max_iterations;
    StripHarmonicBalance hb(structure, c.model.aero, c.model.root_angle_rad, request.speed_m_s, hbn);
    std::string why;
    if (!hb.valid(&why)) throw UsageError(why);
    hb.set_monitor_station(run.monitor_station);
    const StripHbnSolution start = i == 0 ? hb.guess_from_samples(samples) : result.solution.resized(ladder[i]);
    result = hb.solve(start);
    if (!result.converged()) {
      throw SolverFailure(fmt::format("harmonic balance failed: {}: {}", result.BriefReport(),
                                      i == 0 ? "from the time domain's cycle"
                                             : fmt::format("from the converged HB-{}", ladder[i - 1])));
    }
  }
  out.write([&](std::ostream& os) {
    os << "station,xi,alpha_mean_deg,alpha_amplitude_deg\n";
    for (int s = 0; s < structure.station_count(); ++s) {
      write_csv_row(os, {std::to_string(s + 1), csv_number(structure.xi[s]),
                         csv_number(result.station_alpha_mean_deg[static_cast<std::size_t>(s)]),
                         csv_number(result.station_alpha_amplitude_deg[static_cast<std::size_t>(s)])});
    }
  });
  if (request.json) {
    print_json(strip_hb_json(result, structure.xi, run.summary.cycle.frequency_hz));
  } else {
    std::cout << result.FullReport();
    std::cout << fmt::format("Time domain       frequency {:.8g} Hz (the starting cycle)\n", run.summary.cycle.frequency_hz);
  }
  return kExitOk;
}

}  // namespace stallflutter
