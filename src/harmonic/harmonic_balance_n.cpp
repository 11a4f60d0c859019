#include "harmonic/harmonic_balance_n.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <fmt/format.h>
#include <limits>
#include <numbers>
#include <type_traits>

#include "harmonic/aero_transfer.hpp"
#include "harmonic/fourier_basis.hpp"
#include "harmonic/hbn_kernels.hpp"
#include "harmonic/spectrum.hpp"
#include "numerics/angles.hpp"
#include "numerics/damped_newton.hpp"
#include "numerics/option_checks.hpp"

namespace stallflutter {

namespace {
using Complex = std::complex<double>;

double real_part(double x) { return x; }
double real_part(const Complex& x) { return x.real(); }

template <class T>
using Vector = Eigen::Matrix<T, Eigen::Dynamic, 1>;
template <class T>
using Matrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;

// d/dpsi on the coefficients: a cos(n psi) + b sin(n psi) -> n b cos(n psi) - n a sin(n psi).
template <class T>
Vector<T> differentiate(const Vector<T>& x) {
  Vector<T> y(x.size());
  y[0] = T(0.0);
  for (Eigen::Index n = 1; 2 * n < x.size(); ++n) {
    y[2 * n - 1] = static_cast<double>(n) * x[2 * n];
    y[2 * n] = -static_cast<double>(n) * x[2 * n - 1];
  }
  return y;
}
}  // namespace

HbnSolution HbnSolution::resized(int n) const {
  HbnSolution out;
  out.harmonics = n;
  out.omega = omega;
  const Eigen::Index w = 2 * n + 1;
  auto resize = [&](const FourierCoefficients& x) {
    FourierCoefficients y = FourierCoefficients::Zero(w);
    const Eigen::Index m = std::min<Eigen::Index>(w, x.size());
    y.head(m) = x.head(m);
    return y;
  };
  out.q1 = resize(q1);
  out.q2 = resize(q2);
  out.cl2 = resize(cl2);
  out.cm2 = resize(cm2);
  return out;
}

namespace {
// HB-N's Newton: partial pivoting (the system grows as 4 (2N + 1)), up to 30 step halvings.
DampedNewtonOptions newton_options(const HbnOptions& options, int max_iterations) {
  return hbn_newton_options(options.residual_tolerance, options.step_tolerance, max_iterations);
}
}  // namespace

bool HbnOptions::IsValid(std::string* why) const {
  if (harmonics < 1) {
    return refuse(why, fmt::format("HbnOptions::harmonics = {} must be at least 1", harmonics));
  }
  // A product of two N-harmonic signals (r1 Cz2', r2 dCz, ...) reaches harmonic 2N, which M
  // samples fold onto harmonic M - 2N: above N only when M > 3N.
  if (samples < 0 || (samples > 0 && samples < 3 * harmonics + 1)) {
    return refuse(why, fmt::format("HbnOptions::samples = {} must be 0 (the default, 128 per harmonic) or at "
                                   "least 3 harmonics + 1 = {} (no aliasing onto the harmonics kept)",
                                   samples, 3 * harmonics + 1));
  }
  return newton_options(*this, max_iterations).IsValid(why, "HbnOptions");
}

HarmonicBalanceN::HarmonicBalanceN(const ModelDefinition& definition, double speed_m_s, HbnOptions options)
    : definition_(definition), system_(definition, speed_m_s), options_(options) {
  valid_ = options.IsValid(&invalid_why_);
  if (!valid_) return;  // solve() refuses; nothing is sized
  n_ = options.harmonics;
  width_ = 2 * n_ + 1;
  // The kinks of dCz make the AFT projection converge like 1/M^2 only: 128 samples per
  // harmonic keep that aliasing below the truncation error up to N = 16 (measured).
  samples_ = options.samples > 0 ? options.samples : 128 * n_;
  const FourierBasis basis(n_, samples_);
  e0_ = basis.e0;
  e1_ = basis.e1;
  e2_ = basis.e2;
  projection_ = basis.projection;
  products_ = basis.products;
  d1_ = basis.d1;
  d2_ = basis.d2;
  basis_ = basis;
  e0c_ = e0_.cast<Complex>();
  e1c_ = e1_.cast<Complex>();
  e2c_ = e2_.cast<Complex>();
  projection_c_ = projection_.cast<Complex>();
}

template <class T>
const Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>& HarmonicBalanceN::basis(int which) const {
  if constexpr (std::is_same_v<T, double>) {
    return which == 0 ? e0_ : which == 1 ? e1_ : which == 2 ? e2_ : projection_;
  } else {
    return which == 0 ? e0c_ : which == 1 ? e1c_ : which == 2 ? e2c_ : projection_c_;
  }
}

Eigen::VectorXd HarmonicBalanceN::pack(const HbnSolution& x) const {
  Eigen::VectorXd v(4 * width_);
  v << x.q1, x.q2, x.cl2, x.cm2;
  v[width_ + 1] = x.omega;  // q2's a1 is fixed at zero; its slot carries the frequency
  return v;
}

HbnSolution HarmonicBalanceN::unpack(const Eigen::VectorXd& v) const {
  HbnSolution x;
  x.harmonics = n_;
  x.q1 = v.segment(0, width_);
  x.q2 = v.segment(width_, width_);
  x.cl2 = v.segment(2 * width_, width_);
  x.cm2 = v.segment(3 * width_, width_);
  x.omega = v[width_ + 1];
  x.q2[1] = 0.0;
  return x;
}

template <class T>
void HarmonicBalanceN::evaluate(const Vector<T>& v, Vector<T>& r) const {
  evaluate_at(v, T(system_.seconds_per_tau()), r);
}

template <class T, class V>
void HarmonicBalanceN::structure_residual(const V& v, const T& omega, const T& b_over_u, Vector<T>& r) const {
  const Eigen::Index w = width_;
  r.resize(2 * w);
  Vector<T> q1 = v.segment(0, w).template cast<T>(), q2 = v.segment(w, w).template cast<T>();
  q2[1] = T(0.0);
  const Vector<T> cl2 = v.segment(2 * w, w).template cast<T>(), cm2 = v.segment(3 * w, w).template cast<T>();
  const Vector<T>* q[2] = {&q1, &q2};
  const StructuralModel& s = system_.structure();
  const Eigen::Vector2d& hl = system_.stall_lift_vector();
  const Eigen::Vector2d& hm = system_.stall_moment_vector();
  const Eigen::Matrix2d& gt = system_.static_aero_stiffness();
  for (int i = 0; i < 2; ++i) {
    T mean = -system_.static_aero_forcing()[i] * definition_.root_angle_rad - hl[i] * cl2[0] - hm[i] * cm2[0];
    for (int j = 0; j < 2; ++j) {
      mean += (s.stiffness_omega(i, j) * b_over_u * b_over_u - gt(i, j)) * (*q[j])[0];
    }
    r[i * w] = mean;
  }
  Eigen::Matrix<T, 2, 2> zr, zi;
  for (int n = 1; n <= n_; ++n) {
    structural_impedance(system_, T(static_cast<double>(n) * omega), b_over_u, zr, zi);
    for (int i = 0; i < 2; ++i) {
      T fc = -hl[i] * cl2[2 * n - 1] - hm[i] * cm2[2 * n - 1];
      T fs = -hl[i] * cl2[2 * n] - hm[i] * cm2[2 * n];
      for (int j = 0; j < 2; ++j) {
        const T a = (*q[j])[2 * n - 1], b = (*q[j])[2 * n];
        fc += zr(i, j) * a + zi(i, j) * b;
        fs += zr(i, j) * b - zi(i, j) * a;
      }
      r[i * w + 2 * n - 1] = fc;
      r[i * w + 2 * n] = fs;
    }
  }
  // The polynomial springs by AFT: K_ii (b/U)^2 (c2_i q_i^2 + c3_i q_i^3) sampled and projected
  // (a cubic of N harmonics has 3N: the 128 N samples project it without aliasing).
  if (s.nonlinear_stiffness) {
    for (int i = 0; i < 2; ++i) {
      const double c2 = s.quadratic_stiffness[i], c3 = s.cubic_stiffness[i];
      if (c2 == 0.0 && c3 == 0.0) continue;
      const Vector<T> x = basis<T>(0) * (*q[i]);
      const Vector<T> f = x.array().square() * (T(c2) + T(c3) * x.array());
      r.segment(i * w, w) += (s.stiffness_omega(i, i) * b_over_u * b_over_u) * (basis<T>(3) * f);
    }
  }
  // Pitch freeplay by AFT: K_22 (b/U)^2 (F(x) - x), x = E0 q2, on each sample's region (taken
  // from the real part, F linear on it: exact for the complex step). F has corners, so its
  // coefficients decay only algebraically in N (docs/model.md); the trapezoid projection of a
  // kink is O(M^-2) accurate, far below that truncation at the default M = 128 N.
  if (s.pitch_freeplay) {
    const Vector<T> x = basis<T>(0) * q2;
    Vector<T> f(x.size());
    for (Eigen::Index j = 0; j < x.size(); ++j) {
      const int region = s.freeplay.region(real_part(x[j]));
      f[j] = T(Freeplay::slope(region) - 1.0) * x[j] + T(s.freeplay.offset(region));
    }
    r.segment(w, w) += (s.stiffness_omega(1, 1) * b_over_u * b_over_u) * (basis<T>(3) * f);
  }
}

template <class T>
void HarmonicBalanceN::evaluate_at(const Vector<T>& v, const T& b_over_u, Vector<T>& r) const {
  const Eigen::Index w = width_;
  r.resize(4 * w);
  const T omega = v[w + 1];
  Vector<T> q1 = v.segment(0, w), q2 = v.segment(w, w);
  q2[1] = T(0.0);
  const Vector<T> cl2 = v.segment(2 * w, w), cm2 = v.segment(3 * w, w);
  const StructuralModel& s = system_.structure();

  // Structure, harmonic by harmonic.
  Vector<T> structure;
  structure_residual(v, omega, b_over_u, structure);
  r.head(2 * w) = structure;

  // Stall parts by AFT. Derivatives are taken on the coefficients, and every sampled signal
  // comes from one product with the basis: alpha = root + tr.q - hr.q', alpha', Cz2, Cz2'.
  const Eigen::Vector2d& tr = s.theta_reference;
  const Eigen::Vector2d& hr = s.h_reference;
  const Vector<T> tq = tr[0] * q1 + tr[1] * q2, hq = hr[0] * q1 + hr[1] * q2;
  const Vector<T> dhq = differentiate(hq);
  Matrix<T> coefficients(w, 6);
  coefficients << tq - omega * dhq, omega * differentiate(tq) - omega * omega * differentiate(dhq), cl2,
      omega * differentiate(cl2), cm2, omega * differentiate(cm2);
  const Matrix<T> sampled = basis<T>(0) * coefficients;
  const Vector<T> alpha = sampled.col(0).array() + T(definition_.root_angle_rad);
  const auto alpha_rate = sampled.col(1);
  const StaticDeviation& dev = system_.deviation();
  const OneraStallCoefficients& st = system_.stall();
  for (int load = 0; load < 2; ++load) {
    const Vector<T>& c = load == 0 ? cl2 : cm2;
    const auto cv = sampled.col(2 + 2 * load), cr = sampled.col(3 + 2 * load);
    Vector<T> dc(samples_), slope(samples_);
    for (int j = 0; j < samples_; ++j) {
      const double a_re = real_part(alpha[j]);
      const int region = dev.region(a_re);
      const double sl = load == 0 ? dev.lift_slope(region) : dev.moment_slope(region);
      const double d0 = load == 0 ? dev.lift(a_re, region) : dev.moment(a_re, region);
      dc[j] = d0 + sl * (alpha[j] - a_re);  // linear on the branch: exact for the complex step
      slope[j] = sl;
    }
    const T dc_mean = dc.mean();
    Vector<T> residual(samples_);
    for (int j = 0; j < samples_; ++j) {
      const T d = options_.frozen_coefficients ? dc_mean : dc[j];
      const T d2 = d * d;
      const T r1 = st.r10 + st.r12 * d2;
      const T root = st.r20 + st.r22 * d2;
      const T r2 = root * root;
      const T r3 = (st.r30 + st.r32 * d2) * r2;
      residual[j] = r1 * cr[j] + r2 * (cv[j] + dc[j]) + r3 * slope[j] * alpha_rate[j];
    }
    // Cz2'' is linear: projected exactly without sampling (P E0 = I for M > 2N).
    r.segment((2 + load) * w, w) = basis<T>(3) * residual + omega * omega * differentiate(differentiate(c));
  }
}

Eigen::MatrixXd HarmonicBalanceN::multiplication_operator(const Eigen::VectorXd& spectrum) const {
  return basis_.multiplication_operator(spectrum);
}

Eigen::MatrixXd HarmonicBalanceN::complex_step_jacobian(const Eigen::VectorXd& v, double b_over_u) const {
  if (!valid_) return {};
  const Eigen::Index m = 4 * width_;
  Eigen::MatrixXd jac(m, m);
  const double h = 1e-30;
  for (Eigen::Index k = 0; k < m; ++k) {
    Vector<Complex> vc = v.cast<Complex>();
    vc[k] += Complex(0.0, h);
    Vector<Complex> fc;
    evaluate_at<Complex>(vc, Complex(b_over_u), fc);
    jac.col(k) = fc.imag() / h;
  }
  return jac;
}

Eigen::MatrixXd HarmonicBalanceN::jacobian(const Eigen::VectorXd& v, double b_over_u) const {
  if (!valid_) return {};
  const Eigen::Index w = width_, m = 4 * w;
  Eigen::MatrixXd jac = Eigen::MatrixXd::Zero(m, m);
  const Eigen::Index omega_slot = w + 1;
  const double h = 1e-30;
  // The frozen law's mean deviation couples every sample: complex step, column by column.
  if (options_.frozen_coefficients) return complex_step_jacobian(v, b_over_u);
  const double omega = v[omega_slot];
  Eigen::VectorXd q1 = v.segment(0, w), q2 = v.segment(w, w);
  q2[1] = 0.0;
  const StructuralModel& s = system_.structure();
  const Eigen::Vector2d& hl = system_.stall_lift_vector();
  const Eigen::Vector2d& hm = system_.stall_moment_vector();
  const Eigen::Matrix2d& gt = system_.static_aero_stiffness();

  // Structure: linear in the coefficients at fixed omega.
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) jac(i * w, j * w) = s.stiffness_omega(i, j) * b_over_u * b_over_u - gt(i, j);
    jac(i * w, 2 * w) = -hl[i];
    jac(i * w, 3 * w) = -hm[i];
  }
  Eigen::Matrix2d zr, zi;
  for (int n = 1; n <= n_; ++n) {
    structural_impedance(system_, static_cast<double>(n) * omega, b_over_u, zr, zi);
    const Eigen::Index c = 2 * n - 1, sn = 2 * n;
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 2; ++j) {
        jac(i * w + c, j * w + c) = zr(i, j);
        jac(i * w + c, j * w + sn) = zi(i, j);
        jac(i * w + sn, j * w + c) = -zi(i, j);
        jac(i * w + sn, j * w + sn) = zr(i, j);
      }
      jac(i * w + c, 2 * w + c) = -hl[i];
      jac(i * w + sn, 2 * w + sn) = -hl[i];
      jac(i * w + c, 3 * w + c) = -hm[i];
      jac(i * w + sn, 3 * w + sn) = -hm[i];
    }
  }

  // The polynomial springs: d/dq_i of P (K_ii (b/U)^2 (c2 x^2 + c3 x^3)), x = E0 q_i, is the
  // multiplication operator of the pointwise slope K_ii (b/U)^2 (2 c2 x + 3 c3 x^2).
  if (s.nonlinear_stiffness) {
    for (int i = 0; i < 2; ++i) {
      const double c2 = s.quadratic_stiffness[i], c3 = s.cubic_stiffness[i];
      if (c2 == 0.0 && c3 == 0.0) continue;
      const Eigen::VectorXd x = e0_ * (i == 0 ? q1 : q2);
      const Eigen::VectorXd slope = (s.stiffness_omega(i, i) * b_over_u * b_over_u) *
                                    (2.0 * c2 * x.array() + 3.0 * c3 * x.array().square()).matrix();
      jac.block(i * w, i * w, w, w) += multiplication_operator(products_ * slope);
    }
  }
  // Freeplay: the pointwise slope of K_22 (b/U)^2 (F(x) - x) is -K_22 (b/U)^2 in the gap, 0 beyond.
  if (s.pitch_freeplay) {
    const Eigen::VectorXd x = e0_ * q2;
    Eigen::VectorXd slope(x.size());
    for (Eigen::Index j = 0; j < x.size(); ++j) {
      slope[j] = s.stiffness_omega(1, 1) * b_over_u * b_over_u * (Freeplay::slope(s.freeplay.region(x[j])) - 1.0);
    }
    jac.block(w, w, w, w) += multiplication_operator(products_ * slope);
  }

  // Stall parts: R_j = Cz2'' + r1 Cz2' + r2 (Cz2 + dCz) + r3 s alpha', sampled and projected.
  // With E1 = E0 D1 and E2 = E0 D1^2 (D1 differentiates coefficients), each block is a
  // multiplication operator T(pointwise derivative) times a polynomial in D1.
  // The sampled signals from one product with the basis, derivatives on the coefficients:
  // alpha, alpha' and their derivatives in omega; Cz2 and dCz2/dpsi of both loads.
  const Eigen::Vector2d& tr = s.theta_reference;
  const Eigen::Vector2d& hr = s.h_reference;
  const Eigen::VectorXd tq = tr[0] * q1 + tr[1] * q2, hq = hr[0] * q1 + hr[1] * q2;
  const Eigen::VectorXd dtq = differentiate(tq), dhq = differentiate(hq), ddhq = differentiate(dhq);
  const Eigen::VectorXd cl2 = v.segment(2 * w, w), cm2 = v.segment(3 * w, w);
  Eigen::MatrixXd coefficients(w, 8);
  coefficients << tq - omega * dhq, omega * dtq - omega * omega * ddhq, -dhq, dtq - 2.0 * omega * ddhq, cl2,
      differentiate(cl2), cm2, differentiate(cm2);
  const Eigen::MatrixXd sampled = e0_ * coefficients;
  const Eigen::VectorXd alpha = sampled.col(0).array() + definition_.root_angle_rad;
  const auto alpha_rate = sampled.col(1), alpha_per_omega = sampled.col(2), rate_per_omega = sampled.col(3);
  const Eigen::MatrixXd identity = Eigen::MatrixXd::Identity(w, w);
  const StaticDeviation& dev = system_.deviation();
  const OneraStallCoefficients& st = system_.stall();
  // Pointwise, per sample: r1, r2, dR/dalpha, dR/dalpha', dR/domega (at fixed coefficients).
  enum Column { kR1, kR2, kAlpha, kRate, kOmega };
  Eigen::MatrixXd pointwise(samples_, 5);
  for (int load = 0; load < 2; ++load) {
    const Eigen::VectorXd c = v.segment((2 + load) * w, w);
    const auto cv = sampled.col(4 + 2 * load), c1 = sampled.col(5 + 2 * load);
    for (int j = 0; j < samples_; ++j) {
      const int region = dev.region(alpha[j]);
      const double sl = load == 0 ? dev.lift_slope(region) : dev.moment_slope(region);
      const double d = load == 0 ? dev.lift(alpha[j], region) : dev.moment(alpha[j], region);
      const StallSampleDerivatives p = stall_sample_derivatives(st, d, sl, cv[j], omega, c1[j], alpha_rate[j]);
      pointwise(j, kR1) = p.r1;
      pointwise(j, kR2) = p.r2;
      pointwise(j, kAlpha) = p.d_alpha;
      pointwise(j, kRate) = p.d_rate;
      pointwise(j, kOmega) = p.r1 * c1[j] + p.d_alpha * alpha_per_omega[j] + p.d_rate * rate_per_omega[j];
    }
    const Eigen::MatrixXd means = products_ * pointwise;  // one pass over the samples
    const Eigen::Index rows = (2 + load) * w;
    jac.block(rows, (2 + load) * w, w, w) = omega * omega * d2_ +
                                            omega * (multiplication_operator(means.col(kR1)) * d1_) +
                                            multiplication_operator(means.col(kR2));
    const Eigen::MatrixXd t_alpha = multiplication_operator(means.col(kAlpha));
    const Eigen::MatrixXd t_rate = multiplication_operator(means.col(kRate));
    for (int i = 0; i < 2; ++i) {
      jac.block(rows, i * w, w, w) = t_alpha * (tr[i] * identity - hr[i] * omega * d1_) +
                                     t_rate * (tr[i] * omega * d1_ - hr[i] * omega * omega * d2_);
    }
    // q2's a1 is fixed: its column is the frequency's.
    // The projection's coefficients are the first 2N + 1 means, doubled but for the mean.
    Eigen::VectorXd column = 2.0 * means.col(kOmega).head(w);
    column[0] *= 0.5;
    jac.col(omega_slot).segment(rows, w) = column + 2.0 * omega * (d2_ * c);
  }
  // The frequency column's structure rows: a complex step of the (cheap) structure residual.
  Vector<Complex> structure;
  structure_residual(v, Complex(omega, h), Complex(b_over_u), structure);
  jac.col(omega_slot).head(2 * w) = structure.imag() / h;
  return jac;
}

