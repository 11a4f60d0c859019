#include "identification/onera_fit.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <numeric>
#include <utility>

#include "harmonic/report_harmonic_balance.hpp"
#include "integrators/cvode_integrator.hpp"
#include "integrators/event_driven_integration.hpp"
#include "numerics/angles.hpp"
#include "numerics/option_checks.hpp"
#include "numerics/piecewise_ode_system.hpp"

namespace stallflutter {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr int kCoefficients = 6;

// ------------------------------------------------------------------------------------------
// Time domain: the stall oscillators of one cycle, with their fundamental matrix or their
// sensitivities.

/// What one integration of a cycle carries per load.
enum class Pass {
  kPeriodic,     ///< C, C', and the fundamental matrix Phi (columns from (1, 0) and (0, 1))
  kSensitivity,  ///< C, C', and (S_j, S_j') = d(C, C') / d r_j for the six coefficients
};

constexpr std::size_t block_size(Pass pass) { return pass == Pass::kPeriodic ? 6 : 2 + 2 * kCoefficients; }

/// The stall oscillators of lift (and moment) under the prescribed motion, with the region of
/// the deviation held fixed between located kink crossings (as PrescribedMotionSystem does).
class StallCycleSystem final : public PiecewiseOdeSystem {
 public:
  StallCycleSystem(const AerodynamicsDefinition& aero, const PrescribedMotion& motion, bool moment,
                   Pass pass)
      : kinematics_(aero, motion),
        deviation_(make_static_deviation(aero)),
        stall_(aero.stall),
        loads_(moment ? 2 : 1),
        pass_(pass) {}

  [[nodiscard]] std::size_t state_size() const override { return loads_ * block_size(pass_); }
  [[nodiscard]] std::size_t event_count() const override { return 2; }
  [[nodiscard]] std::size_t loads() const { return loads_; }

  bool rhs(double tau, std::span<const double> y, std::span<double> ydot) override {
    const MotionState m = kinematics_.motion_at(tau);
    const std::size_t block = block_size(pass_);
    for (std::size_t load = 0; load < loads_; ++load) {
      const bool moment = load == 1;
      const double dc = moment ? deviation_.moment(m.alpha, region_) : deviation_.lift(m.alpha, region_);
      const double dc_rate =
          (moment ? deviation_.moment_slope(region_) : deviation_.lift_slope(region_)) * m.alpha_rate;
      const double s = dc * dc;
      const double r1 = stall_.r10 + stall_.r12 * s;
      const double root = stall_.r20 + stall_.r22 * s;
      const double r2 = root * root;
      const double q = stall_.r30 + stall_.r32 * s;
      const double r3 = q * r2;
      const std::span<const double> x = y.subspan(load * block, block);
      const std::span<double> xd = ydot.subspan(load * block, block);
      xd[0] = x[1];
      xd[1] = -r1 * x[1] - r2 * (x[0] + dc) - r3 * dc_rate;
      if (pass_ == Pass::kPeriodic) {
        for (std::size_t c = 2; c < 6; c += 2) {
          xd[c] = x[c + 1];
          xd[c + 1] = -r1 * x[c + 1] - r2 * x[c];
        }
      } else {
        // d r1, d r2, d r3 / d (r10, r12, r20, r22, r30, r32).
        const double dr1[kCoefficients] = {1.0, s, 0.0, 0.0, 0.0, 0.0};
        const double dr2[kCoefficients] = {0.0, 0.0, 2.0 * root, 2.0 * root * s, 0.0, 0.0};
        const double dr3[kCoefficients] = {0.0, 0.0, q * 2.0 * root, q * 2.0 * root * s, r2, s * r2};
        for (int j = 0; j < kCoefficients; ++j) {
          const std::size_t c = 2 + 2 * static_cast<std::size_t>(j);
          xd[c] = x[c + 1];
          xd[c + 1] = -r1 * x[c + 1] - r2 * x[c] - dr1[j] * x[1] - dr2[j] * (x[0] + dc) -
                      dr3[j] * dc_rate;
        }
      }
    }
    for (std::size_t i = 0; i < ydot.size(); ++i) {
      if (!std::isfinite(ydot[i])) return false;
    }
    return true;
  }

  void events(double tau, std::span<const double>, std::span<double> g) override {
    const double alpha = kinematics_.motion_at(tau).alpha;
    const std::vector<double>& nodes = deviation_.nodes();
    g[0] = region_ > 0 ? alpha - nodes[static_cast<std::size_t>(region_ - 1)] : 1.0;
    g[1] = region_ < static_cast<int>(nodes.size()) ? alpha - nodes[static_cast<std::size_t>(region_)] : -1.0;
  }

  void start(double tau) { region_ = deviation_.region(kinematics_.motion_at(tau).alpha); }

  void cross(std::size_t event, int direction, double tau, std::span<const double>) override {
    region_ = deviation_.region_after_crossing(region_, event == 1, direction, kinematics_.motion_at(tau).alpha);
  }

