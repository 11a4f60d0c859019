#pragma once
/// @file
/// HB-N with the amplitude prescribed and the airspeed unknown, and the start of a limit-cycle
/// branch at the linear flutter (Hopf) point.
///
/// HarmonicBalanceN solves its 4 (2N + 1) equations at a fixed speed U for the Fourier
/// coefficients of q1, q2, CL2, CM2 and the reduced frequency k (in q2's a1 slot: the phase is
/// fixed by q2 = a0 + b1 sin psi + ...). Near a Hopf point that problem is ill posed: the branch
/// leaves the equilibrium almost vertically in U (dU/dA -> 0 as A -> 0), so at a fixed U close
/// to U_H there is a cycle of a large and poorly determined amplitude, or none. Exchanging the
/// roles of q2's b1 (the first-harmonic amplitude A of q2, prescribed) and U (unknown) gives a
/// square system again, well posed along the whole branch near the Hopf point:
///     r(v(A), U) = 0,   unknowns (v without q2's b1, U),
/// solved by the damped Newton (numerics/damped_newton.hpp) with the exact Jacobian of
/// HarmonicBalanceN::residual_with_speed minus the column of q2's b1.
///
/// The branch's start from the Hopf point: the flutter speed U_H and frequency from
/// find_flutter_speed, the flutter mode (the eigenvector of the equilibrium's linear state matrix
/// at U_H closest to i omega_H) scaled to q2 = A sin psi, the stall parts for that motion, then
/// the solve above from U_H. For a nonlinearity that grows smoothly with the amplitude (a
/// polynomial spring) the branch near U_H is U - U_H = O(A^2), so a small A starts within
/// Newton's reach of the flutter mode; a stall or freeplay nonlinearity that acts only past a
/// threshold needs A past it (below it the equilibrium at U_H is neutral: every A solves).
#include <string>

#include "harmonic/harmonic_balance_n.hpp"
#include "model/model_definition.hpp"

namespace stallflutter {

/// HB-N at q2's first-harmonic amplitude `q2_amplitude` (> 0, the b1 of q2 = a0 + b1 sin psi +
/// ..., modal units), from `guess` at `speed_guess_m_s` (> 0); its b1 of q2 is replaced by
/// q2_amplitude. The result is HarmonicBalanceN's at the speed found (speed_m_s), described
/// there; its termination says why it failed (kInvalidInput for a non-positive amplitude or
/// speed, kInvalidOptions for options HbnOptions::IsValid refuses).
HbnResult solve_hbn_at_amplitude(const ModelDefinition& definition, double speed_guess_m_s, const HbnSolution& guess,
                                 double q2_amplitude, const HbnOptions& options);

/// HB-N on the branch that leaves the equilibrium at the first linear flutter point in
/// [low_m_s, high_m_s] (find_flutter_speed's scan), at q2's first-harmonic amplitude
/// `q2_amplitude` (> 0): the flutter mode scaled to it, then solve_hbn_at_amplitude. Fails
/// (kInvalidInput, with find_flutter_speed's sentence) if there is no flutter point there.
HbnResult solve_hbn_from_hopf_point(const ModelDefinition& definition, double low_m_s, double high_m_s,
                                    double q2_amplitude, const HbnOptions& options);

}  // namespace stallflutter
