// Dominant Floquet multipliers of a 100-state piecewise-linear system (the size of the 2+2-mode
// 16-station stall case to come): a chain of 50 masses with stiffness-proportional damping, forced
// at the first mass and pushed back there by a relay preload (a field that jumps at x_1 = 0, so
// saltations at every crossing; tests/test_systems.hpp's OscillatorChain), over one forcing period
// from a state on the forced response. Three ways:
//   plain    y alone over the period (Odeint fehlberg78): the unit "one period's worth";
//   krylov   dominant_multipliers (the two largest, residual 1e-9; fehlberg78);
//   full     the monodromy matrix (CVODE, n + n^2 = 10100 equations) and its eigenvalues.
// Counters: f evaluations and their ratio to the plain period's ("periods"), products, and for
// krylov the largest |mu| and its difference to the full monodromy's.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "../tests/test_systems.hpp"
#include "integrators/event_driven_integration.hpp"
#include "integrators/odeint_integrator.hpp"
#include "stability/floquet.hpp"
#include "stability/floquet_krylov.hpp"

namespace {

using namespace stallflutter;

constexpr int kMasses = 50;

testing::OscillatorChain make_chain() { return testing::OscillatorChain(kMasses, 1.0, 0.0, 2.0, 1.0, 0.3, 0.05); }

// y alone over `duration` from (0, y0) with region switches; returns the f evaluations.
long plain_integration(testing::OscillatorChain& chain, std::vector<double>& y, double duration) {
  OdeintOptions options;
  options.method = OdeintMethod::kFehlberg78;
  options.tolerances = {1e-10, 1e-12};
  OdeintIntegrator integrator(chain, options);
  struct Switch {
    PiecewiseOdeSystem& system;
    StepAction on_step(const StepView& step, std::vector<double>& restart) { return switch_regions(system, step, restart); }
  } caller{chain};
  const IntegrationRun run = integrate_with_events(integrator, 0.0, y, duration, caller);
  if (!run.usable()) return -1;
  y.assign(integrator.y().begin(), integrator.y().end());
  return integrator.statistics().rhs_evaluations;
}

struct Setup {
  std::vector<double> y0;
  bool region = true;
  long plain_rhs = 0;
  double full_largest = 0.0;
};

// The start on the forced response (20 periods from rest with x_1 = 1), the plain period's cost
// and the full monodromy's largest |mu|.
const Setup& setup() {
  static const Setup s = [] {
    Setup r;
    testing::OscillatorChain chain = make_chain();
    r.y0.assign(2 * kMasses, 0.0);
    r.y0[0] = 1.0;
    plain_integration(chain, r.y0, 20.0 * chain.period());
    r.region = chain.positive;
    std::vector<double> y = r.y0;
    r.plain_rhs = plain_integration(chain, y, chain.period());
    chain.positive = r.region;
    const Monodromy m = monodromy(chain, r.y0, 0.0, chain.period());
    if (m.usable()) r.full_largest = std::abs(classify_multipliers(m.matrix, 1e-6).multipliers.front());
    return r;
  }();
  return s;
}

void BM_PlainPeriod(benchmark::State& state) {
  const Setup& s = setup();
  testing::OscillatorChain chain = make_chain();
  long rhs = 0;
  for (auto _ : state) {
    chain.positive = s.region;
    std::vector<double> y = s.y0;
    rhs = plain_integration(chain, y, chain.period());
    benchmark::DoNotOptimize(y.data());
  }
  state.counters["f_evaluations"] = static_cast<double>(rhs);
  state.counters["periods"] = 1.0;
}
BENCHMARK(BM_PlainPeriod)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_KrylovDominant(benchmark::State& state) {
  const Setup& s = setup();
  testing::OscillatorChain chain = make_chain();
  DominantMultipliersOptions options;
  options.autonomous = false;  // forced: no phase direction
  DominantMultipliers d;
  for (auto _ : state) {
    chain.positive = s.region;
    d = dominant_multipliers(chain, s.y0, 0.0, chain.period(), options, [&] { chain.positive = s.region; });
    benchmark::DoNotOptimize(d.multipliers.data());
  }
  if (!d.converged()) state.SkipWithError(d.message.c_str());
  state.counters["f_evaluations"] = static_cast<double>(d.rhs_evaluations);
  state.counters["periods"] = static_cast<double>(d.rhs_evaluations) / static_cast<double>(s.plain_rhs);
  state.counters["products"] = d.products;
  state.counters["largest_mu"] = d.multipliers.empty() ? 0.0 : std::abs(d.multipliers.front());
  state.counters["diff_to_full"] = d.multipliers.empty() ? 1.0 : std::abs(d.multipliers.front()) - s.full_largest;
}
BENCHMARK(BM_KrylovDominant)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_FullMonodromy(benchmark::State& state) {
  const Setup& s = setup();
  testing::OscillatorChain chain = make_chain();
  Monodromy m;
  double largest = 0.0;
  for (auto _ : state) {
    chain.positive = s.region;
    m = monodromy(chain, s.y0, 0.0, chain.period());
    const FloquetResult f = classify_multipliers(m.matrix, 1e-6);
    largest = f.usable() ? std::abs(f.multipliers.front()) : 0.0;
    benchmark::DoNotOptimize(largest);
  }
  if (!m.usable()) state.SkipWithError(m.message.c_str());
  state.counters["f_evaluations"] = static_cast<double>(m.system_rhs_evaluations);
  state.counters["periods"] = static_cast<double>(m.system_rhs_evaluations) / static_cast<double>(s.plain_rhs);
  state.counters["products"] = 2 * kMasses;
  state.counters["largest_mu"] = largest;
}
BENCHMARK(BM_FullMonodromy)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