 private:
  PrescribedMotionSystem kinematics_;  // for motion_at only
  StaticDeviation deviation_;
  OneraStallCoefficients stall_;
  std::size_t loads_;
  Pass pass_;
  int region_ = 0;
};

struct CycleRun {
  bool ok = false;
  std::string message;
  std::vector<double> end;  // the state at tau = period
  long rhs_evaluations = 0;
};

/// Integrates one cycle from tau = 0, restarting at the kinks, and hands the dense state at each
/// of the (ascending) sample times to `sample`.
template <class Sample>
CycleRun run_cycle(StallCycleSystem& system, const std::vector<double>& y0, double period,
                   const std::vector<double>& times, Sample sample, const LoopEvaluationOptions& options) {
  CycleRun run;
  CvodeOptions cv;
  cv.tolerances = options.tolerances;
  system.start(0.0);
  CvodeIntegrator integrator(system, cv);
  auto at = [&](std::size_t i, double, std::span<const double> y) { sample(i, y); };
  // A time at the very end of the cycle (past it by rounding) is read at its end.
  SampleAndSwitchRegions<decltype(at)> caller{system, times, period, at};
  const IntegrationRun integration = integrate_with_events(integrator, 0.0, y0, period, caller);
  if (!integration.usable()) {
    run.message = integration.message;
    return run;
  }
  run.end.assign(integrator.y().begin(), integrator.y().end());
  run.rhs_evaluations = integrator.statistics().rhs_evaluations;
  run.ok = true;
  return run;
}

double largest_multiplier(const Eigen::Matrix2d& phi) {
  const Eigen::EigenSolver<Eigen::Matrix2d> eig(phi, false);
  return std::max(std::abs(eig.eigenvalues()[0]), std::abs(eig.eigenvalues()[1]));
}

/// The periodic stall parts (and their sensitivities) at the sorted times.
struct StallCycle {
  LoopEvaluationTermination termination = LoopEvaluationTermination::kIntegrationFailed;
  std::string message;
  std::vector<std::vector<double>> c;                 // [load][sample]
  std::vector<std::vector<std::array<double, 6>>> s;  // [load][sample][coefficient]
  std::vector<double> floquet;                        // [load]
  long rhs_evaluations = 0;
};

StallCycle periodic_stall_cycle(const AerodynamicsDefinition& aero, const PrescribedMotion& motion,
                                const std::vector<double>& times, const LoopEvaluationOptions& options) {
  StallCycle out;
  // Adds a pass's evaluations; false (with the termination and message set) if it failed.
  auto account_for = [&out](const CycleRun& run, const char* what) {
    out.rhs_evaluations += run.rhs_evaluations;
    if (run.ok) return true;
    out.termination = LoopEvaluationTermination::kIntegrationFailed;
    out.message = fmt::format("{} could not be integrated: {}", what, run.message);
    return false;
  };
  const double period = kTwoPi / motion.reduced_frequency;
  const std::size_t n = times.size();

  // Pass 1: the particular solution from rest and the fundamental matrix.
  StallCycleSystem first(aero, motion, options.moment, Pass::kPeriodic);
  const std::size_t loads = first.loads();
  std::vector<double> y0(first.state_size(), 0.0);
  for (std::size_t l = 0; l < loads; ++l) {
    y0[6 * l + 2] = 1.0;  // Phi(0) = I
    y0[6 * l + 5] = 1.0;
  }
  std::vector<std::vector<double>> cp(loads, std::vector<double>(n));
  std::vector<std::vector<Eigen::RowVector2d>> phi_row(loads, std::vector<Eigen::RowVector2d>(n));
  const CycleRun run1 = run_cycle(
      first, y0, period, times,
      [&](std::size_t i, std::span<const double> y) {
        for (std::size_t l = 0; l < loads; ++l) {
          cp[l][i] = y[6 * l];
          phi_row[l][i] = Eigen::RowVector2d(y[6 * l + 2], y[6 * l + 4]);
        }
      },
      options);
  if (!account_for(run1, "the stall oscillator's cycle")) return out;
  std::vector<Eigen::Matrix2d> resolvent(loads);  // (I - Phi(T))^-1
  std::vector<Eigen::Vector2d> start(loads);
  out.c.assign(loads, std::vector<double>(n));
  for (std::size_t l = 0; l < loads; ++l) {
    const double* e = run1.end.data() + 6 * l;
    Eigen::Matrix2d phi;
    phi << e[2], e[4], e[3], e[5];
    out.floquet.push_back(largest_multiplier(phi));
    const Eigen::Matrix2d m = Eigen::Matrix2d::Identity() - phi;
    if (!(std::abs(m.determinant()) > 1e-13 * std::max(1.0, phi.squaredNorm()))) {
      out.termination = LoopEvaluationTermination::kNoPeriodicLoop;
      out.message = fmt::format(
          "the {} stall oscillator has a Floquet multiplier 1 over the cycle: there is no unique "
          "periodic loop",
          l == 0 ? "lift" : "moment");
      return out;
    }
    resolvent[l] = m.inverse();
    start[l] = resolvent[l] * Eigen::Vector2d(e[0], e[1]);
    for (std::size_t i = 0; i < n; ++i) out.c[l][i] = cp[l][i] + phi_row[l][i] * start[l];
  }
  if (!options.jacobian) {
    out.termination = LoopEvaluationTermination::kEvaluated;
    return out;
  }

  // Pass 2: from the periodic start, the sensitivities from zero; made periodic with Phi.
  StallCycleSystem second(aero, motion, options.moment, Pass::kSensitivity);
  const std::size_t block = block_size(Pass::kSensitivity);
  std::vector<double> z0(second.state_size(), 0.0);
  for (std::size_t l = 0; l < loads; ++l) {
    z0[block * l] = start[l][0];
    z0[block * l + 1] = start[l][1];
  }
  out.s.assign(loads, std::vector<std::array<double, 6>>(n));
  const CycleRun run2 = run_cycle(
      second, z0, period, times,
      [&](std::size_t i, std::span<const double> y) {
        for (std::size_t l = 0; l < loads; ++l) {
          for (int j = 0; j < kCoefficients; ++j) {
            out.s[l][i][static_cast<std::size_t>(j)] = y[block * l + 2 + 2 * static_cast<std::size_t>(j)];
          }
        }
      },
      options);
  if (!account_for(run2, "the sensitivities of the stall oscillator")) return out;
  for (std::size_t l = 0; l < loads; ++l) {
    for (int j = 0; j < kCoefficients; ++j) {
      const std::size_t c = block * l + 2 + 2 * static_cast<std::size_t>(j);
      const Eigen::Vector2d s0 = resolvent[l] * Eigen::Vector2d(run2.end[c], run2.end[c + 1]);
      for (std::size_t i = 0; i < n; ++i) out.s[l][i][static_cast<std::size_t>(j)] += phi_row[l][i] * s0;
    }
  }
  out.termination = LoopEvaluationTermination::kEvaluated;
  return out;
}

// ------------------------------------------------------------------------------------------
// The report's closed form

/// cos(2 phi) coefficient of the break-point deviation for alpha = a0 + av sin(phi): the
/// listing's DCZC2, -(2/3) (b av / pi) cos^3(phi1) for the positive branch and the opposite for
/// the negative one (phi1 the stall crossing, clamped at +-pi/2 like break_point_harmonics).
double deviation_second_cosine(double a0, double av, double alpha1, double slope) {
  auto crossing = [](double p) { return p >= 1.0 ? 0.5 * kPi : p <= -1.0 ? -0.5 * kPi : std::asin(p); };
  const double phi1 = crossing((alpha1 - a0) / av);
  const double phi1t = crossing((-alpha1 - a0) / av);
  const double scale = slope * av / kPi;
  const double c1 = std::cos(phi1), c2 = std::cos(phi1t);
  return scale * (-2.0 / 3.0) * c1 * c1 * c1 + scale * (2.0 / 3.0) * c2 * c2 * c2;
}

/// The stall part's harmonics in the phase of alpha with r's frozen at dc0 (FUNCVN). r3 is the
/// FIT listing's (r30 + r32 dc0^2) r20, not the time-domain law's (r30 + r32 dc0^2) r2.
template <class T>
void frozen_stall_response(const std::array<T, 6>& r, double dc0, double dcs1, double dcc2, double k,
                           T& s1, T& c1, T& s2, T& c2) {
  if (dcs1 == 0.0 && dcc2 == 0.0) {
    s1 = c1 = s2 = c2 = T(0.0);
    return;
  }
  const double d2 = dc0 * dc0;
  const T r1 = r[0] + r[1] * d2;
  const T root = r[2] + r[3] * d2;
  const T r2 = root * root;
  const T r3 = (r[4] + r[5] * d2) * r[2];
  const T k1 = r2 - k * k, k2 = r1 * k;
  const T rs1 = -r2 * dcs1, rc1 = -r3 * k * dcs1;
  const T det1 = k1 * k1 + k2 * k2;
  s1 = (k1 * rs1 + k2 * rc1) / det1;
  c1 = (k1 * rc1 - k2 * rs1) / det1;
  const T k3 = r2 - 4.0 * k * k, k4 = 2.0 * r1 * k;
  const T rs2 = 2.0 * r3 * k * dcc2, rc2 = -r2 * dcc2;
  const T det2 = k3 * k3 + k4 * k4;
  s2 = (k3 * rs2 + k4 * rc2) / det2;
  c2 = (k3 * rc2 - k4 * rs2) / det2;
}

/// The report model's stall part of one load at the phases (motion phase), with its exact
/// Jacobian by complex step.
void report_stall_part(const AerodynamicsDefinition& aero, const PrescribedMotion& motion,
                       std::span<const double> phase, bool moment, std::vector<double>& c2_out,
                       Eigen::MatrixXd* jacobian) {
  const AlphaHarmonic a = alpha_harmonic(motion);
  const double av = a.amplitude(), psi = a.phase(), k = motion.reduced_frequency;
  const PolarDefinition& polar = aero.polar;
  const double slope = moment ? polar.moment_deviation_slope : polar.lift_deviation_slope;
  const DeviationHarmonics h = break_point_harmonics(a.mean, av, polar.stall_angle_rad, slope);
  const double dcc2 = deviation_second_cosine(a.mean, av, polar.stall_angle_rad, slope);
  const std::array<double, 6> r = to_array(aero.stall);
  double s1 = 0, c1 = 0, s2 = 0, c2 = 0;
  frozen_stall_response(r, h.mean, h.first_sine, dcc2, k, s1, c1, s2, c2);
  const std::size_t n = phase.size();
  c2_out.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double p = phase[i] + psi;
    c2_out[i] = -h.mean + s1 * std::sin(p) + c1 * std::cos(p) + s2 * std::sin(2.0 * p) + c2 * std::cos(2.0 * p);
  }
  if (jacobian == nullptr) return;
  jacobian->setZero(static_cast<Eigen::Index>(n), kCoefficients);
  using Complex = std::complex<double>;
  constexpr double kStep = 1e-30;
  for (int j = 0; j < kCoefficients; ++j) {
    std::array<Complex, 6> rc;
    for (int i = 0; i < kCoefficients; ++i) rc[static_cast<std::size_t>(i)] = r[static_cast<std::size_t>(i)];
    rc[static_cast<std::size_t>(j)] += Complex(0.0, kStep);
    Complex cs1, cc1, cs2, cc2;
    frozen_stall_response(rc, h.mean, h.first_sine, dcc2, k, cs1, cc1, cs2, cc2);
    for (std::size_t i = 0; i < n; ++i) {
      const double p = phase[i] + psi;
      (*jacobian)(static_cast<Eigen::Index>(i), j) =
          (cs1.imag() * std::sin(p) + cc1.imag() * std::cos(p) + cs2.imag() * std::sin(2.0 * p) +
           cc2.imag() * std::cos(2.0 * p)) /
          kStep;
    }
  }
}

