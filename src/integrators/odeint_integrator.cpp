#include "integrators/odeint_integrator.hpp"

#include <algorithm>
#include <array>
// GCC 12 flags the copy of a default-constructed fehlberg78 stepper's stage arrays (scratch,
// written before they are read) when the state is a std::array: a false positive in odeint.
#pragma GCC diagnostic push
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <boost/numeric/odeint.hpp>
#pragma GCC diagnostic pop
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "numerics/finite.hpp"
#include "numerics/option_checks.hpp"

namespace stallflutter {
namespace {

namespace odeint = boost::numeric::odeint;
constexpr double kEps = std::numeric_limits<double>::epsilon();

std::string number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.12g", value);
  return buffer;
}

// odeint's system functions cannot fail, so a rejected state leaves the stepping loop as an
// exception; step() turns it into a failure value.
struct RhsRejected {
  double t;
};

// A try whose error estimate is not finite (NaN passes no test): a failure, as CVODE's.
struct NonFiniteTry {
  double t;
};

// A crossing on (a, b]: g leaves a nonzero value at a and is zero or of the other sign at b.
// A function that is exactly zero at a (after a restart at its root, or at t0) is not
// reported until it has left zero, as in CVODE.
bool crosses(double ga, double gb) {
  return ga != 0.0 && (gb == 0.0 || std::signbit(ga) != std::signbit(gb));
}

template <class State>
struct Rhs {
  OdeSystem* system;
  std::size_t n;
  long* count;
  void operator()(const State& x, State& dxdt, double t) const {
    ++*count;
    if (!system->rhs(t, std::span<const double>(x.data(), n), std::span<double>(dxdt.data(), n))) {
      throw RhsRejected{t};
    }
  }
};

template <class State>
State make_state(std::size_t n) {
  if constexpr (requires(State s) { s.resize(n); }) {
    return State(n);
  } else {
    return State{};
  }
}

}  // namespace

/// The odeint stepper behind OdeintIntegrator, type-erased over the state type so that the
/// event and stop-time logic is written once.
class OdeintIntegrator::Stepper {
 public:
  virtual ~Stepper() = default;
  /// (Re)starts at (t, y) with the first step dt.
  virtual void reset(double t, std::span<const double> y, double dt) = 0;
  /// Makes the next step dt (to end on a stop time).
  virtual void shorten_next_step(double dt) = 0;
  /// Takes one accepted step (throws RhsRejected or std::runtime_error, e.g. odeint's
  /// step_adjustment_error); returns the number of rejected tries.
  virtual long advance() = 0;
  [[nodiscard]] virtual double time() const = 0;       ///< end of the last step
  [[nodiscard]] virtual double next_step() const = 0;  ///< the controller's proposal
  [[nodiscard]] virtual std::span<const double> state() const = 0;
  /// Dense output inside the last step.
  virtual void interpolate(double t, std::span<double> out) = 0;
};

namespace {

/// The error test of CVODE, so that a tolerance means the same with every backend: the
/// weighted RMS norm of the local error estimate, weights atol + rtol max(|y0_i|, |y1_i|)
/// over the step (as Hairer's DOPRI5 and DOP853 codes weigh it). A step passes at <= 1.
template <class State>
double weighted_rms_error(const State& y0, const State& y1, const State& error, std::size_t n,
                          double rtol, double atol) {
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double e = error[i] / (atol + rtol * std::max(std::abs(y0[i]), std::abs(y1[i])));
    sum += e * e;
  }
  return std::sqrt(sum / static_cast<double>(n));
}

/// Step-size control of an embedded pair whose error estimate is O(h^k): Gustafsson's PI
/// controller as Hairer, Norsett and Wanner give it (Solving ODEs I, sec. II.4, and their
/// DOPRI5 code), h_new = h (0.9 / err^(1/k - 0.75 beta)) err_previous^beta, the change
/// limited to a factor 0.2...10 and no growth right after a rejection. odeint's own
/// controller keeps h while 0.5 < err <= 1, so along a cycle, where the error constant
/// keeps changing, a high-order pair is rejected in about one step of four; this one tracks
/// err ~ 0.9^k and is rejected a few times per cycle.
class StepSizeController {
 public:
  StepSizeController(const OdeintOptions& o, double error_order, double beta)
      : rtol_(o.tolerances.relative), atol_(o.tolerances.absolute), max_step_(o.max_step),
        exponent_(1.0 / error_order - 0.75 * beta), beta_(beta) {}