void HarmonicBalanceN::residual_with_speed(const Eigen::VectorXd& y, Eigen::VectorXd& f, Eigen::MatrixXd* jacobian) const {
  if (!valid_) {
    f.resize(0);
    if (jacobian != nullptr) jacobian->resize(0, 0);
    return;
  }
  // y = (unknowns, U); the model depends on U only through b / U in K and D, i.e. in the
  // structure rows.
  const Eigen::Index m = 4 * width_;
  const double b = definition_.semi_chord_m();
  evaluate_at<double>(y.head(m), b / y[m], f);
  if (jacobian == nullptr) return;
  jacobian->resize(m, m + 1);
  jacobian->leftCols(m) = this->jacobian(y.head(m), b / y[m]);
  const double h = 1e-30;
  Vector<Complex> structure;
  structure_residual(y.head(m), Complex(y[width_ + 1]), Complex(b) / Complex(y[m], h), structure);
  jacobian->col(m).setZero();
  jacobian->col(m).head(2 * width_) = structure.imag() / h;
}

Eigen::VectorXd HarmonicBalanceN::pack_unknowns(const HbnSolution& x) const {
  return valid_ ? pack(x.resized(n_)) : Eigen::VectorXd();
}

HbnSolution HarmonicBalanceN::unpack_unknowns(const Eigen::VectorXd& v) const {
  return valid_ ? unpack(v.head(4 * width_)) : HbnSolution{};
}