// ------------------------------------------------------------------------------------------
// The fit

/// The fit's variables x and the map to the coefficients.
class Parametrisation {
 public:
  Parametrisation(const std::array<double, 6>& start, std::vector<int> fitted, bool admissible, double dc_max)
      : base_(start), fitted_(std::move(fitted)), admissible_(admissible), d_(dc_max * dc_max) {}

  /// Empty if the start (and the fixed coefficients) allow the parametrisation; else why not.
  [[nodiscard]] std::string check() const {
    if (!admissible_) return {};
    if (!(d_ > 0.0)) {
      return "no loop reaches the stall (|dC| = 0 throughout): the admissible range is empty";
    }
    const bool f[6] = {has(0), has(1), has(2), has(3), has(4), has(5)};
    if (f[0] != f[1] || f[2] != f[3]) {
      return "--admissible parametrises r10 with r12 and r20 with r22 (their values at both ends "
             "of the range): fit both of a pair or neither";
    }
    const double r1a = base_[0], r1b = base_[0] + base_[1] * d_;
    const double ra = base_[2], rb = base_[2] + base_[3] * d_;
    const std::string range = fmt::format("|dC| <= {:.6g}", std::sqrt(d_));
    if (!(r1a > 0.0 && r1b > 0.0)) {
      return fmt::format(
          "{} r10 = {}, r12 = {} give r1 = {:.6g} and {:.6g} at the ends of {}: the admissible "
          "parametrisation needs r1 > 0 there{}",
          f[0] ? "the starting" : "the fixed", base_[0], base_[1], r1a, r1b, range,
          f[0] ? " to start from (e.g. --set aero.stall.r10=0.25 --set aero.stall.r12=0.1)" : "");
    }
    if (!(ra * rb > 0.0)) {
      return fmt::format(
          "{} r20 = {}, r22 = {} give r20 + r22 dC^2 = {:.6g} and {:.6g} at the ends of {}: the "
          "admissible parametrisation needs one sign there (r2 > 0){}",
          f[2] ? "the starting" : "the fixed", base_[2], base_[3], ra, rb, range,
          f[2] ? " to start from (e.g. --set aero.stall.r20=0.2 --set aero.stall.r22=0.1)" : "");
    }
    return {};
  }

  [[nodiscard]] Eigen::VectorXd start() const {
    Eigen::VectorXd x(static_cast<Eigen::Index>(fitted_.size()));
    const double sign = base_[2] < 0.0 ? -1.0 : 1.0;
    for (std::size_t i = 0; i < fitted_.size(); ++i) {
      const int j = fitted_[i];
      double v = base_[static_cast<std::size_t>(j)];
      if (admissible_) {
        if (j == 0) v = std::log(base_[0]);
        if (j == 1) v = std::log(base_[0] + base_[1] * d_);
        if (j == 2) v = std::log(sign * base_[2]);
        if (j == 3) v = std::log(sign * (base_[2] + base_[3] * d_));
      }
      x[static_cast<Eigen::Index>(i)] = v;
    }
    return x;
  }

