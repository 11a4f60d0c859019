#include "stability/variational_block.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fmt/format.h>
#include <memory>

#include "integrators/cvode_integrator.hpp"
#include "integrators/event_driven_integration.hpp"
#include "integrators/odeint_integrator.hpp"
#include "numerics/ode_system.hpp"

namespace stallflutter::variational {

namespace {

// Two doubles, GCC's and clang's vector extension (SSE2 here, NEON on ARM).
using Double2 = double __attribute__((vector_size(16)));

// out = J_AA V for a small block: J_AA in `padded` (column-major, leading dimension ld, a
// multiple of 4, the padding rows zero), V and out m x k column-major; kCols columns of V at a
// time. Four rows by kCols columns of independent accumulators: the multiply-adds are bound by
// their throughput, not by the latency of one column's chain as in Eigen's coefficient-wise
// product (docs/model.md 9a: the sweep's Floquet of the two-mode wing).
template <std::size_t kCols>
void multiply_columns(const double* padded, std::size_t ld, const double* v, double* out, std::size_t m) {
  for (std::size_t r0 = 0; r0 < m; r0 += 4) {
    Double2 acc[kCols][2] = {};
    for (std::size_t c = 0; c < m; ++c) {
      Double2 low, high;  // rows r0, r0 + 1 and r0 + 2, r0 + 3 of column c (unaligned)
      std::memcpy(&low, padded + c * ld + r0, sizeof low);
      std::memcpy(&high, padded + c * ld + r0 + 2, sizeof high);
      for (std::size_t j = 0; j < kCols; ++j) {
        const double s = v[j * m + c];
        const Double2 broadcast = {s, s};
        acc[j][0] += low * broadcast;
        acc[j][1] += high * broadcast;
      }
    }
    const std::size_t rows = std::min<std::size_t>(4, m - r0);
    for (std::size_t j = 0; j < kCols; ++j) {
      for (std::size_t l = 0; l < rows; ++l) out[j * m + r0 + l] = acc[j][l / 2][l % 2];
    }
  }
}

void multiply_small(const double* padded, std::size_t ld, const double* v, double* out, std::size_t m,
                    std::size_t k) {
  std::size_t j = 0;
  for (; j + 4 <= k; j += 4) multiply_columns<4>(padded, ld, v + j * m, out + j * m, m);
  switch (k - j) {
    case 3: multiply_columns<3>(padded, ld, v + j * m, out + j * m, m); break;
    case 2: multiply_columns<2>(padded, ld, v + j * m, out + j * m, m); break;
    case 1: multiply_columns<1>(padded, ld, v + j * m, out + j * m, m); break;
    default: break;
  }
}

// y and V (column-major, m x k, on the active states) as one OdeSystem; the events are the
// switching functions.
class BlockVariationalSystem final : public OdeSystem {
 public:
  BlockVariationalSystem(PiecewiseOdeSystem& base, std::size_t k, const BlockSettings& settings,
                         std::vector<std::size_t> active)
      : base_(base),
        n_(base.state_size()),
        m_(active.size()),
        k_(k),
        ld_((m_ + 3) / 4 * 4),
        step_(settings.jacobian_step),
        form_(settings.form),
        closed_form_(settings.closed_form_jacobian),
        active_(std::move(active)),
        z_(n_),
        fp_(n_),
        fm_(n_),
        jacobian_(form_ == JacobianForm::kCoordinate || closed_form_ ? n_ * n_ : 0, 0.0),
        padded_(form_ == JacobianForm::kCoordinate || closed_form_ ? ld_ * m_ : 0, 0.0) {}

  [[nodiscard]] std::size_t state_size() const override { return n_ + m_ * k_; }
  [[nodiscard]] std::size_t event_count() const override { return base_.event_count(); }
  void events(double t, std::span<const double> y, std::span<double> g) override {
    base_.events(t, y.first(n_), g);
  }
  [[nodiscard]] long system_rhs_evaluations() const { return system_rhs_; }

  bool rhs(double t, std::span<const double> y, std::span<double> ydot) override {
    const std::span<const double> x = y.first(n_);
    ++system_rhs_;
    if (!base_.rhs(t, x, ydot.first(n_))) return false;
    if (!(closed_form_ && closed_form(t, x, y, ydot))) {
      const bool ok = form_ == JacobianForm::kCoordinate ? coordinate(t, x, y, ydot) : directional(t, x, y, ydot);
      if (!ok) return false;
    }
    for (std::size_t i = n_; i < ydot.size(); ++i) {
      if (!std::isfinite(ydot[i])) return false;
    }
    return true;
  }

