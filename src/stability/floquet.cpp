#include "stability/floquet.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <functional>
#include <limits>

#include "numerics/damped_newton.hpp"
#include "numerics/ode_system.hpp"
#include "numerics/option_checks.hpp"
#include "simulation/limit_cycle.hpp"
#include "stability/variational_block.hpp"

namespace stallflutter {

namespace {

// The aeroelastic system with its node events as the switching surfaces, and with pitch
// freeplay its two corner events after them (k = 2, 3).
class AeroelasticSwitching final : public PiecewiseOdeSystem {
 public:
  explicit AeroelasticSwitching(AeroelasticSystem& system)
      : system_(system), events_(system.event_count()), alpha_gradient_(system.state_size(), 0.0) {
    // alpha_ref is linear in y: its coefficients by unit differences (exact up to rounding).
    std::vector<double> y(system.state_size(), 0.0);
    const double at_zero = system.alpha_reference(0.0, y);
    for (std::size_t i = 0; i < y.size(); ++i) {
      y[i] = 1.0;
      alpha_gradient_[i] = system.alpha_reference(0.0, y) - at_zero;
      y[i] = 0.0;
    }
  }

  [[nodiscard]] std::size_t state_size() const override { return system_.state_size(); }
  bool rhs(double t, std::span<const double> y, std::span<double> ydot) override {
    return system_.rhs(t, y, ydot);
  }
  [[nodiscard]] std::size_t event_count() const override { return system_.pitch_freeplay() ? 4 : 2; }
  void events(double t, std::span<const double> y, std::span<double> g) override {
    system_.events(t, y, events_);
    g[0] = events_[kEventNodeBelow];
    g[1] = events_[kEventNodeAbove];
    if (system_.pitch_freeplay()) {
      g[2] = events_[kEventFreeplayBelow];
      g[3] = events_[kEventFreeplayAbove];
    }
  }
  double switching_gradient(double t, std::span<const double> y, std::size_t k,
                            std::span<double> gradient) override {
    if (k >= 2) {
      system_.freeplay_event_gradient(gradient);  // q2 - corner: no time dependence
      return 0.0;
    }
    // Both node functions are alpha_ref - node: the same gradient. d/dt: the gust, if any.
    std::copy(alpha_gradient_.begin(), alpha_gradient_.end(), gradient.begin());
    const double ht = 1e-6 * (1.0 + std::abs(t));
    return (system_.alpha_reference(t + ht, y) - system_.alpha_reference(t - ht, y)) / (2.0 * ht);
  }
  bool jacobian(double t, std::span<const double> y, std::span<double> jacobian) override {
    system_.jacobian(t, y, jacobian);
    return true;
  }
  [[nodiscard]] std::vector<PassiveState> passive_states() const override { return system_.passive_states(); }
  void cross(std::size_t k, int direction, double t, std::span<const double> y) override {
    if (k >= 2) {
      system_.update_freeplay_region_after_event(k == 2 ? kEventFreeplayBelow : kEventFreeplayAbove, direction,
                                                 y[system_.index_q(1)]);
      return;
    }
    const int event = k == 0 ? kEventNodeBelow : kEventNodeAbove;
    system_.update_region_after_event(event, direction, system_.alpha_reference(t, y));
  }

 private:
  AeroelasticSystem& system_;
  std::vector<double> events_;
  std::vector<double> alpha_gradient_;
};

// Strip theory with its node events (2 per station, the first 2 N) as the switching surfaces;
// the section and limit events after them are ignored. The system's own gradient is exact.
class StripSwitching final : public PiecewiseOdeSystem {
 public:
  explicit StripSwitching(StripAeroelasticSystem& system)
      : system_(system), events_(system.event_count()), count_(2 * static_cast<std::size_t>(system.stations())) {}

  [[nodiscard]] std::size_t state_size() const override { return system_.state_size(); }
  bool rhs(double t, std::span<const double> y, std::span<double> ydot) override { return system_.rhs(t, y, ydot); }
  [[nodiscard]] std::size_t event_count() const override { return count_; }
  void events(double t, std::span<const double> y, std::span<double> g) override {
    system_.events(t, y, events_);
    std::copy_n(events_.begin(), count_, g.begin());
  }
  double switching_gradient(double t, std::span<const double> y, std::size_t k,
                            std::span<double> gradient) override {
    return system_.switching_gradient(t, y, k, gradient);
  }
  void cross(std::size_t k, int direction, double t, std::span<const double> y) override {
    system_.cross(k, direction, t, y);
  }