  [[nodiscard]] std::array<double, 6> coefficients(const Eigen::VectorXd& x) const {
    std::array<double, 6> r = base_;
    for (std::size_t i = 0; i < fitted_.size(); ++i) r[static_cast<std::size_t>(fitted_[i])] = x[static_cast<Eigen::Index>(i)];
    if (admissible_) {
      if (has(0)) {
        const double a = std::exp(value(x, 0)), b = std::exp(value(x, 1));
        r[0] = a;
        r[1] = (b - a) / d_;
      }
      if (has(2)) {
        const double sign = base_[2] < 0.0 ? -1.0 : 1.0;
        const double c = std::exp(value(x, 2)), d = std::exp(value(x, 3));
        r[2] = sign * c;
        r[3] = sign * (d - c) / d_;
      }
    }
    return r;
  }

  /// d r_fitted / d x (p x p).
  [[nodiscard]] Eigen::MatrixXd jacobian(const Eigen::VectorXd& x) const {
    const auto p = static_cast<Eigen::Index>(fitted_.size());
    Eigen::MatrixXd g = Eigen::MatrixXd::Identity(p, p);
    if (!admissible_) return g;
    if (has(0)) {
      const Eigen::Index ia = slot(0), ib = slot(1);
      const double a = std::exp(x[ia]), b = std::exp(x[ib]);
      g(ia, ia) = a;
      g(ib, ia) = -a / d_;
      g(ib, ib) = b / d_;
    }
    if (has(2)) {
      const double sign = base_[2] < 0.0 ? -1.0 : 1.0;
      const Eigen::Index ic = slot(2), id = slot(3);
      const double c = std::exp(x[ic]), d = std::exp(x[id]);
      g(ic, ic) = sign * c;
      g(id, ic) = -sign * c / d_;
      g(id, id) = sign * d / d_;
    }
    return g;
  }

 private:
  [[nodiscard]] bool has(int j) const { return std::find(fitted_.begin(), fitted_.end(), j) != fitted_.end(); }
  [[nodiscard]] Eigen::Index slot(int j) const {
    return static_cast<Eigen::Index>(std::find(fitted_.begin(), fitted_.end(), j) - fitted_.begin());
  }
  [[nodiscard]] double value(const Eigen::VectorXd& x, int j) const { return x[slot(j)]; }

  std::array<double, 6> base_;
  std::vector<int> fitted_;
  bool admissible_;
  double d_;
};

/// (J^T J)^-1 from the SVD of J with its columns scaled to unit length (the scaling keeps the
/// inverse accurate when the coefficients differ in size).
Eigen::MatrixXd inverse_normal_matrix(const Eigen::MatrixXd& j) {
  Eigen::VectorXd norms = j.colwise().norm().transpose();
  for (Eigen::Index i = 0; i < norms.size(); ++i) {
    if (!(norms[i] > 0.0)) norms[i] = 1.0;
  }
  const Eigen::MatrixXd scaled = j * norms.cwiseInverse().asDiagonal();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(scaled, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::MatrixXd& v = svd.matrixV();
  const Eigen::VectorXd inv2 = svd.singularValues().array().square().inverse();
  const Eigen::MatrixXd inner = v * inv2.asDiagonal() * v.transpose();
  return norms.cwiseInverse().asDiagonal() * inner * norms.cwiseInverse().asDiagonal();
}

Identifiability analyse_identifiability(const Eigen::MatrixXd& j, double condition_limit) {
  Identifiability id;
  id.column_norms = j.colwise().norm().transpose();
  Eigen::VectorXd scale = id.column_norms;
  for (Eigen::Index i = 0; i < scale.size(); ++i) {
    if (!(scale[i] > 0.0)) scale[i] = 1.0;  // a coefficient without effect: a zero column
  }
  const Eigen::MatrixXd scaled = j * scale.cwiseInverse().asDiagonal();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(scaled, Eigen::ComputeThinU | Eigen::ComputeThinV);
  id.singular_values = svd.singularValues();
  id.right_singular_vectors = svd.matrixV();
  const double largest = id.singular_values.size() > 0 ? id.singular_values[0] : 0.0;
  const double smallest = id.singular_values.size() > 0 ? id.singular_values[id.singular_values.size() - 1] : 0.0;
  id.condition_number = smallest > 0.0 ? largest / smallest : std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < id.singular_values.size(); ++i) {
    if (id.singular_values[i] > largest / condition_limit) ++id.determined;
  }
  return id;
}

/// The residuals and Jacobians of all loops at one set of coefficients.
struct ResidualEvaluation {
  bool ok = false;
  std::string message;
  Eigen::VectorXd f;
  Eigen::MatrixXd jr;  // d f / d r_fitted
  std::vector<LoopEvaluation> loops;
};

double rms(const std::vector<double>& model, const std::vector<double>& data) {
  if (data.empty()) return 0.0;
  double s = 0.0;
  for (std::size_t i = 0; i < data.size(); ++i) s += (model[i] - data[i]) * (model[i] - data[i]);
  return std::sqrt(s / static_cast<double>(data.size()));
}

std::string number_or_dash(bool valid, double v) { return valid ? fmt::format("{:.6g}", v) : std::string("-"); }

}  // namespace

// ------------------------------------------------------------------------------------------

const char* to_string(LoopModel model) {
  return model == LoopModel::kReport ? "report" : "time-domain";
}

bool LoopEvaluationOptions::IsValid(std::string* why) const {
  if (model != LoopModel::kTimeDomain && model != LoopModel::kReport) {
    return refuse(why, fmt::format("LoopEvaluationOptions::model = {} must be kTimeDomain or kReport",
                                   static_cast<int>(model)));
  }
  return tolerances.IsValid(why, "LoopEvaluationOptions");
}

bool FitOptions::IsValid(std::string* why) const {
  if (model != LoopModel::kTimeDomain && model != LoopModel::kReport) {
    return refuse(why, fmt::format("FitOptions::model = {} must be kTimeDomain or kReport", static_cast<int>(model)));
  }
  if (admissible_dc_max && !(*admissible_dc_max > 0.0 && std::isfinite(*admissible_dc_max))) {
    return refuse(why, fmt::format("FitOptions::admissible_dc_max = {} must be positive and finite", *admissible_dc_max));
  }
  if (!(weight_cm >= 0.0 && std::isfinite(weight_cm))) {
    return refuse(why, fmt::format("FitOptions::weight_cm = {} must be finite and >= 0", weight_cm));
  }
  if (max_iterations < 0) {
    return refuse(why, fmt::format("FitOptions::max_iterations = {} must be >= 0", max_iterations));
  }
  const std::pair<const char*, double> tolerances_of_the_fit[] = {{"function_tolerance", function_tolerance},
                                                                  {"gradient_tolerance", gradient_tolerance},
                                                                  {"parameter_tolerance", parameter_tolerance}};
  for (const auto& [name, value] : tolerances_of_the_fit) {
    if (!(value >= 0.0 && std::isfinite(value))) {
      return refuse(why, fmt::format("FitOptions::{} = {} must be finite and >= 0", name, value));
    }
  }
  if (!(condition_limit >= 1.0)) {
    return refuse(why, fmt::format("FitOptions::condition_limit = {} must be >= 1", condition_limit));
  }
  return tolerances.IsValid(why, "FitOptions");
}

