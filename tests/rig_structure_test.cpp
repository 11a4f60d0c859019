// The polynomial springs, the SI typical section, the linear polar and the Bristol rig cases
// (issue 12): against closed forms, quadrature and the rig model's own equations.

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <string>

#include <Eigen/Dense>

#include "case_file.hpp"
#include "conservative_pitch_cycle.hpp"
#include "harmonic/harmonic_balance_n.hpp"
#include "model/aeroelastic_system.hpp"
#include "model/lag_model.hpp"
#include "model/linear_stability.hpp"
#include "model/model_definition.hpp"
#include "model/pk_method.hpp"
#include "model/static_equilibrium.hpp"
#include "numerics/quadrature.hpp"
#include "simulation/time_simulation.hpp"

namespace stallflutter {
namespace {

constexpr double kPi = std::numbers::pi;

Case bristol(int model) {
  return load_case(std::string(STALLFLUTTER_SOURCE_DIR) + "/cases/bristol-rig-model-" + std::to_string(model) +
                   ".toml");
}

// A pitch-only Duffing oscillator: no aerodynamic load at all (every ONERA coefficient zero),
// no static unbalance (plunge decoupled), no damping: theta'' + w^2 (theta + c3 theta^3) = 0.
ModelDefinition duffing_section(double c3) {
  ModelDefinition d = testing::conservative_pitch_section();
  d.structure.section.pitch_c3_per_rad2 = c3;
  return d;
}

// The exact period of x'' + w^2 (x + c3 x^3) = 0 at amplitude A, from energy conservation:
// T = 4 int_0^A dx / sqrt(2 (V(A) - V(x))), V = w^2 (x^2/2 + c3 x^4/4). With x = A sin(phi),
// V(A) - V(x) = w^2 A^2 cos^2(phi) [1/2 + c3 A^2 (1 + sin^2 phi) / 4], so
// T = (4 / w) int_0^{pi/2} dphi / sqrt(1 + c3 A^2 (1 + sin^2 phi) / 2): a smooth integrand.
double duffing_period(double omega, double c3, double amplitude) {
  const double e = c3 * amplitude * amplitude;
  return 4.0 / omega *
         integrate([&](double phi) { return 1.0 / std::sqrt(1.0 + 0.5 * e * (1.0 + std::sin(phi) * std::sin(phi))); },
                   0.0, 0.5 * kPi);
}

TEST(RigStructure, TheSiSectionResolvesToTheHandComputedGroups) {
  // Bristol model 1, per metre of span, b = 0.15 m, rho = 1.204 kg/m^3 (by calculator):
  //   mu = 5.3 / (pi 1.204 0.0225) = 62.27547, m_T / m_w = 16.9 / 5.3 = 3.188679,
  //   r_alpha = sqrt(0.1724 / (5.3 0.0225)) = 1.202374, omega_alpha = sqrt(54.1162 / 0.1724)
  //   = 17.71720 rad/s, omega_h = sqrt(3529.4 / 16.9) = 14.45131 rad/s,
  //   zeta_alpha = 0.5628 / (2 0.1724 17.71720) = 0.0921280, zeta_h = 14.5756 / (2 16.9 14.45131)
  //   = 0.0298403, c2 = 751.6 / 54.1162 = 13.88863 /rad, c3 = 5006.7 / 54.1162 = 92.51758 /rad^2.
  const Case c = bristol(1);
  ASSERT_TRUE(c.model.structure.section_si.has_value());
  const TypicalSection t = c.model.typical_section();
  EXPECT_NEAR(t.mass_ratio_mu, 62.27547, 1e-5);
  EXPECT_NEAR(t.heave_mass_ratio, 3.188679, 1e-6);
  EXPECT_NEAR(t.radius_of_gyration_r_alpha, 1.202374, 1e-6);
  EXPECT_NEAR(t.pitch_frequency_rad_s, 17.71720, 1e-5);
  EXPECT_NEAR(t.frequency_ratio * t.pitch_frequency_rad_s, 14.45131, 1e-5);
  EXPECT_NEAR(t.pitch_damping_ratio, 0.0921280, 1e-7);
  EXPECT_NEAR(t.plunge_damping_ratio, 0.0298403, 1e-7);
  EXPECT_NEAR(t.pitch_c2_per_rad, 13.88863, 1e-5);
  EXPECT_NEAR(t.pitch_c3_per_rad2, 92.51758, 1e-5);
  EXPECT_EQ(t.plunge_c2, 0.0);
  EXPECT_EQ(c.model.aero.polar.kind, PolarDefinition::Kind::kLinear);
}

TEST(RigStructure, TheSpanDividesMassesAndStiffnessesAlike) {
  // Twice the span with twice the rig: the same section per metre.
  TypicalSectionSi si;
  si.pitch_inertia_kg_m2 = 0.2;
  si.wing_mass_kg = 5.0;
  si.heave_mass_kg = 12.0;
  si.plunge_stiffness_n_m = 3000.0;
  si.pitch_stiffness_n_m_rad = 50.0;
  si.plunge_stiffness2_n_m2 = 1e4;
  si.plunge_stiffness3_n_m3 = 1e6;
  si.plunge_damping_n_s_m = 10.0;
  TypicalSectionSi twice = si;
  twice.span_m = 2.0;
  for (double* v : {&twice.pitch_inertia_kg_m2, &twice.wing_mass_kg, &twice.heave_mass_kg, &twice.plunge_stiffness_n_m,
                    &twice.pitch_stiffness_n_m_rad, &twice.plunge_stiffness2_n_m2, &twice.plunge_stiffness3_n_m3}) {
    *v *= 2.0;
  }
  twice.plunge_damping_n_s_m = 20.0;
  const TypicalSection a = resolve_typical_section(si, 0.1, 1.2), b = resolve_typical_section(twice, 0.1, 1.2);
  EXPECT_NEAR(a.mass_ratio_mu, b.mass_ratio_mu, 1e-12 * a.mass_ratio_mu);
  EXPECT_NEAR(a.plunge_damping_ratio, b.plunge_damping_ratio, 1e-15);
  // The plunge polynomial per h / b: c2_h = k_h2 b / k_h, c3_h = k_h3 b^2 / k_h.
  EXPECT_NEAR(a.plunge_c2, 1e4 * 0.1 / 3000.0, 1e-15);
  EXPECT_NEAR(a.plunge_c3, 1e6 * 0.01 / 3000.0, 1e-14);
  EXPECT_NEAR(b.plunge_c3, a.plunge_c3, 1e-14);
}

TEST(RigStructure, BadStructuralInputIsRefusedNamingTheKey) {
  ModelDefinition d = bristol(1).model;
  std::string why, key;
  d.structure.section_si->plunge_stiffness_n_m = 0.0;
  EXPECT_FALSE(d.Validate(&why, &key));
  EXPECT_EQ(key, "structure.typical_section.plunge_stiffness_n_m") << why;
  d = bristol(1).model;
  d.structure.section_si->heave_mass_kg = 5.0;  // below the wing's 5.3 kg
  EXPECT_FALSE(d.Validate(&why, &key));
  EXPECT_EQ(key, "structure.typical_section.heave_mass_kg") << why;
  EXPECT_NE(why.find("wing_mass_kg = 5.3"), std::string::npos) << why;
  d = bristol(1).model;
  d.structure.section_si->pitch_stiffness_n_m_rad = -1.0;
  EXPECT_FALSE(d.Validate(&why, &key));
  EXPECT_EQ(key, "structure.typical_section.pitch_stiffness_n_m_rad") << why;
  ModelDefinition n = duffing_section(1.0);
  n.structure.section.heave_mass_ratio = 0.5;
  EXPECT_FALSE(n.Validate(&why, &key));
  EXPECT_EQ(key, "structure.typical_section.heave_mass_ratio") << why;
}

TEST(RigStructure, TheCaseReaderRefusesBothFormsTogether) {
  const std::string path = std::string(STALLFLUTTER_SOURCE_DIR) + "/cases/bristol-rig-model-1.toml";
  try {
    (void)load_case(path, {"structure.typical_section.mass_ratio_mu=50"});
    ADD_FAILURE() << "loaded with both forms";
  } catch (const CaseError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("structure.typical_section.mass_ratio_mu"), std::string::npos) << m;
    EXPECT_NE(m.find("one form or the other"), std::string::npos) << m;
  }
  try {
    (void)load_case(path, {"structure.typical_section.pitch_damping_ratio=0.1"});
    ADD_FAILURE() << "loaded with a damper and a damping ratio";
  } catch (const CaseError& e) {
    EXPECT_NE(std::string(e.what()).find("structure.typical_section.pitch_damping_n_m_s_rad"), std::string::npos)
        << e.what();
  }
}

TEST(RigStructure, TheTimeDomainDuffingPeriodIsTheEnergyIntegrals) {
  // theta(0) = A at rest: amplitude A exactly. c3 A^2 = 0.4, far from the backbone's small
  // amplitudes; the period is measured between Poincare crossings located to the integrator's
  // tolerance (1e-10 relative), so 1e-6 relative covers it with margin. On every backend.
  const double c3 = 10.0, amplitude = 0.2;
  const ModelDefinition d = duffing_section(c3);
  for (const IntegratorKind kind : {IntegratorKind::kCvode, IntegratorKind::kDopri5, IntegratorKind::kFehlberg78}) {
    SCOPED_TRACE(to_string(kind));
    const SimulationSummary s = testing::simulate_conservative_pitch(d, kind, amplitude);
    ASSERT_EQ(s.outcome, Outcome::kLimitCycle) << s.BriefReport();
    const double period = duffing_period(10.0, c3, amplitude);
    EXPECT_NEAR(s.cycle.period_s, period, 1e-6 * period);
    EXPECT_NEAR(s.cycle.q2.half_range, amplitude, 1e-6);
  }
}

TEST(RigStructure, HarmonicBalanceFollowsTheDuffingBackbone) {
  // HB-N on the conservative Duffing oscillator: the family of cycles is fixed by holding the
  // first sine harmonic b1 of theta and dropping the pitch cos-1 equation (identically zero for
  // an odd solution). The exact solution is a Jacobi elliptic function whose odd harmonics
  // 2k + 1 fall like q^k, q ~ m / 16 the nome of m = c3 A^2 / (2 (1 + c3 A^2)): q ~ 0.009 at
  // c3 A^2 = 0.4, so with N = 9 the first harmonic left out is ~q^5 ~ 1e-10 of the first (N = 7
  // left 2e-9 in the frequency): within the 1e-9 relative tolerance on the frequency.
  // The analytic Jacobian of the restoring term drives the Newton iteration, so quadratic
  // convergence in a few steps also checks it.
  const double c3 = 10.0, omega_alpha = 10.0, speed = 10.0, b = 1.0;
  const ModelDefinition d = duffing_section(c3);
  HbnOptions options;
  options.harmonics = 9;
  const HarmonicBalanceN hb(d, speed, options);
  ASSERT_TRUE(hb.valid(nullptr));
  for (const double b1 : {0.01, 0.1, 0.2}) {
    const testing::ConservativePitchCycle c =
        testing::solve_conservative_pitch_cycle(hb, 9, b1, omega_alpha * b / speed, speed, 30);
    ASSERT_LT(c.residual, 1e-12) << "b1 = " << b1;
    const HbnSolution& s = c.solution;
    const double amplitude = c.amplitude;
    const double exact_omega = 2.0 * kPi / duffing_period(omega_alpha, c3, amplitude) * b / speed;
    EXPECT_NEAR(s.omega, exact_omega, 1e-9 * exact_omega) << "b1 = " << b1;
    if (b1 == 0.01) {
      // The classical first-order backbone w^2 = w0^2 (1 + 3/4 c3 A^2): its error in w is
      // -3/256 (c3 A^2)^2 relative (the exact series is 1 + 3/8 e - 21/256 e^2, the formula's
      // 1 + 3/8 e - 9/128 e^2), here 1.2e-8 at e = 1e-3: 3e-8 allows for it.
      const double backbone = omega_alpha * std::sqrt(1.0 + 0.75 * c3 * amplitude * amplitude) * b / speed;
      EXPECT_NEAR(s.omega, backbone, 3e-8 * backbone);
    }
  }
}

TEST(RigStructure, TheRestoringTermsAnalyticJacobianIsTheComplexStepOne) {
  ModelDefinition d = bristol(1).model;
  d.structure.section_si->plunge_stiffness2_n_m2 = 2e4;
  d.structure.section_si->plunge_stiffness3_n_m3 = 3e6;
  HbnOptions options;
  options.harmonics = 3;
  const HarmonicBalanceN hb(d, 16.0, options);
  ASSERT_TRUE(hb.valid(nullptr));
  HbnSolution x;
  x.harmonics = 3;
  x.omega = 0.14;
  x.q1 = x.q2 = x.cl2 = x.cm2 = FourierCoefficients::Zero(7);
  x.q1 << 0.01, 0.05, -0.03, 0.01, 0.002, -0.001, 0.0005;
  x.q2 << 0.02, 0.0, 0.06, 0.01, -0.004, 0.002, 0.001;
  const Eigen::VectorXd v = hb.pack_unknowns(x);
  const double b_over_u = 0.15 / 16.0;
  const Eigen::MatrixXd analytic = hb.jacobian(v, b_over_u), reference = hb.complex_step_jacobian(v, b_over_u);
  // Both exact to rounding: the complex step has no truncation error.
  EXPECT_LT((analytic - reference).cwiseAbs().maxCoeff(), 1e-10 * (1.0 + reference.cwiseAbs().maxCoeff()));
}

TEST(RigStructure, TheStaticEquilibriumSolvesTheCubicSpring) {
  // A root angle on the Duffing section with a lift slope: K (theta + c3 theta^3) balances
  // the static moment. Checked by the equation itself, at the returned q.
  ModelDefinition d = duffing_section(50.0);
  d.aero.lift.a0 = 2.0 * kPi;
  d.structure.section.elastic_axis_a_h = 0.2;  // axis aft of the quarter chord: lift twists nose-up
  d.structure.section.mass_ratio_mu = 2.0;
  d.root_angle_rad = 0.1;
  const AeroelasticSystem system(d, 20.0);
  const StaticEquilibrium eq = solve_static_equilibrium(system, 1.0);
  ASSERT_TRUE(eq.found()) << eq.BriefReport();
  const Eigen::Vector2d r = (system.stiffness() - system.static_aero_stiffness()) * eq.q +
                            system.stiffness().diagonal().cwiseProduct(Eigen::Vector2d(0.0, 50.0 * std::pow(eq.q[1], 3))) -
                            system.static_aero_forcing() * d.root_angle_rad;
  EXPECT_LT(r.cwiseAbs().maxCoeff(), 1e-12 * system.stiffness().cwiseAbs().maxCoeff());
  EXPECT_GT(std::abs(eq.q[1]), 1e-3);  // a real twist, so that the cubic matters
}

// model.jl's linear equations (unsteady_model!, N = 0) at U: states (h, alpha, w) and rates,
// M v'' + D v' + K v = 0, written out here from its matrices, h positive down.
Eigen::MatrixXd model_jl_state_matrix(double U, double I_a, double c_a, double c_h, double k_a, double k_h,
                                      double x_a) {
  const double b = 0.15, a = -0.5, rho = 1.204, m_w = 5.3, m_T = 16.9;
  const double c0 = 1, c1 = 0.165, c2 = 0.0455, c3 = 0.335, c4 = 0.3, p = c0 - c1 - c3;
  Eigen::Matrix3d M, D, K;
  M << m_T + kPi * rho * b * b, m_w * x_a * b - a * kPi * rho * b * b * b, 0,
      m_w * x_a * b - a * kPi * rho * b * b * b, I_a + kPi * (1.0 / 8 + a * a) * rho * std::pow(b, 4), 0, 0, 0, 1;
  D << c_h + 2 * kPi * rho * b * U * p, (1 + p * (1 - 2 * a)) * kPi * rho * b * b * U,
      2 * kPi * rho * U * U * b * (c1 * c2 + c3 * c4), -2 * kPi * (a + 0.5) * rho * b * b * p * U,
      c_a + (0.5 - a) * (1 - p * (1 + 2 * a)) * kPi * rho * b * b * b * U,
      -2 * kPi * rho * b * b * U * U * (a + 0.5) * (c1 * c2 + c3 * c4), -1 / b, a - 0.5, (c2 + c4) * U / b;
  K << k_h, 2 * kPi * rho * b * U * U * p, 2 * kPi * rho * U * U * U * c2 * c4 * (c1 + c3), 0,
      k_a - 2 * kPi * (0.5 + a) * rho * p * b * b * U * U, -2 * kPi * rho * b * U * U * U * (a + 0.5) * c2 * c4 * (c1 + c3),
      0, -U / b, c2 * c4 * U * U / (b * b);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(6, 6);
  A.topRightCorner(3, 3).setIdentity();
  const Eigen::Matrix3d Mi = M.inverse();
  A.bottomLeftCorner(3, 3) = -Mi * K;
  A.bottomRightCorner(3, 3) = -Mi * D;
  return A;
}

double max_growth(const Eigen::MatrixXd& a, double* frequency_hz) {
  const Eigen::EigenSolver<Eigen::MatrixXd> eig(a);
  double best = -1e300;
  for (Eigen::Index i = 0; i < eig.eigenvalues().size(); ++i) {
    const std::complex<double> l = eig.eigenvalues()[i];
    if (l.imag() > 1e-6 && l.real() > best) {
      best = l.real();
      if (frequency_hz != nullptr) *frequency_hz = l.imag() / (2.0 * kPi);
    }
  }
  return best;
}

TEST(RigStructure, TheBristolFlutterSpeedIsThatOfTheRigModelsOwnEquations) {
  // Model 1 and 2: our eigenvalue flutter speed against bisection on the eigenvalues of
  // model.jl's matrices, and p-k with Jones' C(ik) (exact at the flutter point, where p = ik).
  // All three solve the same linear equations, so they agree to the bisections' tolerances
  // (1e-12 here, 1e-10 for p-k, the default of find_flutter_speed ~1e-12): 1e-8 relative.
  struct Rig {
    int model;
    double I_a, c_a, c_h, k_a, k_h, x_a;
  };
  for (const Rig& r : {Rig{1, 0.1724, 0.5628, 14.5756, 54.1162, 3529.4, 0.24},
                       Rig{2, 0.1726, 1.0338, 15.4430, 60.291, 3317.8, 0.234}}) {
    double lo = 5.0, hi = 60.0;
    ASSERT_LT(max_growth(model_jl_state_matrix(lo, r.I_a, r.c_a, r.c_h, r.k_a, r.k_h, r.x_a), nullptr), 0.0);
    ASSERT_GT(max_growth(model_jl_state_matrix(hi, r.I_a, r.c_a, r.c_h, r.k_a, r.k_h, r.x_a), nullptr), 0.0);
    while (hi - lo > 1e-12 * hi) {
      const double mid = 0.5 * (lo + hi);
      (max_growth(model_jl_state_matrix(mid, r.I_a, r.c_a, r.c_h, r.k_a, r.k_h, r.x_a), nullptr) < 0.0 ? lo : hi) = mid;
    }
    double f_jl = 0.0;
    (void)max_growth(model_jl_state_matrix(lo, r.I_a, r.c_a, r.c_h, r.k_a, r.k_h, r.x_a), &f_jl);
    const ModelDefinition d = bristol(r.model).model;
    const FlutterSearch eig = find_flutter_speed(d, 5.0, 60.0);
    ASSERT_TRUE(eig.found()) << eig.BriefReport();
    EXPECT_NEAR(eig.speed_m_s, lo, 1e-8 * lo) << "model " << r.model;
    EXPECT_NEAR(eig.frequency_hz, f_jl, 1e-6 * f_jl) << "model " << r.model;
    const LagModel jones = LagModel::jones();
    const PkFlutter pk = pk_flutter(d, 5.0, 60.0, {.relative_tolerance = 1e-10},
                                    [&](double k) { return jones.at_reduced_frequency(k); });
    ASSERT_TRUE(pk.found()) << pk.BriefReport();
    EXPECT_NEAR(pk.speed_m_s, lo, 1e-8 * lo) << "model " << r.model;
  }
}

TEST(RigStructure, TheLinearPolarDrivesNoStallState) {
  // dCz = 0: from rest with a pitch disturbance the stall states stay exactly zero.
  const ModelDefinition d = bristol(1).model;
  AeroelasticSystem system(d, 15.0);
  std::vector<double> y(system.state_size(), 0.0), ydot(system.state_size());
  y[1] = 0.3;  // 17 deg: past any break point a stalling polar would have
  y[3] = 0.1;
  ASSERT_TRUE(system.rhs(0.0, y, ydot));
  for (std::size_t i = system.index_cl2(); i < system.state_size(); ++i) EXPECT_EQ(ydot[i], 0.0) << i;
}

}  // namespace
}  // namespace stallflutter