 private:
  // The system's closed-form Jacobian, then J V; false (and not asked again) if it has none.
  bool closed_form(double t, std::span<const double> x, std::span<const double> y, std::span<double> ydot) {
    if (!base_.jacobian(t, x, jacobian_)) {
      closed_form_ = false;
      return false;
    }
    multiply_block(y, ydot);
    return true;
  }

  // J_AA V into the block of ydot, from the full Jacobian in jacobian_ (column-major, n x n;
  // the coordinate form fills only the active columns).
  void multiply_block(std::span<const double> y, std::span<double> ydot) {
    for (std::size_t c = 0; c < m_; ++c) {
      const double* column = jacobian_.data() + active_[c] * n_;
      for (std::size_t r = 0; r < m_; ++r) padded_[c * ld_ + r] = column[active_[r]];
    }
    const double* v = y.data() + n_;
    double* v_dot = ydot.data() + n_;
    if (m_ <= 32) {
      multiply_small(padded_.data(), ld_, v, v_dot, m_, k_);
      return;
    }
    const auto m = static_cast<Eigen::Index>(m_), k = static_cast<Eigen::Index>(k_);
    const Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>> j(padded_.data(), m, m,
                                                                       Eigen::OuterStride<>(static_cast<Eigen::Index>(ld_)));
    Eigen::Map<Eigen::MatrixXd>(v_dot, m, k).noalias() = j * Eigen::Map<const Eigen::MatrixXd>(v, m, k);
  }

  // Central-difference Jacobian of the region-fixed field (its active columns), then J V.
  bool coordinate(double t, std::span<const double> x, std::span<const double> y, std::span<double> ydot) {
    std::copy(x.begin(), x.end(), z_.begin());
    for (const std::size_t i : active_) {
      const double h = step_ * (1.0 + std::abs(x[i]));
      z_[i] = x[i] + h;
      if (!base_.rhs(t, z_, fp_)) return false;
      z_[i] = x[i] - h;
      if (!base_.rhs(t, z_, fm_)) return false;
      z_[i] = x[i];
      system_rhs_ += 2;
      const double inverse = 1.0 / (2.0 * h);
      double* column = jacobian_.data() + i * n_;
      for (std::size_t r = 0; r < n_; ++r) column[r] = (fp_[r] - fm_[r]) * inverse;
    }
    multiply_block(y, ydot);
    return true;
  }

  // J v_j = (f(y + h v_j) - f(y - h v_j)) / (2h) per column, v_j on the active states (see the
  // header for h).
  bool directional(double t, std::span<const double> x, std::span<const double> y, std::span<double> ydot) {
    double y_scale = 0.0;
    for (const double xi : x) y_scale = std::max(y_scale, std::abs(xi));
    std::copy(x.begin(), x.end(), z_.begin());
    for (std::size_t j = 0; j < k_; ++j) {
      const double* v = y.data() + n_ + j * m_;
      double* out = ydot.data() + n_ + j * m_;
      double v_scale = 0.0;
      for (std::size_t i = 0; i < m_; ++i) v_scale = std::max(v_scale, std::abs(v[i]));
      if (!(v_scale > 0.0)) {  // J 0 = 0 (and a non-finite direction is caught by the caller's check)
        std::fill(out, out + m_, std::isfinite(v_scale) ? 0.0 : v_scale);
        continue;
      }
      const double h = step_ * (1.0 + y_scale) / v_scale;
      for (std::size_t i = 0; i < m_; ++i) z_[active_[i]] = x[active_[i]] + h * v[i];
      if (!base_.rhs(t, z_, fp_)) return false;
      for (std::size_t i = 0; i < m_; ++i) z_[active_[i]] = x[active_[i]] - h * v[i];
      if (!base_.rhs(t, z_, fm_)) return false;
      for (std::size_t i = 0; i < m_; ++i) z_[active_[i]] = x[active_[i]];
      system_rhs_ += 2;
      const double inverse = 1.0 / (2.0 * h);
      for (std::size_t i = 0; i < m_; ++i) out[i] = (fp_[active_[i]] - fm_[active_[i]]) * inverse;
    }
    return true;
  }

  PiecewiseOdeSystem& base_;
  std::size_t n_, m_, k_, ld_;
  double step_;
  JacobianForm form_;
  bool closed_form_;
  std::vector<std::size_t> active_;
  std::vector<double> z_, fp_, fm_;
  std::vector<double> jacobian_;  // n x n, column-major
  std::vector<double> padded_;    // J_AA, ld x m, column-major
  long system_rhs_ = 0;
};

// At every crossing: the saltation S = I + (f+ - f-) grad^T / (grad . f- + dg/dt), applied as
// V += (f+ - f-) (grad^T V) / d, the region switched, and a restart from the jumped V.
// The augmented system without its events, for re-integrating the step of an event.
class WithoutEvents final : public OdeSystem {
 public:
  explicit WithoutEvents(OdeSystem& system) : system_(system) {}
  [[nodiscard]] std::size_t state_size() const override { return system_.state_size(); }
  bool rhs(double t, std::span<const double> y, std::span<double> ydot) override { return system_.rhs(t, y, ydot); }