  void reset() {
    error_previous_ = kErrorFloor;
    rejected_previous_ = false;
  }

  template <class State>
  [[nodiscard]] double error(const State& y0, const State& y1, const State& e, std::size_t n) const {
    return weighted_rms_error(y0, y1, e, n, rtol_, atol_);
  }

  /// Judges a try of size h with error norm err; sets the next step size either way and
  /// returns whether the try is accepted.
  bool judge(double err, double h, double& h_next) {
    if (err <= 1.0) {
      const double proportional = std::pow(std::max(err, kErrorFloor), exponent_);
      const double integral = beta_ > 0.0 ? std::pow(error_previous_, beta_) : 1.0;
      const double shrink = std::clamp(proportional / (integral * kSafety), 1.0 / kMaxGrowth,
                                       1.0 / kMinShrink);
      h_next = h / shrink;
      if (rejected_previous_) h_next = std::min(h_next, h);
      error_previous_ = std::max(err, kErrorFloor);
      rejected_previous_ = false;
    } else {
      h_next = h / std::min(std::pow(err, exponent_) / kSafety, 1.0 / kMinShrink);
      rejected_previous_ = true;
    }
    if (max_step_ > 0.0) h_next = std::min(h_next, max_step_);
    return err <= 1.0;
  }

 private:
  static constexpr double kSafety = 0.9, kMinShrink = 0.2, kMaxGrowth = 10.0, kErrorFloor = 1e-4;
  double rtol_, atol_, max_step_, exponent_, beta_;
  double error_previous_ = kErrorFloor;
  bool rejected_previous_ = false;
};

constexpr long kMaxRejectionsInARow = 500;

void check_step_size(double t, double h) {
  if (t + h == t) throw std::runtime_error("the step size fell below the resolution of t");
}

// The step loop of an embedded pair: tries until the controller accepts, keeping y, y' at
// both ends of the last step. Derived supplies try_step(h) (x_try_ and error_ from (t1_,
// x1_, f1_)) and accepted() (the new end derivative into f1_, and its own bookkeeping).
template <class State, class Derived>
class EmbeddedPairStepper : public OdeintIntegrator::Stepper {
 public:
  EmbeddedPairStepper(OdeSystem& system, std::size_t n, const OdeintOptions& o, long& rhs_count,
                      double error_order, double beta)
      : rhs_{&system, n, &rhs_count},
        control_(o, error_order, beta),
        x0_(make_state<State>(n)), f0_(x0_), x1_(x0_), f1_(x0_), x_try_(x0_), error_(x0_) {}

  void reset(double t, std::span<const double> y, double dt) override {
    std::copy(y.begin(), y.end(), x1_.begin());
    t0_ = t1_ = t;
    dt_ = dt;
    derivative_current_ = false;
    control_.reset();
  }
  void shorten_next_step(double dt) override { dt_ = dt; }
  long advance() override {
    if (!derivative_current_) rhs_(x1_, f1_, t1_);
    derivative_current_ = true;
    for (long rejected = 0;; ++rejected) {
      const double h = dt_;
      static_cast<Derived*>(this)->try_step(h);
      const double err = control_.error(x1_, x_try_, error_, rhs_.n);
      if (!std::isfinite(err)) throw NonFiniteTry{t1_};
      if (control_.judge(err, h, dt_)) {
        std::swap(x0_, x1_);
        std::swap(x1_, x_try_);
        std::swap(f0_, f1_);
        t0_ = t1_;
        t1_ += h;
        derivative_current_ = false;
        static_cast<Derived*>(this)->accepted();
        derivative_current_ = true;
        return rejected;
      }
      if (rejected + 1 >= kMaxRejectionsInARow) throw std::runtime_error("500 step size reductions in a row");
      check_step_size(t1_, dt_);
    }
  }
  [[nodiscard]] double time() const override { return t1_; }
  [[nodiscard]] double next_step() const override { return dt_; }
  [[nodiscard]] std::span<const double> state() const override { return {x1_.data(), rhs_.n}; }