bool HarmonicBalanceN::valid(std::string* why) const {
  if (!valid_ && why != nullptr) *why = invalid_why_;
  return valid_;
}

Eigen::VectorXd HarmonicBalanceN::residual(const HbnSolution& x) const {
  if (!valid_) return {};
  Eigen::VectorXd r;
  evaluate<double>(pack(x.resized(n_)), r);
  return r;
}

FourierCoefficients HarmonicBalanceN::alpha_coefficients(const HbnSolution& x) const {
  if (!valid_) return {};
  const HbnSolution y = x.resized(n_);
  const Eigen::Vector2d& tr = system_.structure().theta_reference;
  const Eigen::Vector2d& hr = system_.structure().h_reference;
  FourierCoefficients a = tr[0] * y.q1 + tr[1] * y.q2 - y.omega * differentiate<double>(hr[0] * y.q1 + hr[1] * y.q2);
  a[0] += definition_.root_angle_rad;
  return a;
}

std::vector<double> HarmonicBalanceN::alpha_samples(const HbnSolution& x) const {
  if (!valid_) return {};
  const HbnSolution y = x.resized(n_);
  const StructuralModel& s = system_.structure();
  const Eigen::VectorXd rate1 = y.omega * (e1_ * y.q1), rate2 = y.omega * (e1_ * y.q2);
  const Eigen::VectorXd a = Eigen::VectorXd::Constant(samples_, definition_.root_angle_rad) +
                            s.theta_reference[0] * (e0_ * y.q1) + s.theta_reference[1] * (e0_ * y.q2) -
                            s.h_reference[0] * rate1 - s.h_reference[1] * rate2;
  return {a.data(), a.data() + a.size()};
}