const char* to_string(FitTermination t) {
  switch (t) {
    case FitTermination::kConverged: return "converged";
    case FitTermination::kUnderdetermined: return "underdetermined";
    case FitTermination::kNoConvergence: return "no_convergence";
    case FitTermination::kFailure: return "failure";
    case FitTermination::kInvalidInput: return "invalid_input";
    case FitTermination::kInvalidOptions: return "invalid_options";
  }
  return "invalid_input";
}

const char* to_string(LoopEvaluationTermination t) {
  switch (t) {
    case LoopEvaluationTermination::kEvaluated: return "evaluated";
    case LoopEvaluationTermination::kIntegrationFailed: return "integration_failed";
    case LoopEvaluationTermination::kNoPeriodicLoop: return "no_periodic_loop";
    case LoopEvaluationTermination::kNonFiniteLoads: return "non_finite_loads";
    case LoopEvaluationTermination::kInvalidInput: return "invalid_input";
    case LoopEvaluationTermination::kInvalidOptions: return "invalid_options";
  }
  return "invalid_input";
}

std::string LoopEvaluation::BriefReport() const {
  return fmt::format("Loop evaluation {}: {}", to_string(termination), message);
}

std::array<double, 6> to_array(const OneraStallCoefficients& r) {
  return {r.r10, r.r12, r.r20, r.r22, r.r30, r.r32};
}

OneraStallCoefficients from_array(const std::array<double, 6>& r) {
  return {r[0], r[1], r[2], r[3], r[4], r[5]};
}

double AlphaHarmonic::amplitude() const { return std::hypot(sine, cosine); }
double AlphaHarmonic::phase() const { return std::atan2(cosine, sine); }

AlphaHarmonic alpha_harmonic(const PrescribedMotion& m) {
  // alpha = theta - h_qc', h_qc / b = h / b + 2 (axis - 1/4) theta (prescribed_motion.hpp).
  const double k = m.reduced_frequency, arm = 2.0 * (m.pitch_axis - 0.25);
  AlphaHarmonic a;
  a.mean = m.theta_mean_rad;
  a.sine = m.theta_amplitude_rad + m.plunge_amplitude * k * std::sin(m.plunge_phase_rad);
  a.cosine = -m.plunge_amplitude * k * std::cos(m.plunge_phase_rad) - arm * m.theta_amplitude_rad * k;
  return a;
}

double max_abs_deviation(const StaticDeviation& deviation, double alpha_low, double alpha_high, bool moment) {
  auto at = [&](double alpha) { return std::abs(moment ? deviation.moment(alpha) : deviation.lift(alpha)); };
  double m = std::max(at(alpha_low), at(alpha_high));
  for (double node : deviation.nodes()) {
    if (node > alpha_low && node < alpha_high) m = std::max(m, at(node));
  }
  return m;
}

LinearLoads linear_loads(const AerodynamicsDefinition& aero, const PrescribedMotion& m, double phase) {
  const double k = m.reduced_frequency, ta = m.theta_amplitude_rad;
  const AlphaHarmonic a = alpha_harmonic(m);
  const double sp = std::sin(phase), cp = std::cos(phase);
  const double alpha_rate = k * (a.sine * cp - a.cosine * sp);
  const double theta_rate = ta * k * cp, theta_acc = -ta * k * k * sp;
  // w = alpha + theta' = mean + ws sin + wc cos = mean + Re((wc - i ws) e^{i phi}).
  const LagModel lag = aero.lag_model();
  const std::complex<double> z = lag.at_reduced_frequency(k) * std::complex<double>(a.cosine + ta * k, -a.sine);
  const double lagged = lag.steady_value() * a.mean + z.real() * cp - z.imag() * sp;
  LinearLoads out;
  const OneraLoadCoefficients& l = aero.lift;
  const OneraLoadCoefficients& mo = aero.moment;
  out.cl1 = l.s1 * alpha_rate + l.s2 * theta_acc + l.s3 * theta_rate + l.a0 * lagged;
  out.cm1 = mo.s1 * alpha_rate + mo.s2 * theta_acc + mo.s3 * theta_rate + mo.a0 * lagged;
  return out;
}

LoopEvaluation evaluate_loop(const AerodynamicsDefinition& aero, const PrescribedMotion& motion,
                             std::span<const double> phase_rad, const LoopEvaluationOptions& options) {
  LoopEvaluation out;
  const std::size_t n = phase_rad.size();
  if (!options.IsValid(&out.message)) {
    out.termination = LoopEvaluationTermination::kInvalidOptions;
    return out;
  }
  if (!(motion.reduced_frequency > 0.0) || !std::isfinite(motion.reduced_frequency)) {
    out.message = "the reduced frequency must be > 0";
    return out;
  }
  for (double p : phase_rad) {
    if (!(p >= 0.0 && p < kTwoPi)) {
      out.message = fmt::format("phase {} rad is outside [0, 2 pi)", p);
      return out;
    }
  }
  out.cl.resize(n);
  out.cl2.resize(n);
  if (options.moment) {
    out.cm.resize(n);
    out.cm2.resize(n);
  }
  if (options.model == LoopModel::kReport) {
    if (aero.polar.kind != PolarDefinition::Kind::kBreakPoint) {
      out.message =
          "the report model's closed forms are those of the break-point polar (aero.polar.kind = "
          "\"break_point\"); this case has a table";
      return out;
    }
    if (!(alpha_harmonic(motion).amplitude() > 0.0)) {
      out.message = "the report model needs an oscillating angle of attack (amplitude > 0)";
      return out;
    }
    report_stall_part(aero, motion, phase_rad, false, out.cl2, options.jacobian ? &out.cl_jacobian : nullptr);
    if (options.moment) {
      report_stall_part(aero, motion, phase_rad, true, out.cm2, options.jacobian ? &out.cm_jacobian : nullptr);
    }
  } else {
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return phase_rad[a] < phase_rad[b]; });
    std::vector<double> times(n);
    for (std::size_t i = 0; i < n; ++i) times[i] = phase_rad[order[i]] / motion.reduced_frequency;
    const StallCycle cycle = periodic_stall_cycle(aero, motion, times, options);
    out.rhs_evaluations = cycle.rhs_evaluations;
    if (cycle.termination != LoopEvaluationTermination::kEvaluated) {
      out.termination = cycle.termination;
      out.message = cycle.message;
      return out;
    }
    out.lift_floquet = cycle.floquet[0];
    if (options.moment) out.moment_floquet = cycle.floquet[1];
    if (options.jacobian) {
      out.cl_jacobian.setZero(static_cast<Eigen::Index>(n), kCoefficients);
      if (options.moment) out.cm_jacobian.setZero(static_cast<Eigen::Index>(n), kCoefficients);
    }
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t row = order[i];
      out.cl2[row] = cycle.c[0][i];
      if (options.moment) out.cm2[row] = cycle.c[1][i];
      if (!options.jacobian) continue;
      for (int j = 0; j < kCoefficients; ++j) {
        out.cl_jacobian(static_cast<Eigen::Index>(row), j) = cycle.s[0][i][static_cast<std::size_t>(j)];
        if (options.moment) out.cm_jacobian(static_cast<Eigen::Index>(row), j) = cycle.s[1][i][static_cast<std::size_t>(j)];
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    const LinearLoads lin = linear_loads(aero, motion, phase_rad[i]);
    out.cl[i] = lin.cl1 + out.cl2[i];
    if (options.moment) out.cm[i] = lin.cm1 + out.cm2[i];
    if (!std::isfinite(out.cl[i]) || (options.moment && !std::isfinite(out.cm[i]))) {
      out.termination = LoopEvaluationTermination::kNonFiniteLoads;
      out.message = "the model's loads are not finite";
      return out;
    }
  }
  out.termination = LoopEvaluationTermination::kEvaluated;
  out.message = fmt::format("the {} model's loads at {} phases", to_string(options.model), n);
  return out;
}

