#include "simulation/time_simulation.hpp"

#include "integrators/event_driven_integration.hpp"
#include "model/modal_model.hpp"
#include "numerics/angles.hpp"
#include "numerics/finite.hpp"
#include "numerics/option_checks.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <fmt/format.h>
#include <limits>
#include <memory>
#include <numbers>
#include <span>
#include <type_traits>

namespace stallflutter {

namespace {

// Cycle bookkeeping on the Poincare section (maxima of the section coordinate).
class CycleTracker {
 public:
  void observe(double value) { running_minimum_ = std::min(running_minimum_, value); }

  void add_maximum(double tau, double value) {
    peaks_.push_back({tau, value, running_minimum_});
    running_minimum_ = std::numeric_limits<double>::infinity();
    ++count_;
    if (peaks_.size() > 64) peaks_.pop_front();
  }

  // Settled if each of the last `cycles` cycles differs from the one before it by less than
  // `tol` (relative) in amplitude and in period.
  [[nodiscard]] bool settled(int cycles, double tol, double min_amplitude) const {
    const std::size_t n = peaks_.size();
    if (n < static_cast<std::size_t>(cycles) + 3) return false;
    for (int c = 0; c < cycles; ++c) {
      const std::size_t k = n - 1 - static_cast<std::size_t>(c);
      const double amp_now = amplitude(k), amp_before = amplitude(k - 1);
      const double period_now = peaks_[k].tau - peaks_[k - 1].tau;
      const double period_before = peaks_[k - 1].tau - peaks_[k - 2].tau;
      if (amp_now <= min_amplitude || !std::isfinite(amp_before)) return false;
      if (std::abs(amp_now - amp_before) > tol * amp_now) return false;
      if (std::abs(period_now - period_before) > tol * period_now) return false;
    }
    return true;
  }

  [[nodiscard]] double last_period() const { return peaks_.back().tau - peaks_[peaks_.size() - 2].tau; }
  [[nodiscard]] int count() const { return count_; }