HbnResult HarmonicBalanceN::newton(Eigen::VectorXd v, const std::vector<int>& active, int max_iterations) const {
  HbnResult result;
  auto finish = [&](HbTermination t, std::string why) {
    result.termination = t;
    result.message = std::move(why);
    result.solution = unpack(v);
    describe(result);
    return result;
  };
  // Inner solves balance only the stall equations (the last m rows), the full solve all of them.
  const DampedNewtonSummary summary = solve_hbn_subset(
      newton_options(options_, max_iterations), [&](const Eigen::VectorXd& u, Eigen::VectorXd& r) { evaluate<double>(u, r); },
      [&](const Eigen::VectorXd& u) { return jacobian(u, system_.seconds_per_tau()); }, active, v);
  result.iterations = summary.iterations;
  result.residual_norm = summary.residual_norm;
  result.step_norm = summary.step_norm;
  if (!summary.converged()) return finish(hb_termination(summary.termination), summary.message);
  if (!(v[width_ + 1] > 0.0)) {
    return finish(HbTermination::kNonphysical, fmt::format("converged to a non-positive frequency {:.6g}", v[width_ + 1]));
  }
  if (std::abs(v[width_ + 2]) + std::abs(v[1]) + std::abs(v[2]) < 1e-9) {
    return finish(HbTermination::kTrivialSolution, "converged to the trivial solution: no oscillation");
  }
  return finish(HbTermination::kConverged, summary.message);
}