// ------------------------------------------------------------------------------------------

FitSummary fit_stall_coefficients(const AerodynamicsDefinition& aero,
                                  const std::vector<LoopObservation>& loops, const FitOptions& options) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point started = Clock::now();
  FitSummary summary;
  summary.model = options.model;
  summary.admissible = options.admissible;
  summary.initial = summary.coefficients = aero.stall;
  for (int j = 0; j < kCoefficients; ++j) {
    if (options.fitted[static_cast<std::size_t>(j)]) summary.parameters.push_back(j);
  }
  auto finish = [&](FitTermination t, std::string why) {
    summary.termination = t;
    summary.message = std::move(why);
    summary.time_s = std::chrono::duration<double>(Clock::now() - started).count();
    return summary;
  };
  if (std::string why; !options.IsValid(&why)) return finish(FitTermination::kInvalidOptions, why);
  const auto p = static_cast<Eigen::Index>(summary.parameters.size());
  if (p == 0) return finish(FitTermination::kInvalidInput, "no coefficient to fit");
  if (loops.empty()) return finish(FitTermination::kInvalidInput, "no loop to fit");
  const bool use_moment = options.weight_cm > 0.0;
  const double wm = std::sqrt(options.weight_cm);

  // The deviation the loops reach, and the size of the problem.
  const StaticDeviation deviation = make_static_deviation(aero);
  std::size_t m = 0;
  for (const LoopObservation& loop : loops) {
    if (loop.phase_rad.size() != loop.cl.size() || (!loop.cm.empty() && loop.cm.size() != loop.cl.size())) {
      return finish(FitTermination::kInvalidInput, loop.name + ": the phases and the loads differ in number");
    }
    const AlphaHarmonic a = alpha_harmonic(loop.motion);
    const double lo = a.mean - a.amplitude(), hi = a.mean + a.amplitude();
    LoopFit fit;
    fit.name = loop.name;
    fit.points = loop.cl.size();
    fit.max_abs_dc = max_abs_deviation(deviation, lo, hi, false);
    if (use_moment && !loop.cm.empty()) {
      fit.max_abs_dc = std::max(fit.max_abs_dc, max_abs_deviation(deviation, lo, hi, true));
    }
    if (options.model == LoopModel::kReport && aero.polar.kind == PolarDefinition::Kind::kBreakPoint &&
        a.amplitude() > 0.0) {
      fit.frozen_dc = break_point_harmonics(a.mean, a.amplitude(), aero.polar.stall_angle_rad,
                                            aero.polar.lift_deviation_slope).mean;
    }
    summary.dc_max = std::max(summary.dc_max, fit.max_abs_dc);
    summary.lift_points += loop.cl.size();
    if (use_moment) summary.moment_points += loop.cm.size();
    summary.loops.push_back(std::move(fit));
  }
  m = summary.lift_points + summary.moment_points;
  summary.degrees_of_freedom = static_cast<int>(m) - static_cast<int>(p);
  if (summary.degrees_of_freedom <= 0) {
    return finish(FitTermination::kInvalidInput,
                  fmt::format("{} residuals for {} coefficients: a fit needs more points than coefficients", m, p));
  }
  if (options.admissible_dc_max) summary.dc_max = *options.admissible_dc_max;
  const Parametrisation map(to_array(aero.stall), summary.parameters, options.admissible, summary.dc_max);
  if (const std::string why = map.check(); !why.empty()) return finish(FitTermination::kInvalidInput, why);

  double model_time = 0.0;
  auto evaluate = [&](const Eigen::VectorXd& x, bool jacobian) {
    const Clock::time_point t0 = Clock::now();
    ResidualEvaluation e;
    AerodynamicsDefinition trial = aero;
    trial.stall = from_array(map.coefficients(x));
    e.f.resize(static_cast<Eigen::Index>(m));
    if (jacobian) e.jr.resize(static_cast<Eigen::Index>(m), p);
    Eigen::Index row = 0;
    for (const LoopObservation& loop : loops) {
      LoopEvaluationOptions lo;
      lo.model = options.model;
      lo.moment = use_moment && !loop.cm.empty();
      lo.jacobian = jacobian;
      lo.tolerances = options.tolerances;
      LoopEvaluation le = evaluate_loop(trial, loop.motion, loop.phase_rad, lo);
      ++summary.model_evaluations;
      if (!le.usable()) {
        e.message = loop.name + ": " + le.message;
        model_time += std::chrono::duration<double>(Clock::now() - t0).count();
        return e;
      }
      for (std::size_t i = 0; i < loop.cl.size(); ++i, ++row) {
        e.f[row] = le.cl[i] - loop.cl[i];
        if (!jacobian) continue;
        for (Eigen::Index c = 0; c < p; ++c) e.jr(row, c) = le.cl_jacobian(static_cast<Eigen::Index>(i), summary.parameters[static_cast<std::size_t>(c)]);
      }
      if (lo.moment) {
        for (std::size_t i = 0; i < loop.cm.size(); ++i, ++row) {
          e.f[row] = wm * (le.cm[i] - loop.cm[i]);
          if (!jacobian) continue;
          for (Eigen::Index c = 0; c < p; ++c) {
            e.jr(row, c) = wm * le.cm_jacobian(static_cast<Eigen::Index>(i), summary.parameters[static_cast<std::size_t>(c)]);
          }
        }
      }
      e.loops.push_back(std::move(le));
    }
    e.ok = e.f.allFinite() && (!jacobian || e.jr.allFinite());
    if (!e.ok) e.message = "the residuals or their Jacobian are not finite";
    model_time += std::chrono::duration<double>(Clock::now() - t0).count();
    return e;
  };

  // Levenberg-Marquardt (More's scaling, Nielsen's damping update), each step from the QR
  // factorisation of [J; sqrt(mu) D] so that J^T J is never formed.
  Eigen::VectorXd x = map.start();
  ResidualEvaluation current = evaluate(x, true);
  if (!current.ok) {
    summary.model_time_s = model_time;
    return finish(FitTermination::kFailure, "the model cannot be evaluated at the start: " + current.message);
  }
  auto jx_of = [&](const ResidualEvaluation& e, const Eigen::VectorXd& at) { return Eigen::MatrixXd(e.jr * map.jacobian(at)); };
  Eigen::MatrixXd jx = jx_of(current, x);
  double cost = 0.5 * current.f.squaredNorm();
  summary.initial_cost = cost;
  Eigen::VectorXd scale = jx.colwise().norm().transpose();
  for (Eigen::Index i = 0; i < p; ++i) {
    if (!(scale[i] > 0.0)) scale[i] = 1.0;
  }
  double mu = 1e-3, nu = 2.0;
  FitTermination outcome = FitTermination::kNoConvergence;
  std::string reason = fmt::format("{} iterations without meeting a convergence test", options.max_iterations);
  for (int iteration = 1; iteration <= options.max_iterations; ++iteration) {
    summary.iterations = iteration;
    const Eigen::VectorXd g = jx.transpose() * current.f;
    const double fnorm = current.f.norm();
    double gradient_measure = 0.0;
    for (Eigen::Index i = 0; i < p; ++i) {
      const double col = jx.col(i).norm();
      if (col > 0.0 && fnorm > 0.0) gradient_measure = std::max(gradient_measure, std::abs(g[i]) / (col * fnorm));
    }
    if (fnorm == 0.0 || gradient_measure <= options.gradient_tolerance) {
      outcome = FitTermination::kConverged;
      reason = fmt::format("gradient tolerance: max_j |J_j . f| / (|J_j| |f|) = {:.3g} <= {:.3g}",
                           gradient_measure, options.gradient_tolerance);
      summary.iterations = iteration - 1;
      break;
    }
    for (Eigen::Index i = 0; i < p; ++i) scale[i] = std::max(scale[i], jx.col(i).norm());
    Eigen::MatrixXd a(static_cast<Eigen::Index>(m) + p, p);
    a.topRows(static_cast<Eigen::Index>(m)) = jx;
    a.bottomRows(p) = (std::sqrt(mu) * scale).asDiagonal();
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(m) + p);
    rhs.head(static_cast<Eigen::Index>(m)) = -current.f;
    const Eigen::VectorXd step = a.colPivHouseholderQr().solve(rhs);
    if (step.norm() <= options.parameter_tolerance * (x.norm() + options.parameter_tolerance)) {
      outcome = FitTermination::kConverged;
      reason = fmt::format("parameter tolerance: |dx| = {:.3g} <= {:.3g} (|x| + {:.3g})", step.norm(),
                           options.parameter_tolerance, options.parameter_tolerance);
      summary.iterations = iteration - 1;
      break;
    }
    const Eigen::VectorXd x_trial = x + step;
    ResidualEvaluation trial = evaluate(x_trial, true);
    const double predicted = cost - 0.5 * (current.f + jx * step).squaredNorm();
    const double trial_cost = trial.ok ? 0.5 * trial.f.squaredNorm() : std::numeric_limits<double>::infinity();
    const double rho = predicted > 0.0 ? (cost - trial_cost) / predicted : -1.0;
    const bool accepted = trial.ok && rho > 1e-4;
    bool stop = false;
    if (accepted) {
      const double decrease = (cost - trial_cost) / cost;
      x = x_trial;
      current = std::move(trial);
      jx = jx_of(current, x);
      cost = trial_cost;
      ++summary.successful_steps;
      mu *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3));
      nu = 2.0;
      if (decrease <= options.function_tolerance) {
        outcome = FitTermination::kConverged;
        reason = fmt::format("function tolerance: relative cost decrease {:.3g} <= {:.3g}", decrease,
                             options.function_tolerance);
        stop = true;
      }
    } else {
      mu *= nu;
      nu *= 2.0;
      if (mu > 1e20) {
        outcome = FitTermination::kConverged;
        reason = "no step reduces the cost any more (damping above 1e20): a minimum to round-off";
        stop = true;
      }
    }
    if (options.progress) {
      options.progress(FitProgress{iteration, cost, summary.initial_cost, accepted, summary.model_evaluations,
                                   std::chrono::duration<double>(Clock::now() - started).count()});
    }
    if (stop) break;
  }

  // The solution and what the data say about it.
  summary.coefficients = from_array(map.coefficients(x));
  summary.final_cost = cost;
  summary.chi_square = 2.0 * cost;
  std::vector<double> all_model_cl, all_data_cl, all_model_cm, all_data_cm;
  for (std::size_t l = 0; l < loops.size(); ++l) {
    const LoopEvaluation& le = current.loops[l];
    LoopFit& fit = summary.loops[l];
    fit.cl = le.cl;
    fit.cm = le.cm;
    fit.rms_cl = rms(le.cl, loops[l].cl);
    fit.lift_floquet = le.lift_floquet;
    fit.moment_floquet = le.moment_floquet;
    all_model_cl.insert(all_model_cl.end(), le.cl.begin(), le.cl.end());
    all_data_cl.insert(all_data_cl.end(), loops[l].cl.begin(), loops[l].cl.end());
    if (!le.cm.empty()) {
      fit.rms_cm = rms(le.cm, loops[l].cm);
      all_model_cm.insert(all_model_cm.end(), le.cm.begin(), le.cm.end());
      all_data_cm.insert(all_data_cm.end(), loops[l].cm.begin(), loops[l].cm.end());
    }
  }
  summary.rms_cl = rms(all_model_cl, all_data_cl);
  summary.rms_cm = rms(all_model_cm, all_data_cm);
  summary.identifiability = analyse_identifiability(current.jr, options.condition_limit);
  summary.model_time_s = model_time;
  const Identifiability& id = summary.identifiability;
  if (!(id.condition_number <= options.condition_limit)) {
    return finish(FitTermination::kUnderdetermined,
                  fmt::format("the data determine {} of the {} fitted combinations of coefficients: the "
                              "column-scaled Jacobian has condition number {:.3g} > {:.3g} at the "
                              "last iterate ({})",
                              id.determined, p, id.condition_number, options.condition_limit, reason));
  }
  if (outcome != FitTermination::kConverged) return finish(outcome, reason);

  // Covariance chi2 / (m - p) (J_x^T J_x)^-1 in the fit's variables, carried to the
  // coefficients with the Jacobian of the parametrisation.
  const double s2 = summary.chi_square / summary.degrees_of_freedom;
  const Eigen::MatrixXd gmap = map.jacobian(x);
  const Eigen::MatrixXd cov_x = s2 * inverse_normal_matrix(jx);
  summary.covariance = gmap * cov_x * gmap.transpose();
  summary.correlation = summary.covariance;
  for (Eigen::Index i = 0; i < p; ++i) {
    summary.standard_errors[static_cast<std::size_t>(summary.parameters[static_cast<std::size_t>(i)])] =
        std::sqrt(summary.covariance(i, i));
    for (Eigen::Index j = 0; j < p; ++j) {
      summary.correlation(i, j) =
          summary.covariance(i, j) / std::sqrt(summary.covariance(i, i) * summary.covariance(j, j));
    }
  }
  return finish(FitTermination::kConverged, reason);
}

