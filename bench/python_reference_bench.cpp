// The C++ side of the Python module's overhead (bench/python_overhead.py): `simulate` of
// cases/stall-flutter-lco.toml at 14 m/s with its history and the cycle's Floquet stability,
// exactly the library calls the module's simulate makes (apps/command_support.hpp's
// simulate_options, simulate, floquet_multipliers, the JSON text), without Python.
#include <benchmark/benchmark.h>

#include <optional>
#include <string>

#include "case_file.hpp"
#include "command_support.hpp"
#include "json_output.hpp"
#include "simulation/time_simulation.hpp"
#include "stability/floquet.hpp"

namespace {

using namespace stallflutter;

void BM_SimulateWithHistoryAndStability(benchmark::State& state) {
  const Case c = load_case(std::string(STALLFLUTTER_SOURCE_DIR) + "/cases/stall-flutter-lco.toml", {});
  const double speed_m_s = 14.0;
  const SimulationOptions options = simulate_options(c, speed_m_s, std::nullopt, false, false, "cvode", true);
  std::size_t rows = 0;
  for (auto _ : state) {
    const SimulationSummary summary = simulate(c.model, speed_m_s, c.disturbance, options);
    std::optional<FloquetResult> stability;
    if (summary.outcome == Outcome::kLimitCycle) stability = floquet_multipliers(c.model, speed_m_s, summary.cycle);
    const std::string json = simulation_json(summary, stability ? &*stability : nullptr).dump(2);
    benchmark::DoNotOptimize(json.data());
    rows = summary.history.size();
  }
  state.counters["history_rows"] = static_cast<double>(rows);
}
BENCHMARK(BM_SimulateWithHistoryAndStability)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
