// AeroelasticSystem::jacobian (the closed-form d rhs / d y the Floquet computations use) against
// central differences of rhs, on the stall-flutter wing in stalled and attached regions, with
// polynomial springs and with pitch freeplay.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <span>
#include <string>
#include <vector>

#include "case_file.hpp"
#include "model/aeroelastic_system.hpp"

namespace stallflutter {
namespace {

const std::string kCases = std::string(STALLFLUTTER_SOURCE_DIR) + "/cases/";

/// Central differences with step h (1 + |y_i|).
Eigen::MatrixXd central(AeroelasticSystem& s, double tau, std::vector<double> y, double h0) {
  const std::size_t n = s.state_size();
  Eigen::MatrixXd j(n, n);
  std::vector<double> fp(n), fm(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double yi = y[i], h = h0 * (1.0 + std::abs(yi));
    y[i] = yi + h;
    s.rhs(tau, y, fp);
    y[i] = yi - h;
    s.rhs(tau, y, fm);
    y[i] = yi;
    for (std::size_t r = 0; r < n; ++r) j(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(i)) = (fp[r] - fm[r]) / (2 * h);
  }
  return j;
}

/// Central differences extrapolated (Richardson: (4 D(h/2) - D(h)) / 3) from h = 2e-4: the
/// truncation falls from h^2 |f'''| / 6 (the stall terms are polynomials of degree 6 in dCz,
/// f''' up to a few hundred) to O(h^4), the rounding stays about eps |f| / h = 1e-12: the
/// reference is good to about 1e-10 of the entries' scale.
Eigen::MatrixXd differenced(AeroelasticSystem& s, double tau, const std::vector<double>& y) {
  return (4.0 * central(s, tau, y, 1e-4) - central(s, tau, y, 2e-4)) / 3.0;
}

Eigen::MatrixXd closed_form(const AeroelasticSystem& s, double tau, const std::vector<double>& y) {
  const auto n = static_cast<Eigen::Index>(s.state_size());
  Eigen::MatrixXd j(n, n);
  s.jacobian(tau, y, std::span<double>(j.data(), static_cast<std::size_t>(n * n)));
  return j;
}

/// A state with every component nonzero: the steady state at q plus a spread of rates, lags and
/// stall parts, so that every term of every row takes part.
std::vector<double> busy_state(AeroelasticSystem& s, const Eigen::Vector2d& q) {
  std::vector<double> y = s.steady_state(q);
  for (std::size_t i = 2; i < y.size(); ++i) y[i] += 0.05 * std::sin(1.7 * static_cast<double>(i) + 0.3);
  s.set_regions_from_state(0.0, y);
  return y;
}

void expect_jacobians_agree(AeroelasticSystem& s, const std::vector<double>& y) {
  const Eigen::MatrixXd exact = closed_form(s, 0.0, y), fd = differenced(s, 0.0, y);
  const double scale = fd.cwiseAbs().maxCoeff();
  ASSERT_GT(scale, 0.0);
  for (Eigen::Index r = 0; r < exact.rows(); ++r) {
    for (Eigen::Index c = 0; c < exact.cols(); ++c) {
      EXPECT_NEAR(exact(r, c), fd(r, c), 1e-9 * scale) << "row " << r << ", column " << c;
    }
  }
}

TEST(AeroelasticJacobian, EqualsCentralDifferencesOfTheRightHandSideInEveryRegionOfTheStallFlutterWing) {
  const Case c = load_case(kCases + "stall-flutter-lco.toml");
  AeroelasticSystem s(c.model, 14.0);
  // q2 from attached flow to deep stall: the static deviation's regions on both sides of its nodes.
  int regions_seen = 0, last_region = -1;
  for (const double q2 : {-0.4, -0.2, 0.0, 0.1, 0.2, 0.4, 0.6}) {
    const std::vector<double> y = busy_state(s, Eigen::Vector2d(0.3, q2));
    if (s.region() != last_region) ++regions_seen;
    last_region = s.region();
    expect_jacobians_agree(s, y);
  }
  EXPECT_GE(regions_seen, 2);
}

TEST(AeroelasticJacobian, EqualsCentralDifferencesWithPolynomialSpringsAndWithFreeplay) {
  const Case springs = load_case(kCases + "typical-section-lee-price-wong.toml",
                                 {"structure.typical_section.pitch_c3_per_rad2=40",
                                  "structure.typical_section.plunge_c2=3"});
  AeroelasticSystem a(springs.model, 10.0);
  expect_jacobians_agree(a, busy_state(a, Eigen::Vector2d(0.02, 0.05)));
  const Case freeplay = load_case(kCases + "freeplay-section.toml");
  AeroelasticSystem b(freeplay.model, 10.0);
  for (const double q2 : {-0.02, 0.0, 0.02}) expect_jacobians_agree(b, busy_state(b, Eigen::Vector2d(0.0, q2)));
}

}  // namespace
}  // namespace stallflutter