 protected:
  Rhs<State> rhs_;
  StepSizeController control_;
  State x0_, f0_, x1_, f1_;  // y, y' at the last step's ends
  State x_try_, error_;      // the try; x_try_ is scratch between tries
  double t0_ = 0.0, t1_ = 0.0, dt_ = 0.0;
  bool derivative_current_ = false;  // f1_ = f(t1_, x1_)
};

// Dormand-Prince 5(4), odeint's FSAL error stepper, with its native 4th-order continuous
// extension (which reads the stages of the last step: interpolation follows an accepted try).
template <class State>
class Dopri5Stepper final : public EmbeddedPairStepper<State, Dopri5Stepper<State>> {
  using Base = EmbeddedPairStepper<State, Dopri5Stepper<State>>;

 public:
  Dopri5Stepper(OdeSystem& system, std::size_t n, const OdeintOptions& o, long& rhs_count)
      : Base(system, n, o, rhs_count, 5.0, 0.04), f_try_(this->x0_) {}

  void interpolate(double t, std::span<double> out) override {
    rk_.calc_state(t, this->x_try_, this->x0_, this->f0_, this->t0_, this->x1_, this->f1_, this->t1_);
    std::copy_n(this->x_try_.begin(), this->rhs_.n, out.begin());
  }

 private:
  friend Base;
  void try_step(double h) {
    rk_.do_step(this->rhs_, this->x1_, this->f1_, this->t1_, this->x_try_, f_try_, h, this->error_);
  }
  void accepted() { std::swap(this->f1_, f_try_); }  // FSAL: the try's end derivative

  odeint::runge_kutta_dopri5<State> rk_;
  State f_try_;
};

// Runge-Kutta-Fehlberg 7(8), odeint's error stepper, which has no continuous extension:
// dense output is Hermite interpolation on the step's end points.
template <class State>
class Fehlberg78Stepper final : public EmbeddedPairStepper<State, Fehlberg78Stepper<State>> {
  using Base = EmbeddedPairStepper<State, Fehlberg78Stepper<State>>;
  using Base::f0_, Base::f1_, Base::rhs_, Base::t0_, Base::t1_, Base::x0_, Base::x1_;

 public:
  Fehlberg78Stepper(OdeSystem& system, std::size_t n, const OdeintOptions& o, long& rhs_count)
      : Base(system, n, o, rhs_count, 8.0, 0.0),  // beta = 0 as in Hairer's DOP853
        a0_(x0_), a1_(x0_), work_(x0_) {}

  void interpolate(double t, std::span<double> out) override {
    const double h = t1_ - t0_, s = (t - t0_) / h, r = 1.0 - s;
    if (!second_derivatives_) {
      // y'' = df/dt along the solution by one-sided differences of f from inside the step,
      // only in the steps that are interpolated in (events, output): two evaluations there,
      // none elsewhere. Should f reject a perturbed state, the step falls back to cubic.
      quintic_ = second_derivative(t0_, x0_, f0_, a0_, h) &&
                 second_derivative(t1_, x1_, f1_, a1_, -h);
      second_derivatives_ = true;
    }
    if (!quintic_) {  // cubic Hermite on y, y' at both ends
      const double h00 = (1.0 + 2.0 * s) * r * r, h10 = s * r * r * h;
      const double h01 = s * s * (3.0 - 2.0 * s), h11 = -s * s * r * h;
      for (std::size_t i = 0; i < rhs_.n; ++i) {
        out[i] = h00 * x0_[i] + h10 * f0_[i] + h01 * x1_[i] + h11 * f1_[i];
      }
      return;
    }
    // Quintic Hermite on y, y', y'' at both ends.
    const double s2 = s * s, s3 = s2 * s, r2 = r * r, r3 = r2 * r;
    const double h0 = r3 * (1.0 + 3.0 * s + 6.0 * s2), h1 = s * r3 * (1.0 + 3.0 * s) * h;
    const double h2 = 0.5 * s2 * r3 * h * h;
    const double g0 = s3 * (10.0 - 15.0 * s + 6.0 * s2), g1 = -s3 * r * (4.0 - 3.0 * s) * h;
    const double g2 = 0.5 * s3 * r2 * h * h;
    for (std::size_t i = 0; i < rhs_.n; ++i) {
      out[i] = h0 * x0_[i] + h1 * f0_[i] + h2 * a0_[i] + g0 * x1_[i] + g1 * f1_[i] + g2 * a1_[i];
    }
  }

