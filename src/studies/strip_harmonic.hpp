#pragma once
/// @file
/// HB-N of a strip-theory case started from its time domain (issue 11), in the library so that
/// `hb --method hbn`, `crosscheck`, the validation and the Python module get the same answer
/// from the same function. No I/O.
///
/// The strategy: the strip run at the speed (simulate_strip: the static equilibrium disturbed),
/// which must settle into a limit cycle; its settled cycle integrated once more over one period
/// and sampled uniformly (strip_cycle_samples, all n modes); then StripHarmonicBalance
/// (AFT at every station) climbing N = 1, 2, 4, ..., up to the asked N (the last rung is N
/// itself): HB-1 from the samples' first harmonics (guess_from_samples), each next rung from the
/// previous converged solution zero-padded (StripHbnSolution::resized). The stall parts' higher
/// harmonics make a cold start at large N fragile; the climb is cheap (the rungs below N cost
/// less than N's own solve).
///
/// The strip cross-check: the same at the cross-check's tight tolerances
/// (crosscheck_simulation_options), the settled cycle's modal first harmonics (the samples'
/// spectrum) and the monitor station's alpha first harmonic (alpha_s is linear in the modes:
/// StripHarmonicBalance::alpha_coefficients of the samples' Fourier coefficients, exact) against
/// HB-N's: relative differences (HB-N - TD) / TD.

#include <string>
#include <vector>

#include "harmonic/strip_harmonic_balance.hpp"
#include "model/model_definition.hpp"
#include "model/strip_structure.hpp"
#include "simulation/time_simulation.hpp"
#include "studies/crosscheck.hpp"
#include "studies/strip_simulation.hpp"

namespace stallflutter {

struct StripHbnClimbOptions {
  int harmonics = 8;        ///< N asked (the last rung of the climb), >= 1
  int max_iterations = 50;  ///< Newton steps of each rung's solve, >= 1
  int cycle_samples = 256;  ///< samples of the settled period that start HB-1, >= 8 and >= 2 (N + 1)
  StripRunOptions run;      ///< the time-domain run (the Floquet analysis of its cycle by default)

  /// The fields above, and run.IsValid.
  [[nodiscard]] bool IsValid(std::string* why) const;
};

enum class StripHbnClimbTermination {
  kConverged,       ///< every rung converged; the last is HB-N at the asked N
  kNoLimitCycle,    ///< the time domain did not settle into a limit cycle (or did not start, or
                    ///< its cycle could not be sampled): nothing to start from
  kNotConverged,    ///< the solve of one rung did not converge (the last entry of `climb`)
  kInvalidOptions,  ///< StripHbnClimbOptions::IsValid or StripHarmonicBalance refused: nothing solved
};
/// "converged", "no_limit_cycle", "not_converged", "invalid_options".
const char* to_string(StripHbnClimbTermination termination);

struct StripHbnClimb {
  StripHbnClimbTermination termination = StripHbnClimbTermination::kInvalidOptions;
  /// One sentence: why it ended (kConverged: the N reached and the rungs).
  std::string message;
  StripRun run;                       ///< the time-domain run it started from
  StripCycleSamples samples;          ///< the settled cycle's samples (usable if the run settled)
  std::vector<StripHbnResult> climb;  ///< every rung solved, in order (the last may have failed)

  [[nodiscard]] bool converged() const { return termination == StripHbnClimbTermination::kConverged; }
  /// converged(): `final()` is HB-N at the asked N.
  [[nodiscard]] bool usable() const { return converged(); }
  /// The last rung solved (climb must not be empty).
  [[nodiscard]] const StripHbnResult& final() const { return climb.back(); }
  /// One line: the termination and the message.
  [[nodiscard]] std::string BriefReport() const;
};

/// The whole strategy: simulate_strip(definition, structure, speed_m_s, disturbance, simulation,
/// options.run), then strip_hbn_from_run.
StripHbnClimb strip_hbn_from_time_domain(const ModelDefinition& definition, const StripStructure& structure,
                                         double speed_m_s, const Disturbance& disturbance,
                                         const SimulationOptions& simulation, const StripHbnClimbOptions& options);

/// The climb from a run already made (`run`, moved into the result; the caller's simulate_strip
/// of `structure` at speed_m_s with `simulation`): the samples (integrated with `simulation`'s
/// integrator and tolerances, without its progress callback), then HB-N up to options.harmonics
/// with the run's monitor station. options.run is not used.
StripHbnClimb strip_hbn_from_run(const ModelDefinition& definition, const StripStructure& structure, double speed_m_s,
                                 StripRun run, const SimulationOptions& simulation,
                                 const StripHbnClimbOptions& options);

/// The strip cross-check's result: the settled time-domain cycle against HB-N at the asked N.
struct StripCrosscheckResult {
  CrosscheckTermination termination = CrosscheckTermination::kInvalidOptions;
  std::string message;  ///< why not, or empty when HB-N converged (else why it did not)
  StripHbnClimb hbn;    ///< the run, the samples and the climb
  int monitor_station = 0;  ///< 0-based
  /// The time domain's description: frequency (Hz), first harmonic of every mode, of the
  /// monitor station's alpha (deg), from the settled cycle's samples.
  double td_frequency_hz = 0.0, td_monitor_alpha_amplitude_deg = 0.0;
  std::vector<double> td_modal_means, td_modal_amplitudes;
  /// HB-N's (hb_available: it converged at the asked N).
  bool hb_available = false;
  double hb_frequency_hz = 0.0, hb_monitor_alpha_amplitude_deg = 0.0;
  std::vector<double> hb_modal_means, hb_modal_amplitudes;
  /// (HB-N - TD) / TD; modal_amplitude_differences per mode, worst the largest in modulus.
  double frequency_difference = 0.0, monitor_alpha_amplitude_difference = 0.0, worst_modal_amplitude_difference = 0.0;
  std::vector<double> modal_amplitude_differences;

  /// A cycle to compare with (the time domain's; HB-N may still have failed).
  [[nodiscard]] bool usable() const { return termination == CrosscheckTermination::kCompared; }
  /// One line: the termination and, when compared, HB-N's differences.
  [[nodiscard]] std::string BriefReport() const;
};

/// The cross-check of a strip case at speed_m_s: the time domain at
/// crosscheck_simulation_options(options.simulation) (with the Floquet analysis of its cycle,
/// hbn.run.stability, if options.stability), its settled period
/// sampled at that many samples (harmonic_samples, >= 512), HB-N climbing to options.harmonics.
/// options.spectrum_periods and options.report (the report's HB-1, a two-mode method) are not
/// used. kNoLimitCycle: no settled cycle; a run that did not start says why in the message.
StripCrosscheckResult run_strip_crosscheck(const ModelDefinition& definition, const StripStructure& structure,
                                           double speed_m_s, const Disturbance& disturbance,
                                           const CrosscheckOptions& options);

}  // namespace stallflutter