 private:
  struct Peak {
    double tau, maximum, minimum_before;
  };
  [[nodiscard]] double amplitude(std::size_t k) const {
    return 0.5 * (peaks_[k].maximum - peaks_[k].minimum_before);
  }
  std::deque<Peak> peaks_;
  double running_minimum_ = std::numeric_limits<double>::infinity();
  int count_ = 0;
};

// Mean, first harmonic and half range of one period sampled uniformly (no end point).
CycleStatistic cycle_statistic(std::span<const double> x) {
  const std::size_t n = x.size();
  CycleStatistic s;
  double c = 0.0, si = 0.0;
  for (std::size_t j = 0; j < n; ++j) {
    const double phase = 2.0 * std::numbers::pi * static_cast<double>(j) / static_cast<double>(n);
    s.mean += x[j];
    c += x[j] * std::cos(phase);
    si += x[j] * std::sin(phase);
  }
  const auto [lo, hi] = std::minmax_element(x.begin(), x.end());
  s.mean /= static_cast<double>(n);
  s.cosine = 2.0 * c / static_cast<double>(n);
  s.sine = 2.0 * si / static_cast<double>(n);
  s.first_harmonic = std::hypot(s.cosine, s.sine);
  s.half_range = 0.5 * (*hi - *lo);
  return s;
}

const char* integrator_name(IntegratorKind kind) {
  return kind == IntegratorKind::kCvode ? "CVODE" : "Odeint";
}

std::unique_ptr<TimeIntegrator> make_integrator(OdeSystem& system, const SimulationOptions& options) {
  if (options.integrator == IntegratorKind::kCvode) {
    return std::make_unique<CvodeIntegrator>(system, options.cvode);
  }
  OdeintOptions o;
  o.method = options.integrator == IntegratorKind::kDopri5 ? OdeintMethod::kDopri5
                                                           : OdeintMethod::kFehlberg78;
  o.tolerances = options.cvode.tolerances;
  o.max_step = options.cvode.max_step;
  o.max_internal_steps = options.cvode.max_internal_steps;
  return std::make_unique<OdeintIntegrator>(system, o);
}

// The name of state component i (AeroelasticSystem's layout), for messages.
std::string state_name(const AeroelasticSystem& system, std::size_t i) {
  const std::size_t poles = system.lag_poles();
  if (i < 2) return fmt::format("q{}", i + 1);
  if (i < 4) return fmt::format("q{}'", i - 1);
  if (i < 4 + 2 * poles) return fmt::format("the lag state Z[{}][{}]", (i - 4) / 2, (i - 4) % 2);
  if (i < 4 + 3 * poles) return fmt::format("the reference lag state zr[{}]", i - 4 - 2 * poles);
  constexpr const char* kStall[] = {"CL2", "CL2'", "CM2", "CM2'"};
  const std::size_t k = i - system.index_cl2();
  return k < 4 ? kStall[k] : fmt::format("component {}", i);
}

// The name of state component i (StripAeroelasticSystem's layout), for messages.
std::string state_name(const StripAeroelasticSystem& system, std::size_t i) {
  const auto n = static_cast<std::size_t>(system.modes());
  if (i < n) return fmt::format("q{}", i + 1);
  if (i < 2 * n) return fmt::format("q{}'", i - n + 1);
  const std::size_t poles = system.lag_poles();
  if (i < system.index_cl2(0)) {
    return fmt::format("lag state {} of station {}", (i - 2 * n) % poles + 1, (i - 2 * n) / poles + 1);
  }
  constexpr const char* kStall[] = {"CL2", "CL2'", "CM2", "CM2'"};
  const std::size_t k = i - system.index_cl2(0);
  return k < 4 * static_cast<std::size_t>(system.stations())
             ? fmt::format("{} of station {}", kStall[k % 4], k / 4 + 1)
             : fmt::format("component {}", i);
}

double default_output_interval_s(const AeroelasticSystem& system) {
  const double omega_max = system.structure().natural_frequencies_rad_s.maxCoeff();
  return 2.0 * std::numbers::pi / omega_max / 40.0;
}

double default_output_interval_s(const StripAeroelasticSystem& system) {
  const double omega_max =
      undamped_natural_frequencies_rad_s(system.structure().mass, system.structure().stiffness_omega).maxCoeff();
  return 2.0 * std::numbers::pi / omega_max / 40.0;
}

// What the run needs of each system beyond OdeSystem: its events, its regions, its modes.
std::size_t mode_count(const AeroelasticSystem&) { return 2; }
std::size_t mode_count(const StripAeroelasticSystem& s) { return static_cast<std::size_t>(s.modes()); }
std::size_t alpha_limit_event(const AeroelasticSystem&) { return kEventAlphaLimit; }
std::size_t alpha_limit_event(const StripAeroelasticSystem& s) { return s.event_alpha_limit(); }
std::size_t modal_limit_event(const AeroelasticSystem&) { return kEventModalLimit; }
std::size_t modal_limit_event(const StripAeroelasticSystem& s) { return s.event_modal_limit(); }
std::size_t section_event(const AeroelasticSystem&) { return kEventSection; }
std::size_t section_event(const StripAeroelasticSystem& s) { return s.event_section(); }
const char* alpha_bound_where(const AeroelasticSystem&) { return "at the reference station"; }
const char* alpha_bound_where(const StripAeroelasticSystem&) { return "at a station"; }
int region_at(const AeroelasticSystem& s) { return s.region(); }
int region_at(const StripAeroelasticSystem& s) { return s.regions()[s.monitor_station()]; }

// Switches the regions of the node events that crossed; true if any did (a restart).
bool switch_crossed_regions(AeroelasticSystem& system, std::span<const int> dirs, double tau,
                            std::span<const double> y) {
  return system.switch_crossed_regions(dirs, tau, y);
}

bool switch_crossed_regions(StripAeroelasticSystem& system, std::span<const int> dirs, double tau,
                            std::span<const double> y) {
  bool switched = false;
  for (std::size_t k = 0; k < 2 * static_cast<std::size_t>(system.stations()); ++k) {
    if (dirs[k] != 0) {
      system.cross(k, dirs[k], tau, y);
      switched = true;
    }
  }
  return switched;
}

}  // namespace

const char* to_string(IntegratorKind kind) {
  switch (kind) {
    case IntegratorKind::kCvode: return "cvode";
    case IntegratorKind::kDopri5: return "dopri5";
    case IntegratorKind::kFehlberg78: return "fehlberg78";
  }
  return "cvode";
}

bool SimulationOptions::IsValid(std::string* why) const {
  if (!(duration_s > 0.0 && std::isfinite(duration_s))) {
    return refuse(why, fmt::format("SimulationOptions::duration_s = {} must be positive and finite", duration_s));
  }
  if (integrator != IntegratorKind::kCvode && integrator != IntegratorKind::kDopri5 &&
      integrator != IntegratorKind::kFehlberg78) {
    return refuse(why, fmt::format("SimulationOptions::integrator = {} must be kCvode, kDopri5 or kFehlberg78",
                                   static_cast<int>(integrator)));
  }
  if (!cvode.IsValid(why)) return false;
  if (!(alpha_limit_rad > 0.0 && alpha_limit_rad <= 0.5 * std::numbers::pi)) {
    return refuse(why, fmt::format("SimulationOptions::alpha_limit_rad = {} must lie in (0, pi/2]", alpha_limit_rad));
  }
  if (!(modal_limit > 0.0 && std::isfinite(modal_limit))) {
    return refuse(why, fmt::format("SimulationOptions::modal_limit = {} must be positive and finite", modal_limit));
  }
  if (section_mode != 0 && section_mode != 1) {
    return refuse(why, fmt::format("SimulationOptions::section_mode = {} must be 0 (q1) or 1 (q2)", section_mode));
  }
  if (!(settle_tolerance > 0.0 && std::isfinite(settle_tolerance))) {
    return refuse(why, fmt::format("SimulationOptions::settle_tolerance = {} must be positive and finite",
                                   settle_tolerance));
  }
  if (settle_cycles < 1) {
    return refuse(why, fmt::format("SimulationOptions::settle_cycles = {} must be >= 1", settle_cycles));
  }
  if (!(decay_fraction > 0.0 && decay_fraction < 1.0)) {
    return refuse(why, fmt::format("SimulationOptions::decay_fraction = {} must lie in (0, 1)", decay_fraction));
  }
  if (harmonic_samples < 8) {
    return refuse(why, fmt::format("SimulationOptions::harmonic_samples = {} must be >= 8", harmonic_samples));
  }
  if (spectrum_periods < 1) {
    return refuse(why, fmt::format("SimulationOptions::spectrum_periods = {} must be >= 1", spectrum_periods));
  }
  if (!(output_interval_s >= 0.0 && std::isfinite(output_interval_s))) {
    return refuse(why, fmt::format("SimulationOptions::output_interval_s = {} must be finite and >= 0 (0: a "
                                   "fortieth of the shortest natural period)",
                                   output_interval_s));
  }
  if (max_history_rows < 1) {
    return refuse(why, fmt::format("SimulationOptions::max_history_rows = {} must be >= 1", max_history_rows));
  }
  if (max_steps < 1) return refuse(why, fmt::format("SimulationOptions::max_steps = {} must be >= 1", max_steps));
  if (const long long samples = static_cast<long long>(harmonic_samples) * spectrum_periods; samples > kMaxCycleSamples) {
    return refuse(why, fmt::format("SimulationOptions::harmonic_samples * spectrum_periods = {} * {} = {} samples "
                                   "exceed {}",
                                   harmonic_samples, spectrum_periods, samples, kMaxCycleSamples));
  }
  return true;
}

const char* to_string(RunRefusal refusal) {
  switch (refusal) {
    case RunRefusal::kNone: return "none";
    case RunRefusal::kSpeed: return "speed";
    case RunRefusal::kTauSpan: return "tau_span";
    case RunRefusal::kHistoryRows: return "history_rows";
    case RunRefusal::kSteps: return "steps";
    case RunRefusal::kStartAlpha: return "start_alpha";
    case RunRefusal::kStartModal: return "start_modal";
  }
  return "none";
}

double planned_history_rows(const ModelDefinition& definition, const SimulationOptions& options) {
  if (!options.record_history) return 0.0;
  const double interval_s = options.output_interval_s > 0.0
                                ? options.output_interval_s
                                : default_output_interval_s(AeroelasticSystem(definition, 1.0));
  return std::floor(options.duration_s / interval_s) + 1.0;
}

RunCheck check_run(const ModelDefinition& definition, double speed_m_s, const Disturbance& disturbance,
                   const SimulationOptions& options) {
  RunCheck check;
  auto refused = [&](RunRefusal refusal, double implied, double bound, std::string message) {
    check.refusal = refusal;
    check.implied = implied;
    check.bound = bound;
    check.message = std::move(message);
    return check;
  };
  if (std::string why; !definition.ValidateSpeed(speed_m_s, &why)) return refused(RunRefusal::kSpeed, 0.0, 0.0, why);
  const double tau_span = options.duration_s * speed_m_s / definition.semi_chord_m();
  if (!(tau_span <= kMaxTauSpan)) {
    return refused(RunRefusal::kTauSpan, tau_span, kMaxTauSpan,
                   fmt::format("SimulationOptions::duration_s = {} s at {} m/s spans tau = U t / b = {:.4g}, above "
                               "{:g} (beyond it a step in tau is lost in the rounding of tau)",
                               options.duration_s, speed_m_s, tau_span, kMaxTauSpan));
  }
  if (const double rows = planned_history_rows(definition, options); rows > static_cast<double>(options.max_history_rows)) {
    return refused(RunRefusal::kHistoryRows, rows, static_cast<double>(options.max_history_rows),
                   fmt::format("SimulationOptions::duration_s = {} s recorded every {} s gives {:.4g} history rows, "
                               "above max_history_rows = {}",
                               options.duration_s, options.duration_s / std::max(rows - 1.0, 1.0), rows,
                               options.max_history_rows));
  }
  if (options.cvode.max_step > 0.0) {
    if (const double steps = std::ceil(tau_span / options.cvode.max_step); steps > static_cast<double>(options.max_steps)) {
      return refused(RunRefusal::kSteps, steps, static_cast<double>(options.max_steps),
                     fmt::format("SimulationOptions::duration_s = {} s with cvode.max_step = {:.4g} (in tau) needs at "
                                 "least {:.4g} steps, above max_steps = {}",
                                 options.duration_s, options.cvode.max_step, steps, options.max_steps));
    }
  }
  if (!(std::abs(definition.root_angle_rad) < options.alpha_limit_rad)) {
    return refused(RunRefusal::kStartAlpha, std::abs(definition.root_angle_rad) * kDegPerRad,
                   options.alpha_limit_rad * kDegPerRad,
                   fmt::format("the root angle {:.6g} deg is at or beyond the divergence bound "
                               "SimulationOptions::alpha_limit_rad = {:.6g} deg: the run would start diverged",
                               definition.root_angle_rad * kDegPerRad, options.alpha_limit_rad * kDegPerRad));
  }
  if (const double q = disturbance.q.norm(); !options.start_from_equilibrium && !(q < options.modal_limit)) {
    return refused(RunRefusal::kStartModal, q, options.modal_limit,
                   fmt::format("the disturbance |q| = {:.6g} is at or beyond the divergence bound "
                               "SimulationOptions::modal_limit = {:.6g}: the run would start diverged",
                               q, options.modal_limit));
  }
  return check;
}

const char* to_string(Outcome outcome) {
  switch (outcome) {
    case Outcome::kDecayed: return "decayed";
    case Outcome::kLimitCycle: return "limit_cycle";
    case Outcome::kDiverged: return "diverged";
    case Outcome::kUnsettled: return "unsettled";
    case Outcome::kFailed: return "failed";
  }
  return "failed";
}

std::string check_admissibility(const ModelDefinition& definition, const SimulationOptions& options) {
  const AeroelasticSystem system(definition, 1.0);
  const double alpha_max = options.alpha_limit_rad;
  const double dc_max = std::max(system.deviation().max_abs_lift(alpha_max),
                                 system.deviation().max_abs_moment(alpha_max));
  const OneraStallCoefficients& s = definition.aero.stall;
  if (s.is_self_damped(dc_max)) return {};
  return fmt::format(
      "inadmissible ONERA stall coefficients (r10 = {}, r12 = {}, r20 = {}, r22 = {}): the stall "
      "oscillator Cz2'' + r1 Cz2' + r2 Cz2 is not damped by itself for |dCz| <= {:.4g}, the "
      "deviation reached within the divergence bound |alpha| <= {:.4g} deg. It needs r1 = r10 + "
      "r12 dCz^2 > 0 and r20 + r22 dCz^2 != 0 there; r1 ranges over [{:.4g}, {:.4g}]. In the time "
      "domain such a set grows without bound within a few tau of the first stall crossing, "
      "although a harmonic balance may still solve. Use an admissible set, or pass "
      "--allow-unstable-aero to run it anyway",
      s.r10, s.r12, s.r20, s.r22, dc_max, alpha_max * kDegPerRad, std::min(s.r10, s.r1(dc_max)),
      std::max(s.r10, s.r1(dc_max)));
}

StaticEquilibrium starting_equilibrium(const AeroelasticSystem& system, const ModelDefinition& definition,
                                       const SimulationOptions& options, SimulationSummary& diverged) {
  StaticEquilibrium equilibrium;
  if (options.start_from_equilibrium) {
    equilibrium = solve_static_equilibrium(system, options.alpha_limit_rad);
    if (!equilibrium.found()) {
      diverged.speed_m_s = system.speed_m_s();
      diverged.outcome = Outcome::kDiverged;
      diverged.termination = "statically diverged: " + equilibrium.message;
      diverged.equilibrium = equilibrium;
    }
  } else {
    // Not solved: the start is the rigid root angle, which stands for the equilibrium here.
    equilibrium.termination = StaticEquilibriumTermination::kFound;
    equilibrium.alpha_reference = definition.root_angle_rad;
    equilibrium.message = "the rigid root angle (SimulationOptions::start_from_equilibrium is off)";
  }
  return equilibrium;
}

SimulationSummary simulate(const ModelDefinition& definition, double speed_m_s,
                           const Disturbance& disturbance, const SimulationOptions& options) {
  SimulationSummary summary;
  summary.speed_m_s = speed_m_s;
  if (!options.IsValid(&summary.termination)) return summary;
  if (!options.allow_unstable_aero) {
    if (std::string why = check_admissibility(definition, options); !why.empty()) {
      summary.termination = why;
      return summary;
    }
  }
  if (const RunCheck check = check_run(definition, speed_m_s, disturbance, options); !check.ok()) {
    summary.termination = check.message;
    return summary;
  }
  // On the heap, beside the integrator's stage vectors: on the stack the right-hand side's
  // speed depended on where the caller's stack happened to lie (measured with fehlberg78:
  // 0-9 % slower depending on the environment's size, against 0-3 % on the heap).
  const auto system_storage = std::make_unique<AeroelasticSystem>(definition, speed_m_s);
  AeroelasticSystem& system = *system_storage;
  system.set_gust(disturbance.gust);
  const StaticEquilibrium equilibrium = starting_equilibrium(system, definition, options, summary);
  if (!equilibrium.found()) return summary;
  std::vector<double> y0 = system.steady_state(equilibrium.q);
  const double s_per_tau = system.seconds_per_tau();  // dq/dtau = dq/dt * b / U
  for (int i = 0; i < 2; ++i) {
    y0[system.index_q(i)] += disturbance.q[i];
    y0[system.index_rate(i)] += disturbance.q_rate_per_s[i] * s_per_tau;
  }
  // The disturbed start itself within the divergence bounds (else it would "diverge" at t = 0).
  const double alpha0 = system.alpha_reference(0.0, y0);
  const double q0 = std::sqrt(y0[0] * y0[0] + y0[1] * y0[1]);
  if (!(std::abs(alpha0) < options.alpha_limit_rad) || !(q0 < options.modal_limit)) {
    summary.termination = fmt::format(
        "the disturbed start (alpha_ref = {:.6g} deg, |q| = {:.6g}) is at or beyond the divergence bound "
        "|alpha| < {:.6g} deg, |q| < {:.6g} (SimulationOptions::alpha_limit_rad, modal_limit): the run would start "
        "diverged",
        alpha0 * kDegPerRad, q0, options.alpha_limit_rad * kDegPerRad, options.modal_limit);
    return summary;
  }
  system.set_regions_from_state(0.0, y0);
  std::vector<ModalImpulse> impulses;
  if (disturbance.impulse_q_rate_per_s.squaredNorm() > 0.0) {
    impulses.push_back({disturbance.impulse_time_s, disturbance.impulse_q_rate_per_s});
  }
  std::vector<double> break_points;
  if (disturbance.gust.duration_s > 0.0 && disturbance.gust.peak_velocity_m_s != 0.0) {
    break_points = {disturbance.gust.start_s, disturbance.gust.start_s + disturbance.gust.duration_s};
  }
  summary = simulate_from_state(system, std::move(y0), equilibrium.q, options, impulses, break_points);
  summary.equilibrium = equilibrium;
  return summary;
}

namespace {

/// The time-domain run as the caller of integrate_with_events: the history and the settled
/// cycle's samples as outputs, the break points (impulses, gust edges) as stop times, and at
/// every step the outcome logic (divergence, kink crossings, the Poincare section, decay).
/// `System` is AeroelasticSystem or StripAeroelasticSystem (the overloads above).
template <class System>
class SimulationRun {
 public:
  SimulationRun(System& system, std::span<const double> equilibrium_q, const SimulationOptions& options,
                const std::vector<ModalImpulse>& impulses, std::vector<double> break_points, double tau_end,
                std::span<const double> y0, SimulationSummary& summary)
      : system_(system), modes_(mode_count(system)), equilibrium_q_(equilibrium_q.begin(), equilibrium_q.end()),
        options_(options), impulses_(impulses),
        break_points_(std::move(break_points)), tau_end_(tau_end), s_per_tau_(system.seconds_per_tau()),
        mode_(static_cast<std::size_t>(options.section_mode)),
        n_samples_(static_cast<std::size_t>(options.harmonic_samples)),
        n_total_(n_samples_ * static_cast<std::size_t>(options.spectrum_periods)), summary_(summary) {
    output_dt_ = (options.output_interval_s > 0.0 ? options.output_interval_s : default_output_interval_s(system)) /
                 s_per_tau_;
    if (options.record_history) {
      record(0.0, y0);
      next_history_ = output_dt_;
    }
    peak_deviation_ = deviation(y0);
  }

