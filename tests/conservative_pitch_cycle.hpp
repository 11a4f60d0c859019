#pragma once
// A conservative pitch oscillator: a typical section with no aerodynamic load at all (every
// ONERA coefficient zero), no static unbalance (plunge decoupled), no damping, omega_alpha = 10
// rad/s, b = 1 m; its time-domain run from theta(0) = A at rest; and HB-N on it: the family of cycles is fixed by holding the first sine harmonic b1 of theta and dropping the
// pitch cos-1 equation (identically zero for an odd solution); Newton on the rest with the
// analytic Jacobian. Shared by the Duffing (rig_structure_test.cpp) and freeplay tests.

#include <Eigen/Dense>

#include "harmonic/harmonic_balance_n.hpp"
#include "model/model_definition.hpp"
#include "simulation/time_simulation.hpp"

namespace stallflutter::testing {

inline ModelDefinition conservative_pitch_section() {
  ModelDefinition d;
  d.chord_m = 2.0;  // b = 1 m
  d.structure.kind = StructureKind::kTypicalSection;
  d.structure.section = TypicalSection{-0.5, 0.0, 0.5, 0.3, 100.0, 10.0, 0.0, 0.0};
  d.aero.lift = {0.0, 0.0, 0.0, 0.0};
  d.aero.moment = {0.0, 0.0, 0.0, 0.0};
  d.aero.lag = LagKind::kJones;
  d.aero.polar.kind = PolarDefinition::Kind::kLinear;
  return d;
}

/// The run from theta(0) = amplitude at rest (so the amplitude is exactly that) at 10 m/s, 20 s,
/// to 1e-10 relative, the Poincare section on q2.
inline SimulationSummary simulate_conservative_pitch(const ModelDefinition& d, IntegratorKind kind, double amplitude) {
  SimulationOptions o;
  o.integrator = kind;
  o.duration_s = 20.0;
  o.start_from_equilibrium = false;
  o.section_mode = 1;
  o.cvode.tolerances.relative = 1e-10;
  o.cvode.tolerances.absolute = 1e-12;
  o.alpha_limit_rad = 1.0;
  Disturbance dist;
  dist.q << 0.0, amplitude;
  return simulate(d, 10.0, dist, o);
}

struct ConservativePitchCycle {
  HbnSolution solution;
  double residual = 1.0;   ///< max |r_i| of the reduced equations at the last iterate
  double amplitude = 0.0;  ///< theta at psi = pi/2 (the odd series' maximum)
};

inline ConservativePitchCycle solve_conservative_pitch_cycle(const HarmonicBalanceN& hb, int harmonics, double b1,
                                                             double omega_guess, double speed, int max_iterations) {
  const Eigen::Index w = 2 * harmonics + 1;
  HbnSolution x;
  x.harmonics = harmonics;
  x.omega = omega_guess;
  x.q1 = x.q2 = x.cl2 = x.cm2 = FourierCoefficients::Zero(w);
  x.q2[2] = b1;
  Eigen::VectorXd v = hb.pack_unknowns(x);
  const Eigen::Index fixed = w + 2, dropped = w + 1, m = v.size();
  auto reduce_rows = [&](const Eigen::MatrixXd& a) {
    Eigen::MatrixXd r(m - 1, a.cols());
    r << a.topRows(dropped), a.bottomRows(m - dropped - 1);
    return r;
  };
  ConservativePitchCycle out;
  for (int it = 0; it < max_iterations && out.residual > 1e-14; ++it) {
    Eigen::VectorXd y(m + 1);
    y << v, speed;
    Eigen::VectorXd f;
    Eigen::MatrixXd j;
    hb.residual_with_speed(y, f, &j);
    Eigen::MatrixXd jr = reduce_rows(j.leftCols(m));
    Eigen::MatrixXd jc(m - 1, m - 1);
    jc << jr.leftCols(fixed), jr.rightCols(m - fixed - 1);
    const Eigen::VectorXd fr = reduce_rows(f);
    out.residual = fr.cwiseAbs().maxCoeff();
    const Eigen::VectorXd dz = jc.fullPivLu().solve(-fr);
    v.head(fixed) += dz.head(fixed);
    v.tail(m - fixed - 1) += dz.tail(m - fixed - 1);
  }
  out.solution = hb.unpack_unknowns(v);
  // Sum of (-1)^((n-1)/2) b_n over odd n.
  for (int n = 1; n <= harmonics; n += 2) out.amplitude += ((n / 2) % 2 == 0 ? 1.0 : -1.0) * out.solution.q2[2 * n];
  return out;
}

}  // namespace stallflutter::testing