HbnResult HarmonicBalanceN::solve(HbnSolution guess) const {
  if (!valid_) {
    HbnResult refusal;
    refusal.termination = HbTermination::kInvalidOptions;
    refusal.message = invalid_why_;
    return refusal;
  }
  if (guess.q1.size() == 0) {
    HbnResult refusal;
    refusal.message = "the starting guess has no coefficients (e.g. from samples that resolve no harmonic)";
    return refusal;
  }
  const Eigen::VectorXd v = pack(guess.resized(n_));
  std::vector<int> all(static_cast<std::size_t>(4 * width_));
  for (int i = 0; i < 4 * width_; ++i) all[static_cast<std::size_t>(i)] = i;
  return newton(v, all, options_.max_iterations);
}

HbnSolution HarmonicBalanceN::guess_from_report(const Hb1State& s) const {
  if (!valid_) return {};
  HbnSolution x;
  x.harmonics = n_;
  x.omega = s.reduced_frequency;
  x.q1 = FourierCoefficients::Zero(width_);
  x.q2 = FourierCoefficients::Zero(width_);
  x.cl2 = FourierCoefficients::Zero(width_);
  x.cm2 = FourierCoefficients::Zero(width_);
  x.q1 << s.q10, s.q1c, s.q1s, Eigen::VectorXd::Zero(width_ - 3);
  x.q2 << s.q20, 0.0, s.q2s, Eigen::VectorXd::Zero(width_ - 3);
  return with_stall_parts(x);
}

