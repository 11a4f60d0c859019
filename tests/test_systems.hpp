#pragma once
// Small ODE systems with closed-form solutions, shared by the integrator and driver tests.

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <span>
#include <vector>

#include "numerics/piecewise_ode_system.hpp"

namespace stallflutter::testing {

constexpr double kOmega = 2.0;

// x'' = -w^2 x as (x, v); x(0) = 1, v(0) = 0 gives x = cos(w t), v = -w sin(w t).
// Optionally with the event g = x.
class Oscillator : public OdeSystem {
 public:
  explicit Oscillator(bool with_event = false) : with_event_(with_event) {}
  std::size_t state_size() const override { return 2; }
  bool rhs(double /*t*/, std::span<const double> y, std::span<double> ydot) override {
    ydot[0] = y[1];
    ydot[1] = -kOmega * kOmega * y[0];
    return true;
  }
  std::size_t event_count() const override { return with_event_ ? 1 : 0; }
  void events(double /*t*/, std::span<const double> y, std::span<double> g) override {
    g[0] = y[0];
  }

 private:
  bool with_event_;
};

// y' = +1 in region 0 and -1 in region 1. Region 0 ends at its boundary y = 1 (the event
// g = y - 1, where cross() switches to region 1); region 1 has no boundary (g = -1).
class Piecewise : public PiecewiseOdeSystem {
 public:
  int region = 0;
  int crossings = 0;
  std::size_t state_size() const override { return 1; }
  bool rhs(double /*t*/, std::span<const double> /*y*/, std::span<double> ydot) override {
    ydot[0] = region == 0 ? 1.0 : -1.0;
    return true;
  }
  std::size_t event_count() const override { return 1; }
  void events(double /*t*/, std::span<const double> y, std::span<double> g) override {
    g[0] = region == 0 ? y[0] - 1.0 : -1.0;
  }
  void cross(std::size_t /*event*/, int /*direction*/, double /*t*/, std::span<const double> /*y*/) override {
    region = 1;
    ++crossings;
  }
};

// y' = 1, but the state is declared inadmissible once t > 0.5.
class RejectsLate : public OdeSystem {
 public:
  std::size_t state_size() const override { return 1; }
  bool rhs(double t, std::span<const double> /*y*/, std::span<double> ydot) override {
    ydot[0] = 1.0;
    return t <= 0.5;
  }
};

// y' = 1, then NaN for t > 0.5, without saying so: a model that does not check.
class TurnsNaN : public OdeSystem {
 public:
  std::size_t state_size() const override { return 1; }
  bool rhs(double t, std::span<const double> /*y*/, std::span<double> ydot) override {
    ydot[0] = t <= 0.5 ? 1.0 : std::numeric_limits<double>::quiet_NaN();
    return true;
  }
};

// x'' + 2 zeta x' + x = F sign(x'): a negative Coulomb friction feeds the damped oscillator.
// From a maximum X each half cycle is a damped free oscillation about -F (or +F) lasting
// exactly pi / wd, so the symmetric cycle has X = F (1 + E) / (1 - E), E = exp(-zeta pi / wd),
// period T = 2 pi / wd, and multipliers 1 and E^2 (the half-cycle map X -> (X + F) E + F).
// The field jumps by 2F at both switchings: without the saltation matrices the monodromy would
// have determinant exp(-2 zeta T) = E^4 and no multiplier 1.
class RelayOscillator final : public PiecewiseOdeSystem {
 public:
  RelayOscillator(double zeta, double force) : zeta_(zeta), force_(force) {}
  [[nodiscard]] std::size_t state_size() const override { return 2; }
  bool rhs(double, std::span<const double> y, std::span<double> ydot) override {
    ydot[0] = y[1];
    ydot[1] = -2.0 * zeta_ * y[1] - y[0] + (rising_ ? force_ : -force_);
    return true;
  }
  [[nodiscard]] std::size_t event_count() const override { return 1; }
  void events(double, std::span<const double> y, std::span<double> g) override { g[0] = y[1]; }
  double switching_gradient(double, std::span<const double>, std::size_t, std::span<double> gradient) override {
    gradient[0] = 0.0;
    gradient[1] = 1.0;
    return 0.0;
  }
  void cross(std::size_t, int direction, double, std::span<const double>) override { rising_ = direction > 0; }
  bool rising_ = false;

