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
// The same three on the strip-theory case itself (issue 16's third "Done when"): the 2 + 2-mode,
// 16-station cycle of cases/stall-flutter-strip.toml at 12 m/s (88 states), settled tightly;
// BM_Strip* (the plain period at the Krylov integration's tolerances, 1e-9 / 1e-11, fehlberg78).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "../apps/case_file.hpp"
#include "../tests/test_systems.hpp"
#include "integrators/event_driven_integration.hpp"
#include "integrators/odeint_integrator.hpp"
#include "stability/floquet.hpp"
#include "stability/floquet_krylov.hpp"
#include "studies/strip_simulation.hpp"

namespace {

using namespace stallflutter;

constexpr int kMasses = 50;

testing::OscillatorChain make_chain() { return testing::OscillatorChain(kMasses, 1.0, 0.0, 2.0, 1.0, 0.3, 0.05); }

// y alone over `duration` from (t0, y0) with region switches; returns the f evaluations.
long plain_integration(PiecewiseOdeSystem& chain, std::vector<double>& y, double duration,
                       IntegrationTolerances tolerances = {1e-10, 1e-12}, double t0 = 0.0) {
  OdeintOptions options;
  options.method = OdeintMethod::kFehlberg78;
  options.tolerances = tolerances;
  OdeintIntegrator integrator(chain, options);
  struct Switch {
    PiecewiseOdeSystem& system;
    StepAction on_step(const StepView& step, std::vector<double>& restart) { return switch_regions(system, step, restart); }
  } caller{chain};
  const IntegrationRun run = integrate_with_events(integrator, t0, y, t0 + duration, caller);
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

// The strip case's settled cycle and its system.
struct StripSetup {
  Case c;
  std::vector<double> y0;
  double tau0 = 0.0, period_tau = 0.0;
  long plain_rhs = 0;
};

const StripSetup& strip_setup() {
  static const StripSetup s = [] {
    StripSetup r;
    r.c = load_case(STALLFLUTTER_SOURCE_DIR "/cases/stall-flutter-strip.toml");
    SimulationOptions options = r.c.simulation;
    options.record_history = false;
    options.settle_tolerance = 1e-8;
    options.duration_s = 150.0;
    StripRunOptions run_options;
    run_options.stability = false;
    const StripRun run = simulate_strip(r.c.model, *r.c.strip, 12.0, r.c.disturbance, options, run_options);
    r.y0 = run.summary.cycle.samples.state_at_tau0;
    r.tau0 = run.summary.cycle.samples.tau0;
    r.period_tau = run.summary.cycle.samples.period_tau;
    return r;
  }();
  return s;
}

StripAeroelasticSystem strip_system(const StripSetup& s) {
  StripAeroelasticSystem system(*s.c.strip, s.c.model.aero, s.c.model.root_angle_rad, 12.0);
  system.set_regions_from_state(s.tau0, s.y0);
  return system;
}

long strip_plain_rhs(const StripSetup& s) {
  StripAeroelasticSystem system = strip_system(s);
  std::vector<double> y = s.y0;
  return plain_integration(system, y, s.period_tau, DominantMultipliersOptions{}.tolerances, s.tau0);
}

void BM_StripPlainPeriod(benchmark::State& state) {
  const StripSetup& s = strip_setup();
  if (s.y0.empty()) state.SkipWithError("the strip case did not settle");
  long rhs = 0;
  for (auto _ : state) {
    rhs = strip_plain_rhs(s);
    benchmark::DoNotOptimize(rhs);
  }
  state.counters["f_evaluations"] = static_cast<double>(rhs);
  state.counters["periods"] = 1.0;
}
BENCHMARK(BM_StripPlainPeriod)->Unit(benchmark::kMillisecond)->UseRealTime();

void strip_floquet(benchmark::State& state, FloquetOptions options) {
  const StripSetup& s = strip_setup();
  if (s.y0.empty()) state.SkipWithError("the strip case did not settle");
  const double plain = static_cast<double>(strip_plain_rhs(s));
  options.start_tau = s.tau0;
  FloquetResult f;
  for (auto _ : state) {
    StripAeroelasticSystem system = strip_system(s);
    f = floquet_multipliers(system, s.y0, s.period_tau, options);
    benchmark::DoNotOptimize(f.multipliers.data());
  }
  if (!f.usable()) state.SkipWithError(f.message.c_str());
  state.counters["f_evaluations"] = static_cast<double>(f.rhs_evaluations);
  state.counters["periods"] = static_cast<double>(f.rhs_evaluations) / plain;
  state.counters["products"] = f.products;
  state.counters["largest_mu"] = f.largest_nontrivial_modulus;
}

void BM_StripKrylovDominant(benchmark::State& state) { strip_floquet(state, strip_floquet_defaults()); }
BENCHMARK(BM_StripKrylovDominant)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

void BM_StripFullMonodromy(benchmark::State& state) {
  FloquetOptions options;
  options.method = FloquetMethod::kFullMonodromy;
  strip_floquet(state, options);
}
BENCHMARK(BM_StripFullMonodromy)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