 private:
  friend Base;
  void try_step(double h) { rk_.do_step(rhs_, x1_, f1_, t1_, this->x_try_, h, this->error_); }
  void accepted() {
    second_derivatives_ = false;
    // The end derivative serves the interpolation and is the next step's first stage.
    rhs_(x1_, f1_, t1_);
  }

  // a = (f(t + d, x + d f) - f) / d with d = sqrt(eps) h towards the inside of the step
  // (h < 0 at its end): truncation and rounding errors both ~1e-8 relative.
  bool second_derivative(double t, const State& x, const State& f, State& a, double h) {
    const double d = std::sqrt(kEps) * h;
    for (std::size_t i = 0; i < rhs_.n; ++i) work_[i] = x[i] + d * f[i];
    try {
      rhs_(work_, a, t + d);
    } catch (const RhsRejected&) {
      return false;
    }
    for (std::size_t i = 0; i < rhs_.n; ++i) a[i] = (a[i] - f[i]) / d;
    return true;
  }

  odeint::runge_kutta_fehlberg78<State> rk_;
  State a0_, a1_;  // y'' at the last step's ends
  State work_;     // scratch
  bool second_derivatives_ = false;  // a0_, a1_ belong to the last step
  bool quintic_ = false;
};

template <template <class> class Method>
std::unique_ptr<OdeintIntegrator::Stepper> make_stepper(OdeSystem& system, std::size_t n,
                                                        const OdeintOptions& o, long& count) {
  // Fixed sizes let odeint's array algebra unroll its loops and keep the stages on the stack:
  // the aeroelastic state has 4 + 3P + 4 components for P = 1 or 2 lag poles, and its Floquet
  // integration n + (n - P)^2 (the directions on all but the P passive reference lags).
  switch (n) {
    case 11: return std::make_unique<Method<std::array<double, 11>>>(system, n, o, count);
    case 14: return std::make_unique<Method<std::array<double, 14>>>(system, n, o, count);
    case 111: return std::make_unique<Method<std::array<double, 111>>>(system, n, o, count);
    case 183: return std::make_unique<Method<std::array<double, 183>>>(system, n, o, count);
    default: return std::make_unique<Method<std::vector<double>>>(system, n, o, count);
  }
}

}  // namespace

bool OdeintOptions::IsValid(std::string* why) const {
  if (method != OdeintMethod::kDopri5 && method != OdeintMethod::kFehlberg78) {
    return refuse(why, fmt::format("OdeintOptions::method = {} must be kDopri5 or kFehlberg78", static_cast<int>(method)));
  }
  if (!tolerances.IsValid(why, "OdeintOptions")) return false;
  if (!(max_step >= 0.0 && std::isfinite(max_step))) {
    return refuse(why, fmt::format("OdeintOptions::max_step = {} must be finite and >= 0 (0: no bound)", max_step));
  }
  if (!(initial_step >= 0.0 && std::isfinite(initial_step))) {
    return refuse(why, fmt::format("OdeintOptions::initial_step = {} must be finite and >= 0 (0: estimated)", initial_step));
  }
  return true;
}

OdeintIntegrator::OdeintIntegrator(OdeSystem& system, OdeintOptions options)
    : system_(system), options_(options) {}

OdeintIntegrator::~OdeintIntegrator() = default;

