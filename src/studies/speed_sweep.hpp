#pragma once
/// @file
/// Time-domain sweeps in airspeed: `simulate` at each of a list of speeds, in parallel on a pool
/// of worker threads, or sequentially with each run started from the previous run's end state
/// (a quasi-static sweep: up, then down, shows the hysteresis of a bistable range). No I/O.
///
/// The results come in the order of the speeds whatever the thread count, and are the same bit
/// for bit: every run is independent of the others (its own system, integrator and CVODE
/// context) and deterministic, only the wall times differ.

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "stability/floquet.hpp"
#include "simulation/time_simulation.hpp"
#include "model/model_definition.hpp"
#include "model/strip_structure.hpp"

namespace stallflutter {

struct SweepOptions {
  /// Worker threads; 0: std::thread::hardware_concurrency() (1 if unknown). Never more than
  /// there are speeds. Ignored with continue_from_previous (the runs depend on each other).
  int threads = 0;
  /// Run the speeds sequentially in the given order, each from the previous run's end state
  /// (SimulationSummary::final_state, the rates rescaled from the previous speed's tau to this
  /// one's so that the physical velocities carry over), with no disturbance. The first run, and
  /// any run after one that did not end on a usable state (failed, diverged, no equilibrium),
  /// starts from the disturbed static equilibrium like `simulate`.
  bool continue_from_previous = false;
  /// The Floquet multipliers of every settled limit cycle (floquet_multipliers, its default: the
  /// dominant ones by Krylov, about as costly as settling the cycle), computed on the worker that
  /// ran it.
  bool stability = true;
  /// If > 0, each run's options.cvode.max_step (in tau) is set to this bound in seconds at its
  /// speed, max_step_s U / b (as simulation_options_at does for a case); else the options' own.
  double max_step_s = 0.0;
  /// Bound on the speeds of one sweep (the runs and their results in memory), >= 1; more are
  /// refused (kInvalidOptions) before anything runs.
  std::size_t max_speeds = 100000;
  /// Called on the calling thread after each run: runs done, runs in all, seconds since the
  /// start of the sweep (for an estimate of the time left).
  std::function<void(std::size_t done, std::size_t total, double elapsed_s)> progress;

  /// threads >= 0, max_step_s finite and >= 0, max_speeds >= 1.
  [[nodiscard]] bool IsValid(std::string* why) const;
};

struct SweepPoint {
  double speed_m_s = 0.0;
  bool continued = false;  ///< started from the previous run's end state
  SimulationSummary summary;
  /// The limit cycle's Floquet analysis (SweepOptions::stability and a limit cycle), else empty.
  std::optional<FloquetResult> stability;
};

enum class SweepTermination {
  kCompleted,       ///< every speed was run (each point says how its run ended)
  kInvalidOptions,  ///< SweepOptions::IsValid refused: nothing was run
};
/// "completed", "invalid_options".
const char* to_string(SweepTermination termination);

/// The runs of a sweep, in the order of the speeds.
struct SpeedSweepResult {
  SweepTermination termination = SweepTermination::kCompleted;
  std::string message;  ///< one sentence: why it ended
  std::vector<SweepPoint> points;

  [[nodiscard]] bool usable() const { return termination == SweepTermination::kCompleted; }
  /// One line: the termination, the runs and how many settled into a limit cycle.
  [[nodiscard]] std::string BriefReport() const;
};

/// One run of a sweep: fills p.summary (and p.stability, p.continued) at p.speed_m_s; `previous`
/// is the point before it with SweepOptions::continue_from_previous (null for the first run and
/// for independent runs). Called from the worker threads for independent runs: it must touch
/// nothing but p (and read what it captured).
using SweepRun = std::function<void(SweepPoint& p, const SweepPoint* previous)>;

/// The scheduling of every sweep, whatever its runs: `run` at every speed, in order with
/// continue_from_previous (or one worker), else on the pool; SweepOptions::IsValid and
/// max_speeds checked first; progress and exceptions as sweep_time_domain says.
SpeedSweepResult run_speed_sweep(const std::vector<double>& speeds, const SweepOptions& sweep, const SweepRun& run);

/// `simulate(definition, speeds[i], disturbance, options)` for every i (or the continued runs,
/// see SweepOptions), point i at speeds[i]. options.progress is not called (it is not for
/// concurrent runs; SweepOptions::progress is the sweep's); set options.record_history = false
/// unless the histories are wanted: each point keeps its own. Speeds must be > 0. An exception
/// thrown by a run stops the sweep (the runs under way finish) and is rethrown here. Invalid
/// SweepOptions are refused (kInvalidOptions, no point) before anything runs.
SpeedSweepResult sweep_time_domain(const ModelDefinition& definition,
                                          const std::vector<double>& speeds,
                                          const Disturbance& disturbance,
                                          const SimulationOptions& options,
                                          const SweepOptions& sweep = {});

/// The same for strip theory (aero.spanwise = "strip"): simulate_strip of `structure`
/// (strip_structure_of(definition)) at every speed, with the stability of every settled cycle
/// (SweepOptions::stability: the strip run's dominant multiplier, strip_floquet_defaults); with
/// continue_from_previous each run starts from the previous one's end state when it is usable
/// (StripRunOptions::start_state, the rates rescaled), else from the disturbed equilibrium. A run
/// the strip run refuses (an impulse disturbance, inadmissible aerodynamics) is kFailed with the
/// refusal as its termination. The points keep no history.
SpeedSweepResult sweep_time_domain(const ModelDefinition& definition, const StripStructure& structure,
                                   const std::vector<double>& speeds, const Disturbance& disturbance,
                                   const SimulationOptions& options, const SweepOptions& sweep = {});

/// The run at `speed_m_s` started from `previous`'s end state (its rates rescaled from
/// previous.speed_m_s to this speed), no disturbance; the static equilibrium at this speed is
/// the reference for "decayed" and SimulationSummary::equilibrium. Without a usable end state
/// (failed, diverged, none) it is `simulate(definition, speed_m_s, disturbance, options)`;
/// `continued` says which.
SimulationSummary simulate_continued(const ModelDefinition& definition, double speed_m_s,
                                     const SimulationSummary& previous,
                                     const Disturbance& disturbance,
                                     const SimulationOptions& options, bool* continued = nullptr);

}  // namespace stallflutter