 private:
  OdeSystem& system_;
};

struct Saltation {
  PiecewiseOdeSystem& system;
  std::size_t n, k;
  const std::vector<std::size_t>& active;  // the rows of V (m of them)
  int max_crossings;
  const char* label;
  std::vector<double> f_minus, f_plus, gradient;
  int crossings = 0;
  std::string failure;  // the reason when the reaction stops the run
  MonodromyTermination failed_as = MonodromyTermination::kCrossingFailed;
  /// If set, the directions at an event are not the dense output's but this integrator's, from
  /// the start of the event's step to the event time (see integrate_block).
  TimeIntegrator* refine = nullptr;
  double t_last = 0.0;          // start of the current step (last step end or restart)
  std::vector<double> z_last;  // the state there

  StepAction on_step(const StepView& step, std::vector<double>& z) {
    if (step.status != StepStatus::kEventFound) {
      if (refine != nullptr) remember(step.t, step.y);
      return StepAction::kContinue;
    }
    const double t = step.t;
    const auto ni = static_cast<Eigen::Index>(n);
    z.assign(step.y.begin(), step.y.end());
    if (refine != nullptr && t_last == step.t_previous && t > t_last) {
      if (!refine->initialize(t_last, z_last)) return fail(fmt::format("{}: {}", label, refine->message()), MonodromyTermination::kIntegrationFailed);
      for (StepStatus s = StepStatus::kStepTaken; s != StepStatus::kStopReached;) {
        s = refine->step(t);
        if (s == StepStatus::kFailure) return fail(fmt::format("{}: {}", label, refine->message()), MonodromyTermination::kIntegrationFailed);
      }
      // The directions only: y stays the located one (past the surface, as the driver needs it
      // to see the crossing once), which the dense output interpolates from y' without noise.
      std::copy(refine->y().begin() + static_cast<std::ptrdiff_t>(n), refine->y().end(),
                z.begin() + static_cast<std::ptrdiff_t>(n));
    }
    const std::span<const double> y(z.data(), n);
    const auto m = static_cast<Eigen::Index>(active.size());
    Eigen::Map<Eigen::MatrixXd> v(z.data() + n, m, static_cast<Eigen::Index>(k));
    for (std::size_t e = 0; e < step.events.size(); ++e) {
      if (step.events[e] == 0) continue;
      if (!system.rhs(t, y, f_minus)) {
        return fail(fmt::format("{}: f rejected the state at t = {}", label, t), MonodromyTermination::kCrossingFailed);
      }
      const double g_t = system.switching_gradient(t, y, e, gradient);
      system.cross(e, step.events[e], t, y);
      if (!system.rhs(t, y, f_plus)) {
        return fail(fmt::format("{}: f rejected the state at t = {}", label, t), MonodromyTermination::kCrossingFailed);
      }
      const Eigen::Map<const Eigen::VectorXd> fm(f_minus.data(), ni), fp(f_plus.data(), ni);
      const Eigen::Map<const Eigen::VectorXd> grad(gradient.data(), ni);
      const double normal_speed = grad.dot(fm) + g_t;
      Eigen::VectorXd jump(m), grad_active(m);
      for (Eigen::Index i = 0; i < m; ++i) {
        const auto a = static_cast<Eigen::Index>(active[static_cast<std::size_t>(i)]);
        jump(i) = fp(a) - fm(a);
        grad_active(i) = grad(a);
      }
      if (jump.squaredNorm() > 0.0) {
        if (!(std::abs(normal_speed) > 0.0) || !std::isfinite(normal_speed)) {
          return fail(fmt::format("{}: a grazing crossing of switching surface {} at t = {} "
                                  "(zero normal speed): no saltation matrix",
                                  label, e, t),
                      MonodromyTermination::kCrossingFailed);
        }
        const Eigen::RowVectorXd row = grad_active.transpose() * v;
        v += jump * row / normal_speed;
      }
      ++crossings;
    }
    if (crossings > max_crossings) {
      return fail(fmt::format("{}: more than {} crossings", label, max_crossings), MonodromyTermination::kCrossingLimit);
    }
    if (refine != nullptr) remember(t, z);
    return StepAction::kRestart;
  }
  void remember(double t, std::span<const double> z) {
    t_last = t;
    z_last.assign(z.begin(), z.end());
  }
  StepAction fail(std::string why, MonodromyTermination as) {
    failure = std::move(why);
    failed_as = as;
    return StepAction::kStop;
  }
};

std::unique_ptr<TimeIntegrator> make_integrator(OdeSystem& augmented, const BlockSettings& settings) {
  if (settings.backend == Backend::kCvode) {
    CvodeOptions cvode;
    cvode.tolerances = settings.tolerances;
    cvode.max_internal_steps = settings.max_internal_steps;
    return std::make_unique<CvodeIntegrator>(augmented, cvode);
  }
  OdeintOptions odeint;
  odeint.method = settings.backend == Backend::kDopri5 ? OdeintMethod::kDopri5 : OdeintMethod::kFehlberg78;
  odeint.tolerances = settings.tolerances;
  odeint.max_internal_steps = settings.max_internal_steps;
  return std::make_unique<OdeintIntegrator>(augmented, odeint);
}

const char* backend_name(Backend backend) {
  switch (backend) {
    case Backend::kCvode: return "CVODE";
    case Backend::kDopri5: return "dopri5";
    case Backend::kFehlberg78: return "fehlberg78";
  }
  return "CVODE";
}

}  // namespace

BlockFlow integrate_block(PiecewiseOdeSystem& system, std::span<const double> y0, const Eigen::MatrixXd& v0,
                          double t0, double duration, const BlockSettings& settings, const char* label) {
  BlockFlow result;
  const std::size_t n = system.state_size();
  const auto k = static_cast<std::size_t>(v0.cols());
  std::vector<std::size_t> active = settings.active_states;
  if (active.empty()) {
    active.resize(n);
    for (std::size_t i = 0; i < n; ++i) active[i] = i;
  }
  const auto mi = static_cast<Eigen::Index>(active.size());
  BlockVariationalSystem augmented(system, k, settings, active);
  std::vector<double> z(n + active.size() * k, 0.0);
  std::copy(y0.begin(), y0.end(), z.begin());
  Eigen::Map<Eigen::MatrixXd>(z.data() + n, mi, v0.cols()) = v0;
  const std::unique_ptr<TimeIntegrator> integrator = make_integrator(augmented, settings);

  Saltation saltation{system, n, k, active, settings.max_crossings, label, std::vector<double>(n), std::vector<double>(n),
                      std::vector<double>(n), 0, {}, MonodromyTermination::kCrossingFailed, nullptr, t0, z};
  // fehlberg78's dense output is a Hermite interpolant with y'' from a difference of the field,
  // which for the directions is itself a difference of f: the directions interpolated at an
  // event carry that noise (1e-4 in the multipliers of the relay oscillator). There they are
  // integrated instead, from the start of the event's step to the event (one or two steps).
  WithoutEvents smooth(augmented);
  std::unique_ptr<TimeIntegrator> refine;
  if (settings.backend == Backend::kFehlberg78) {
    refine = make_integrator(smooth, settings);
    saltation.refine = refine.get();
  }
  const IntegrationRun run = integrate_with_events(*integrator, t0, z, t0 + duration, saltation);

  const IntegratorStatistics& st = integrator->statistics();
  result.steps = st.steps;
  result.rhs_evaluations = st.rhs_evaluations;
  result.system_rhs_evaluations = augmented.system_rhs_evaluations();
  result.crossings = saltation.crossings;
  result.termination = MonodromyTermination::kIntegrationFailed;
  const char* backend = backend_name(settings.backend);
  switch (run.termination) {
    case IntegrationTermination::kReachedEnd: break;
    case IntegrationTermination::kStopped:
      result.termination = saltation.failed_as;
      result.message = saltation.failure;
      return result;
    case IntegrationTermination::kStartFailed:
      result.message = fmt::format("{}: {} could not start: {}", label, backend, run.message);
      return result;
    case IntegrationTermination::kRestartFailed:
      result.message = fmt::format("{}: {} restart failed: {}", label, backend, integrator->message());
      return result;
    default: result.message = fmt::format("{}: {}", label, run.message); return result;
  }
  const std::span<const double> zf = integrator->y();
  result.final_state.assign(zf.begin(), zf.begin() + static_cast<std::ptrdiff_t>(n));
  result.block = Eigen::Map<const Eigen::MatrixXd>(zf.data() + n, mi, v0.cols());
  if (!result.block.allFinite()) {
    result.termination = MonodromyTermination::kNonFiniteMatrix;
    result.message = fmt::format("{}: the integrated directions are not finite", label);
    return result;
  }
  result.termination = MonodromyTermination::kComputed;
  result.message = fmt::format("{}: integrated over {:.10g} with {} crossings", label, duration, result.crossings);
  return result;
}

}  // namespace stallflutter::variational
