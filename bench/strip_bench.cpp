// Strip theory's cost (issue 11): the wing of cases/stall-flutter-lco.toml with 2 bending + 2
// torsion Ritz modes (coupled) and ONERA stall at 16 Gauss stations, at 14 m/s, rtol 1e-8,
// atol 1e-10: 300 periods of the two-mode model's settled cycle, and one right-hand side.
#include <benchmark/benchmark.h>

#include <limits>

#include "case_file.hpp"
#include "harmonic/strip_harmonic_balance.hpp"
#include "integrators/cvode_integrator.hpp"
#include "integrators/event_driven_integration.hpp"
#include "integrators/odeint_integrator.hpp"
#include "model/cantilever_structure.hpp"
#include "model/modal_model.hpp"
#include "model/strip_aeroelastic_system.hpp"
#include "simulation/time_simulation.hpp"

namespace {

using namespace stallflutter;

struct StripCase {
  Case c;
  StripStructure structure;
  double period_tau = 0.0;  // of the two-mode model's settled cycle
};

const StripCase& strip_case() {
  static const StripCase sc = [] {
    StripCase s;
    s.c = load_case(std::string(STALLFLUTTER_SOURCE_DIR) + "/cases/stall-flutter-lco.toml", {});
    const ModelDefinition& d = s.c.model;
    const CantileverModes modes =
        compute_cantilever_modes(cantilever_properties(d.structure.cantilever, d.chord_m), CantileverModesOptions{2, 2});
    const CantileverModalModel table = modal_model_from_cantilever(modes);
    StripOptions options;
    options.stations = 16;
    s.structure = strip_structure_from_modal(table.model, d.air_density_kg_m3, 0.0, 0.0, options).structure;
    const SimulationSummary settled = simulate(d, 14.0, s.c.disturbance, s.c.simulation);
    s.period_tau = settled.cycle.period_s * 14.0 / d.semi_chord_m();
    return s;
  }();
  return sc;
}

// Switches the stations' regions at their kinks and counts the maxima of the section mode.
struct CountCycles {
  StripAeroelasticSystem& system;
  int maxima = 0;
  StepAction on_step(const StepView& step, std::vector<double>& restart_state) {
    if (step.status != StepStatus::kEventFound) return StepAction::kContinue;
    maxima += step.events[system.event_section()] < 0;
    bool switched = false;
    for (std::size_t k = 0; k < 2 * static_cast<std::size_t>(system.stations()); ++k) {
      if (step.events[k] != 0) {
        system.cross(k, step.events[k], step.t, step.y);
        switched = true;
      }
    }
    if (!switched) return StepAction::kContinue;
    restart_state.assign(step.y.begin(), step.y.end());
    return StepAction::kRestart;
  }
};

// Arg: 0 CVODE Adams, 3 Odeint fehlberg78 (simulate_bench's numbering).
void BM_StripThreeHundredCycles(benchmark::State& state) {
  const StripCase& sc = strip_case();
  const IntegrationTolerances tolerances{1e-8, 1e-10};
  long rhs = 0, steps = 0;
  int maxima = 0, regions_stalled = 0;
  for (auto _ : state) {
    StripAeroelasticSystem system(sc.structure, sc.c.model.aero, sc.c.model.root_angle_rad, 14.0);
    std::vector<double> y0 = system.steady_state(Eigen::VectorXd::Zero(system.modes()));
    y0[system.index_rate(0)] += 0.05;  // a kick, as the case's disturbance
    CountCycles caller{system};
    std::unique_ptr<TimeIntegrator> integrator;
    if (state.range(0) == 0) {
      CvodeOptions o;
      o.tolerances = tolerances;
      integrator = std::make_unique<CvodeIntegrator>(system, o);
    } else {
      OdeintOptions o;
      o.method = OdeintMethod::kFehlberg78;
      o.tolerances = tolerances;
      integrator = std::make_unique<OdeintIntegrator>(system, o);
    }
    const IntegrationRun run = integrate_with_events(*integrator, 0.0, y0, 300.0 * sc.period_tau, caller);
    if (!run.usable()) {
      state.SkipWithError(run.BriefReport().c_str());
      return;
    }
    rhs = integrator->statistics().rhs_evaluations;
    steps = integrator->statistics().steps;
    maxima = caller.maxima;
    regions_stalled = 0;
    for (int r : system.regions()) regions_stalled += r != system.deviation().region(0.0);
  }
  state.counters["maxima"] = maxima;
  state.counters["rhs_evaluations"] = static_cast<double>(rhs);
  state.counters["steps"] = static_cast<double>(steps);
  state.counters["states"] = static_cast<double>(StripAeroelasticSystem(sc.structure, sc.c.model.aero, 0.0, 14.0).state_size());
  state.SetLabel(state.range(0) == 0 ? "adams" : "fehlberg78");
}
BENCHMARK(BM_StripThreeHundredCycles)->Arg(0)->Arg(3)->Unit(benchmark::kMillisecond);

// One right-hand side, 2 + 2 modes at N stations, chained through the state (its latency).
void BM_StripRightHandSide(benchmark::State& state) {
  const Case c = load_case(std::string(STALLFLUTTER_SOURCE_DIR) + "/cases/stall-flutter-lco.toml", {});
  const CantileverModes modes = compute_cantilever_modes(
      cantilever_properties(c.model.structure.cantilever, c.model.chord_m), CantileverModesOptions{2, 2});
  StripOptions options;
  options.stations = static_cast<int>(state.range(0));
  const StripStructure structure =
      strip_structure_from_modal(modal_model_from_cantilever(modes).model, c.model.air_density_kg_m3, 0.0, 0.0, options)
          .structure;
  StripAeroelasticSystem system(structure, c.model.aero, c.model.root_angle_rad, 14.0);
  std::vector<double> y = system.steady_state(Eigen::Vector4d(0.02, 0.01, 0.03, 0.005)), ydot(y.size());
  OdeSystem& ode = system;
  for (auto _ : state) {
    ode.rhs(0.0, y, ydot);
    y[1] += 1e-15 * ydot[ydot.size() - 1];
    benchmark::DoNotOptimize(ydot.data());
  }
}
BENCHMARK(BM_StripRightHandSide)->Arg(4)->Arg(16)->Arg(64);

// HB-8 of cases/stall-flutter-strip.toml (2 + 2 modes, 16 stations) at 12 m/s, re-solved from
// the padded HB-4 solution (its neighbourhood): Newton with the analytic AFT Jacobian,
// 612 unknowns, 1024 samples per station.
void BM_StripHbn(benchmark::State& state) {
  const Case c = load_case(std::string(STALLFLUTTER_SOURCE_DIR) + "/cases/stall-flutter-strip.toml", {});
  const double speed = 12.0;
  StripAeroelasticSystem system(*c.strip, c.model.aero, c.model.root_angle_rad, speed);
  const StripEquilibrium eq = strip_static_equilibrium(system, Eigen::VectorXd::Zero(system.modes()));
  std::vector<double> y0 = system.steady_state(eq.q);
  y0[system.index_q(0)] += c.disturbance.q[0];
  system.set_regions_from_state(0.0, y0);
  SimulationOptions options = simulation_options_at(c, speed);
  options.record_history = false;
  const SimulationSummary td = simulate_from_state(system, y0, eq.q, options);
  const StripCycleSamples samples = strip_cycle_samples(system, td.cycle.samples, options);
  HbnOptions four;
  four.harmonics = 4;
  const StripHarmonicBalance hb4(*c.strip, c.model.aero, c.model.root_angle_rad, speed, four);
  const StripHbnResult start = hb4.solve(hb4.guess_from_samples(samples));
  if (!start.converged()) {
    state.SkipWithError(start.BriefReport().c_str());
    return;
  }
  HbnOptions eight;
  eight.harmonics = 8;
  const StripHarmonicBalance hb8(*c.strip, c.model.aero, c.model.root_angle_rad, speed, eight);
  int iterations = 0;
  for (auto _ : state) {
    const StripHbnResult r = hb8.solve(start.solution.resized(8));
    if (!r.converged()) {
      state.SkipWithError(r.BriefReport().c_str());
      return;
    }
    iterations = r.iterations;
    benchmark::DoNotOptimize(r.frequency_hz);
  }
  state.counters["iterations"] = iterations;
}
BENCHMARK(BM_StripHbn)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