 private:
  double zeta_, force_;
};

// A state a quarter of the way down from the maximum of the relay oscillator's symmetric cycle
// (in the falling region), its period and its nontrivial multiplier E^2 (see above).
struct RelayCycle {
  std::vector<double> y0;
  double period;
  double multiplier;
};
inline RelayCycle relay_cycle(double zeta, double force) {
  const double pi = std::numbers::pi;
  const double wd = std::sqrt(1.0 - zeta * zeta), e = std::exp(-zeta * pi / wd);
  const double x_max = force * (1.0 + e) / (1.0 - e);
  // u = x + F is a damped free oscillation from u0 = x_max + F.
  const double s = 0.3 * pi / wd, u0 = x_max + force;
  const double u = u0 * std::exp(-zeta * s) * (std::cos(wd * s) + zeta / wd * std::sin(wd * s));
  const double v = -u0 / wd * std::exp(-zeta * s) * std::sin(wd * s);
  return {{u - force, v}, 2.0 * pi / wd, e * e};
}

// A cycle whose stability changes at s = 0: with r^2 = x^2 + y^2,
//   x' = s (1 - r^2) x - w y,   y' = w x + s (1 - r^2) y,   z' = -kappa z,
// i.e. r' = s r (1 - r^2), theta' = w. The circle r = 1, z = 0 has the period T = 2 pi / w and
// the multipliers 1 (phase), exp(-2 s T) (radial: d r'/d r = -2 s at r = 1) and exp(-kappa T).
class RadialCycle : public PiecewiseOdeSystem {
 public:
  RadialCycle(double s, double w, double kappa) : s_(s), w_(w), kappa_(kappa) {}
  std::size_t state_size() const override { return 3; }
  bool rhs(double /*t*/, std::span<const double> y, std::span<double> ydot) override {
    const double g = s_ * (1.0 - y[0] * y[0] - y[1] * y[1]);
    ydot[0] = g * y[0] - w_ * y[1];
    ydot[1] = w_ * y[0] + g * y[1];
    ydot[2] = -kappa_ * y[2];
    return true;
  }
  double period() const { return 2.0 * std::numbers::pi / w_; }

 private:
  double s_, w_, kappa_;
};

// A chain of m unit masses between fixed walls, springs of stiffness k, Rayleigh damping
// C = a I + b K (so that higher modes are more damped), the first mass forced by
// force cos(w t) and pushed back by a relay preload -preload sign(x_1): piecewise linear, with
// a field that jumps by 2 preload at the switching surface x_1 = 0 (the saltation matters).
// State (x_1 .. x_m, v_1 .. v_m): 2m components; non-autonomous (period 2 pi / w).
class OscillatorChain : public PiecewiseOdeSystem {
 public:
  OscillatorChain(int masses, double k, double a, double b, double force, double w, double preload)
      : m_(static_cast<std::size_t>(masses)), k_(k), a_(a), b_(b), force_(force), w_(w), preload_(preload) {}
  std::size_t state_size() const override { return 2 * m_; }
  bool rhs(double t, std::span<const double> y, std::span<double> ydot) override {
    const double* x = y.data();
    const double* v = y.data() + m_;
    for (std::size_t i = 0; i < m_; ++i) {
      const double xl = i > 0 ? x[i - 1] : 0.0, xr = i + 1 < m_ ? x[i + 1] : 0.0;
      const double vl = i > 0 ? v[i - 1] : 0.0, vr = i + 1 < m_ ? v[i + 1] : 0.0;
      const double kx = k_ * (2.0 * x[i] - xl - xr), kv = k_ * (2.0 * v[i] - vl - vr);
      ydot[i] = v[i];
      ydot[m_ + i] = -kx - a_ * v[i] - b_ * kv;
    }
    ydot[m_] += force_ * std::cos(w_ * t) - (positive ? preload_ : -preload_);
    return true;
  }
  std::size_t event_count() const override { return 1; }
  void events(double /*t*/, std::span<const double> y, std::span<double> g) override { g[0] = y[0]; }
  double switching_gradient(double, std::span<const double>, std::size_t, std::span<double> gradient) override {
    std::fill(gradient.begin(), gradient.end(), 0.0);
    gradient[0] = 1.0;
    return 0.0;
  }
  void cross(std::size_t, int direction, double, std::span<const double>) override { positive = direction > 0; }
  double period() const { return 2.0 * std::numbers::pi / w_; }
  bool positive = true;  ///< the region: x_1 > 0

 private:
  std::size_t m_;
  double k_, a_, b_, force_, w_, preload_;
};

}  // namespace stallflutter::testing