 private:
  StripAeroelasticSystem& system_;
  std::vector<double> events_;
  std::size_t count_;
};

// Sets the wrapped system's regions from a state at t (how every integration of a period starts).
using RegionSetter = std::function<void(double t, std::span<const double> y)>;

}  // namespace

Monodromy monodromy(PiecewiseOdeSystem& system, std::span<const double> y0, double t0,
                    double duration, const MonodromyOptions& options) {
  Monodromy result;
  if (!options.IsValid(&result.message)) {
    result.termination = MonodromyTermination::kInvalidOptions;
    return result;
  }
  const std::size_t n = system.state_size();
  if (y0.size() != n) {
    result.message = fmt::format("monodromy: the state has {} components, the system {}", y0.size(), n);
    return result;
  }
  if (!(std::isfinite(duration) && duration > 0.0) || !std::isfinite(t0)) {
    result.message = fmt::format("monodromy: needs a finite start and a positive duration, got {} and {}",
                                 t0, duration);
    return result;
  }
  variational::BlockSettings settings;
  settings.tolerances = options.tolerances;
  settings.jacobian_step = options.jacobian_step;
  settings.max_internal_steps = options.max_internal_steps;
  settings.max_crossings = options.max_crossings;
  settings.closed_form_jacobian = options.closed_form_jacobian;
  const auto ni = static_cast<Eigen::Index>(n);
  variational::BlockFlow flow = variational::integrate_block(system, y0, Eigen::MatrixXd::Identity(ni, ni), t0,
                                                             duration, settings, "monodromy");
  result.termination = flow.termination;
  result.message = std::move(flow.message);
  result.crossings = flow.crossings;
  result.steps = flow.steps;
  result.rhs_evaluations = flow.rhs_evaluations;
  result.system_rhs_evaluations = flow.system_rhs_evaluations;
  if (flow.final_state.empty()) return result;
  result.final_state = std::move(flow.final_state);
  result.matrix = std::move(flow.block);
  if (result.termination == MonodromyTermination::kNonFiniteMatrix) {
    result.message = "monodromy: the monodromy matrix is not finite";
  }
  return result;
}

const char* to_string(MonodromyTermination t) {
  switch (t) {
    case MonodromyTermination::kComputed: return "computed";
    case MonodromyTermination::kCrossingFailed: return "crossing_failed";
    case MonodromyTermination::kCrossingLimit: return "crossing_limit";
    case MonodromyTermination::kIntegrationFailed: return "integration_failed";
    case MonodromyTermination::kNonFiniteMatrix: return "non_finite_matrix";
    case MonodromyTermination::kInvalidInput: return "invalid_input";
    case MonodromyTermination::kInvalidOptions: return "invalid_options";
  }
  return "invalid_input";
}

std::string Monodromy::BriefReport() const {
  return fmt::format("Monodromy {}: {}", to_string(termination), message);
}

const char* to_string(FloquetTermination t) {
  switch (t) {
    case FloquetTermination::kComputed: return "computed";
    case FloquetTermination::kIntegrationFailed: return "integration_failed";
    case FloquetTermination::kEigenvalueFailure: return "eigenvalue_failure";
    case FloquetTermination::kNotConverged: return "not_converged";
    case FloquetTermination::kInvalidInput: return "invalid_input";
    case FloquetTermination::kInvalidOptions: return "invalid_options";
  }
  return "invalid_input";
}

const char* to_string(FloquetMethod method) {
  switch (method) {
    case FloquetMethod::kKrylov: return "krylov";
    case FloquetMethod::kFullMonodromy: return "full_monodromy";
  }
  return "krylov";
}

const char* to_string(PeriodicOrbitTermination t) {
  switch (t) {
    case PeriodicOrbitTermination::kConverged: return "converged";
    case PeriodicOrbitTermination::kMaxIterations: return "max_iterations";
    case PeriodicOrbitTermination::kDiverged: return "diverged";
    case PeriodicOrbitTermination::kSingularSystem: return "singular_system";
    case PeriodicOrbitTermination::kIntegrationFailed: return "integration_failed";
    case PeriodicOrbitTermination::kMultipliersFailed: return "multipliers_failed";
    case PeriodicOrbitTermination::kInvalidInput: return "invalid_input";
    case PeriodicOrbitTermination::kInvalidOptions: return "invalid_options";
  }
  return "invalid_input";
}

std::string FloquetResult::BriefReport() const {
  return fmt::format("Floquet {}: {}", to_string(termination), message);
}

std::string PeriodicOrbit::BriefReport() const {
  return fmt::format("Shooting {}: {}", to_string(termination), message);
}

namespace {

bool valid_integration(std::string* why, const char* owner, const IntegrationTolerances& tolerances,
                       double jacobian_step, long max_internal_steps) {
  if (!tolerances.IsValid(why, owner)) return false;
  if (!(jacobian_step > 0.0 && jacobian_step < 1.0)) {
    return refuse(why, fmt::format("{}::jacobian_step = {} must lie in (0, 1)", owner, jacobian_step));
  }
  if (max_internal_steps < 1) {
    return refuse(why, fmt::format("{}::max_internal_steps = {} must be at least 1", owner, max_internal_steps));
  }
  return true;
}

}  // namespace

bool MonodromyOptions::IsValid(std::string* why) const {
  if (!valid_integration(why, "MonodromyOptions", tolerances, jacobian_step, max_internal_steps)) return false;
  if (max_crossings < 0) {
    return refuse(why, fmt::format("MonodromyOptions::max_crossings = {} must not be negative", max_crossings));
  }
  return true;
}

bool FloquetOptions::IsValid(std::string* why) const {
  if (!valid_integration(why, "FloquetOptions", tolerances, jacobian_step, max_internal_steps)) return false;
  if (!(stability_tolerance >= 0.0 && stability_tolerance < 1.0)) {
    return refuse(why, fmt::format("FloquetOptions::stability_tolerance = {} must lie in [0, 1)", stability_tolerance));
  }
  if (!std::isfinite(start_tau)) {
    return refuse(why, fmt::format("FloquetOptions::start_tau = {} must be finite", start_tau));
  }
  if (method != FloquetMethod::kKrylov && method != FloquetMethod::kFullMonodromy) {
    return refuse(why, fmt::format("FloquetOptions::method = {} must be kKrylov or kFullMonodromy",
                                   static_cast<int>(method)));
  }
  if (method == FloquetMethod::kKrylov && !krylov.IsValid(why)) return false;
  return true;
}

bool PeriodicOrbitOptions::IsValid(std::string* why) const {
  if (!floquet.IsValid(why)) return false;
  if (max_iterations < 1) {
    return refuse(why, fmt::format("PeriodicOrbitOptions::max_iterations = {} must be at least 1", max_iterations));
  }
  if (!(tolerance > 0.0 && std::isfinite(tolerance))) {
    return refuse(why, fmt::format("PeriodicOrbitOptions::tolerance = {} must be positive and finite", tolerance));
  }
  if (section_mode != 0 && section_mode != 1) {
    return refuse(why, fmt::format("PeriodicOrbitOptions::section_mode = {} must be 0 (bending) or 1 (torsion)",
                                   section_mode));
  }
  return true;
}

FloquetResult classify_multipliers(const Eigen::MatrixXd& monodromy_matrix, double stability_tolerance) {
  FloquetResult r;
  r.monodromy = monodromy_matrix;
  if (monodromy_matrix.rows() == 0 || monodromy_matrix.rows() != monodromy_matrix.cols() ||
      !monodromy_matrix.allFinite()) {
    r.termination = FloquetTermination::kInvalidInput;
    r.message = "classify_multipliers: needs a finite square matrix";
    return r;
  }
  const Eigen::EigenSolver<Eigen::MatrixXd> eigen(monodromy_matrix, false);
  if (eigen.info() != Eigen::Success) {
    r.termination = FloquetTermination::kEigenvalueFailure;
    r.message = "classify_multipliers: the eigenvalue iteration did not converge";
    return r;
  }
  const Eigen::VectorXcd& values = eigen.eigenvalues();
  r.multipliers.assign(values.data(), values.data() + values.size());
  std::sort(r.multipliers.begin(), r.multipliers.end(),
            [](const std::complex<double>& a, const std::complex<double>& b) {
              const double ma = std::abs(a), mb = std::abs(b);
              return ma != mb ? ma > mb : a.imag() > b.imag();
            });
  std::size_t trivial = 0;
  for (std::size_t i = 1; i < r.multipliers.size(); ++i) {
    if (std::abs(r.multipliers[i] - 1.0) < std::abs(r.multipliers[trivial] - 1.0)) trivial = i;
  }
  r.trivial = r.multipliers[trivial];
  r.largest_nontrivial_modulus = 0.0;
  for (std::size_t i = 0; i < r.multipliers.size(); ++i) {
    if (i != trivial) r.largest_nontrivial_modulus = std::max(r.largest_nontrivial_modulus, std::abs(r.multipliers[i]));
  }
  r.termination = FloquetTermination::kComputed;
  r.stable = r.largest_nontrivial_modulus < 1.0 - stability_tolerance;
  r.message = fmt::format("{} multipliers; largest nontrivial |mu| = {:.8g}: {}", r.multipliers.size(),
                          r.largest_nontrivial_modulus, r.stable ? "stable" : "not stable");
  return r;
}

namespace {

DominantMultipliersOptions krylov_options(const FloquetOptions& options) {
  DominantMultipliersOptions k = options.krylov;
  k.autonomous = true;
  return k;
}

// max_i |y_i(T) - y0_i| / max(1, max_i |y0_i|)
double closure(std::span<const double> y0, std::span<const double> y_end) {
  double difference = 0.0, scale = 1.0;
  for (std::size_t i = 0; i < y0.size(); ++i) {
    difference = std::max(difference, std::abs(y_end[i] - y0[i]));
    scale = std::max(scale, std::abs(y0[i]));
  }
  return difference / scale;
}

// The Krylov path of floquet_multipliers: the region is set from y0 before every integration.
FloquetResult krylov_multipliers(PiecewiseOdeSystem& switching, const RegionSetter& set_regions,
                                 const std::vector<double>& y0, double period_tau, const FloquetOptions& options) {
  const DominantMultipliersOptions k = krylov_options(options);
  auto reset = [&] { set_regions(options.start_tau, y0); };
  reset();
  const DominantMultipliers d = dominant_multipliers(switching, y0, options.start_tau, period_tau, k, reset);
  FloquetResult r;
  r.method = FloquetMethod::kKrylov;
  r.kink_crossings = d.crossings;
  r.products = d.products;
  r.rhs_evaluations = d.rhs_evaluations;
  switch (d.termination) {
    case DominantMultipliersTermination::kConverged: r.termination = FloquetTermination::kComputed; break;
    case DominantMultipliersTermination::kNotConverged: r.termination = FloquetTermination::kNotConverged; break;
    case DominantMultipliersTermination::kIntegrationFailed: r.termination = FloquetTermination::kIntegrationFailed; break;
    case DominantMultipliersTermination::kEigenvalueFailure: r.termination = FloquetTermination::kEigenvalueFailure; break;
    case DominantMultipliersTermination::kInvalidInput: r.termination = FloquetTermination::kInvalidInput; break;
    case DominantMultipliersTermination::kInvalidOptions: r.termination = FloquetTermination::kInvalidOptions; break;
  }
  if (!d.final_state.empty()) r.closure_error = closure(y0, d.final_state);
  if (!d.converged()) {
    r.message = d.message;
    return r;
  }
  r.trivial = d.trivial;
  r.multipliers.assign(d.multipliers.begin(), d.multipliers.begin() + d.wanted);
  r.largest_nontrivial_modulus = std::abs(d.multipliers.front());
  r.multipliers.push_back(d.trivial);
  std::stable_sort(r.multipliers.begin(), r.multipliers.end(),
                   [](const std::complex<double>& a, const std::complex<double>& b) {
                     const double ma = std::abs(a), mb = std::abs(b);
                     return ma != mb ? ma > mb : a.imag() > b.imag();
                   });
  r.stable = r.largest_nontrivial_modulus < 1.0 - options.stability_tolerance;
  r.message = fmt::format("{} dominant multipliers over one period of {:.10g} (tau) by Krylov ({} products), {} kink "
                          "crossings; trivial multiplier {:.3e} from 1; largest nontrivial |mu| = {:.8g}: {}",
                          d.wanted, period_tau, d.products, r.kink_crossings, std::abs(r.trivial - 1.0),
                          r.largest_nontrivial_modulus, r.stable ? "stable" : "not stable");
  return r;
}

MonodromyOptions monodromy_options(const FloquetOptions& options) {
  MonodromyOptions m;
  m.tolerances = options.tolerances;
  m.jacobian_step = options.jacobian_step;
  m.max_internal_steps = options.max_internal_steps;
  m.closed_form_jacobian = options.closed_form_jacobian;
  return m;
}

// floquet_multipliers of any system through its switching view (regions set from y0 by set_regions).
FloquetResult floquet_of(PiecewiseOdeSystem& switching, const RegionSetter& set_regions, const std::vector<double>& y0,
                         double period_tau, const FloquetOptions& options) {
  FloquetResult refusal;
  if (!options.IsValid(&refusal.message)) {
    refusal.termination = FloquetTermination::kInvalidOptions;
    return refusal;
  }
  if (y0.size() != switching.state_size()) {
    refusal.message = fmt::format("floquet_multipliers: the state has {} components, the system {}", y0.size(),
                                  switching.state_size());
    return refusal;
  }
  if (options.method == FloquetMethod::kKrylov) return krylov_multipliers(switching, set_regions, y0, period_tau, options);
  set_regions(options.start_tau, y0);
  const Monodromy monodromy_result = monodromy(switching, y0, options.start_tau, period_tau, monodromy_options(options));
  if (!monodromy_result.usable()) {
    FloquetResult r;
    r.termination = FloquetTermination::kIntegrationFailed;
    r.message = monodromy_result.message;
    r.kink_crossings = monodromy_result.crossings;
    return r;
  }
  FloquetResult r = classify_multipliers(monodromy_result.matrix, options.stability_tolerance);
  r.kink_crossings = monodromy_result.crossings;
  r.products = static_cast<int>(y0.size());
  r.rhs_evaluations = monodromy_result.system_rhs_evaluations;
  r.closure_error = closure(y0, monodromy_result.final_state);
  if (r.usable()) {
    r.message = fmt::format("{} multipliers over one period of {:.10g} (tau), {} kink crossings; trivial "
                            "multiplier {:.3e} from 1; largest nontrivial |mu| = {:.8g}: {}",
                            r.multipliers.size(), period_tau, r.kink_crossings, std::abs(r.trivial - 1.0),
                            r.largest_nontrivial_modulus, r.stable ? "stable" : "not stable");
  }
  return r;
}

// find_periodic_orbit of any system through its switching view; `phase`: the index of the
// section mode's rate.
PeriodicOrbit shoot(PiecewiseOdeSystem& switching, const RegionSetter& set_regions, std::size_t phase,
                    const std::vector<double>& y_guess, double period_guess, const PeriodicOrbitOptions& options) {
  PeriodicOrbit orbit;
  auto finish = [&](PeriodicOrbitTermination t, std::string why) {
    orbit.termination = t;
    orbit.message = std::move(why);
    return orbit;
  };
  if (std::string why; !options.IsValid(&why)) return finish(PeriodicOrbitTermination::kInvalidOptions, why);
  const std::size_t n = switching.state_size();
  if (y_guess.size() != n || !(period_guess > 0.0)) {
    return finish(PeriodicOrbitTermination::kInvalidInput,
                  fmt::format("find_periodic_orbit: needs a full state ({} components, got {}) and a positive "
                              "period (got {})",
                              n, y_guess.size(), period_guess));
  }
  const auto ni = static_cast<Eigen::Index>(n);
  const MonodromyOptions m = monodromy_options(options.floquet);
  const double t0 = options.floquet.start_tau;

  // x = (y0, T); G(x) = (y(T; y0) - y0, q'_mode(y0)), and the closure is max |G_i| over the
  // state's scale max(1, max |y0_i|). Each evaluation is one shot, which also gives the
  // Jacobian [Phi - I, f(y(T)); e_phase^T, 0] (Newton asks for it at the last shot's x).
  Monodromy shot;
  std::string failure;
  auto state_scale = [n](const Eigen::VectorXd& x) {
    double scale = 1.0;
    for (std::size_t i = 0; i < n; ++i) scale = std::max(scale, std::abs(x[static_cast<Eigen::Index>(i)]));
    return scale;
  };
  DampedNewtonProblem problem;
  problem.residual = [&](const Eigen::VectorXd& x, Eigen::VectorXd& g) {
    const double period = x[ni];
    if (!(period > 0.0)) {
      failure = "find_periodic_orbit: the period became non-positive";
      return false;
    }
    const std::vector<double> y(x.data(), x.data() + ni);
    set_regions(t0, y);
    shot = monodromy(switching, y, t0, period, m);
    if (!shot.usable()) {
      failure = "find_periodic_orbit: " + shot.message;
      return false;
    }
    g.resize(ni + 1);
    for (std::size_t i = 0; i < n; ++i) g[static_cast<Eigen::Index>(i)] = shot.final_state[i] - y[i];
    g[ni] = y[phase];
    return true;
  };
  problem.jacobian = [&](const Eigen::VectorXd& x, Eigen::MatrixXd& a) {
    std::vector<double> f(n);
    if (!switching.rhs(t0 + x[ni], shot.final_state, f)) {
      failure = "find_periodic_orbit: the right-hand side rejected the state";
      return false;
    }
    a = Eigen::MatrixXd::Zero(ni + 1, ni + 1);
    a.topLeftCorner(ni, ni) = shot.matrix - Eigen::MatrixXd::Identity(ni, ni);
    for (std::size_t i = 0; i < n; ++i) a(static_cast<Eigen::Index>(i), ni) = f[i];
    a(ni, static_cast<Eigen::Index>(phase)) = 1.0;
    return true;
  };
  problem.residual_norm = [&](const Eigen::VectorXd& x, const Eigen::VectorXd& g) {
    return g.allFinite() ? g.cwiseAbs().maxCoeff() / state_scale(x) : std::numeric_limits<double>::infinity();
  };
  DampedNewtonOptions newton;
  newton.max_iterations = options.max_iterations;
  newton.residual_tolerance = options.tolerance;
  newton.step_tolerance = std::numeric_limits<double>::infinity();  // the closure alone decides
  newton.line_search = false;  // undamped: every shot is costly; a closure that doubles ends it
  newton.max_growth = 2.0;
  newton.factorization = DampedNewtonOptions::Factorization::kFullPivLu;
  newton.min_rcond = 0.0;

  Eigen::VectorXd x(ni + 1);
  for (std::size_t i = 0; i < n; ++i) x[static_cast<Eigen::Index>(i)] = y_guess[i];
  x[ni] = period_guess;
  const DampedNewtonSummary summary = solve_damped_newton(newton, problem, x);
  orbit.iterations = summary.iterations;
  orbit.state.assign(x.data(), x.data() + ni);
  orbit.period_tau = x[ni];
  orbit.closure_error = summary.residual_norm;
  switch (summary.termination) {
    case DampedNewtonTermination::kConverged: break;
    case DampedNewtonTermination::kMaxIterations:
    case DampedNewtonTermination::kDiverged:
    case DampedNewtonTermination::kLineSearchFailed:  // not searched: undamped
      return finish(summary.termination == DampedNewtonTermination::kDiverged ? PeriodicOrbitTermination::kDiverged
                                                                              : PeriodicOrbitTermination::kMaxIterations,
                    fmt::format("find_periodic_orbit: no convergence after {} iterations (closure {:.3e})",
                                summary.iterations, summary.residual_norm));
    case DampedNewtonTermination::kSingularJacobian:
      return finish(PeriodicOrbitTermination::kSingularSystem, "find_periodic_orbit: singular shooting system");
    case DampedNewtonTermination::kEvaluationFailed:
      return finish(PeriodicOrbitTermination::kIntegrationFailed, failure);
    case DampedNewtonTermination::kNonFiniteResidual:
      return finish(PeriodicOrbitTermination::kIntegrationFailed, "find_periodic_orbit: the closure is not finite");
    case DampedNewtonTermination::kInvalidOptions:
      return finish(PeriodicOrbitTermination::kInvalidOptions, summary.message);
  }
  orbit.floquet = classify_multipliers(shot.matrix, options.floquet.stability_tolerance);
  orbit.floquet.kink_crossings = shot.crossings;
  double difference = 0.0;
  for (std::size_t i = 0; i < n; ++i) difference = std::max(difference, std::abs(shot.final_state[i] - orbit.state[i]));
  orbit.floquet.closure_error = difference / state_scale(x);
  if (!orbit.floquet.usable()) {
    return finish(PeriodicOrbitTermination::kMultipliersFailed, "find_periodic_orbit: " + orbit.floquet.message);
  }
  finish(PeriodicOrbitTermination::kConverged,
         fmt::format("converged in {} Newton iterations: closure {:.2e}, period {:.10g} (tau), largest nontrivial "
                     "|mu| = {:.8g}",
                     orbit.iterations, orbit.closure_error, orbit.period_tau,
                     orbit.floquet.largest_nontrivial_modulus));
  orbit.floquet.message = orbit.message;
  return orbit;
}

// Both systems set their regions from a state the same way.
template <class System>
RegionSetter regions_of(System& system) {
  return [&system](double t, std::span<const double> y) { system.set_regions_from_state(t, y); };
}

}  // namespace

FloquetResult floquet_multipliers(AeroelasticSystem& system, std::vector<double> y0, double period_tau,
                                  const FloquetOptions& options) {
  AeroelasticSwitching switching(system);
  return floquet_of(switching, regions_of(system), y0, period_tau, options);
}

FloquetResult floquet_multipliers(StripAeroelasticSystem& system, std::vector<double> y0, double period_tau,
                                  const FloquetOptions& options) {
  StripSwitching switching(system);
  return floquet_of(switching, regions_of(system), y0, period_tau, options);
}

PeriodicOrbit find_periodic_orbit(AeroelasticSystem& system, std::vector<double> y_guess, double period_guess,
                                  const PeriodicOrbitOptions& options) {
  AeroelasticSwitching switching(system);
  const auto mode = static_cast<std::size_t>(std::clamp(options.section_mode, 0, 1));  // else IsValid refuses
  return shoot(switching, regions_of(system), system.index_rate(mode), y_guess, period_guess, options);
}

PeriodicOrbit find_periodic_orbit(StripAeroelasticSystem& system, std::vector<double> y_guess, double period_guess,
                                  const PeriodicOrbitOptions& options) {
  if (options.section_mode >= system.modes()) {
    PeriodicOrbit orbit;
    orbit.termination = PeriodicOrbitTermination::kInvalidOptions;
    orbit.message = fmt::format("PeriodicOrbitOptions::section_mode = {} must be a mode of the strip structure "
                                "(0 to {})",
                                options.section_mode, system.modes() - 1);
    return orbit;
  }
  StripSwitching switching(system);
  const auto mode = static_cast<std::size_t>(std::max(options.section_mode, 0));  // negative: IsValid refuses
  return shoot(switching, regions_of(system), system.index_rate(mode), y_guess, period_guess, options);
}

FloquetResult floquet_multipliers(const ModelDefinition& definition, double speed_m_s,
                                  const LimitCycle& cycle, FloquetOptions options) {
  if (cycle.samples.state_at_tau0.empty() || !(cycle.samples.period_tau > 0.0)) {
    FloquetResult r;
    r.message = "floquet_multipliers: the limit cycle carries no settled samples (not a settled run?)";
    return r;
  }
  AeroelasticSystem system(definition, speed_m_s);
  options.start_tau = cycle.samples.tau0;
  return floquet_multipliers(system, cycle.samples.state_at_tau0, cycle.samples.period_tau, options);
}

}  // namespace stallflutter