bool OdeintIntegrator::initialize(double t0, std::span<const double> y0) {
  stepper_.reset();
  statistics_ = {};
  t_ = t_previous_ = step_end_ = t0;
  const std::size_t n = system_.state_size();
  const double rtol = options_.tolerances.relative;
  const double atol = options_.tolerances.absolute;
  if (!options_.IsValid(&message_)) return false;
  if (n == 0) {
    message_ = "OdeintIntegrator: the system has no state.";
    return false;
  }
  if (y0.size() != n) {
    message_ = "OdeintIntegrator: the initial state has " + std::to_string(y0.size()) +
               " components, the system " + std::to_string(n) + ".";
    return false;
  }
  if (!std::isfinite(t0) || !all_finite(y0)) {
    message_ = "OdeintIntegrator: the initial time and state must be finite.";
    return false;
  }
  y_.assign(y0.begin(), y0.end());
  y_end_.assign(n, 0.0);

  double h = options_.initial_step;
  if (h == 0.0) {
    // Hairer's first guess, 1% of the time scale |y| / |f| in the error norm: cheap, and the
    // controller corrects it within a step or two. y_end_ is scratch here.
    ++statistics_.rhs_evaluations;
    if (!system_.rhs(t0, y_, y_end_)) {
      message_ = "OdeintIntegrator: the right-hand side rejected the initial state.";
      return false;
    }
    double d0 = 0.0, d1 = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double scale = atol + rtol * std::abs(y_[i]);
      d0 = std::max(d0, std::abs(y_[i]) / scale);
      d1 = std::max(d1, std::abs(y_end_[i]) / scale);
    }
    h = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
  }
  if (options_.max_step > 0.0) h = std::min(h, options_.max_step);

  switch (options_.method) {
    case OdeintMethod::kDopri5:
      stepper_ = make_stepper<Dopri5Stepper>(system_, n, options_, statistics_.rhs_evaluations);
      break;
    case OdeintMethod::kFehlberg78:
      stepper_ = make_stepper<Fehlberg78Stepper>(system_, n, options_, statistics_.rhs_evaluations);
      break;
  }
  stepper_->reset(t0, y_, h);
  step_guess_ = h;
  const std::size_t m = system_.event_count();
  g_.assign(m, 0.0);
  g_end_.assign(m, 0.0);
  g_lo_.assign(m, 0.0);
  g_mid_.assign(m, 0.0);
  event_directions_.assign(m, 0);
  evaluate_events(t0, y_, g_);
  steps_towards_stop_ = 0;
  current_stop_ = std::numeric_limits<double>::quiet_NaN();
  message_.clear();
  return true;
}

bool OdeintIntegrator::restart(double t, std::span<const double> y) {
  if (!stepper_) {
    message_ = "OdeintIntegrator: restart() before a successful initialize().";
    return false;
  }
  if (y.size() != y_.size() || !std::isfinite(t) || !all_finite(y)) {
    message_ = "OdeintIntegrator: restart() needs a finite time and a finite state of size " +
               std::to_string(y_.size()) + ".";
    return false;
  }
  stepper_->reset(t, y, step_guess_);
  const bool at_event = t == t_ && std::any_of(event_directions_.begin(), event_directions_.end(),
                                               [](int d) { return d != 0; });
  t_ = t_previous_ = step_end_ = t;
  std::copy(y.begin(), y.end(), y_.begin());
  // The system may have changed with the restart (a new region): new reference signs.
  evaluate_events(t, y_, g_);
  if (at_event) {
    // The event is reported just past its root, so a function that just crossed is still
    // within the root tolerance of zero; if the new dynamics turn it straight back (a switch
    // that reverses g'), that is no new crossing: it starts at zero, which is what CVODE sees
    // when its root lands on an exact zero. A look-ahead along f, 0.1 step as CVODE's, tells.
    ++statistics_.rhs_evaluations;
    if (system_.rhs(t, y_, y_end_)) {
      const double dt = 0.1 * step_guess_;
      for (std::size_t i = 0; i < y_.size(); ++i) y_end_[i] = y_[i] + dt * y_end_[i];
      evaluate_events(t + dt, y_end_, g_mid_);
      for (std::size_t i = 0; i < g_.size(); ++i) {
        if (event_directions_[i] != 0 && crosses(g_[i], g_mid_[i])) g_[i] = 0.0;
      }
    }
  }
  std::fill(event_directions_.begin(), event_directions_.end(), 0);
  ++statistics_.restarts;
  steps_towards_stop_ = 0;
  return true;
}