  [[nodiscard]] double stop_time() const {
    return next_break_ < break_points_.size() ? break_points_[next_break_] : tau_end_;
  }

  [[nodiscard]] double next_output_time() const {
    const double history = options_.record_history ? next_history_ : kNone;
    return std::min(history, sampling_ ? sample_time() : kNone);
  }

  void output(double tau, std::span<const double> y) {
    if (options_.record_history && tau == next_history_) {
      record(tau, y);
      next_history_ += output_dt_;
    }
    if (sampling_ && tau == sample_time()) {
      take_sample(tau, y);
      if (s_q1_.size() == n_total_) finish_sampling();
    }
  }

  StepAction on_step(const StepView& step, std::vector<double>& restart_state) {
    if (stopped_) return StepAction::kStop;  // the cycle is sampled and early_stop is set
    const std::span<const double> y = step.y;
    const double t_now = step.t;
    // A non-finite state is a failure, never a divergence (its event functions are NaN too).
    // The deviation sums every structural state, and a non-finite aerodynamic state reaches
    // them within the step (the integrators also refuse a non-finite error estimate): one
    // test per step instead of one per state.
    const double dev = deviation(y);
    if (!std::isfinite(dev)) {
      const auto bad = static_cast<std::size_t>(
          std::find_if(y.begin(), y.end(), [](double v) { return !std::isfinite(v); }) - y.begin());
      return stop(Outcome::kFailed,
                  bad < y.size() ? fmt::format("the state became non-finite at t = {:.6g} s: {} = {}",
                                               t_now * s_per_tau_, state_name(system_, bad), y[bad])
                                 : fmt::format("the modal deviation overflowed at t = {:.6g} s", t_now * s_per_tau_));
    }
    tracker_.observe(y[mode_]);
    bool restart = false;
    if (step.status == StepStatus::kEventFound) {
      const std::span<const int> dirs = step.events;
      const bool alpha_bound = dirs[alpha_limit_event(system_)] < 0;
      if (alpha_bound || dirs[modal_limit_event(system_)] < 0) {
        summary_.event_time_s = t_now * s_per_tau_;
        return stop(Outcome::kDiverged,
                    alpha_bound
                        ? fmt::format("diverged at t = {:.6g} s: |alpha| {} reached the bound {:.4g} deg",
                                      t_now * s_per_tau_, alpha_bound_where(system_),
                                      options_.alpha_limit_rad * kDegPerRad)
                        : fmt::format("diverged at t = {:.6g} s: the modal amplitude |q| reached "
                                      "the bound {:.4g}",
                                      t_now * s_per_tau_, options_.modal_limit));
      }
      restart = switch_crossed_regions(system_, dirs, t_now, y);
      if (dirs[section_event(system_)] < 0) {
        tracker_.add_maximum(t_now, y[mode_]);
        const double min_amplitude = 1e-9 * std::max(1.0, std::abs(y[mode_]));
        if (!settled_ && tracker_.settled(options_.settle_cycles, options_.settle_tolerance, min_amplitude)) {
          settled_ = sampling_ = true;
          sample_start_ = t_now;
          sample_period_ = tracker_.last_period();
          take_sample(t_now, y);
          state_at_start_.assign(y.begin(), y.end());
          region_at_start_ = region_at(system_);
        }
      }
    }

    peak_deviation_ = std::max(peak_deviation_, dev);
    const bool disturbances_over = next_break_ >= break_points_.size();
    if (!decided_ && !sampling_ && disturbances_over && dev <= options_.decay_fraction * peak_deviation_) {
      decide(Outcome::kDecayed,
             fmt::format("decayed: the deviation from the static equilibrium fell below {:.1e} of "
                         "its peak at t = {:.6g} s",
                         options_.decay_fraction, t_now * s_per_tau_),
             t_now);
      if (options_.early_stop) return stop(decided_outcome_, decided_message_);
    }

    if (restart) restart_state.assign(y.begin(), y.end());
    if (step.status == StepStatus::kStopReached && next_break_ < break_points_.size() &&
        t_now >= break_points_[next_break_]) {
      restart_state.assign(y.begin(), y.end());
      for (const ModalImpulse& i : impulses_) {
        if (std::abs(i.time_s / s_per_tau_ - t_now) <= 1e-12 * std::max(1.0, t_now)) {
          restart_state[modes_] += i.q_rate_per_s[0] * s_per_tau_;
          restart_state[modes_ + 1] += i.q_rate_per_s[1] * s_per_tau_;
          peak_deviation_ = std::max(peak_deviation_, deviation(restart_state));
        }
      }
      ++next_break_;
      restart = true;
    }
    if ((options_.progress || options_.stop) && t_now < tau_end_ && ++steps_since_progress_ >= 2000) {
      steps_since_progress_ = 0;
      if (options_.progress) options_.progress(t_now * s_per_tau_, options_.duration_s);
      if (options_.stop && options_.stop()) return stop_on_request(t_now);
    }
    return restart ? StepAction::kRestart : StepAction::kContinue;
  }

