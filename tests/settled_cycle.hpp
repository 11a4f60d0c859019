#pragma once
// Settled cycles for the tests: the report's wing settled into its cycle from a small bending
// displacement, tightly (settle tolerance 1e-8; the start of the Floquet tests), and the tight
// options of the HB-N comparisons.

#include "model/model_definition.hpp"
#include "simulation/time_simulation.hpp"

namespace stallflutter::testing {

inline SimulationSummary settle_tightly(const ModelDefinition& d, double speed_m_s) {
  Disturbance disturbance;
  disturbance.q << 0.02, 0.0;
  SimulationOptions options;
  options.record_history = false;
  options.settle_tolerance = 1e-8;
  options.duration_s = 150.0;
  return simulate(d, speed_m_s, disturbance, options);
}

/// Time-domain options that settle a cycle far below the 1e-6 / 1e-4 the HB-N comparisons ask:
/// CVODE at rtol 1e-10, atol 1e-12, settled to 1e-9 over 5 cycles, 1024 samples of the period.
inline SimulationOptions tight_options(double duration_s) {
  SimulationOptions options;
  options.record_history = false;
  options.duration_s = duration_s;
  options.settle_tolerance = 1e-9;
  options.settle_cycles = 5;
  options.cvode.tolerances.relative = 1e-10;
  options.cvode.tolerances.absolute = 1e-12;
  options.harmonic_samples = 1024;
  return options;
}

}  // namespace stallflutter::testing
