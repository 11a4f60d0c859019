#pragma once
/// @file
/// Time-domain stall-flutter simulation: the aeroelastic system integrated (CVODE, or an
/// explicit Runge-Kutta pair of Boost.Odeint, see IntegratorKind) from a
/// disturbed static equilibrium until it decays, settles into a limit cycle (LCO), diverges or
/// runs out of time. Inputs and outputs in SI (seconds, m/s, degrees where named so); the
/// integration itself runs in tau = U t / b.

#include <Eigen/Dense>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include "integrators/cvode_integrator.hpp"
#include "integrators/odeint_integrator.hpp"
#include "model/aeroelastic_system.hpp"
#include "model/model_definition.hpp"
#include "model/strip_aeroelastic_system.hpp"
#include "model/static_equilibrium.hpp"
#include "simulation/limit_cycle.hpp"

namespace stallflutter {

/// What knocks the wing out of its equilibrium. All parts may be combined.
struct Disturbance {
  Eigen::Vector2d q = Eigen::Vector2d::Zero();             ///< initial modal displacement (added)
  Eigen::Vector2d q_rate_per_s = Eigen::Vector2d::Zero();  ///< initial modal velocity dq/dt (1/s)
  Eigen::Vector2d impulse_q_rate_per_s = Eigen::Vector2d::Zero();  ///< velocity jump at impulse_time_s
  double impulse_time_s = 0.0;
  Gust gust;
};

/// Time-integration backend. CVODE is the reference; the Odeint pairs are several times faster
/// on this non-stiff system and agree with it to the tolerance.
enum class IntegratorKind {
  kCvode,   ///< CVODE, method and options in SimulationOptions::cvode
  kDopri5,  ///< Boost.Odeint Dormand-Prince 5(4) with dense output (cvode's rtol, atol, max_step)
  kFehlberg78,  ///< Boost.Odeint Runge-Kutta-Fehlberg 7(8), Hermite dense output (the same)
};
/// "cvode", "dopri5", "fehlberg78".
const char* to_string(IntegratorKind kind);

/// Bound on harmonic_samples * spectrum_periods (five vectors of that many doubles).
inline constexpr long long kMaxCycleSamples = 10'000'000;

/// Options of simulate() and simulate_from_state(); IsValid says what they accept.
struct SimulationOptions {
  double duration_s = 60.0;           ///< bound on the physical time simulated (s), > 0
  bool early_stop = true;             ///< stop once decayed or settled (a divergence always stops)
  bool start_from_equilibrium = true; ///< else from the undeformed wing (q = 0)
  bool allow_unstable_aero = false;   ///< run an ONERA set whose stall oscillator is not self-damped
  IntegratorKind integrator = IntegratorKind::kCvode;
  CvodeOptions cvode;                 ///< tolerances, max_step and max_internal_steps apply to all
  double alpha_limit_rad = std::numbers::pi / 4.0;  ///< |alpha_ref| bound: diverged (45 deg), in (0, pi/2]
  double modal_limit = 20.0;          ///< |q| bound: diverged, > 0
  int section_mode = 0;               ///< Poincare section at the maxima of q1 (0) or q2 (1)
  double settle_tolerance = 1e-5;     ///< relative cycle-to-cycle change of amplitude and period, > 0
  int settle_cycles = 5;              ///< consecutive cycles within settle_tolerance, >= 1
  double decay_fraction = 1e-3;       ///< decayed below this fraction of the peak deviation, in (0, 1)
  int harmonic_samples = 256;         ///< samples of the settled period for its harmonics, >= 8
  /// Settled periods sampled (harmonic_samples each, from CVODE's dense output) into
  /// LimitCycle::samples, >= 1; the CycleStatistic fields always come from the first of them.
  int spectrum_periods = 1;
  bool record_history = true;
  double output_interval_s = 0.0;     ///< history interval (s), >= 0; 0: a fortieth of the shortest natural period
  /// Bound on the history rows a run records, duration_s / interval + 1 (checked before the
  /// run, check_run), >= 1. Ten million rows of HistoryRow are about 1 GB. (The settled-cycle
  /// samples, harmonic_samples * spectrum_periods, are bounded by kMaxCycleSamples.)
  long max_history_rows = 10'000'000;
  /// Bound on the integrator steps of one run (restarts included), >= 1: reached, the run ends
  /// as kFailed with SimulationSummary::step_limit set. Checked before the run too where
  /// cvode.max_step implies more steps than this (check_run). About 3 minutes of one core.
  long max_steps = 10'000'000;
  std::function<void(double t_s, double duration_s)> progress;  ///< called now and then if set
  /// Asked at the progress cadence (every 2000 steps) and before the first step, if set: true
  /// ends the run as kFailed, "stopped on request at t = ... s" (a user's Ctrl-C: the Python
  /// module sets it). Called on the run's thread; it must be cheap (an atomic flag).
  std::function<bool()> stop;