  /// Where the run stopped (kStopped): its outcome and sentence.
  [[nodiscard]] Outcome stop_outcome() const { return stop_outcome_; }
  [[nodiscard]] const std::string& stop_message() const { return stop_message_; }
  /// Reached the end: what was decided on the way, if anything.
  [[nodiscard]] bool decided() const { return decided_; }
  [[nodiscard]] Outcome decided_outcome() const { return decided_outcome_; }
  [[nodiscard]] const std::string& decided_message() const { return decided_message_; }
  [[nodiscard]] int cycles() const { return tracker_.count(); }

 private:
  static constexpr double kNone = std::numeric_limits<double>::infinity();

  void record(double tau, std::span<const double> y) {
    const StationOutputs o = system_.outputs(tau, y);
    const double b = system_.semi_chord_m();
    const double q2 = modes_ > 1 ? y[1] : 0.0, q2_rate = modes_ > 1 ? y[modes_ + 1] : 0.0;
    summary_.history.push_back({tau * s_per_tau_, tau, y[0], q2, y[modes_] / s_per_tau_, q2_rate / s_per_tau_,
                                o.h_elastic_axis * b, o.theta * kDegPerRad, o.alpha * kDegPerRad, o.cl, o.cm,
                                o.cl2, o.cm2});
    if constexpr (!std::is_same_v<System, AeroelasticSystem>) {
      summary_.history_states.insert(summary_.history_states.end(), y.begin(), y.end());
    }
  }

