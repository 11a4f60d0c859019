#include "harmonic/strip_harmonic_balance.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <fmt/format.h>
#include <numbers>

#include "harmonic/hbn_kernels.hpp"
#include "harmonic/spectrum.hpp"
#include "numerics/angles.hpp"
#include "numerics/damped_newton.hpp"
#include "numerics/option_checks.hpp"

namespace stallflutter {

namespace {
using Complex = std::complex<double>;
constexpr Complex kI(0.0, 1.0);

FourierCoefficients resized_coefficients(const FourierCoefficients& x, Eigen::Index width) {
  FourierCoefficients y = FourierCoefficients::Zero(width);
  const Eigen::Index m = std::min<Eigen::Index>(width, x.size());
  y.head(m) = x.head(m);
  return y;
}

}  // namespace

StripHbnSolution StripHbnSolution::resized(int n) const {
  StripHbnSolution out = *this;
  out.harmonics = n;
  for (std::vector<FourierCoefficients>* set : {&out.q, &out.cl2, &out.cm2}) {
    for (FourierCoefficients& c : *set) c = resized_coefficients(c, 2 * n + 1);
  }
  return out;
}

StripHarmonicBalance::StripHarmonicBalance(const StripStructure& structure, const AerodynamicsDefinition& aero,
                                           double root_angle_rad, double speed_m_s, HbnOptions options)
    : system_(structure, aero, root_angle_rad, speed_m_s),
      lift_(aero.lift),
      moment_(aero.moment),
      lag_(aero.lag_model()),
      stall_(aero.stall),
      options_(options),
      root_angle_(root_angle_rad) {
  valid_ = options.IsValid(&invalid_why_);
  if (valid_ && options.frozen_coefficients) {
    valid_ = refuse(&invalid_why_, "HbnOptions::frozen_coefficients = true must be false for strip theory (the "
                                   "report's frozen law belongs to its one reference station)");
  }
  if (!valid_) return;
  n_ = options.harmonics;
  width_ = 2 * n_ + 1;
  n_modes_ = structure.mode_count();
  n_stations_ = structure.station_count();
  // 128 samples per harmonic, as HarmonicBalanceN (the kinks' O(M^-2) aliasing).
  basis_ = FourierBasis(n_, options.samples > 0 ? options.samples : 128 * n_);
  lift_weight_t_ = strip_lift_weights(structure).transpose();      // n x N_s
  moment_weight_t_ = strip_moment_weights(structure).transpose();  // n x N_s
  rho_ = structure.chord_ratios();
  const Eigen::MatrixXd rho_theta = rho_.asDiagonal() * structure.theta, rho_h = rho_.asDiagonal() * structure.h_qc;
  const Eigen::MatrixXd rho2_theta = rho_.asDiagonal() * rho_theta;
  for (int x = 0; x < 2; ++x) {
    const Eigen::MatrixXd& weight_t = x == 0 ? lift_weight_t_ : moment_weight_t_;
    rate_theta_[x] = weight_t * rho_theta;
    rate_h_[x] = weight_t * rho_h;
    acceleration_theta_[x] = weight_t * rho2_theta;
  }
  circulation_ = strip_circulation_groups(structure, lift_.a0, moment_.a0);
  speed_terms_ = speed_terms(speed_m_s);
  // The root angle's steady circulatory load, a0 C(0) per radian at every station.
  const double c0 = lag_.steady_value();
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(n_stations_);
  root_load_ = (lift_.a0 * lift_weight_t_ + moment_.a0 * moment_weight_t_) * ones * c0;
}

bool StripHarmonicBalance::valid(std::string* why) const {
  if (!valid_ && why != nullptr) *why = invalid_why_;
  return valid_;
}

void StripHarmonicBalance::impedance(double nu, const SpeedTerms& speed, Eigen::MatrixXcd& g,
                                     Eigen::MatrixXcd* dg) const {
  impedance_at(Complex(0.0, nu), speed, g, dg);
  if (dg != nullptr) *dg *= kI;  // d/dnu = i d/ds on s = i nu
}

void StripHarmonicBalance::impedance_at(Complex s, const SpeedTerms& speed, Eigen::MatrixXcd& g,
                                        Eigen::MatrixXcd* dg) const {
  const Eigen::MatrixXd& m = system_.structure().mass;
  g = speed.stiffness.cast<Complex>() + s * speed.damping.cast<Complex>() + (s * s) * m.cast<Complex>();
  if (dg != nullptr) *dg = speed.damping.cast<Complex>() + (2.0 * s) * m.cast<Complex>();
  // Noncirculatory loads per phasor, in the station's own time: s1 rho alpha' + s2 rho^2 theta''
  // + s3 rho theta' (the header's G(nu) at i nu = s).
  for (int x = 0; x < 2; ++x) {
    const OneraLoadCoefficients& k = x == 0 ? lift_ : moment_;
    g -= ((k.s1 + k.s3) * s) * rate_theta_[x].cast<Complex>() - (k.s1 * s * s) * rate_h_[x].cast<Complex>() +
         (k.s2 * s * s) * acceleration_theta_[x].cast<Complex>();
    if (dg != nullptr) {
      *dg -= (k.s1 + k.s3) * rate_theta_[x].cast<Complex>() - (2.0 * k.s1 * s) * rate_h_[x].cast<Complex>() +
             (2.0 * k.s2 * s) * acceleration_theta_[x].cast<Complex>();
    }
  }
  // Circulatory loads a0 C(rho s) w per chord ratio rho, w = ((1 + rho s) Theta - s H) Q.
  for (const StripCirculationGroup& group : circulation_) {
    const double rho = group.chord_ratio;
    Complex c = lag_.direct, dc = 0.0;  // C(rho s) and its derivative in s
    for (std::size_t k = 0; k < lag_.pole_count(); ++k) {
      const Complex den = rho * s + lag_.poles[k];
      c += lag_.residues[k] / den;
      dc += -rho * lag_.residues[k] / (den * den);
    }
    const Eigen::MatrixXcd on_theta = group.on_theta.cast<Complex>(), on_h = group.on_h.cast<Complex>();
    g -= (c * (1.0 + rho * s)) * on_theta - (c * s) * on_h;
    if (dg != nullptr) *dg -= (dc * (1.0 + rho * s) + c * rho) * on_theta - (dc * s + c) * on_h;
  }
}

Eigen::MatrixXd StripHarmonicBalance::modal_matrix(const Eigen::VectorXd& v, int phase_mode) const {
  Eigen::MatrixXd q(width_, n_modes_);
  for (int k = 0; k < n_modes_; ++k) q.col(k) = v.segment(k * width_, width_);
  q(1, phase_mode) = 0.0;  // its slot holds omega
  return q;
}

void StripHarmonicBalance::evaluate(const Eigen::VectorXd& v, int phase_mode, const SpeedTerms& speed,
                                    Eigen::VectorXd& r) const {
  const Eigen::Index w = width_, nq = n_modes_, ns = n_stations_;
  r.resize((nq + 2 * ns) * w);
  const double omega = v[phase_mode * w + 1];
  const Eigen::MatrixXd q = modal_matrix(v, phase_mode);
  Eigen::MatrixXd cl2(w, ns), cm2(w, ns);
  for (Eigen::Index s = 0; s < ns; ++s) {
    cl2.col(s) = v.segment((nq + 2 * s) * w, w);
    cm2.col(s) = v.segment((nq + 2 * s + 1) * w, w);
  }

  // Structure, harmonic by harmonic: G(n omega) Q_n minus the stall parts' generalised forces.
  const Eigen::MatrixXd stall_load = lift_weight_t_ * cl2.transpose() + moment_weight_t_ * cm2.transpose();  // n x W
  Eigen::MatrixXcd g;
  for (int n = 0; n <= n_; ++n) {
    impedance(n * omega, speed, g, nullptr);
    if (n == 0) {
      const Eigen::VectorXd r0 = (g * q.row(0).transpose().cast<Complex>()).real() - root_load_ * root_angle_;
      for (Eigen::Index i = 0; i < nq; ++i) r[i * w] = r0[i] - stall_load(i, 0);
      continue;
    }
    const Eigen::VectorXcd phasor = q.row(2 * n - 1).transpose().cast<Complex>() - kI * q.row(2 * n).transpose().cast<Complex>();
    const Eigen::VectorXcd rn = g * phasor;
    for (Eigen::Index i = 0; i < nq; ++i) {
      r[i * w + 2 * n - 1] = rn[i].real() - stall_load(i, 2 * n - 1);
      r[i * w + 2 * n] = -rn[i].imag() - stall_load(i, 2 * n);
    }
  }

  // Stall parts by AFT at every station: alpha_s = theta_R + Theta_s q - H_s q' sampled from its
  // coefficients (derivatives on the coefficients), r1, r2, r3 at the instantaneous dCz(alpha_s).
  const StripStructure& st = system_.structure();
  const Eigen::MatrixXd tq = q * st.theta.transpose(), hq = q * st.h_qc.transpose();  // W x N_s
  Eigen::MatrixXd alpha = basis_.e0 * tq - omega * (basis_.e1 * hq);
  alpha.array() += root_angle_;
  const Eigen::MatrixXd alpha_rate = omega * (basis_.e1 * tq) - omega * omega * (basis_.e2 * hq);
  const StaticDeviation& dev = system_.deviation();
  const int m = basis_.samples;
  Eigen::MatrixXd residual(m, ns);
  for (int load = 0; load < 2; ++load) {
    const Eigen::MatrixXd& c = load == 0 ? cl2 : cm2;
    const Eigen::MatrixXd cv = basis_.e0 * c, c1 = basis_.e1 * c;
    for (Eigen::Index s = 0; s < ns; ++s) {
      for (int j = 0; j < m; ++j) {
        const double a = alpha(j, s);
        const int region = dev.region(a);
        const double sl = load == 0 ? dev.lift_slope(region) : dev.moment_slope(region);
        const double d = load == 0 ? dev.lift(a, region) : dev.moment(a, region);
        // In the station's own time tau / rho: rho^2 Cz2'' + rho r1 Cz2' + r2 (Cz2 + dCz) + rho r3 dCz'.
        residual(j, s) = rho_[s] * stall_.r1(d) * omega * c1(j, s) + stall_.r2(d) * (cv(j, s) + d) +
                         rho_[s] * stall_.r3(d) * sl * alpha_rate(j, s);
      }
    }
    // Cz2'' is linear: exact on the coefficients.
    const Eigen::MatrixXd projected =
        basis_.projection * residual + omega * omega * (basis_.d2 * c) * rho_.cwiseProduct(rho_).asDiagonal();
    for (Eigen::Index s = 0; s < ns; ++s) r.segment((nq + 2 * s + load) * w, w) = projected.col(s);
  }
}

Eigen::MatrixXd StripHarmonicBalance::jacobian(const Eigen::VectorXd& v, int phase_mode) const {
  if (!valid_) return {};
  return jacobian_at(v, phase_mode, speed_terms_);
}

Eigen::MatrixXd StripHarmonicBalance::jacobian_at(const Eigen::VectorXd& v, int phase_mode,
                                                  const SpeedTerms& speed) const {
  const Eigen::Index w = width_, nq = n_modes_, ns = n_stations_, size = (nq + 2 * ns) * w;
  Eigen::MatrixXd jac = Eigen::MatrixXd::Zero(size, size);
  const Eigen::Index omega_slot = phase_mode * w + 1;
  const double omega = v[omega_slot];
  const Eigen::MatrixXd q = modal_matrix(v, phase_mode);
  Eigen::VectorXd omega_column = Eigen::VectorXd::Zero(size);

  // Structure rows: linear in the coefficients at fixed omega; d/domega = n dG/dnu Q_n.
  Eigen::MatrixXcd g, dg;
  for (int n = 0; n <= n_; ++n) {
    impedance(n * omega, speed, g, &dg);
    const Eigen::MatrixXd gr = g.real(), gi = g.imag();
    for (Eigen::Index i = 0; i < nq; ++i) {
      for (Eigen::Index s = 0; s < ns; ++s) {
        for (Eigen::Index a = (n == 0 ? 0 : 2 * n - 1); a <= 2 * n; ++a) {
          jac(i * w + a, (nq + 2 * s) * w + a) = -lift_weight_t_(i, s);
          jac(i * w + a, (nq + 2 * s + 1) * w + a) = -moment_weight_t_(i, s);
        }
      }
      for (Eigen::Index k = 0; k < nq; ++k) {
        if (n == 0) {
          jac(i * w, k * w) = gr(i, k);
          continue;
        }
        const Eigen::Index c = 2 * n - 1, sn = 2 * n;
        jac(i * w + c, k * w + c) = gr(i, k);
        jac(i * w + c, k * w + sn) = gi(i, k);
        jac(i * w + sn, k * w + c) = -gi(i, k);
        jac(i * w + sn, k * w + sn) = gr(i, k);
      }
    }
    if (n == 0) continue;
    const Eigen::VectorXcd phasor = q.row(2 * n - 1).transpose().cast<Complex>() - kI * q.row(2 * n).transpose().cast<Complex>();
    const Eigen::VectorXcd d = static_cast<double>(n) * (dg * phasor);
    for (Eigen::Index i = 0; i < nq; ++i) {
      omega_column[i * w + 2 * n - 1] = d[i].real();
      omega_column[i * w + 2 * n] = -d[i].imag();
    }
  }

  // Stall rows: R_j = Cz2'' + r1 Cz2' + r2 (Cz2 + dCz) + r3 s alpha', per station. With
  // E1 = E0 D1 and E2 = E0 D1^2, each block is a multiplication operator of a pointwise
  // derivative times a polynomial in D1 (as HarmonicBalanceN::jacobian).
  const StripStructure& st = system_.structure();
  const Eigen::MatrixXd& d2 = basis_.d2;
  for_each_stall_linearisation(v, phase_mode, false, [&](Eigen::Index s, int load, const Eigen::MatrixXd& means) {
    const double rho = rho_[s];
    const Eigen::Index col = (nq + 2 * s + load) * w;
    jac.block(col, col, w, w) = (rho * rho * omega * omega) * d2 +
                                omega * FourierBasis::times_d1(basis_.multiplication_operator(means.col(kStallR1))) +
                                basis_.multiplication_operator(means.col(kStallR2));
    const Eigen::MatrixXd t_alpha = basis_.multiplication_operator(means.col(kStallAlpha));
    const Eigen::MatrixXd t_rate = basis_.multiplication_operator(means.col(kStallRate));
    const Eigen::MatrixXd t_alpha_d1 = FourierBasis::times_d1(t_alpha), t_rate_d1 = FourierBasis::times_d1(t_rate);
    const Eigen::MatrixXd t_rate_d2 = FourierBasis::times_d2(t_rate);
    for (Eigen::Index k = 0; k < nq; ++k) {
      const double th = st.theta(s, k), h = st.h_qc(s, k);
      jac.block(col, k * w, w, w) =
          th * t_alpha - (h * omega) * t_alpha_d1 + (th * omega) * t_rate_d1 - (h * omega * omega) * t_rate_d2;
    }
    // The projection's coefficients are the first 2N + 1 means, doubled but for the mean.
    Eigen::VectorXd column = 2.0 * means.col(kStallOmega).head(w);
    column[0] *= 0.5;
    omega_column.segment(col, w) = column + (2.0 * rho * rho * omega) * (d2 * v.segment(col, w));
  });
  jac.col(omega_slot) = omega_column;  // the phase mode's a1 is fixed: its column is omega's
  return jac;
}

void StripHarmonicBalance::for_each_stall_linearisation(
    const Eigen::VectorXd& v, int phase_mode, bool hill_operator,
    const std::function<void(Eigen::Index, int, const Eigen::MatrixXd&)>& use) const {
  const Eigen::Index w = width_, nq = n_modes_, ns = n_stations_;
  const double omega = v[phase_mode * w + 1];
  const Eigen::MatrixXd q = modal_matrix(v, phase_mode);
  const StripStructure& st = system_.structure();
  const Eigen::MatrixXd tq = q * st.theta.transpose(), hq = q * st.h_qc.transpose();
  Eigen::MatrixXd alpha = basis_.e0 * tq - omega * (basis_.e1 * hq);
  alpha.array() += root_angle_;
  const Eigen::MatrixXd e1t = basis_.e1 * tq, e2h = basis_.e2 * hq;
  const Eigen::MatrixXd alpha_rate = omega * e1t - omega * omega * e2h;
  const Eigen::MatrixXd alpha_per_omega = -(basis_.e1 * hq), rate_per_omega = e1t - 2.0 * omega * e2h;
  const StaticDeviation& dev = system_.deviation();
  const int m = basis_.samples;
  // Every station's and load's samples side by side (columns 5 (2 s + load) ...), so that their
  // coefficients and means are one product each.
  Eigen::MatrixXd coefficients(w, 2 * ns);
  for (Eigen::Index b = 0; b < 2 * ns; ++b) coefficients.col(b) = v.segment((nq + b) * w, w);
  const Eigen::MatrixXd values = basis_.e0 * coefficients, rates = basis_.e1 * coefficients;  // m x 2 N_s
  Eigen::MatrixXd pointwise_all(m, 5 * 2 * ns);
  std::vector<int> region(static_cast<std::size_t>(m));
  for (Eigen::Index s = 0; s < ns; ++s) {
    const double rho = rho_[s];
    for (int j = 0; j < m; ++j) region[static_cast<std::size_t>(j)] = dev.region(alpha(j, s));
    for (int load = 0; load < 2; ++load) {
      const auto cv = values.col(2 * s + load), c1 = rates.col(2 * s + load);
      auto pointwise = pointwise_all.middleCols(5 * (2 * s + load), 5);
      // Sample j's derivatives on the branch of the polar of region r.
      auto sample = [&](int j, int r) {
        const double a = alpha(j, s);
        const double sl = load == 0 ? dev.lift_slope(r) : dev.moment_slope(r);
        const double d = load == 0 ? dev.lift(a, r) : dev.moment(a, r);
        // The station's own time: its rates are rho times the reference ones (evaluate()).
        const StallSampleDerivatives p =
            stall_sample_derivatives(stall_, d, sl, cv[j], rho * omega, c1[j], rho * alpha_rate(j, s));
        Eigen::Matrix<double, 1, 5> row;
        row[kStallR1] = rho * p.r1;
        row[kStallR2] = p.r2;
        row[kStallAlpha] = p.d_alpha;
        row[kStallRate] = rho * p.d_rate;
        row[kStallOmega] =
            rho * p.r1 * c1[j] + p.d_alpha * alpha_per_omega(j, s) + rho * p.d_rate * rate_per_omega(j, s);
        return row;
      };
      for (int j = 0; j < m; ++j) {
        const int r = region[static_cast<std::size_t>(j)];
        pointwise.row(j) = sample(j, r);
        if (!hill_operator) continue;
        // A node crossed within sample j's cell [psi_j - h/2, psi_j + h/2] (alpha linear between
        // samples): the cell's share past it on its own branch.
        for (const int side : {-1, 1}) {
          const int k = (j + side + m) % m;
          const int other = region[static_cast<std::size_t>(k)];
          if (std::abs(other - r) != 1) continue;
          const double node = dev.nodes()[static_cast<std::size_t>(std::min(r, other))];
          const double t = (node - alpha(j, s)) / (alpha(k, s) - alpha(j, s));  // from psi_j towards psi_k
          if (t >= 0.0 && t < 0.5) pointwise.row(j) += (0.5 - t) * (sample(j, other) - pointwise.row(j));
        }
      }
    }
  }
  if (!hill_operator) {
    const Eigen::MatrixXd means = basis_.products * pointwise_all;  // one pass over the samples
    for (Eigen::Index s = 0; s < ns; ++s) {
      for (int load = 0; load < 2; ++load) use(s, load, means.middleCols(5 * (2 * s + load), 5));
    }
    return;
  }
  // Hill's operator needs the first four columns; those of a station attached over the whole cycle
  // are constant (dCz = 0: r1 = r10, r2 = r20^2, no alpha terms), their means exact without the product.
  std::vector<Eigen::Index> varying;
  for (Eigen::Index b = 0; b < 2 * ns; ++b) {
    const auto block = pointwise_all.middleCols(5 * b, 4);
    if ((block.rowwise() - block.row(0)).cwiseAbs().maxCoeff() > 0.0) varying.push_back(b);
  }
  Eigen::MatrixXd gathered(m, 4 * static_cast<Eigen::Index>(varying.size()));
  for (std::size_t i = 0; i < varying.size(); ++i) {
    gathered.middleCols(4 * static_cast<Eigen::Index>(i), 4) = pointwise_all.middleCols(5 * varying[i], 4);
  }
  const Eigen::MatrixXd products = basis_.products * gathered;
  Eigen::MatrixXd means = Eigen::MatrixXd::Zero(basis_.products.rows(), 5);
  for (Eigen::Index b = 0, next = 0; b < 2 * ns; ++b) {
    means.setZero();
    if (next < static_cast<Eigen::Index>(varying.size()) && varying[static_cast<std::size_t>(next)] == b) {
      means.leftCols(4) = products.middleCols(4 * next, 4);
      ++next;
    } else {
      means.row(0).head(4) = pointwise_all.row(0).segment(5 * b, 4);
    }
    use(b / 2, static_cast<int>(b % 2), means);
  }
}

Eigen::VectorXd StripHarmonicBalance::pack_unknowns(const StripHbnSolution& solution) const {
  if (!valid_) return {};
  const StripHbnSolution x = solution.resized(n_);
  const Eigen::Index w = width_, nq = n_modes_, ns = n_stations_;
  Eigen::VectorXd v = Eigen::VectorXd::Zero((nq + 2 * ns) * w);
  for (Eigen::Index k = 0; k < nq && k < static_cast<Eigen::Index>(x.q.size()); ++k) v.segment(k * w, w) = x.q[k];
  for (Eigen::Index s = 0; s < ns; ++s) {
    if (s < static_cast<Eigen::Index>(x.cl2.size())) v.segment((nq + 2 * s) * w, w) = x.cl2[s];
    if (s < static_cast<Eigen::Index>(x.cm2.size())) v.segment((nq + 2 * s + 1) * w, w) = x.cm2[s];
  }
  v[x.phase_mode * w + 1] = x.omega;
  return v;
}

StripHbnSolution StripHarmonicBalance::unpack_unknowns(const Eigen::VectorXd& v, int phase_mode) const {
  StripHbnSolution x;
  if (!valid_) return x;
  const Eigen::Index w = width_, nq = n_modes_, ns = n_stations_;
  x.harmonics = n_;
  x.phase_mode = phase_mode;
  x.omega = v[phase_mode * w + 1];
  for (Eigen::Index k = 0; k < nq; ++k) x.q.emplace_back(v.segment(k * w, w));
  x.q[phase_mode][1] = 0.0;
  for (Eigen::Index s = 0; s < ns; ++s) {
    x.cl2.emplace_back(v.segment((nq + 2 * s) * w, w));
    x.cm2.emplace_back(v.segment((nq + 2 * s + 1) * w, w));
  }
  return x;
}

Eigen::VectorXd StripHarmonicBalance::residual(const Eigen::VectorXd& v, int phase_mode) const {
  if (!valid_) return {};
  Eigen::VectorXd r;
  evaluate(v, phase_mode, speed_terms_, r);
  return r;
}

StripHarmonicBalance::SpeedTerms StripHarmonicBalance::speed_terms(double speed_m_s) const {
  const StripStructure& st = system_.structure();
  const double b_over_u = st.semi_chord_m / speed_m_s;
  return {st.stiffness_omega * (b_over_u * b_over_u), st.damping_omega * b_over_u};
}

void StripHarmonicBalance::residual_with_speed(const Eigen::VectorXd& y, int phase_mode, Eigen::VectorXd& f,
                                               Eigen::MatrixXd* jacobian) const {
  if (!valid_) {
    f.resize(0);
    if (jacobian != nullptr) jacobian->resize(0, 0);
    return;
  }
  const Eigen::Index size = y.size() - 1;
  const double u = y[size];
  const Eigen::VectorXd v = y.head(size);
  const SpeedTerms speed = speed_terms(u);
  evaluate(v, phase_mode, speed, f);
  if (jacobian == nullptr) return;
  jacobian->resize(size, size + 1);
  jacobian->leftCols(size) = jacobian_at(v, phase_mode, speed);
  // dr/dU: only the structure rows' K(U) = K_omega (b/U)^2 and D(U) = D_omega b/U move, so
  // dG(nu)/dU = -(2 K(U) + i nu D(U)) / U applied to Q_n, in closed form.
  Eigen::VectorXd column = Eigen::VectorXd::Zero(size);
  const Eigen::Index w = width_, nq = n_modes_;
  const double omega = v[phase_mode * w + 1];
  const Eigen::MatrixXd q = modal_matrix(v, phase_mode);
  const Eigen::MatrixXd dk = -2.0 / u * speed.stiffness, dd = -1.0 / u * speed.damping;
  const Eigen::VectorXd r0 = dk * q.row(0).transpose();
  for (Eigen::Index i = 0; i < nq; ++i) column[i * w] = r0[i];
  for (int n = 1; n <= n_; ++n) {
    const Eigen::VectorXcd phasor = q.row(2 * n - 1).transpose().cast<Complex>() - kI * q.row(2 * n).transpose().cast<Complex>();
    const Eigen::VectorXcd rn = (dk.cast<Complex>() + kI * (n * omega) * dd.cast<Complex>()) * phasor;
    for (Eigen::Index i = 0; i < nq; ++i) {
      column[i * w + 2 * n - 1] = rn[i].real();
      column[i * w + 2 * n] = -rn[i].imag();
    }
  }
  jacobian->col(size) = column;
}

StripHbnResult StripHarmonicBalance::newton(Eigen::VectorXd v, int phase_mode, const std::vector<int>& active,
                                            int max_iterations) const {
  StripHbnResult result;
  auto finish = [&](HbTermination t, std::string why) {
    result.termination = t;
    result.message = std::move(why);
    result.solution = unpack_unknowns(v, phase_mode);
    describe(result);
    return result;
  };
  // An inner solve (the stall unknowns, which are last) balances only the last rows.
  const DampedNewtonSummary summary = solve_hbn_subset(
      hbn_newton_options(options_.residual_tolerance, options_.step_tolerance, max_iterations),
      [&](const Eigen::VectorXd& u, Eigen::VectorXd& r) { evaluate(u, phase_mode, speed_terms_, r); },
      [&](const Eigen::VectorXd& u) { return jacobian(u, phase_mode); }, active, v);
  result.iterations = summary.iterations;
  result.residual_norm = summary.residual_norm;
  result.step_norm = summary.step_norm;
  if (!summary.converged()) return finish(hb_termination(summary.termination), summary.message);
  const double omega = v[phase_mode * width_ + 1];
  if (!(omega > 0.0)) {
    return finish(HbTermination::kNonphysical, fmt::format("converged to a non-positive frequency {:.6g}", omega));
  }
  double first = 0.0;
  for (int k = 0; k < n_modes_; ++k) {
    first += std::abs(v[k * width_ + 2]) + (k == phase_mode ? 0.0 : std::abs(v[k * width_ + 1]));
  }
  if (first < 1e-9) return finish(HbTermination::kTrivialSolution, "converged to the trivial solution: no oscillation");
  return finish(HbTermination::kConverged, summary.message);
}

StripHbnResult StripHarmonicBalance::solve(const StripHbnSolution& guess) const {
  StripHbnResult refusal;
  if (!valid_) {
    refusal.termination = HbTermination::kInvalidOptions;
    refusal.message = invalid_why_;
    return refusal;
  }
  if (static_cast<int>(guess.q.size()) != n_modes_ || guess.phase_mode < 0 || guess.phase_mode >= n_modes_) {
    refusal.message = fmt::format("the starting guess has {} modes (phase mode {}) for a structure of {}; e.g. from "
                                  "samples that resolve no harmonic",
                                  guess.q.size(), guess.phase_mode, n_modes_);
    return refusal;
  }
  const Eigen::VectorXd v = pack_unknowns(guess);
  std::vector<int> all(static_cast<std::size_t>(v.size()));
  for (int i = 0; i < static_cast<int>(v.size()); ++i) all[static_cast<std::size_t>(i)] = i;
  return newton(v, guess.phase_mode, all, options_.max_iterations);
}

StripHbnSolution StripHarmonicBalance::with_stall_parts(StripHbnSolution x) const {
  // The stall equations are linear in Cz2 once the motion is fixed: Newton on them alone.
  x.cl2.assign(static_cast<std::size_t>(n_stations_), FourierCoefficients::Zero(width_));
  x.cm2.assign(static_cast<std::size_t>(n_stations_), FourierCoefficients::Zero(width_));
  const Eigen::VectorXd v = pack_unknowns(x);
  std::vector<int> stall;
  for (int i = n_modes_ * width_; i < static_cast<int>(v.size()); ++i) stall.push_back(i);
  return newton(v, x.phase_mode, stall, 10).solution;
}

StripHbnSolution StripHarmonicBalance::guess_from_samples(const StripCycleSamples& samples, int phase_mode) const {
  if (!valid_ || !samples.usable || samples.periods < 1 || samples.q.cols() != n_modes_) return {};
  const int n_max = std::min(n_, static_cast<int>(samples.q.rows()) / (2 * samples.periods) - 1);
  std::vector<SignalSpectrum> spectra;
  for (int k = 0; k < n_modes_; ++k) {
    const Eigen::VectorXd column = samples.q.col(k);
    spectra.push_back(periodic_spectrum(std::span<const double>(column.data(), column.size()), samples.periods, n_max));
    if (!spectra.back().usable() || spectra.back().harmonics.empty()) return {};
  }
  if (phase_mode < 0 || phase_mode >= n_modes_) {
    phase_mode = 0;
    for (int k = 1; k < n_modes_; ++k) {
      if (spectra[k].harmonics[0].amplitude > spectra[phase_mode].harmonics[0].amplitude) phase_mode = k;
    }
  }
  // Harmonic n: A sin(n psi + phi_n); the origin moved to the phase mode's phi_p makes
  // phi_n -> phi_n - n phi_p, and its first cosine coefficient vanish.
  const double phi = spectra[phase_mode].harmonics[0].phase_rad;
  StripHbnSolution x;
  x.harmonics = n_;
  x.phase_mode = phase_mode;
  x.omega = samples.reduced_frequency;
  for (const SignalSpectrum& s : spectra) {
    FourierCoefficients c = FourierCoefficients::Zero(width_);
    c[0] = s.mean;
    for (int n = 1; n <= n_max; ++n) {
      const Harmonic& h = s.harmonics[static_cast<std::size_t>(n - 1)];
      c[2 * n - 1] = h.amplitude * std::sin(h.phase_rad - n * phi);
      c[2 * n] = h.amplitude * std::cos(h.phase_rad - n * phi);
    }
    x.q.push_back(c);
  }
  x.q[phase_mode][1] = 0.0;
  return with_stall_parts(x);
}

std::vector<FourierCoefficients> StripHarmonicBalance::alpha_coefficients(const StripHbnSolution& solution) const {
  if (!valid_ || static_cast<int>(solution.q.size()) != n_modes_) return {};
  const Eigen::VectorXd v = pack_unknowns(solution);
  const Eigen::MatrixXd q = modal_matrix(v, solution.phase_mode);
  const StripStructure& st = system_.structure();
  Eigen::MatrixXd a = q * st.theta.transpose() - solution.omega * (basis_.d1 * (q * st.h_qc.transpose()));
  a.row(0).array() += root_angle_;
  std::vector<FourierCoefficients> out;
  for (int s = 0; s < n_stations_; ++s) out.emplace_back(a.col(s));
  return out;
}

std::vector<double> StripHarmonicBalance::state_at_phase(const StripHbnSolution& solution, double psi) const {
  if (!valid_ || static_cast<int>(solution.q.size()) != n_modes_) return {};
  // Shifting the time origin by psi: harmonic n turns by n psi.
  StripHbnSolution x = solution.resized(n_);
  x.q[x.phase_mode][1] = 0.0;
  for (std::vector<FourierCoefficients>* set : {&x.q, &x.cl2, &x.cm2}) {
    for (FourierCoefficients& c : *set) c = shifted_coefficients(c, psi);
  }
  auto value = [](const FourierCoefficients& c) { return value_at_origin(c); };
  auto rate = [&](const FourierCoefficients& c) { return rate_at_origin(c, x.omega); };
  const StripAeroelasticSystem& s = system_;
  std::vector<double> y(s.state_size(), 0.0);
  for (int k = 0; k < n_modes_; ++k) {
    y[s.index_q(k)] = value(x.q[k]);
    y[s.index_rate(k)] = rate(x.q[k]);
  }
  // Lags: rho z_k' = -p z_k + c w_s answers harmonic n of w_s = alpha_s + rho Theta_s q' with
  // c / (i n omega rho + p).
  const StripStructure& st = s.structure();
  for (int station = 0; station < n_stations_; ++station) {
    const auto i = static_cast<std::size_t>(station);
    y[s.index_cl2(i)] = value(x.cl2[i]);
    y[s.index_cl2(i) + 1] = rate(x.cl2[i]);
    y[s.index_cm2(i)] = value(x.cm2[i]);
    y[s.index_cm2(i) + 1] = rate(x.cm2[i]);
    const double rho = rho_[station];
    std::vector<Complex> wn(static_cast<std::size_t>(n_ + 1), 0.0);
    wn[0] = root_angle_;
    for (int k = 0; k < n_modes_; ++k) {
      const double th = st.theta(station, k), h = st.h_qc(station, k);
      wn[0] += th * x.q[k][0];
      for (int n = 1; n <= n_; ++n) {
        const Complex qn(x.q[k][2 * n - 1], -x.q[k][2 * n]);
        const Complex iw = kI * (n * x.omega);
        wn[n] += (th - iw * h + iw * rho * th) * qn;
      }
    }
    for (std::size_t pole = 0; pole < lag_.pole_count(); ++pole) {
      const double p = lag_.poles[pole], c = lag_.residues[pole];
      double z = (c / p * wn[0]).real();
      for (int n = 1; n <= n_; ++n) z += (c / (kI * (n * x.omega * rho) + p) * wn[n]).real();
      y[s.index_lag(i, pole)] = z;
    }
  }
  return y;
}

void StripHarmonicBalance::describe(StripHbnResult& r) const {
  const StripHbnSolution& x = r.solution;
  r.speed_m_s = system_.speed_m_s();
  r.frequency_hz = x.omega / system_.seconds_per_tau() / (2.0 * std::numbers::pi);
  r.modal_amplitudes.clear();
  for (const FourierCoefficients& c : x.q) r.modal_amplitudes.push_back(std::hypot(c[1], c[2]));
  r.station_alpha_mean_deg.clear();
  r.station_alpha_amplitude_deg.clear();
  for (const FourierCoefficients& a : alpha_coefficients(x)) {
    r.station_alpha_mean_deg.push_back(a[0] * kDegPerRad);
    r.station_alpha_amplitude_deg.push_back(std::hypot(a[1], a[2]) * kDegPerRad);
  }
  r.monitor_station = static_cast<int>(system_.monitor_station());
  if (!r.station_alpha_amplitude_deg.empty()) {
    r.monitor_alpha_amplitude_deg = r.station_alpha_amplitude_deg[static_cast<std::size_t>(r.monitor_station)];
    r.tip_alpha_amplitude_deg = r.station_alpha_amplitude_deg.back();
  }
}

std::string StripHbnResult::BriefReport() const {
  return fmt::format("HB-{} {}: {}", solution.harmonics, to_string(termination), message);
}

std::string StripHbnResult::FullReport() const {
  std::string s = fmt::format("Termination       {} ({})\n", to_string(termination), message);
  s += fmt::format("Harmonics         {}, strip theory: {} modes, {} stations\n", solution.harmonics,
                   solution.q.size(), solution.cl2.size());
  s += fmt::format("Iterations        {}, residual {:.3e}, last step {:.3e}\n", iterations, residual_norm, step_norm);
  if (converged()) {
    s += fmt::format("Speed             {:.6g} m/s, frequency {:.8g} Hz (k = {:.8g})\n", speed_m_s, frequency_hz,
                     solution.omega);
    for (std::size_t k = 0; k < modal_amplitudes.size(); ++k) {
      s += fmt::format("{:<18}mean {:.6g}, first harmonic {:.8g}\n", fmt::format("q{}", k + 1), solution.q[k][0],
                       modal_amplitudes[k]);
    }
    s += fmt::format("alpha tip         first harmonic {:.6g} deg (mean {:.6g} deg)\n", tip_alpha_amplitude_deg,
                     station_alpha_mean_deg.empty() ? 0.0 : station_alpha_mean_deg.back());
    s += fmt::format("alpha monitor     station {}: first harmonic {:.6g} deg\n", monitor_station + 1,
                     monitor_alpha_amplitude_deg);
  }
  return s;
}

StripCycleSamples strip_cycle_samples(StripAeroelasticSystem& system, const SettledSamples& samples,
                                      const SimulationOptions& options, int count) {
  StripCycleSamples out;
  if (count < 8 || samples.periods < 1 || !(samples.period_tau > 0.0) ||
      samples.state_at_tau0.size() != system.state_size()) {
    out.message = fmt::format("no settled cycle to sample ({} samples asked, a state of {} values for a system of {})",
                              count, samples.state_at_tau0.size(), system.state_size());
    return out;
  }
  // One more period from the settled state, recorded at count uniform times.
  SimulationOptions o = options;
  o.duration_s = samples.period_tau * system.seconds_per_tau();
  o.early_stop = false;
  o.record_history = true;
  o.output_interval_s = o.duration_s / count;
  o.progress = {};
  system.set_regions_from_state(0.0, samples.state_at_tau0);
  const SimulationSummary run = simulate_from_state(system, samples.state_at_tau0,
                                                    Eigen::VectorXd::Zero(system.modes()), o);
  const std::size_t size = system.state_size();
  if (!run.usable() || run.history_states.size() < static_cast<std::size_t>(count) * size) {
    out.message = fmt::format("the settled period could not be sampled again: {}", run.BriefReport());
    return out;
  }
  out.q.resize(count, system.modes());
  for (int j = 0; j < count; ++j) {
    for (int k = 0; k < system.modes(); ++k) out.q(j, k) = run.history_states[static_cast<std::size_t>(j) * size + k];
  }
  out.usable = true;
  out.periods = 1;
  out.reduced_frequency = 2.0 * std::numbers::pi / samples.period_tau;
  out.message = fmt::format("sampled one settled period at {} points", count);
  return out;
}

}  // namespace stallflutter
