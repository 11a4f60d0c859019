#pragma once
/// @file
/// The cross-check the project exists for: the settled time-domain limit cycle, transformed,
/// against HB-N (same model, N harmonics) and the report's HB-1 at the same speed, both started
/// from the transformed cycle; with the cycle's Floquet stability (on by default, as in `sweep`
/// and `simulate`).

#include <optional>
#include <string>

#include "harmonic/harmonic_balance_n.hpp"
#include "harmonic/report_harmonic_balance.hpp"
#include "harmonic/spectrum.hpp"
#include "simulation/time_simulation.hpp"
#include "model/model_definition.hpp"
#include "stability/floquet.hpp"

namespace stallflutter {

/// Mean and first two harmonics of one signal; phases relative to q2's first harmonic
/// (x_n = amplitude sin(n psi + phase), psi with q2 = A sin(psi)), degrees.
struct HarmonicSummary {
  double mean = 0.0;
  double amplitude1 = 0.0, phase1_deg = 0.0;
  double amplitude2 = 0.0, phase2_deg = 0.0;
};

/// One method's description of the cycle.
struct CycleDescription {
  bool available = false;
  double frequency_hz = 0.0;
  double reduced_frequency = 0.0;
  HarmonicSummary q1, q2, alpha_deg;
};

struct CrosscheckOptions {
  int harmonics = 8;          ///< N of HB-N, >= 1
  int spectrum_periods = 2;   ///< periods of the settled cycle transformed, >= 1
  SimulationOptions simulation;  ///< the time domain (settle tolerance etc.)
  HarmonicBalanceOptions report;  ///< the report's HB-1
  /// The Floquet multipliers of the settled cycle (floquet_multipliers with its defaults; strip
  /// theory: the strip run's, StripRunOptions::floquet).
  bool stability = true;

  [[nodiscard]] bool IsValid(std::string* why) const;
};

enum class CrosscheckTermination {
  kCompared,        ///< the time domain settled into a cycle; the methods that converged describe it
  kNoLimitCycle,    ///< the time domain did not settle into a limit cycle (or its samples do not
                    ///< resolve two harmonics): nothing to compare
  kInvalidOptions,  ///< CrosscheckOptions::IsValid refused: nothing was run
};
/// "compared", "no_limit_cycle", "invalid_options".
const char* to_string(CrosscheckTermination termination);

struct CrosscheckResult {
  CrosscheckTermination termination = CrosscheckTermination::kInvalidOptions;
  std::string message;           ///< why not, or a note (empty when every method converged)
  SimulationSummary td;
  double td_leakage = 0.0;       ///< energy of q2 outside its first two harmonics / total
  CycleDescription time_domain, hb, hb_report;
  HbnResult hbn;
  Hb1Result hb1;
  /// The settled cycle's Floquet analysis (CrosscheckOptions::stability and a limit cycle).
  std::optional<FloquetResult> stability;
  /// (method - time domain) / time domain.
  double hb_frequency_difference = 0.0, hb_q2_amplitude_difference = 0.0;
  double report_frequency_difference = 0.0, report_q2_amplitude_difference = 0.0;

  /// A cycle to compare with (the time domain's; HB-N and HB-1 may still have failed).
  [[nodiscard]] bool usable() const { return termination == CrosscheckTermination::kCompared; }
  /// One line: the termination and, when compared, HB-N's and HB-1's differences.
  [[nodiscard]] std::string BriefReport() const;
};

/// Tightens `simulation` for a cross-check: rtol <= 1e-10, settle tolerance <= 1e-9.
SimulationOptions crosscheck_simulation_options(SimulationOptions simulation);

CrosscheckResult run_crosscheck(const ModelDefinition& definition, double speed_m_s,
                                const Disturbance& disturbance, const CrosscheckOptions& options);

/// Describes an HB-N solution like the time domain's spectrum; unavailable unless it converged
/// and hbn's samples of alpha resolve two harmonics.
CycleDescription describe_hbn(const HarmonicBalanceN& hbn, const HbnResult& result);

}  // namespace stallflutter