// ------------------------------------------------------------------------------------------
// Reports

std::string FitSummary::BriefReport() const {
  std::string s = fmt::format("ONERA fit ({}{}): {} loops, {} residuals, iterations {}, cost {:.6g} -> {:.6g}, RMS CL residual {:.4g}, termination {}",
                              to_string(model), admissible ? ", admissible" : "", loops.size(),
                              lift_points + moment_points, iterations, initial_cost, final_cost,
                              rms_cl, to_string(termination));
  if (converged()) {
    for (int j : parameters) {
      s += fmt::format("; {} = {:.6g} +- {:.2g}", kStallCoefficientNames[static_cast<std::size_t>(j)],
                       to_array(coefficients)[static_cast<std::size_t>(j)],
                       standard_errors[static_cast<std::size_t>(j)]);
    }
  }
  return s + "\n";
}

std::string FitSummary::FullReport() const {
  const bool ok = converged();
  std::string s = fmt::format("ONERA stall-coefficient fit: {} model{}\n", to_string(model),
                              admissible ? fmt::format(", admissible parametrisation over |dC| <= {:.6g}", dc_max) : "");
  s += fmt::format("Termination       {}: {}\n", to_string(termination), message);
  s += fmt::format("Residuals         {} lift{}, {} coefficients, {} degrees of freedom\n", lift_points,
                   moment_points > 0 ? fmt::format(" + {} moment", moment_points) : "", parameters.size(),
                   degrees_of_freedom);
  s += fmt::format("Iterations        {} ({} successful steps), {} loop evaluations\n", iterations,
                   successful_steps, model_evaluations);
  s += fmt::format("Time              {:.3f} s ({:.3f} s in the model)\n", time_s, model_time_s);
  s += fmt::format("Cost              {:.6g} -> {:.6g} (chi-square {:.6g})\n", initial_cost, final_cost, chi_square);
  s += fmt::format("RMS residual      CL {:.6g}{}\n", rms_cl, moment_points > 0 ? fmt::format(", CM {:.6g}", rms_cm) : "");
  if (termination == FitTermination::kInvalidInput || termination == FitTermination::kInvalidOptions ||
      termination == FitTermination::kFailure) {
    return s;
  }

  s += fmt::format("\n{:<6} {:>14} {:>14} {:>14}\n", "", "start", "fitted", "std. error");
  const std::array<double, 6> start = to_array(initial), fitted = to_array(coefficients);
  for (std::size_t j = 0; j < 6; ++j) {
    const bool free = std::find(parameters.begin(), parameters.end(), static_cast<int>(j)) != parameters.end();
    s += fmt::format("{:<6} {:>14.6g} {:>14} {:>14}\n", kStallCoefficientNames[j], start[j],
                     free ? number_or_dash(ok, fitted[j]) : fmt::format("{:.6g}", fitted[j]),
                     free ? number_or_dash(ok, standard_errors[j]) : std::string("fixed"));
  }
  if (ok && parameters.size() > 1) {
    s += "\nCorrelation\n      ";
    for (int j : parameters) s += fmt::format(" {:>7}", kStallCoefficientNames[static_cast<std::size_t>(j)]);
    s += "\n";
    for (std::size_t i = 0; i < parameters.size(); ++i) {
      s += fmt::format("{:<6}", kStallCoefficientNames[static_cast<std::size_t>(parameters[i])]);
      for (std::size_t j = 0; j < parameters.size(); ++j) {
        s += fmt::format(" {:>7.3f}", correlation(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)));
      }
      s += "\n";
    }
  }
  const Identifiability& id = identifiability;
  s += fmt::format("\nIdentifiability   condition number of the column-scaled Jacobian {:.3g}; {} of {} "
                   "combinations determined\n",
                   id.condition_number, id.determined, parameters.size());
  for (Eigen::Index k = 0; k < id.singular_values.size(); ++k) {
    std::string combination;
    for (Eigen::Index j = 0; j < id.right_singular_vectors.rows(); ++j) {
      const double v = id.right_singular_vectors(j, k);
      if (std::abs(v) >= 0.05) {
        combination += fmt::format(" {:+.3f} {}", v, kStallCoefficientNames[static_cast<std::size_t>(parameters[static_cast<std::size_t>(j)])]);
      }
    }
    s += fmt::format("  sigma {:<2} {:>10.4g} {:<12}{}\n", k + 1, id.singular_values[k],
                     k < id.determined ? "determined" : "undetermined", combination);
  }
  s += "  (combinations of r_j |dF/dr_j|, |dF/dr_j| the length of coefficient j's Jacobian column)\n";
  std::size_t width = 4;
  for (const LoopFit& l : loops) width = std::max(width, l.name.size());
  s += fmt::format("\n{:<{}} {:>7} {:>10} {:>10} {:>10}\n", "loop", width, "points", "rms CL", "max |dC|",
                   "Floquet");
  for (const LoopFit& l : loops) {
    s += fmt::format("{:<{}} {:>7} {:>10.4g} {:>10.4g} {:>10}\n", l.name, width, l.points, l.rms_cl, l.max_abs_dc,
                     model == LoopModel::kTimeDomain ? fmt::format("{:.4g}", l.lift_floquet) : std::string("-"));
  }
  return s;
}

}  // namespace stallflutter
