#include "harmonic/fourier_basis.hpp"

#include <cmath>
#include <cstdlib>
#include <numbers>

namespace stallflutter {

FourierBasis::FourierBasis(int n, int m) : harmonics(n), width(2 * n + 1), samples(m) {
  e0.resize(samples, width);
  e1.resize(samples, width);
  e2.resize(samples, width);
  projection.resize(width, samples);
  for (int j = 0; j < samples; ++j) {
    const double psi = 2.0 * std::numbers::pi * j / samples;
    e0(j, 0) = 1.0;
    e1(j, 0) = e2(j, 0) = 0.0;
    projection(0, j) = 1.0 / samples;
    for (int k = 1; k <= n; ++k) {
      const double c = std::cos(k * psi), s = std::sin(k * psi);
      e0(j, 2 * k - 1) = c;
      e0(j, 2 * k) = s;
      e1(j, 2 * k - 1) = -k * s;
      e1(j, 2 * k) = k * c;
      e2(j, 2 * k - 1) = -k * k * c;
      e2(j, 2 * k) = -k * k * s;
      projection(2 * k - 1, j) = 2.0 * c / samples;
      projection(2 * k, j) = 2.0 * s / samples;
    }
  }
  // Mean products with cos(m psi), sin(m psi) up to m = 2N (multiplication_operator).
  products.resize(4 * n + 1, samples);
  for (int j = 0; j < samples; ++j) {
    const double psi = 2.0 * std::numbers::pi * j / samples;
    products(0, j) = 1.0 / samples;
    for (int k = 1; k <= 2 * n; ++k) {
      products(2 * k - 1, j) = std::cos(k * psi) / samples;
      products(2 * k, j) = std::sin(k * psi) / samples;
    }
  }
  // d/dpsi of a cos(n psi) + b sin(n psi) has the coefficients (n b, -n a).
  d1 = Eigen::MatrixXd::Zero(width, width);
  d2 = Eigen::MatrixXd::Zero(width, width);
  for (int k = 1; k <= n; ++k) {
    d1(2 * k - 1, 2 * k) = k;
    d1(2 * k, 2 * k - 1) = -k;
    d2(2 * k - 1, 2 * k - 1) = d2(2 * k, 2 * k) = -k * k;
  }
}

Eigen::MatrixXd FourierBasis::multiplication_operator(const Eigen::VectorXd& spectrum) const {
  // T(a, b) = c_a mean_j(d_j phi_a(psi_j) phi_b(psi_j)), c_0 = 1, else 2: the product of two
  // basis functions is a sum of two of order up to 2N, so T follows from d's mean products
  // with cos(m psi) and sin(m psi), m <= 2N (products d), exactly (no use of orthogonality).
  auto cos_mean = [&](int m) { return m == 0 ? spectrum[0] : spectrum[2 * std::abs(m) - 1]; };
  auto sin_mean = [&](int m) { return m == 0 ? 0.0 : m > 0 ? spectrum[2 * m] : -spectrum[-2 * m]; };
  Eigen::MatrixXd t(width, width);
  for (int a = 0; a < width; ++a) {
    const int k = (a + 1) / 2;
    const bool a_sine = a > 0 && a % 2 == 0;
    for (int b = 0; b < width; ++b) {
      const int l = (b + 1) / 2;
      const bool b_sine = b > 0 && b % 2 == 0;
      double mean;
      if (a == 0 || b == 0) {  // a constant factor: one function of order k + l
        mean = (a_sine || b_sine) ? sin_mean(k + l) : cos_mean(k + l);
      } else if (!a_sine && !b_sine) {
        mean = 0.5 * (cos_mean(k - l) + cos_mean(k + l));
      } else if (a_sine && b_sine) {
        mean = 0.5 * (cos_mean(k - l) - cos_mean(k + l));
      } else if (a_sine) {  // sin k cos l
        mean = 0.5 * (sin_mean(k + l) + sin_mean(k - l));
      } else {  // cos k sin l
        mean = 0.5 * (sin_mean(k + l) - sin_mean(k - l));
      }
      t(a, b) = (a == 0 ? 1.0 : 2.0) * mean;
    }
  }
  return t;
}

Eigen::MatrixXd FourierBasis::times_d1(const Eigen::MatrixXd& t) {
  Eigen::MatrixXd out(t.rows(), t.cols());
  out.col(0).setZero();
  for (Eigen::Index k = 1; 2 * k < t.cols(); ++k) {
    out.col(2 * k) = static_cast<double>(k) * t.col(2 * k - 1);
    out.col(2 * k - 1) = -static_cast<double>(k) * t.col(2 * k);
  }
  return out;
}

Eigen::MatrixXd FourierBasis::times_d2(const Eigen::MatrixXd& t) {
  Eigen::MatrixXd out(t.rows(), t.cols());
  out.col(0).setZero();
  for (Eigen::Index k = 1; 2 * k < t.cols(); ++k) {
    out.middleCols(2 * k - 1, 2) = -static_cast<double>(k * k) * t.middleCols(2 * k - 1, 2);
  }
  return out;
}

}  // namespace stallflutter