  // "Decayed" is measured on the structural state's distance from the static equilibrium.
  // (Once per step: a plain root, not std::hypot, whose overflow guard costs more here.)
  [[nodiscard]] double deviation(std::span<const double> y) const {
    // The two-mode system's count is known at compile time: the loop unrolls (once per step).
    const std::size_t modes = std::is_same_v<System, AeroelasticSystem> ? 2 : modes_;
    double sum = 0.0;
    for (std::size_t k = 0; k < modes; ++k) {
      const double d = y[k] - equilibrium_q_[k];
      sum += d * d + y[modes + k] * y[modes + k];
    }
    return std::sqrt(sum);
  }

  // The next of the settled periods' uniform samples (statistics from the first period).
  [[nodiscard]] double sample_time() const {
    return sample_start_ + sample_period_ * static_cast<double>(s_q1_.size()) / static_cast<double>(n_samples_);
  }

  void take_sample(double tau, std::span<const double> y) {
    const StationOutputs o = system_.outputs(tau, y);
    s_q1_.push_back(y[0]);
    s_q2_.push_back(modes_ > 1 ? y[1] : 0.0);
    s_alpha_.push_back(o.alpha * kDegPerRad);
    s_cl_.push_back(o.cl);
    s_cm_.push_back(o.cm);
  }