void OdeintIntegrator::evaluate_events(double t, std::span<const double> y, std::vector<double>& g) {
  if (g.empty()) return;
  system_.events(t, y, g);
  ++statistics_.event_evaluations;
}

bool OdeintIntegrator::take_step(double t_stop) {
  // The step that would pass t_stop is shortened to end on it.
  const double h = stepper_->next_step();
  const bool clamped = t_ + h >= t_stop;
  if (clamped) stepper_->shorten_next_step(t_stop - t_);
  const double t_start = t_;
  try {
    statistics_.error_test_failures += stepper_->advance();
  } catch (const NonFiniteTry& failed) {
    message_ = "OdeintIntegrator: non-finite state in the step from t = " + number(failed.t);
    return false;
  } catch (const RhsRejected& rejected) {
    message_ = "OdeintIntegrator: step failed at t = " + number(t_start) +
               ": the right-hand side rejected the state at t = " + number(rejected.t);
    return false;
  } catch (const std::exception& error) {  // odeint's step_adjustment_error
    message_ = "OdeintIntegrator: step size underflow at t = " + number(t_start) + " (" +
               error.what() + ")";
    return false;
  }
  ++statistics_.steps;
  double end = stepper_->time();
  // A rejection shrinks the step by at least 10%, so an end this close is the full shortened
  // step: land on t_stop exactly, not an ulp off.
  if (clamped && end >= t_stop - 1e-3 * (t_stop - t_start)) end = t_stop;
  if (!(end > t_start) || (!clamped && end - t_start <= 16.0 * kEps * std::abs(t_start))) {
    message_ = "OdeintIntegrator: step size underflow at t = " + number(t_start) +
               ": the step no longer advances t";
    return false;
  }
  if (!all_finite(stepper_->state())) {
    message_ = "OdeintIntegrator: non-finite state at t = " + number(end);
    return false;
  }
  // A restart reuses the last natural step size, not one shortened for t_stop.
  step_guess_ = clamped ? std::max(h, stepper_->next_step()) : stepper_->next_step();
  step_end_ = end;
  return true;
}

StepStatus OdeintIntegrator::step(double t_stop) {
  if (!stepper_) {
    message_ = "OdeintIntegrator: step() before a successful initialize().";
    return StepStatus::kFailure;
  }
  std::fill(event_directions_.begin(), event_directions_.end(), 0);
  if (t_stop == t_) {
    t_previous_ = t_;
    return StepStatus::kStopReached;
  }
  if (!(t_stop > t_)) {
    message_ = "OdeintIntegrator: step() towards t_stop = " + number(t_stop) +
               ", which is not ahead of t = " + number(t_);
    return StepStatus::kFailure;
  }
  if (t_stop != current_stop_) {
    current_stop_ = t_stop;
    steps_towards_stop_ = 0;
  }
  if (t_ >= step_end_) {  // the last step is reported in full: take a new one
    const long limit = options_.max_internal_steps;
    if (limit > 0 && steps_towards_stop_ >= limit) {
      message_ = "OdeintIntegrator: step() failed at t = " + number(t_) + ": " +
                 std::to_string(limit) + " internal steps taken towards t_stop = " +
                 number(t_stop) + " without reaching it";
      return StepStatus::kFailure;
    }
    if (!take_step(t_stop)) {
      // Back to the last good point, so that the stepper and t(), y() agree; there is no
      // dense output any more.
      stepper_->reset(t_, y_, step_guess_);
      t_previous_ = step_end_ = t_;
      return StepStatus::kFailure;
    }
    ++steps_towards_stop_;
  }

  // Report (t_, t_end]: the stepper's last step, or what is left of it after an event.
  const double t_end = std::min(step_end_, t_stop);
  if (t_end == step_end_) {
    const std::span<const double> x = stepper_->state();
    std::copy(x.begin(), x.end(), y_end_.begin());
  } else {
    stepper_->interpolate(t_end, y_end_);
  }
  evaluate_events(t_end, y_end_, g_end_);
  for (std::size_t i = 0; i < g_.size(); ++i) {
    if (crosses(g_[i], g_end_[i])) {
      locate_event(t_end);
      steps_towards_stop_ = 0;
      return StepStatus::kEventFound;
    }
  }
  t_previous_ = t_;
  t_ = t_end;
  std::copy(y_end_.begin(), y_end_.end(), y_.begin());
  std::swap(g_, g_end_);
  if (t_ == t_stop) {
    steps_towards_stop_ = 0;
    return StepStatus::kStopReached;
  }
  return StepStatus::kStepTaken;
}

