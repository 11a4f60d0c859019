#pragma once
/// @file
/// The report's harmonic balance (HB-1): one harmonic in the structure, the mean and first
/// harmonic of the break-point deviation dCz in closed form (its (2.41)-(2.43) with the partial,
/// no and full stall cases and the symmetric negative branch of Appendix 1), the stall
/// coefficients r1, r2, r3 frozen at the cycle-mean deviation dC0, Newton-Raphson.
///
/// The equations are those of the FLUTTER listing's FUNCV, written for the general modal model
/// of `AeroelasticSystem` (for the report's cantilever they reduce term by term to FUNCV; a test
/// keeps a transcription of FUNCV to prove it). Motion, in tau = U t / b:
///     q_i(tau) = q_i0 + q_is sin(k tau) + q_ic cos(k tau),   q2c = 0 fixes the phase.
/// Two formulations:
///  - amplitude prescribed (the report's): given q2s, unknowns q10, q20, q1s, q1c, the torsional
///    reduced frequency ka = omega_a b / U and k; then U = omega_a b / ka, f = U k / (2 pi b);
///  - speed prescribed: given U, unknowns q10, q20, q1s, q1c, q2s, k.
/// Newton (solve_damped_newton, with full-pivoting LU and up to 20 step halvings) uses an exact
/// Jacobian (complex step), a backtracking line search, and stops when both the residual and the
/// step are below their tolerances.

#include <array>
#include <numbers>
#include <string>
#include <vector>

#include "simulation/limit_cycle.hpp"
#include "model/aeroelastic_system.hpp"
#include "model/model_definition.hpp"

namespace stallflutter {

struct HarmonicBalanceOptions {
  int max_iterations = 50;            ///< Newton steps, >= 1
  double residual_tolerance = 1e-10;  ///< on max |F_i| (the equations as written: nondimensional), > 0
  double step_tolerance = 1e-10;      ///< on max |dx_i| / (1 + max |x_i|), > 0 (+inf: the residual alone)
  bool line_search = true;            ///< false: full Newton steps
  /// Evaluate the closed forms with the listing's constants (PI = 3.14159 and pi/2 written as
  /// 1.571), to reproduce its output digit for digit; off: exact pi.
  bool listing_constants = false;

  [[nodiscard]] bool IsValid(std::string* why) const;
};

enum class HbTermination {
  kConverged,
  kNoConvergence,     ///< max_iterations reached
  kSingularJacobian,
  kLineSearchFailed,  ///< no step along the Newton direction reduced the residual
  kTrivialSolution,   ///< converged to the static equilibrium (no oscillation)
  kNonphysical,       ///< converged to k <= 0 or ka <= 0
  kNonFinite,
  kInvalidInput,      ///< a prescribed amplitude or speed out of range
  kInvalidOptions,    ///< the options' IsValid refused them (the message says which field)
};
const char* to_string(HbTermination termination);

enum class DampedNewtonTermination;
/// HB-1's and HB-N's reading of how their Newton solve ended.
HbTermination hb_termination(DampedNewtonTermination termination);

/// Harmonic components (nondimensional modal coordinates) and frequencies.
struct Hb1State {
  double q10 = 0, q20 = 0, q1s = 0, q1c = 0, q2s = 0, q2c = 0;
  double reduced_frequency = 0;             ///< k = omega b / U
  double torsional_reduced_frequency = 0;   ///< ka = omega_a b / U
};

/// The HB-1 unknowns of a settled time-domain cycle: its means and first harmonics, the time
/// origin shifted so that q2c = 0 (torsional_reduced_frequency left 0: it needs the speed).
/// The start of HB-1 (ReportHarmonicBalance::state_from_limit_cycle) and of HB-N.
Hb1State hb1_state_of_cycle(const LimitCycle& cycle);

/// Where a harmonic-balance solution (HB-1 or HB-N) lies outside the model's validity: flags,
/// not failures (the solution solves its equations). Beyond the static divergence speed the
/// cycle oscillates about no static equilibrium (the structure's stiffness is exhausted); a mean
/// alpha past the alpha limit is one the time domain calls diverged.
struct HbSanity {
  bool beyond_divergence = false;      ///< speed above the static divergence speed
  bool mean_alpha_past_limit = false;  ///< |mean alpha_ref| above the alpha limit
  double divergence_speed_m_s = 0.0;   ///< +inf if there is no divergence
  double alpha_limit_deg = 0.0;

  [[nodiscard]] bool any() const { return beyond_divergence || mean_alpha_past_limit; }
  /// One sentence naming each flag with its numbers; empty if none is raised.
  [[nodiscard]] std::string warning(double speed_m_s, double alpha_mean_deg) const;
};
/// The flags of a solution at `speed_m_s` with mean reference alpha `alpha_mean_deg`.
HbSanity hb_sanity(double speed_m_s, double alpha_mean_deg, double divergence_speed_m_s, double alpha_limit_deg);

/// How a harmonic-balance solve ended, shared by HB-1 (Hb1Result) and HB-N (HbnResult).
struct HbSolveStatus {
  HbTermination termination = HbTermination::kInvalidInput;
  std::string message;  ///< one sentence: why it ended
  int iterations = 0;   ///< Newton steps taken
  double residual_norm = 0.0;
  double step_norm = 0.0;  ///< of the last step, relative to the unknowns