  void finish_sampling() {
    sampling_ = false;
    LimitCycle& c = summary_.cycle;
    c.period_s = sample_period_ * s_per_tau_;
    c.frequency_hz = 1.0 / c.period_s;
    c.reduced_frequency = 2.0 * std::numbers::pi / sample_period_;
    auto first_period = [&](const std::vector<double>& x) {
      return cycle_statistic(std::span<const double>(x).first(n_samples_));
    };
    c.q1 = first_period(s_q1_);
    c.q2 = first_period(s_q2_);
    c.alpha_deg = first_period(s_alpha_);
    c.cl = first_period(s_cl_);
    c.cm = first_period(s_cm_);
    SettledSamples& samples = c.samples;
    samples.tau0 = sample_start_;
    samples.period_tau = sample_period_;
    samples.periods = options_.spectrum_periods;
    samples.q1 = std::move(s_q1_);
    samples.q2 = std::move(s_q2_);
    samples.alpha_deg = std::move(s_alpha_);
    samples.cl = std::move(s_cl_);
    samples.cm = std::move(s_cm_);
    samples.state_at_tau0 = std::move(state_at_start_);
    samples.region_at_tau0 = region_at_start_;
    decide(Outcome::kLimitCycle,
           fmt::format("settled into a limit cycle: the amplitude and period of {} changed by "
                       "less than {:.1e} from cycle to cycle over {} cycles",
                       mode_ == 0 ? "q1" : "q2", options_.settle_tolerance, options_.settle_cycles),
           sample_start_);
    if (options_.early_stop) {
      stopped_ = true;
      stop_outcome_ = decided_outcome_;
      stop_message_ = decided_message_;
    }
  }