HbnSolution HarmonicBalanceN::with_stall_parts(HbnSolution x) const {
  // The stall equations are linear in Cz2 once the motion is fixed: an inner Newton on them
  // alone converges at once.
  std::vector<int> stall;
  for (int i = 2 * width_; i < 4 * width_; ++i) stall.push_back(i);
  x.cl2 = FourierCoefficients::Zero(width_);
  x.cm2 = FourierCoefficients::Zero(width_);
  return newton(pack(x), stall, 10).solution;
}

HbnSolution HarmonicBalanceN::guess_from_samples(const SettledSamples& samples, double reduced_frequency) const {
  if (!valid_) return {};
  // Harmonic n: A sin(n psi + phi_n); with the origin moved to q2's first-harmonic phase phi2,
  // phi_n -> phi_n - n phi2, so that q2's first cosine coefficient vanishes.
  if (samples.periods < 1) return {};
  const int n_max = std::min(n_, static_cast<int>(samples.q2.size()) / (2 * samples.periods) - 1);
  const SignalSpectrum s1 = periodic_spectrum(samples.q1, samples.periods, n_max);
  const SignalSpectrum s2 = periodic_spectrum(samples.q2, samples.periods, n_max);
  if (!s1.usable() || !s2.usable() || s2.harmonics.empty()) return {};
  const double phi2 = s2.harmonics[0].phase_rad;
  HbnSolution x;
  x.harmonics = n_;
  x.omega = reduced_frequency;
  auto coefficients = [&](const SignalSpectrum& s) {
    FourierCoefficients c = FourierCoefficients::Zero(width_);
    c[0] = s.mean;
    for (int n = 1; n <= n_max; ++n) {
      const Harmonic& h = s.harmonics[static_cast<std::size_t>(n - 1)];
      const double phase = h.phase_rad - n * phi2;
      c[2 * n - 1] = h.amplitude * std::sin(phase);
      c[2 * n] = h.amplitude * std::cos(phase);
    }
    return c;
  };
  x.q1 = coefficients(s1);
  x.q2 = coefficients(s2);
  x.q2[1] = 0.0;
  return with_stall_parts(x);
}

