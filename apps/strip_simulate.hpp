#pragma once
/// @file
/// `simulate` on a strip-theory case (aero.spanwise = "strip"; docs/commands.md): the run is
/// the library's simulate_strip (studies/strip_simulation.hpp); here its outputs: the history
/// with every mode and the angle of attack at the tip and the monitor station, the JSON with
/// per-mode and per-station amplitudes, the stability of a settled cycle.

#include <cstddef>
#include <iosfwd>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "case_file.hpp"
#include "simulation/time_simulation.hpp"
#include "studies/strip_simulation.hpp"

namespace stallflutter {

/// Runs `c` (with c.strip set) at `speed_m_s`: simulate_strip (studies/strip_simulation.hpp)
/// with the stability of a settled cycle (run_options.stability is set; its snapshot requests
/// are kept). Throws UsageError for a disturbance the strip run does not take (an impulse; q2
/// with one mode), naming the case file and the key, and SolverFailure for inadmissible
/// aerodynamics; no static equilibrium is the outcome "diverged".
StripRun simulate_strip_case(const Case& c, double speed_m_s, SimulationOptions options,
                             StripRunOptions run_options = {});

/// What `--stations-out FILE --stations-at WHEN` asks for: WHEN is "end" (the default: the state
/// the run ended in), "cycle" (every history row of the settled cycle's last period; refused
/// after a run that did not settle) or comma-separated times in s.
struct StationsRequest {
  std::string path;  ///< empty: no span-wise output
  std::vector<double> times_s;
  bool settled_cycle = false;

  [[nodiscard]] bool at_end() const { return times_s.empty() && !settled_cycle; }
};
/// Parses --stations-at: throws UsageError naming the option, the value and what is allowed
/// (end, cycle, or times in [0, duration_s] s).
StationsRequest parse_stations_at(const std::string& path, const std::string& when, double duration_s);

/// The history CSV of a strip run: the two-mode columns (kHistoryCsvHeader; alpha, CL, CM, h and
/// theta those of the monitor station), then q3..qn, q3_rate_per_s..qn_rate_per_s,
/// alpha_tip_deg and alpha_monitor_deg.
void write_strip_history_csv(std::ostream& out, const StripRun& run);

/// The strip history's columns after kHistoryCsvHeader's: q3..qn, q3_rate_per_s..qn_rate_per_s
/// (1/s), alpha_tip_deg and alpha_monitor_deg (deg).
std::vector<std::string> strip_history_extra_names(const StripRun& run);

/// Row `row` of those columns into `values` (cleared first), in their order.
void strip_history_extra_values(const StripRun& run, std::size_t row, std::vector<double>& values);

/// Half the peak-to-peak range of each mode (q1..qn) and of each station's alpha (deg) over the
/// history rows of the last period of a settled cycle, or of the last quarter of the run
/// otherwise (the history's resolution: its output interval).
struct StripAmplitudes {
  std::vector<double> modal, station_alpha_deg;
};
StripAmplitudes strip_amplitudes(const StripRun& run);

/// `--stations-out`: one row per snapshot and station, root to tip:
/// t_s,station,xi,y_m,alpha_deg,cl,cm,stalled,alpha_amplitude_deg — alpha, CL, CM (quarter chord)
/// and the stalled flag at the snapshot's time, and the station's alpha amplitude as
/// strip_amplitudes measures it. The snapshots are the run's (StripRun::snapshots) unless
/// `at_end`: then the state the run ended in (for a limit cycle, the point of the settled cycle
/// where it stopped), at t_s = the run's end time.
void write_strip_stations_csv(std::ostream& out, const StripRun& run, bool at_end);

/// simulation_json of the run plus strip_modes, strip_stations, stations_xi, monitor_station_xi,
/// modal_amplitudes (q1..qn), station_alpha_amplitudes_deg and the strip equilibrium as
/// static_equilibrium {found, q, message}; q1_amplitude, q2_amplitude are the first two modes'.
nlohmann::ordered_json strip_simulation_json(const StripRun& run);

/// `simulate`'s strip branch: runs, writes --out (write_strip_history_csv) and --plot (the
/// monitor station's history), prints the report or the JSON; exit code as `simulate`'s.
/// A settled cycle's stability is printed as the two-mode run's (stability_line) and in the JSON
/// (simulation_json's stability).
int run_strip_simulate(const Case& c, double speed_m_s, const SimulationOptions& options, const std::string& out,
                       const std::string& plot, const StationsRequest& stations, bool json);

}  // namespace stallflutter
