#pragma once
/// @file
/// One time-domain run of strip theory (aero.spanwise = "strip"; issue 11): the strategy of
/// `simulate` on a strip case, in the library so that the command line, the sweep and the
/// validation get the same answer. No I/O.
///
/// The StripAeroelasticSystem of the structure at the speed, started from its static equilibrium
/// (strip_static_equilibrium; or the undeformed wing with start_from_equilibrium = false),
/// disturbed as the two-mode run is (Disturbance::q and q_rate_per_s added to the first two
/// modes, the rates converted to tau), integrated by simulate_from_state with the history
/// recorded; then every station's alpha at every history row, every station's loads at the end,
/// and the Floquet multipliers of a settled limit cycle (floquet_multipliers of the strip system
/// through LimitCycle::samples.state_at_tau0 over samples.period_tau).

#include <Eigen/Dense>

#include <optional>
#include <string>
#include <vector>

#include "model/model_definition.hpp"
#include "model/strip_aeroelastic_system.hpp"
#include "model/strip_structure.hpp"
#include "simulation/time_simulation.hpp"
#include "stability/floquet.hpp"

namespace stallflutter {

/// The FloquetOptions of a strip run: the defaults with krylov.count = 1 (the largest nontrivial
/// multiplier decides the verdict), krylov.max_dimension = 60 and krylov.residual_tolerance =
/// 1e-6. Strip theory's J v are directional differences of f, whose noise leaves the Ritz
/// residuals a floor: on the 16-station wing at 12 m/s (88 states) the largest multiplier has
/// settled to 2e-8 by 10 products, with its residual at 3e-7, which then falls by 2 in 27 more
/// products (1e-8 took 37). At 1e-6: 10 products, |mu| within 1.9e-8 of the full monodromy's,
/// 63 ms against 241 ms (bench/floquet_bench.cpp, BM_Strip*).
inline FloquetOptions strip_floquet_defaults() {
  FloquetOptions f;
  f.krylov.count = 1;
  f.krylov.max_dimension = 60;
  f.krylov.residual_tolerance = 1e-6;
  return f;
}

struct StripRunOptions {
  /// The Floquet multipliers of a settled limit cycle (floquet.method: the dominant ones by
  /// Krylov by default).
  bool stability = true;
  /// start_tau is set to the cycle's samples.tau0 (defaults: strip_floquet_defaults).
  FloquetOptions floquet = strip_floquet_defaults();
  /// If not empty: the whole state (StripAeroelasticSystem layout, rates per tau at
  /// start_state_speed_m_s) to start from instead of the disturbed equilibrium, with no
  /// disturbance (a continued sweep: the previous run's SimulationSummary::final_state). Its
  /// derivatives per tau (q', CL2', CM2' of every station) are rescaled by
  /// start_state_speed_m_s / speed so that the physical rates carry over; the equilibrium at
  /// this speed stays the reference for "decayed".
  std::vector<double> start_state;
  double start_state_speed_m_s = 0.0;  ///< m/s, > 0 when start_state is given
  /// Span-wise snapshots (StripRun::snapshots) at these times (s, each finite and >= 0; any
  /// order): every station's outputs at the history row nearest each time (rows are
  /// SimulationOptions::output_interval_s apart; the snapshot carries the row's time). A time
  /// past the end of the run (a run that stopped early) gives no snapshot.
  std::vector<double> snapshot_times_s;
  /// With a settled limit cycle: a snapshot at every history row of its last period, after
  /// those of snapshot_times_s (none for another outcome).
  bool snapshot_settled_cycle = false;

  /// floquet.IsValid; start_state finite and start_state_speed_m_s > 0 if it is given;
  /// snapshot_times_s finite and >= 0.
  [[nodiscard]] bool IsValid(std::string* why) const;
};

/// Why a strip run did not start (kRan: it did; the summary says how it ended).
enum class StripRunStatus {
  kRan,
  kImpulseDisturbance,  ///< Disturbance::impulse_q_rate_per_s is not zero (not supported yet)
  kSecondModeDisturbance,  ///< a disturbance of q2 on a structure of one mode
  kInadmissibleAero,    ///< check_admissibility refused the aerodynamics (message: why)
  kInvalidOptions,      ///< StripRunOptions::IsValid refused them, or a start_state of the wrong size
};
/// "ran", "impulse_disturbance", "second_mode_disturbance", "inadmissible_aero", "invalid_options".
const char* to_string(StripRunStatus status);

/// Every station's kinematics and loads at one time of a run.
struct StripSnapshot {
  double t_s = 0.0;  ///< the history row's time (s)
  std::vector<StripStationOutputs> stations;  ///< root to tip
};

/// One strip-theory run and what its outputs need.
struct StripRun {
  StripRunStatus status = StripRunStatus::kRan;
  /// kRan: empty; otherwise one sentence naming the key(s) of the case (without the file) or the
  /// admissibility check's reason.
  std::string message;
  SimulationSummary summary;
  StripEquilibrium equilibrium;  ///< the static equilibrium the run started from
  int modes = 0, stations = 0;
  int monitor_station = 0;  ///< nearest aero.strip_monitor_xi (0-based)
  int tip_station = 0;      ///< the outermost station (the Gauss nodes exclude the tip itself)
  Eigen::VectorXd xi;       ///< the stations' span fractions
  /// Per station: alpha (deg) of every history row, row-major (rows x stations).
  std::vector<double> station_alpha_deg;
  /// Every station's kinematics and loads at the end of the run (empty if it never started).
  std::vector<StripStationOutputs> final_stations;
  /// StripRunOptions::snapshot_times_s (in their order, those within the run), then the settled
  /// cycle's rows (StripRunOptions::snapshot_settled_cycle).
  std::vector<StripSnapshot> snapshots;
  double span_m = 0.0;
  /// The settled limit cycle's Floquet analysis (StripRunOptions::stability and a limit cycle).
  std::optional<FloquetResult> stability;

  [[nodiscard]] bool started() const { return status == StripRunStatus::kRan; }
};

/// The run of `definition` (strip theory; its aerodynamics, root angle and monitor station) on
/// `structure` (strip_structure_of(definition), built once by the caller) at speed_m_s.
/// options.record_history is forced on: the per-mode and per-station amplitudes are measured
/// on the history. No static equilibrium: outcome kDiverged ("statically diverged: ...").
StripRun simulate_strip(const ModelDefinition& definition, const StripStructure& structure, double speed_m_s,
                        const Disturbance& disturbance, SimulationOptions options,
                        const StripRunOptions& run_options = {});

}  // namespace stallflutter