HbnSolution HarmonicBalanceN::guess_from_limit_cycle(const LimitCycle& cycle) const {
  return guess_from_report(hb1_state_of_cycle(cycle));
}

double HarmonicBalanceN::phase_of_maximum(const HbnSolution& solution, int mode) const {
  if (!valid_) return std::numeric_limits<double>::quiet_NaN();
  const FourierCoefficients& c = mode == 0 ? solution.q1 : solution.q2;
  const Eigen::VectorXd v = e0_ * c.head(width_);
  Eigen::Index best = 0;
  v.maxCoeff(&best);
  // Newton on dq/dpsi = 0 from the best sample.
  double psi = 2.0 * std::numbers::pi * static_cast<double>(best) / samples_;
  for (int it = 0; it < 20; ++it) {
    double d1 = 0.0, d2 = 0.0;
    for (int n = 1; n <= n_; ++n) {
      const double a = c[2 * n - 1], b = c[2 * n];
      d1 += n * (-a * std::sin(n * psi) + b * std::cos(n * psi));
      d2 += -n * n * (a * std::cos(n * psi) + b * std::sin(n * psi));
    }
    if (d2 == 0.0) break;
    const double step = d1 / d2;
    psi -= step;
    if (std::abs(step) < 1e-14) break;
  }
  return psi;
}

