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
// BM_Strip* (the plain period at the Krylov integration's tolerances, 1e-9 / 1e-11, fehlberg78),
// and BM_StripHill: Hill's method on the HB-N of that cycle (N = 8, 16), its cost in periods by time.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <map>
#include <vector>

#include "../apps/case_file.hpp"
#include "../tests/test_systems.hpp"
#include "harmonic/strip_harmonic_balance.hpp"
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
  SettledSamples samples;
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
    r.samples = run.summary.cycle.samples;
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

// Hill's method on the HB-N of the same cycle (StripHarmonicBalance::hill_exponents): the
// largest nontrivial exponent by Newton from the Krylov multiplier's log(mu) / T, on HB-N
// solutions climbed from the cycle's samples (N = 1, 2, 4, 8, 16; the argument is N). The
// counter `periods` is its time over the plain period's, both timed in this run.
void BM_StripHill(benchmark::State& state) {
  const StripSetup& s = strip_setup();
  if (s.y0.empty()) state.SkipWithError("the strip case did not settle");
  const int harmonics = static_cast<int>(state.range(0));
  static std::map<int, StripHbnSolution> solutions;
  static std::complex<double> seed;
  if (solutions.empty()) {
    StripAeroelasticSystem system = strip_system(s);
    SimulationOptions options = s.c.simulation;
    options.cvode.tolerances = {1e-10, 1e-12};
    const StripCycleSamples samples = strip_cycle_samples(system, s.samples, options, 1024);
    StripHbnSolution x;
    for (int n : {1, 2, 4, 8, 16}) {
      HbnOptions ho;
      ho.harmonics = n;
      const StripHarmonicBalance hb(*s.c.strip, s.c.model.aero, s.c.model.root_angle_rad, 12.0, ho);
      const StripHbnResult r = hb.solve(n == 1 ? hb.guess_from_samples(samples) : x.resized(n));
      if (!r.converged()) break;
      x = r.solution;
      solutions[n] = x;
    }
    StripAeroelasticSystem fs = strip_system(s);
    FloquetOptions f = strip_floquet_defaults();
    f.start_tau = s.tau0;
    const FloquetResult k = floquet_multipliers(fs, s.y0, s.period_tau, f);
    for (const std::complex<double>& mu : k.multipliers) {
      if (k.usable() && mu != k.trivial) {
        seed = std::log(mu) / s.period_tau;
        break;
      }
    }
  }
  if (!solutions.contains(harmonics)) {
    state.SkipWithError("no HB-N solution");
    return;
  }
  HbnOptions ho;
  ho.harmonics = harmonics;
  const StripHarmonicBalance hb(*s.c.strip, s.c.model.aero, s.c.model.root_angle_rad, 12.0, ho);
  std::vector<HillExponent> e;
  for (auto _ : state) {
    e = hb.hill_exponents(solutions[harmonics], {seed});
    benchmark::DoNotOptimize(e.data());
  }
  if (e.empty() || !e.front().converged()) {
    state.SkipWithError(e.empty() ? "no exponent" : e.front().message.c_str());
    return;
  }
  // The plain period's time in the same run, for the cost in periods (the machine's noise cancels).
  static const double plain_ms = [&] {
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < 200; ++i) benchmark::DoNotOptimize(strip_plain_rhs(s));
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / 200.0;
  }();
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < 20; ++i) benchmark::DoNotOptimize(hb.hill_exponents(solutions[harmonics], {seed}).data());
  const double hill_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / 20.0;
  state.counters["periods"] = hill_ms / plain_ms;
  state.counters["newton_steps"] = e.front().iterations;
  state.counters["largest_mu"] = std::abs(e.front().multiplier);
}
BENCHMARK(BM_StripHill)->Arg(8)->Arg(16)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
