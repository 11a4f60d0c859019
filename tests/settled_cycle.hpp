#pragma once
// The report's wing settled into its cycle from a small bending displacement, tightly (settle
// tolerance 1e-8): the start of the Floquet tests.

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

}  // namespace stallflutter::testing