std::vector<double> HarmonicBalanceN::state_at_phase(const HbnSolution& solution, double psi) const {
  if (!valid_) return {};
  // Shifting the time origin by psi: harmonic n turns by n psi.
  HbnSolution x = solution.resized(n_);
  for (FourierCoefficients* c : {&x.q1, &x.q2, &x.cl2, &x.cm2}) *c = shifted_coefficients(*c, psi);
  const AeroelasticSystem& s = system_;
  std::vector<double> y(s.state_size(), 0.0);
  const FourierCoefficients* q[2] = {&x.q1, &x.q2};
  // Value and tau-rate at psi = 0 of a coefficient vector.
  auto value = [](const FourierCoefficients& c) { return value_at_origin(c); };
  auto rate = [&](const FourierCoefficients& c) { return rate_at_origin(c, x.omega); };
  for (int i = 0; i < 2; ++i) {
    y[s.index_q(i)] = value(*q[i]);
    y[s.index_rate(i)] = rate(*q[i]);
  }
  y[s.index_cl2()] = value(x.cl2);
  y[s.index_cl2() + 1] = rate(x.cl2);
  y[s.index_cm2()] = value(x.cm2);
  y[s.index_cm2() + 1] = rate(x.cm2);
  // Lags: z_k' = -p z_k + c u(tau) answers harmonic n of u with c / (i n omega + p).
  const LagModel& lag = s.lag();
  const Eigen::Matrix2d& gt = s.static_aero_stiffness();
  const Eigen::Matrix2d& gd = s.lag_rate_input();
  const Eigen::Vector2d& tr = s.structure().theta_reference;
  const Eigen::Vector2d& hr = s.structure().h_reference;
  const double theta_r = definition_.root_angle_rad;
  const Eigen::Vector2d q0(x.q1[0], x.q2[0]);
  const Eigen::Vector2d input0 = s.static_aero_forcing() * theta_r + gt * q0;
  const double w0 = theta_r + tr.dot(q0);
  for (std::size_t k = 0; k < lag.pole_count(); ++k) {
    const double p = lag.poles[k], c = lag.residues[k];
    Eigen::Vector2d z = input0 * c / p;
    double zr = w0 * c / p;
    for (int n = 1; n <= n_; ++n) {
      const Eigen::Vector2cd qn(Complex(x.q1[2 * n - 1], -x.q1[2 * n]), Complex(x.q2[2 * n - 1], -x.q2[2 * n]));
      const Complex iw(0.0, n * x.omega);
      const Eigen::Vector2cd un = gt.cast<Complex>() * qn + iw * (gd.cast<Complex>() * qn);
      const Complex wn = tr.cast<Complex>().dot(qn) + iw * (tr - hr).cast<Complex>().dot(qn);
      const Complex gain = c / (iw + p);
      z += (gain * un).real();
      zr += (gain * wn).real();
    }
    y[s.index_lag(k, 0)] = z[0];
    y[s.index_lag(k, 1)] = z[1];
    y[s.index_reference_lag(k)] = zr;
  }
  return y;
}

void HarmonicBalanceN::describe(HbnResult& r) const {
  const HbnSolution& x = r.solution;
  r.speed_m_s = system_.speed_m_s();
  r.frequency_hz = x.omega / system_.seconds_per_tau() / (2.0 * std::numbers::pi);
  r.q1_amplitude = x.first_harmonic(x.q1);
  r.q2_amplitude = x.first_harmonic(x.q2);
  const FourierCoefficients h = alpha_coefficients(x);
  r.alpha_mean_deg = h[0] * kDegPerRad;
  r.alpha_amplitude_deg = std::hypot(h[1], h[2]) * kDegPerRad;
}

std::string HbnResult::BriefReport() const {
  return fmt::format("HB-{} {}: {}", solution.harmonics, to_string(termination), message);
}

std::string HbnResult::FullReport() const {
  std::string s = fmt::format("Termination       {} ({})\n", to_string(termination), message);
  s += fmt::format("Harmonics         {}\n", solution.harmonics);
  s += fmt::format("Iterations        {}, residual {:.3e}, last step {:.3e}\n", iterations, residual_norm, step_norm);
  if (converged()) {
    s += fmt::format("Speed             {:.6g} m/s, frequency {:.8g} Hz (k = {:.8g})\n", speed_m_s, frequency_hz, solution.omega);
    s += fmt::format("q1, q2            mean {:.6g}, {:.6g}; first harmonic {:.8g}, {:.8g}\n", solution.q1[0],
                     solution.q2[0], q1_amplitude, q2_amplitude);
    s += fmt::format("alpha_ref         mean {:.6g} deg, first harmonic {:.6g} deg\n", alpha_mean_deg, alpha_amplitude_deg);
  }
  return s;
}

}  // namespace stallflutter