  [[nodiscard]] bool converged() const { return termination == HbTermination::kConverged; }
};

struct Hb1Result : HbSolveStatus {
  Hb1State state;
  double speed_m_s = 0.0;
  double frequency_hz = 0.0;
  double alpha_mean_deg = 0.0;       ///< at the reference station
  double alpha_amplitude_deg = 0.0;  ///< first harmonic at the reference station
  HbSanity sanity;                   ///< beyond divergence, mean alpha past the limit (describe)

  [[nodiscard]] std::string BriefReport() const;  ///< one line: termination and message
  [[nodiscard]] std::string FullReport() const;
};

/// Mean and sin(phi) component of the break-point deviation dCz for alpha = alpha0 + alpha_v
/// sin(phi) (the report's (2.41)-(2.42) plus the negative branch of its Appendix 1):
/// dCz ~ mean + first_sine sin(phi) (the deviation is single-valued in alpha, so there is no
/// cos(phi) term).
struct DeviationHarmonics {
  double mean = 0.0;
  double first_sine = 0.0;
};
DeviationHarmonics break_point_harmonics(double alpha0, double alpha_v, double stall_angle,
                                         double slope, bool listing_constants = false);

class ReportHarmonicBalance {
 public:
  /// Requires a break-point polar (the closed forms are for it). `alpha_limit_rad` is the bound
  /// on |mean alpha_ref| above which a solution is flagged (HbSanity; the time domain's
  /// SimulationOptions::alpha_limit_rad, 45 deg by default).
  explicit ReportHarmonicBalance(const ModelDefinition& definition, double alpha_limit_rad = std::numbers::pi / 4.0);

  /// FUNCV's six residuals, in its order: mean bending, mean torsion, bending sine, bending
  /// cosine, torsion sine, torsion cosine.
  [[nodiscard]] std::array<double, 6> residual(const Hb1State& state, bool listing_constants) const;

  [[nodiscard]] Hb1Result solve_amplitude(double q2s, const Hb1State& guess,
                                          const HarmonicBalanceOptions& options) const;
  [[nodiscard]] Hb1Result solve_speed(double speed_m_s, const Hb1State& guess,
                                      const HarmonicBalanceOptions& options) const;

  /// Amplitude sweep from `from` to `to` in `count` points, each started from the previous
  /// solution; a point that fails is approached again with the step halved (up to 8 times).
  /// With invalid options every point is the refusal (kInvalidOptions).
  [[nodiscard]] std::vector<Hb1Result> sweep_amplitudes(double from, double to, int count,
                                                        const Hb1State& guess,
                                                        const HarmonicBalanceOptions& options) const;

  /// Starting point from the linear flutter point (eigenvalues of the unstalled system): the
  /// flutter speed and frequency, the flutter mode scaled to q2s = amplitude, the static
  /// equilibrium of the root angle as the mean. Fails (converged() false) without a flutter point.
  [[nodiscard]] Hb1Result linear_flutter_guess(double amplitude) const;

  /// Starting point from the Hopf point of the static equilibrium, the branch's vanishing-
  /// amplitude limit: the first speed in [0.02, 40] b omega_a (flutter_scan_options' grid) at
  /// which an oscillatory root of the equilibrium's linearisation turns unstable. The
  /// linearisation is the full model's (stall states included, the equilibrium's region of the
  /// break-point polar: r's at the equilibrium's deviation, as HB-1 freezes them), by central
  /// differences of its right-hand side; its critical mode, scaled to q2s = amplitude, and the
  /// equilibrium give the state. Below stall it is linear_flutter_guess's point; past stall
  /// (the shipped example above 9.5 m/s) the unstalled flutter point is not on the branch.
  /// Fails (converged() false) without a Hopf point or an equilibrium.
  [[nodiscard]] Hb1Result hopf_point_guess(double amplitude) const;

  /// HB-1 at the prescribed amplitude q2s on the branch born at the Hopf point (hopf_point_guess):
  /// the first solve at an amplitude small enough that alpha stays within half its margin to
  /// the stall angle (where HB-1 is the linearisation, so Newton starts at its solution), then
  /// continuation in amplitude, steps growing by kHopfContinuationRatio, each solve started from
  /// the previous solution and its step halved on failure (up to 8 times). If there is no Hopf
  /// point, a cold start from linear_flutter_guess. The message says how the amplitude was reached.
  [[nodiscard]] Hb1Result solve_amplitude_from_hopf_point(double q2s, const HarmonicBalanceOptions& options) const;
  static constexpr double kHopfContinuationRatio = 1.5;

  /// Starting point from a settled time-domain cycle at `speed_m_s`: its means and first
  /// harmonics, the time origin shifted so that q2c = 0.
  [[nodiscard]] Hb1State state_from_limit_cycle(const LimitCycle& cycle, double speed_m_s) const;

  /// Fills speed, frequency, the angle of attack and the sanity flags of a state.
  void describe(Hb1Result& result) const;

 private:
  template <class T>
  void evaluate(const std::array<T, 8>& v, bool listing_constants, std::array<T, 6>& f) const;
  Hb1Result solve(std::array<double, 8> v, const std::array<int, 6>& unknowns,
                  const HarmonicBalanceOptions& options) const;
  /// Solves at `target` from the solution `start` at amplitude `at`, halving the step on
  /// failure (up to 8 times); `start` and `at` follow the converged solves.
  Hb1Result approach(double target, double& at, Hb1State& start, const HarmonicBalanceOptions& options) const;

  ModelDefinition definition_;
  AeroelasticSystem system_;  // at 1 m/s: its U-independent matrices
  double omega_a_ = 1.0, semi_chord_ = 1.0;
  double divergence_speed_m_s_ = 0.0, alpha_limit_rad_ = 0.0;
};

}  // namespace stallflutter