  /// simulate() and simulate_from_state() refuse what this refuses (outcome kFailed, this
  /// sentence as termination).
  [[nodiscard]] bool IsValid(std::string* why) const;
};

enum class Outcome { kDecayed, kLimitCycle, kDiverged, kUnsettled, kFailed };
/// "decayed", "limit_cycle", "diverged", "unsettled", "failed".
const char* to_string(Outcome outcome);

/// One output sample (SI; angles in degrees where named so).
struct HistoryRow {
  double t_s, tau, q1, q2, q1_rate_per_s, q2_rate_per_s, h_m, theta_deg, alpha_deg, cl, cm, cl2, cm2;
};

/// Ceres-style result: the outcome (the termination enum), why the run ended (one sentence in
/// `termination`), what it cost.
struct SimulationSummary {
  Outcome outcome = Outcome::kFailed;
  std::string termination;       ///< one sentence: why the run ended
  double speed_m_s = 0.0;
  double end_time_s = 0.0;
  double event_time_s = 0.0;     ///< diverged: when the bound was crossed; LCO: when it settled
  StaticEquilibrium equilibrium;
  LimitCycle cycle;              ///< valid for kLimitCycle
  int cycles = 0;                ///< Poincare crossings counted
  long steps = 0;
  long rhs_evaluations = 0;
  long rejected_steps = 0;       ///< error test failures
  long restarts = 0;             ///< kink crossings and disturbances
  double wall_time_s = 0.0;
  std::vector<HistoryRow> history;
  /// Strip theory only (StripAeroelasticSystem runs): the whole state at every history row,
  /// row-major (history.size() rows of the system's state_size(); rates per tau), from which
  /// the n modes and every station's angle of attack follow. Empty for the two-mode system.
  std::vector<double> history_states;
  /// The state (AeroelasticSystem layout, rates per tau) at end_time_s, where the integration
  /// stopped; empty if it never started (statically diverged, inadmissible). To continue from.
  std::vector<double> final_state;
  /// kFailed because SimulationOptions::max_steps was reached before the end (the work bound).
  bool step_limit = false;

