#pragma once
/// @file
/// Machine-readable results: the JSON objects the commands print with --json, and the results
/// of the `linear` and `static` commands they are made from. Keys are in a fixed, documented
/// order (docs/commands.md); a quantity that does not exist for a result (no limit cycle, no
/// converged solution, no flutter point, an infinite divergence speed) is null, never a number.

#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "studies/crosscheck.hpp"
#include "studies/linear_analysis.hpp"
#include "stability/floquet.hpp"
#include "harmonic/report_harmonic_balance.hpp"
#include "simulation/time_simulation.hpp"
#include "model/linear_stability.hpp"
#include "model/pk_method.hpp"
#include "model/static_equilibrium.hpp"

namespace stallflutter {

/// A value that may be infinite (no divergence): null then, as JSON has no infinity.
nlohmann::ordered_json finite_or_null(double value);

/// A value that may not exist for a result: null when it does not.
nlohmann::ordered_json json_value(const std::optional<double>& value);

/// Prints `j` on stdout, indented by 2, with a newline: a command's --json result.
void print_json(const nlohmann::ordered_json& j);

/// The summary of a simulation as one JSON object. The limit-cycle quantities are null unless
/// the outcome is limit_cycle; "amplitude" is the first-harmonic amplitude of the settled cycle.
/// `stability`, if given, is the Floquet analysis of that cycle ("stability": null otherwise).
nlohmann::ordered_json simulation_json(const SimulationSummary& summary,
                                       const FloquetResult* stability = nullptr);

/// Floquet stability of a limit cycle: stable, the largest nontrivial multiplier, the trivial
/// multiplier's distance from 1 (the accuracy check).
nlohmann::ordered_json stability_json(const FloquetResult& stability);

/// A static equilibrium: found, alpha_deg, q1, q2, stalled (all but found null if not found).
nlohmann::ordered_json static_equilibrium_json(const StaticEquilibrium& equilibrium);

/// One harmonic-balance solve. The solver's account (converged, termination, message,
/// iterations, residual_norm) is always given; the solution (speed, frequencies, harmonics,
/// angle of attack) is null unless it converged.
nlohmann::ordered_json harmonic_balance_json(const Hb1Result& result);

/// flutter_found, flutter_speed_m_s, flutter_speed_nondimensional, flutter_frequency_hz,
/// flutter_reduced_frequency, flutter_message, divergence_speed_m_s, stall_onset_speed_m_s and
/// pk: {found, flutter_speed_m_s, ..., message}.
nlohmann::ordered_json linear_stability_json(const LinearAnalysis& analysis);

/// The static equilibrium at one speed of a `static` sweep.
struct StaticPoint {
  double speed_m_s = 0.0;
  StaticEquilibrium equilibrium;
  double twist_rad = 0.0;  ///< alpha_reference - root angle (valid if found)
};

/// The `static` command's result.
struct StaticSweep {
  double divergence_speed_m_s = 0.0;  ///< infinite if there is none
  StallOnset stall_onset;
  std::vector<StaticPoint> points;
};

/// {divergence_speed_m_s, stall_onset_speed_m_s, points: [{speed_m_s, found, alpha_deg, q1, q2,
/// stalled, twist_deg, message}, ...]}.
nlohmann::ordered_json static_sweep_json(const StaticSweep& sweep);

/// Why a method of a cross-check has no description of the cycle; empty for one that has.
struct CrosscheckMessages {
  std::string hb;         ///< HB-N: "<termination>: <message>"
  std::string hb_report;  ///< HB-1: a table polar, or "<termination>: <message>"
};

/// A cross-check that found a limit cycle (result.ok), as one object: `td`, `hb`, `hb_message`,
/// `hb_report`, `hb_report_message`, `relative_difference`. Each method is an object
/// {available, frequency_hz, reduced_frequency, q1, q2, alpha_deg, ...} with q1, q2, alpha_deg
/// nested {mean, amplitude1, phase1_deg, amplitude2, phase2_deg} (HB-1 has no second harmonic:
/// null there), or null with its message (the message is null for an available method).
/// relative_difference: {hb: {frequency, q2_amplitude}, hb_report: {...}}, fractions of the
/// time domain's value, a method null where it is unavailable. td.stability: the settled
/// cycle's Floquet analysis (stability_json), null without one.
nlohmann::ordered_json crosscheck_json(const CrosscheckResult& result,
                                       const CrosscheckMessages& messages);

}  // namespace stallflutter