void OdeintIntegrator::locate_event(double t_end) {
  // The earliest crossing in (t_, t_end] by the Illinois variant of regula falsi, as in
  // CVODE's cvRootfind: the secant estimate of the earliest crossing function, the retained
  // end's value halved (alpha) when the same end is kept twice, and every estimate kept half
  // a tolerance inside the bracket so that it always shrinks. The bracket [lo, hi] has no
  // crossing on (t_, lo] and one on (lo, hi]; the event is reported at hi, past the root, so
  // that the functions already have their new signs there. y_ serves as scratch.
  double lo = t_, hi = t_end;
  std::copy(g_.begin(), g_.end(), g_lo_.begin());
  const double tol = 100.0 * kEps * (std::abs(hi) + std::abs(hi - lo));
  double alpha = 1.0;
  int side_previous = 0;
  for (int iteration = 0; hi - lo > tol; ++iteration) {
    double tm = hi;
    for (std::size_t i = 0; i < g_.size(); ++i) {
      if (crosses(g_lo_[i], g_end_[i])) {
        tm = std::min(tm, hi - (hi - lo) * g_end_[i] / (g_end_[i] - alpha * g_lo_[i]));
      }
    }
    if (iteration >= 60) tm = 0.5 * (lo + hi);  // a guard only: Illinois converges superlinearly
    tm = std::clamp(tm, lo + 0.5 * tol, hi - 0.5 * tol);
    stepper_->interpolate(tm, y_);
    evaluate_events(tm, y_, g_mid_);
    bool crossed = false;
    for (std::size_t i = 0; i < g_.size() && !crossed; ++i) crossed = crosses(g_lo_[i], g_mid_[i]);
    const int side = crossed ? 1 : 2;
    if (crossed) {
      hi = tm;
      std::swap(g_end_, g_mid_);
      std::swap(y_end_, y_);
    } else {
      lo = tm;
      std::swap(g_lo_, g_mid_);
    }
    alpha = side == side_previous ? (side == 2 ? 2.0 * alpha : 0.5 * alpha) : 1.0;
    side_previous = side;
  }
  for (std::size_t i = 0; i < g_.size(); ++i) {
    event_directions_[i] = crosses(g_lo_[i], g_end_[i]) ? (g_lo_[i] < 0.0 ? +1 : -1) : 0;
  }
  t_previous_ = t_;
  t_ = hi;
  std::copy(y_end_.begin(), y_end_.end(), y_.begin());
  std::swap(g_, g_end_);
}

bool OdeintIntegrator::dense(double t, std::span<double> y_out) {
  if (!stepper_) {
    message_ = "OdeintIntegrator: dense() before a successful initialize().";
    return false;
  }
  if (y_out.size() != y_.size()) {
    message_ = "OdeintIntegrator: dense() needs an output of size " + std::to_string(y_.size()) + ".";
    return false;
  }
  // CVODE's slack for the interval ends, so that a time rounded onto an end is accepted.
  const double slack = 100.0 * kEps * (std::abs(t_) + std::abs(t_ - t_previous_));
  if (!(t >= t_previous_ - slack && t <= t_ + slack)) {
    message_ = "OdeintIntegrator: dense() at t = " + number(t) + " outside the last step [" +
               number(t_previous_) + ", " + number(t_) + "]";
    return false;
  }
  // After initialize() or restart() there is no step to interpolate in.
  if (t == t_ || t_previous_ == t_) {
    std::copy(y_.begin(), y_.end(), y_out.begin());
  } else {
    stepper_->interpolate(t, y_out);
  }
  return true;
}

}  // namespace stallflutter