  /// The outcome is a result (not kFailed: invalid options, an integrator failure, ...).
  [[nodiscard]] bool usable() const { return outcome != Outcome::kFailed; }
  [[nodiscard]] std::string BriefReport() const;  ///< one line
  [[nodiscard]] std::string FullReport() const;
};

/// Why a definition cannot be simulated as it is (empty if it can): the stall oscillator of
/// the ONERA set must be damped by itself over the dCz the run can reach.
std::string check_admissibility(const ModelDefinition& definition, const SimulationOptions& options);

/// What check_run refuses; kNone: the run may start.
enum class RunRefusal {
  kNone,
  kSpeed,        ///< a reduced frequency omega b / U outside the representable window (ModelDefinition::ValidateSpeed)
  kTauSpan,      ///< duration_s U / b is not finite or exceeds kMaxTauSpan
  kHistoryRows,  ///< duration_s / output interval + 1 exceeds max_history_rows
  kSteps,        ///< duration_s / cvode.max_step (in tau) exceeds max_steps
  kStartAlpha,   ///< the start's |alpha_ref| is at or beyond alpha_limit_rad
  kStartModal,   ///< the start's |q| is at or beyond modal_limit
};
/// "none", "speed", "tau_span", "history_rows", "steps", "start_alpha", "start_modal".
const char* to_string(RunRefusal refusal);

/// The largest span of tau = U t / b a run may cover: beyond it a step of order one in tau is
/// resolved by fewer than about 8 bits of a double (2^53 is 9e15).
inline constexpr double kMaxTauSpan = 1e15;

/// check_run's answer: kNone, or what is refused with the number the options imply and the
/// bound it breaks (in the units of the message: rows, steps, tau, deg, |q|).
struct RunCheck {
  RunRefusal refusal = RunRefusal::kNone;
  std::string message;  ///< one sentence naming the SimulationOptions field or the group
  double implied = 0.0;
  double bound = 0.0;
  [[nodiscard]] bool ok() const { return refusal == RunRefusal::kNone; }
};

/// What is checked before a run at `speed_m_s` can start, cheapest first (options.IsValid()
/// assumed): the reduced frequencies, the span of tau of the duration, the history rows (with
/// record_history), the fewest steps cvode.max_step allows, and the start: the root angle
/// (and, from the undeformed wing, the disturbance's q) within the divergence bounds.
/// simulate() refuses the same (kFailed, this message) and also checks the disturbed
/// equilibrium it starts from, which needs the static solve.
RunCheck check_run(const ModelDefinition& definition, double speed_m_s, const Disturbance& disturbance,
                   const SimulationOptions& options);

/// The history rows a run records: duration_s / interval + 1 (interval as
/// SimulationOptions::output_interval_s says), as a double since it may be huge; 0 without
/// record_history.
double planned_history_rows(const ModelDefinition& definition, const SimulationOptions& options);

/// The reference equilibrium a run starts from (options.start_from_equilibrium) or, if not, the
/// undeformed wing. If there is no static equilibrium, `diverged` is filled in (outcome
/// diverged, "statically diverged: ...") and the equilibrium's found flag is false.
StaticEquilibrium starting_equilibrium(const AeroelasticSystem& system, const ModelDefinition& definition,
                                       const SimulationOptions& options, SimulationSummary& diverged);

SimulationSummary simulate(const ModelDefinition& definition, double speed_m_s,
                           const Disturbance& disturbance, const SimulationOptions& options);

/// A jump of the modal velocities at a time: an impulsive load.
struct ModalImpulse {
  double time_s = 0.0;
  Eigen::Vector2d q_rate_per_s = Eigen::Vector2d::Zero();
};

/// Integrates from an explicit initial state (in the AeroelasticSystem layout) for tests and
/// analyses: same outcome logic, `equilibrium_q` is the reference for "decayed". The integrator
/// is restarted at every impulse and at the `break_points_s` (e.g. the edges of a gust).
SimulationSummary simulate_from_state(AeroelasticSystem& system, std::vector<double> y0,
                                      const Eigen::Vector2d& equilibrium_q,
                                      const SimulationOptions& options,
                                      const std::vector<ModalImpulse>& impulses = {},
                                      std::vector<double> break_points_s = {});

/// The same for strip theory with n modes and the stall at every station (the state in
/// StripAeroelasticSystem's layout; the system's regions as set, e.g. by steady_state or
/// set_regions_from_state): the outcome logic on all n modes (decay on their distance from
/// `equilibrium_q`), the kinks of every station located and restarted at, the alpha bound on
/// every station. The history and LimitCycle's q1, q2 are the first two modes; alpha, CL and CM
/// those of the system's monitor station (StripAeroelasticSystem::set_monitor_station). The
/// section is on SimulationOptions::section_mode (q1 or q2).
SimulationSummary simulate_from_state(StripAeroelasticSystem& system, std::vector<double> y0,
                                      const Eigen::VectorXd& equilibrium_q, const SimulationOptions& options,
                                      std::vector<double> break_points_s = {});

}  // namespace stallflutter
