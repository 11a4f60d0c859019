#pragma once
/// @file
/// Gauss-Legendre quadrature on an interval: composite, for the mode integrals; an n-point
/// rule, for the span stations of strip theory.

#include <functional>
#include <vector>

namespace stallflutter {

/// Integrates f over [a, b] with composite Gauss-Legendre quadrature: `panels` panels of
/// 10 nodes each. For the smooth mode shapes here, 8 panels reach machine precision.
double integrate(const std::function<double(double)>& f, double a, double b, int panels = 8);

/// The most points gauss_legendre_rule builds (its Newton iteration and the O(n^2) work stay
/// accurate and cheap far beyond the stations a wing needs).
inline constexpr int kMaxGaussLegendrePoints = 1000;

/// An n-point rule: sum_i weights[i] f(nodes[i]) approximates int_a^b f.
struct QuadratureRule {
  std::vector<double> nodes;    ///< ascending, inside (a, b)
  std::vector<double> weights;  ///< positive, summing to b - a
};

/// The n-point Gauss-Legendre rule on [a, b] (exact for polynomials of degree 2n - 1), for
/// 1 <= n <= kMaxGaussLegendrePoints and a < b finite; empty otherwise. Nodes are the roots of
/// the Legendre polynomial P_n, found by Newton's method from Tricomi's approximation
/// cos(pi (i - 1/4) / (n + 1/2)); weights 2 / ((1 - x^2) P_n'(x)^2). Both to a few ulp.
QuadratureRule gauss_legendre_rule(int n, double a, double b);

}  // namespace stallflutter
