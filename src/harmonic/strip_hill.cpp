// Hill's method on the HB-N of strip theory: StripHarmonicBalance::hill_exponents
// (hill_exponent.hpp; docs/model.md section 9a).
#include <Eigen/Dense>
#include <cmath>
#include <cstdint>
#include <fmt/format.h>
#include <numbers>

#include "harmonic/hill_exponent.hpp"
#include "harmonic/strip_harmonic_balance.hpp"
#include "numerics/angles.hpp"
#include "numerics/option_checks.hpp"
#include "numerics/pseudo_random.hpp"

namespace stallflutter {

bool HillOptions::IsValid(std::string* why) const {
  if (max_iterations < 1) {
    return refuse(why, fmt::format("HillOptions::max_iterations = {} must be at least 1", max_iterations));
  }
  if (!(tolerance > 0.0 && tolerance < 1.0)) {
    return refuse(why, fmt::format("HillOptions::tolerance = {} must lie in (0, 1)", tolerance));
  }
  return true;
}

const char* to_string(HillTermination t) {
  switch (t) {
    case HillTermination::kConverged: return "converged";
    case HillTermination::kNotConverged: return "not_converged";
    case HillTermination::kSingular: return "singular";
    case HillTermination::kInvalidInput: return "invalid_input";
    case HillTermination::kInvalidOptions: return "invalid_options";
  }
  return "invalid_input";
}

std::string HillExponent::BriefReport() const { return fmt::format("Hill {}: {}", to_string(termination), message); }

namespace {

using Complex = std::complex<double>;
constexpr Complex kI(0.0, 1.0);

// One station's load (its stall rows): with L = omega D1 + lambda the rate per tau,
//   B(lambda) = rho^2 L^2 + T(rho r1) L + T(r2) = b0 + lambda b1 + lambda^2 rho^2,  (d R / d Cz2)
//   X(lambda) = T(dR/dalpha) + T(rho dR/dalpha') L = x0 + lambda x1,
//   Y(lambda) = -T(dR/dalpha) L - T(rho dR/dalpha') L^2 = y0 + lambda y1 - lambda^2 x1,
// so that its rows' derivative along mode k is Theta_sk X + H_sk Y (alpha_s = Theta_s q - H_s q').
struct StallRows {
  Eigen::MatrixXd b0, b1, x0, x1, y0, y1;
  double rho2 = 1.0;
  // A station attached over the whole cycle: the four derivatives are constants (the means
  // below), the operators functions of L alone, diagonal harmonic by harmonic.
  bool constant = false;
  double r1 = 0.0, r2 = 0.0, alpha = 0.0, rate = 0.0;
};

// A function of L = omega D1 + lambda given by its values f(s) at s = lambda (harmonic 0) and
// s = lambda +- i n omega (harmonic n), applied to coefficients r: on harmonic n's (a, b),
// a' = (f+ + f-) a / 2 - i (f+ - f-) b / 2,  b' = i (f+ - f-) a / 2 + (f+ + f-) b / 2
// (D1's eigenvectors (1, +-i) with eigenvalues +-i n).
template <class In, class Out>
void apply_function_of_rate(const Eigen::VectorXcd& plus, const Eigen::VectorXcd& minus, const In& r, Out&& out) {
  out[0] = plus[0] * r[0];
  for (Eigen::Index n = 1; 2 * n < r.size(); ++n) {
    const std::complex<double> sum = 0.5 * (plus[n] + minus[n]), diff = 0.5 * (plus[n] - minus[n]);
    const std::complex<double> a = r[2 * n - 1], b = r[2 * n];
    out[2 * n - 1] = sum * a - std::complex<double>(0.0, 1.0) * diff * b;
    out[2 * n] = std::complex<double>(0.0, 1.0) * diff * a + sum * b;
  }
}
// The same function as a W x W matrix.
void function_of_rate_matrix(const Eigen::VectorXcd& plus, const Eigen::VectorXcd& minus,
                             Eigen::Ref<Eigen::MatrixXcd> m) {
  m.setZero();
  m(0, 0) = plus[0];
  for (Eigen::Index n = 1; 2 * n < m.rows(); ++n) {
    const std::complex<double> sum = 0.5 * (plus[n] + minus[n]), diff = 0.5 * (plus[n] - minus[n]);
    m(2 * n - 1, 2 * n - 1) = m(2 * n, 2 * n) = sum;
    m(2 * n - 1, 2 * n) = -std::complex<double>(0.0, 1.0) * diff;
    m(2 * n, 2 * n - 1) = std::complex<double>(0.0, 1.0) * diff;
  }
}

}  // namespace

std::vector<HillExponent> StripHarmonicBalance::hill_exponents(const StripHbnSolution& solution,
                                                               const std::vector<std::complex<double>>& seeds,
                                                               const HillOptions& options) const {
  return hill_exponents(solution, system_.speed_m_s(), seeds, options);
}

std::vector<HillExponent> StripHarmonicBalance::hill_exponents(const StripHbnSolution& solution, double speed_m_s,
                                                               const std::vector<std::complex<double>>& seeds,
                                                               const HillOptions& options) const {
  std::vector<HillExponent> out(seeds.size());
  for (std::size_t i = 0; i < seeds.size(); ++i) out[i].seed = seeds[i];
  auto refuse_all = [&](HillTermination t, const std::string& why) {
    for (HillExponent& e : out) {
      e.termination = t;
      e.message = why;
    }
    return out;
  };
  if (!valid_) return refuse_all(HillTermination::kInvalidOptions, invalid_why_);
  if (std::string why; !options.IsValid(&why)) return refuse_all(HillTermination::kInvalidOptions, why);
  if (static_cast<int>(solution.q.size()) != n_modes_ || static_cast<int>(solution.cl2.size()) != n_stations_ ||
      static_cast<int>(solution.cm2.size()) != n_stations_ || solution.phase_mode < 0 ||
      solution.phase_mode >= n_modes_) {
    return refuse_all(HillTermination::kInvalidInput,
                      fmt::format("hill_exponents: the solution has {} modes and {} stations for a structure of {} "
                                  "and {}",
                                  solution.q.size(), solution.cl2.size(), n_modes_, n_stations_));
  }
  if (!(std::isfinite(speed_m_s) && speed_m_s > 0.0)) {
    return refuse_all(HillTermination::kInvalidInput,
                      fmt::format("hill_exponents: the airspeed {} m/s is not positive", speed_m_s));
  }
  // The pointwise derivatives below are those of a field continuous at the polar's nodes: with
  // r3 != 0 there the field jumps (r3 dCz' with dCz' = slope alpha'), and the jump's saltation
  // would be a delta in the linearisation that the Fourier coefficients do not hold.
  const StaticDeviation& dev = system_.deviation();
  for (std::size_t k = 0; k < dev.nodes().size(); ++k) {
    const double node = dev.nodes()[k];
    const int below = static_cast<int>(k), above = below + 1;
    for (int load = 0; load < 2; ++load) {
      const double d = load == 0 ? dev.lift(node, below) : dev.moment(node, below);
      const double jump = load == 0 ? dev.lift_slope(above) - dev.lift_slope(below)
                                    : dev.moment_slope(above) - dev.moment_slope(below);
      if (stall_.r3(d) * jump != 0.0) {
        return refuse_all(HillTermination::kInvalidInput,
                          fmt::format("hill_exponents: the stall field jumps at the polar's node alpha = {:.6g} deg "
                                      "(r3 = {:.6g} of the {} there, aero.stall.r30 / r32): Hill's method needs it "
                                      "continuous; the time-domain Floquet multipliers take the jump's saltation",
                                      node * kDegPerRad, stall_.r3(d), load == 0 ? "lift" : "moment"));
      }
    }
  }
  const SpeedTerms speed = speed_terms(speed_m_s);
  const double omega = solution.omega;
  if (!(std::isfinite(omega) && omega > 0.0)) {
    return refuse_all(HillTermination::kInvalidInput,
                      fmt::format("hill_exponents: the solution's frequency {} is not positive", omega));
  }
  const double period = 2.0 * std::numbers::pi / omega;
  const Eigen::VectorXd v = pack_unknowns(solution);
  const Eigen::Index w = width_, nq = n_modes_, ns = n_stations_, nqw = nq * w, size = (nq + 2 * ns) * w;
  const StripStructure& st = system_.structure();

  // The stall rows' polynomial parts, per station and load (index 2 s + load), once.
  std::vector<StallRows> rows(static_cast<std::size_t>(2 * ns));
  const Eigen::MatrixXd& d1 = basis_.d1;
  const Eigen::MatrixXd& d2 = basis_.d2;
  for_each_stall_linearisation(v, solution.phase_mode, true, [&](Eigen::Index s, int load, const Eigen::MatrixXd& means) {
    StallRows& r = rows[static_cast<std::size_t>(2 * s + load)];
    const double rho = rho_[s];
    const Eigen::MatrixXd t_r1 = basis_.multiplication_operator(means.col(kStallR1));
    const Eigen::MatrixXd t_r2 = basis_.multiplication_operator(means.col(kStallR2));
    const Eigen::MatrixXd t_alpha = basis_.multiplication_operator(means.col(kStallAlpha));
    const Eigen::MatrixXd t_rate = basis_.multiplication_operator(means.col(kStallRate));
    r.rho2 = rho * rho;
    const Eigen::MatrixXd t_r1_d1 = FourierBasis::times_d1(t_r1), t_alpha_d1 = FourierBasis::times_d1(t_alpha), t_rate_d1 = FourierBasis::times_d1(t_rate);
    r.b0 = (r.rho2 * omega * omega) * d2 + omega * t_r1_d1 + t_r2;
    r.b1 = (2.0 * r.rho2 * omega) * d1 + t_r1;
    r.x0 = t_alpha + omega * t_rate_d1;
    r.x1 = t_rate;
    r.y0 = -omega * t_alpha_d1 - (omega * omega) * FourierBasis::times_d2(t_rate);
    r.y1 = -t_alpha - (2.0 * omega) * t_rate_d1;
    r.constant = means.bottomRows(means.rows() - 1).leftCols(4).cwiseAbs().maxCoeff() == 0.0;
    r.r1 = means(0, kStallR1);
    r.r2 = means(0, kStallR2);
    r.alpha = means(0, kStallAlpha);
    r.rate = means(0, kStallRate);
  });
  auto weight = [&](int load, Eigen::Index i, Eigen::Index s) {
    return load == 0 ? lift_weight_t_(i, s) : moment_weight_t_(i, s);
  };

  // G(s) and dG/ds at s = lambda (harmonic 0) and s = lambda +- i n omega (harmonic n): entry
  // (i, k) of G(L) is the function of L with those values (function_of_rate_matrix); at
  // lambda = 0, G- = conj(G+) and it is the HB-N's Re G, Im G.
  struct Structure {
    // Per mode pair i + n k, per harmonic: G+, G-, dG+/ds, dG-/ds.
    std::vector<Eigen::VectorXcd> plus, minus, d_plus, d_minus;
  };
  auto structure_at = [&](Complex lambda) {
    Structure s;
    for (auto* v : {&s.plus, &s.minus, &s.d_plus, &s.d_minus}) {
      v->assign(static_cast<std::size_t>(nq * nq), Eigen::VectorXcd(n_ + 1));
    }
    Eigen::MatrixXcd g, dg;
    for (int n = 0; n <= n_; ++n) {
      for (const int sign : {1, -1}) {
        if (n == 0 && sign < 0) continue;
        impedance_at(lambda + static_cast<double>(sign * n) * omega * kI, speed, g, &dg);
        for (Eigen::Index i = 0; i < nq; ++i) {
          for (Eigen::Index k = 0; k < nq; ++k) {
            const auto p = static_cast<std::size_t>(i + nq * k);
            (sign > 0 ? s.plus : s.minus)[p][n] = g(i, k);
            (sign > 0 ? s.d_plus : s.d_minus)[p][n] = dg(i, k);
            if (n == 0) {
              s.minus[p][0] = g(i, k);
              s.d_minus[p][0] = dg(i, k);
            }
          }
        }
      }
    }
    return s;
  };
  // y_q = G(L) x_q (or dG/ds(L) x_q with `derivative`), the structure rows' own part.
  auto apply_structure = [&](const Structure& s, bool derivative, const Eigen::VectorXcd& x, Eigen::VectorXcd& y) {
    Eigen::VectorXcd term(w);
    for (Eigen::Index i = 0; i < nq; ++i) {
      y.segment(i * w, w).setZero();
      for (Eigen::Index k = 0; k < nq; ++k) {
        const auto p = static_cast<std::size_t>(i + nq * k);
        apply_function_of_rate(derivative ? s.d_plus[p] : s.plus[p], derivative ? s.d_minus[p] : s.minus[p],
                               x.segment(k * w, w), term);
        y.segment(i * w, w) += term;
      }
    }
  };
  // Theta_s . x_q and H_s . x_q as W-vectors of coefficients.
  auto station_motion = [&](const Eigen::VectorXcd& x, Eigen::Index s, Eigen::VectorXcd& theta, Eigen::VectorXcd& h) {
    theta.setZero(w);
    h.setZero(w);
    for (Eigen::Index k = 0; k < nq; ++k) {
      theta += st.theta(s, k) * x.segment(k * w, w);
      h += st.h_qc(s, k) * x.segment(k * w, w);
    }
  };
  // y = A(lambda) x, or A'(lambda) x with `derivative` (the structure-to-stall coupling, -W ⊗ I, is constant).
  auto apply = [&](Complex lambda, const Structure& s, bool derivative, const Eigen::VectorXcd& x) {
    Eigen::VectorXcd y = Eigen::VectorXcd::Zero(size);
    apply_structure(s, derivative, x, y);
    Eigen::VectorXcd theta, h;
    for (Eigen::Index st_i = 0; st_i < ns; ++st_i) {
      station_motion(x, st_i, theta, h);
      for (int load = 0; load < 2; ++load) {
        const StallRows& r = rows[static_cast<std::size_t>(2 * st_i + load)];
        const Eigen::Index col = (nq + 2 * st_i + load) * w;
        const Eigen::VectorXcd xs = x.segment(col, w);
        if (derivative) {
          y.segment(col, w) = r.x1 * theta + (r.y1 - 2.0 * lambda * r.x1) * h + r.b1 * xs + (2.0 * lambda * r.rho2) * xs;
        } else {
          y.segment(col, w) = (r.x0 + lambda * r.x1) * theta + (r.y0 + lambda * r.y1 - lambda * lambda * r.x1) * h +
                              (r.b0 + lambda * r.b1) * xs + (lambda * lambda * r.rho2) * xs;
          for (Eigen::Index i = 0; i < nq; ++i) y.segment(i * w, w) -= weight(load, i, st_i) * xs;
        }
      }
    }
    return y;
  };

  // A(lambda) factorised: every station's stall block B eliminated (P = B^-1 X, Q = B^-1 Y), then
  // the Schur complement on the structure unknowns, S = G(L) + sum_s,load W_is (Theta_sk P + H_sk Q):
  // with P and Q of every block as the columns of one matrix (vec P_b, vec Q_b), the sum for all
  // (i, k) is one product with the coefficients W_is Theta_sk and W_is H_sk.
  Eigen::MatrixXd coupling = Eigen::MatrixXd::Zero(4 * ns, nq * nq);
  for (Eigen::Index s = 0; s < ns; ++s) {
    for (int load = 0; load < 2; ++load) {
      const Eigen::Index b = 2 * s + load;
      for (Eigen::Index i = 0; i < nq; ++i) {
        for (Eigen::Index k = 0; k < nq; ++k) {
          coupling(2 * b, i + nq * k) = weight(load, i, s) * st.theta(s, k);
          coupling(2 * b + 1, i + nq * k) = weight(load, i, s) * st.h_qc(s, k);
        }
      }
    }
  }
  struct Factorised {
    Structure structure;
    std::vector<Eigen::PartialPivLU<Eigen::MatrixXcd>> blocks;
    std::vector<Eigen::VectorXcd> inverse_plus, inverse_minus;  // 1 / B(s) of a constant block, per harmonic
    Eigen::MatrixXcd pq;  // W^2 x 4 N_s: vec P_b, vec Q_b
    Eigen::PartialPivLU<Eigen::MatrixXcd> schur;
    [[nodiscard]] Eigen::Map<const Eigen::MatrixXcd> p(std::size_t b, Eigen::Index w) const {
      return {pq.col(static_cast<Eigen::Index>(2 * b)).data(), w, w};
    }
    [[nodiscard]] Eigen::Map<const Eigen::MatrixXcd> q(std::size_t b, Eigen::Index w) const {
      return {pq.col(static_cast<Eigen::Index>(2 * b + 1)).data(), w, w};
    }
  };
  auto factorise = [&](Complex lambda, Factorised& f) {
    f.structure = structure_at(lambda);
    Eigen::MatrixXcd schur = Eigen::MatrixXcd::Zero(nqw, nqw);
    for (Eigen::Index i = 0; i < nq; ++i) {  // G(L), a function of L per mode pair
      for (Eigen::Index k = 0; k < nq; ++k) {
        const auto p = static_cast<std::size_t>(i + nq * k);
        function_of_rate_matrix(f.structure.plus[p], f.structure.minus[p], schur.block(i * w, k * w, w, w));
      }
    }
    f.blocks.resize(rows.size());
    f.inverse_plus.resize(rows.size());
    f.inverse_minus.resize(rows.size());
    f.pq.resize(w * w, 4 * ns);
    const Eigen::MatrixXcd identity = Eigen::MatrixXcd::Identity(w, w);
    Eigen::MatrixXcd rhs(w, 2 * w);
    Eigen::VectorXcd p_plus(n_ + 1), p_minus(n_ + 1), q_plus(n_ + 1), q_minus(n_ + 1);
    for (std::size_t b = 0; b < rows.size(); ++b) {
      const StallRows& r = rows[b];
      auto p_of = [&](std::size_t column) {
        return Eigen::Map<Eigen::MatrixXcd>(f.pq.col(static_cast<Eigen::Index>(column)).data(), w, w);
      };
      if (r.constant) {  // B, X, Y at s = lambda +- i n omega, harmonic by harmonic
        f.inverse_plus[b].resize(n_ + 1);
        f.inverse_minus[b].resize(n_ + 1);
        for (int n = 0; n <= n_; ++n) {
          for (const int sign : {1, -1}) {
            const Complex sv = lambda + static_cast<double>(sign * n) * omega * kI;
            const Complex inverse = 1.0 / (r.rho2 * sv * sv + r.r1 * sv + r.r2);
            const Complex p = (r.alpha + r.rate * sv) * inverse, q = -(r.alpha + r.rate * sv) * sv * inverse;
            (sign > 0 ? f.inverse_plus[b][n] : f.inverse_minus[b][n]) = inverse;
            (sign > 0 ? p_plus[n] : p_minus[n]) = p;
            (sign > 0 ? q_plus[n] : q_minus[n]) = q;
          }
        }
        function_of_rate_matrix(p_plus, p_minus, p_of(2 * b));
        function_of_rate_matrix(q_plus, q_minus, p_of(2 * b + 1));
        continue;
      }
      f.blocks[b].compute(r.b0.cast<Complex>() + lambda * r.b1.cast<Complex>() + (lambda * lambda * r.rho2) * identity);
      rhs.leftCols(w) = r.x0.cast<Complex>() + lambda * r.x1.cast<Complex>();
      rhs.rightCols(w) = r.y0.cast<Complex>() + lambda * r.y1.cast<Complex>() - (lambda * lambda) * r.x1.cast<Complex>();
      Eigen::Map<Eigen::MatrixXcd>(f.pq.col(static_cast<Eigen::Index>(2 * b)).data(), w, 2 * w) = f.blocks[b].solve(rhs);
    }
    if (!f.pq.allFinite()) return false;
    const Eigen::MatrixXcd sums = f.pq * coupling;  // W^2 x n^2: column i + n k is block (i, k)
    for (Eigen::Index i = 0; i < nq; ++i) {
      for (Eigen::Index k = 0; k < nq; ++k) {
        schur.block(i * w, k * w, w, w) += Eigen::Map<const Eigen::MatrixXcd>(sums.col(i + nq * k).data(), w, w);
      }
    }
    f.schur.compute(schur);
    return f.schur.matrixLU().allFinite() && f.schur.matrixLU().diagonal().cwiseAbs().minCoeff() > 0.0;
  };
  // x = A(lambda)^-1 y by the elimination above.
  auto solve = [&](const Factorised& f, const Eigen::VectorXcd& y) {
    Eigen::VectorXcd x(size);
    Eigen::VectorXcd rq = y.head(nqw);
    std::vector<Eigen::VectorXcd> stall(rows.size());
    for (Eigen::Index s = 0; s < ns; ++s) {
      for (int load = 0; load < 2; ++load) {
        const auto b = static_cast<std::size_t>(2 * s + load);
        if (rows[b].constant) {
          stall[b].resize(w);
          apply_function_of_rate(f.inverse_plus[b], f.inverse_minus[b], y.segment((nq + 2 * s + load) * w, w), stall[b]);
        } else {
          stall[b] = f.blocks[b].solve(y.segment((nq + 2 * s + load) * w, w));
        }
        for (Eigen::Index i = 0; i < nq; ++i) rq.segment(i * w, w) += weight(load, i, s) * stall[b];
      }
    }
    x.head(nqw) = f.schur.solve(rq);
    Eigen::VectorXcd theta, h;
    for (Eigen::Index s = 0; s < ns; ++s) {
      station_motion(x, s, theta, h);
      for (int load = 0; load < 2; ++load) {
        const auto b = static_cast<std::size_t>(2 * s + load);
        x.segment((nq + 2 * s + load) * w, w) = stall[b] - f.p(b, w) * theta - f.q(b, w) * h;
      }
    }
    return x;
  };

  std::uint64_t seed_state = 0x9E3779B97F4A7C15ULL;
  const Eigen::VectorXcd start = pseudo_random_vector(size, seed_state).cast<Complex>();
  const Eigen::VectorXcd c = start.normalized();
  for (HillExponent& e : out) {
    if (!std::isfinite(e.seed.real()) || !std::isfinite(e.seed.imag())) {
      e.termination = HillTermination::kInvalidInput;
      e.message = fmt::format("hill_exponents: the seed ({}, {}) is not finite", e.seed.real(), e.seed.imag());
      continue;
    }
    Complex lambda = e.seed;
    Factorised f;
    auto singular = [&](const char* what) {
      e.termination = HillTermination::kSingular;
      e.message = fmt::format("hill_exponents: {} at lambda = {:.6g}{:+.6g}i (from the seed {:.6g}{:+.6g}i)", what,
                              lambda.real(), lambda.imag(), e.seed.real(), e.seed.imag());
    };
    if (!factorise(lambda, f)) {
      singular("A(lambda) is singular");
      continue;
    }
    // Two inverse iterations at the seed (one factorisation) align the start with the
    // eigenvector nearest it; Newton on (P, lambda) from there, c^H P = 1:
    //   A(lambda) u = A'(lambda) P,  lambda <- lambda - 1 / (c^H u),  P <- u / (c^H u).
    Eigen::VectorXcd x = start;
    for (int i = 0; i < 2; ++i) {
      x = solve(f, apply(lambda, f.structure, true, x));
      x /= c.dot(x);
    }
    e.termination = HillTermination::kNotConverged;
    for (int it = 1; it <= options.max_iterations; ++it) {
      if (it > 1 && !factorise(lambda, f)) {
        singular("A(lambda) is singular");
        break;
      }
      e.iterations = it;
      const Eigen::VectorXcd u = solve(f, apply(lambda, f.structure, true, x));
      const Complex den = c.dot(u);
      if (!(std::abs(den) > 0.0) || !std::isfinite(std::abs(den)) || !u.allFinite()) {
        singular("the Newton denominator c^H A^-1 A' P vanished");
        break;
      }
      const Complex step = c.dot(x) / den;
      lambda -= step;
      x = u / den;
      if (std::abs(step) * period <= options.tolerance) {
        e.termination = HillTermination::kConverged;
        break;
      }
    }
    e.exponent = lambda;
    e.multiplier = std::exp(lambda * period);
    const Structure at = structure_at(lambda);
    e.residual = apply(lambda, at, false, x).norm() / x.norm();
    double top = 0.0;
    for (Eigen::Index block = 0; block < nq + 2 * ns; ++block) {
      top += std::norm(x[block * w + 2 * n_ - 1]) + std::norm(x[block * w + 2 * n_]);
    }
    e.highest_harmonic_share = top / x.squaredNorm();
    if (e.termination == HillTermination::kSingular) continue;
    e.message = fmt::format("{} after {} Newton steps from {:.6g}{:+.6g}i: lambda = {:.10g}{:+.10g}i per tau, |mu| = "
                            "{:.10g}, residual {:.1e}, {:.1e} of the eigenvector in harmonic {}",
                            e.converged() ? "converged" : "not converged", e.iterations, e.seed.real(), e.seed.imag(),
                            lambda.real(), lambda.imag(), std::abs(e.multiplier), e.residual,
                            e.highest_harmonic_share, n_);
  }
  return out;
}

}  // namespace stallflutter