  void decide(Outcome outcome, std::string why, double tau) {
    decided_ = true;
    decided_outcome_ = outcome;
    decided_message_ = std::move(why);
    summary_.event_time_s = tau * s_per_tau_;
  }

  /// SimulationOptions::stop said so.
  StepAction stop_on_request(double tau) {
    return stop(Outcome::kFailed, fmt::format("stopped on request at t = {:.6g} s (SimulationOptions::stop)",
                                              tau * s_per_tau_));
  }

  StepAction stop(Outcome outcome, std::string why) {
    stopped_ = true;
    stop_outcome_ = outcome;
    stop_message_ = std::move(why);
    return StepAction::kStop;
  }

  System& system_;
  std::size_t modes_;
  std::vector<double> equilibrium_q_;
  const SimulationOptions& options_;
  const std::vector<ModalImpulse>& impulses_;
  std::vector<double> break_points_;  // in tau, sorted, within the run
  std::size_t next_break_ = 0;
  double tau_end_, s_per_tau_;
  std::size_t mode_;
  double output_dt_ = 0.0, next_history_ = 0.0;
  double peak_deviation_ = 0.0;
  CycleTracker tracker_;
  // Settled periods sampled uniformly for their harmonics.
  bool settled_ = false, sampling_ = false;
  double sample_start_ = 0.0, sample_period_ = 0.0;
  std::size_t n_samples_, n_total_;
  std::vector<double> state_at_start_;
  int region_at_start_ = 0;
  std::vector<double> s_q1_, s_q2_, s_alpha_, s_cl_, s_cm_;
  // The outcome once known; with !early_stop the integration goes on to the end.
  bool decided_ = false;
  Outcome decided_outcome_ = Outcome::kUnsettled;
  std::string decided_message_;
  bool stopped_ = false;
  Outcome stop_outcome_ = Outcome::kUnsettled;
  std::string stop_message_;
  long steps_since_progress_ = 0;
  SimulationSummary& summary_;
};

}  // namespace

namespace {
template <class System>
SimulationSummary run_from_state(System& system, std::vector<double> y0, std::span<const double> equilibrium_q,
                                 const SimulationOptions& options, const std::vector<ModalImpulse>& impulses,
                                 std::vector<double> break_points_s) {
  const auto wall_start = std::chrono::steady_clock::now();
  SimulationSummary summary;
  summary.speed_m_s = system.speed_m_s();
  if (!options.IsValid(&summary.termination)) return summary;
  const double s_per_tau = system.seconds_per_tau();
  const double tau_end = options.duration_s / s_per_tau;
  // check_run's bounds that need no model definition, for the callers that start here.
  const double interval_s = options.output_interval_s > 0.0 ? options.output_interval_s : default_output_interval_s(system);
  if (!(tau_end <= kMaxTauSpan) ||
      (options.record_history && std::floor(options.duration_s / interval_s) + 1.0 > static_cast<double>(options.max_history_rows))) {
    summary.termination = fmt::format("SimulationOptions::duration_s = {} s at {} m/s spans tau = {:.4g} (at most {:g}) "
                                      "and records {:.4g} history rows (at most max_history_rows = {})",
                                      options.duration_s, system.speed_m_s(), tau_end, kMaxTauSpan,
                                      options.record_history ? std::floor(options.duration_s / interval_s) + 1.0 : 0.0,
                                      options.max_history_rows);
    return summary;
  }
  system.set_limits(options.alpha_limit_rad, options.modal_limit);
  system.set_section_mode(options.section_mode);

  // Break points in tau, sorted: impulses and the caller's, within the run.
  for (const ModalImpulse& i : impulses) break_points_s.push_back(i.time_s);
  std::vector<double> break_points;
  for (double t : break_points_s) {
    if (t > 0.0 && t / s_per_tau < tau_end) break_points.push_back(t / s_per_tau);
  }
  std::sort(break_points.begin(), break_points.end());

  if (options.stop && options.stop()) {  // a sweep's runs not yet started when the user stops it
    summary.outcome = Outcome::kFailed;
    summary.termination = "stopped on request before the run (SimulationOptions::stop)";
    return summary;
  }
  const std::unique_ptr<TimeIntegrator> backend = make_integrator(system, options);
  TimeIntegrator& integrator = *backend;
  SimulationRun<System> run(system, equilibrium_q, options, impulses, std::move(break_points), tau_end, y0, summary);
  const IntegrationRun integration = integrate_with_events(integrator, 0.0, y0, tau_end, run, options.max_steps);

  auto finish = [&](Outcome outcome, std::string why) {
    summary.outcome = outcome;
    summary.termination = std::move(why);
    summary.end_time_s = integrator.t() * s_per_tau;
    summary.final_state.assign(integrator.y().begin(), integrator.y().end());
    const IntegratorStatistics& st = integrator.statistics();
    summary.steps = st.steps;
    summary.rhs_evaluations = st.rhs_evaluations;
    summary.rejected_steps = st.error_test_failures;
    summary.restarts = st.restarts;
    summary.cycles = run.cycles();
    summary.wall_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    return summary;
  };
  const char* const name = integrator_name(options.integrator);
  switch (integration.termination) {
    case IntegrationTermination::kStartFailed: {
      SimulationSummary refused;
      refused.speed_m_s = summary.speed_m_s;
      refused.termination = std::string(name) + " could not start: " + integration.message;
      return refused;
    }
    case IntegrationTermination::kStepFailed:
      return finish(Outcome::kFailed, integration.message);
    case IntegrationTermination::kDenseOutputFailed:
      return finish(Outcome::kFailed, std::string(name) + " " + integration.message);
    case IntegrationTermination::kRestartFailed:
      return finish(Outcome::kFailed, std::string(name) + " restart failed: " + integrator.message());
    case IntegrationTermination::kStopped:
      return finish(run.stop_outcome(), run.stop_message());
    case IntegrationTermination::kStepLimit:
      summary.step_limit = true;
      return finish(Outcome::kFailed,
                    fmt::format("too much work: SimulationOptions::max_steps = {} steps taken by t = {:.6g} s of the "
                                "{:.6g} s",
                                options.max_steps, integrator.t() * s_per_tau, options.duration_s));
    case IntegrationTermination::kReachedEnd:
      break;
  }
  if (run.decided()) return finish(run.decided_outcome(), run.decided_message());
  return finish(Outcome::kUnsettled,
                fmt::format("unsettled: no decay, settled limit cycle or divergence within "
                            "{:.6g} s ({} cycles counted)",
                            options.duration_s, run.cycles()));
}
}  // namespace

SimulationSummary simulate_from_state(AeroelasticSystem& system, std::vector<double> y0,
                                      const Eigen::Vector2d& equilibrium_q,
                                      const SimulationOptions& options,
                                      const std::vector<ModalImpulse>& impulses,
                                      std::vector<double> break_points_s) {
  return run_from_state(system, std::move(y0), std::span<const double>(equilibrium_q.data(), 2), options, impulses,
                        std::move(break_points_s));
}

SimulationSummary simulate_from_state(StripAeroelasticSystem& system, std::vector<double> y0,
                                      const Eigen::VectorXd& equilibrium_q, const SimulationOptions& options,
                                      std::vector<double> break_points_s) {
  if (equilibrium_q.size() != system.modes() || y0.size() != system.state_size()) {
    SimulationSummary refused;
    refused.speed_m_s = system.speed_m_s();
    refused.termination = fmt::format("simulate_from_state: the state has {} components and the equilibrium {} modes; "
                                      "the strip system has {} states and {} modes",
                                      y0.size(), equilibrium_q.size(), system.state_size(), system.modes());
    return refused;
  }
  return run_from_state(system, std::move(y0), std::span<const double>(equilibrium_q.data(), system.modes()), options,
                        {}, std::move(break_points_s));
}

std::string SimulationSummary::BriefReport() const {
  return fmt::format("{} at {:.6g} m/s: {}", to_string(outcome), speed_m_s, termination);
}

std::string SimulationSummary::FullReport() const {
  std::string s = fmt::format("Outcome           {}\n", to_string(outcome));
  s += fmt::format("Termination       {}\n", termination);
  s += fmt::format("Speed             {:.6g} m/s\n", speed_m_s);
  if (equilibrium.found()) {
    s += fmt::format("Static alpha_ref  {:.6g} deg ({})\n", equilibrium.alpha_reference * kDegPerRad,
                     equilibrium.stalled ? "stalled" : "attached");
  }
  if (outcome == Outcome::kLimitCycle) {
    s += fmt::format("Frequency         {:.6g} Hz (reduced frequency k = {:.6g})\n",
                     cycle.frequency_hz, cycle.reduced_frequency);
    s += fmt::format("alpha_ref         mean {:.6g} deg, first harmonic {:.6g} deg, half range {:.6g} deg\n",
                     cycle.alpha_deg.mean, cycle.alpha_deg.first_harmonic, cycle.alpha_deg.half_range);
    s += fmt::format("q1                mean {:.6g}, first harmonic {:.6g}, half range {:.6g}\n",
                     cycle.q1.mean, cycle.q1.first_harmonic, cycle.q1.half_range);
    s += fmt::format("q2                mean {:.6g}, first harmonic {:.6g}, half range {:.6g}\n",
                     cycle.q2.mean, cycle.q2.first_harmonic, cycle.q2.half_range);
  }
  s += fmt::format("Simulated         {:.6g} s, {} cycles\n", end_time_s, cycles);
  s += fmt::format("Cost              {} steps ({} rejected), {} rhs evaluations, {} restarts, {:.3g} s wall\n",
                   steps, rejected_steps, rhs_evaluations, restarts, wall_time_s);
  return s;
}

}  // namespace stallflutter
