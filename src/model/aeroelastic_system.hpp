#pragma once
/// @file
/// The coupled ONERA-aerodynamics / two-mode-structure equations at one airspeed, as a
/// first-order system in the nondimensional time tau = U t / b.
///
/// State layout (all nondimensional, derivatives in tau), with P the number of lag poles:
///   q1, q2                 modal coordinates
///   q1', q2'               modal rates
///   Z[k][i] (P x 2)        generalised circulatory lag states: int (a0L H_i + 2 a0M Theta_i) z_k
///   zr[k] (P)              lag states of the reference station (for its CL, CM outputs)
///   CL2, CL2', CM2, CM2'   ONERA stall parts at the reference station
/// The linear aerodynamics is strip theory integrated with the mode shapes; the stall part is
/// evaluated from the angle of attack at the reference station and applied uniformly along the
/// span (the report's approximation). The accelerations enter the loads through the apparent
/// mass; they are solved for exactly in every call (a constant 2 x 2 system, pre-inverted).
///
/// The static deviation dCz is piecewise linear in alpha: the branch (region) is a member,
/// held fixed between events that locate the node crossings, so that the right-hand side is
/// smooth wherever the integrator evaluates it. Pitch freeplay (typical section,
/// model/freeplay.hpp) is handled the same way: its region (below / inside / above the gap) is
/// a second member, switched at the corner events kEventFreeplayBelow / kEventFreeplayAbove,
/// which exist only with a gap (event_count() is then kEventCountWithFreeplay). The vector field
/// is continuous across a corner (F is), so no state jumps and the saltation matrix there is the
/// identity: the corner events need no reset, only the restart.

#include <Eigen/Dense>
#include <cstdint>
#include <span>
#include <vector>

#include "numerics/ode_system.hpp"
#include "numerics/piecewise_ode_system.hpp"
#include "model/gust.hpp"
#include "model/lag_model.hpp"
#include "model/model_definition.hpp"
#include "model/static_deviation.hpp"
#include "model/structural_model.hpp"

namespace stallflutter {

/// Load and kinematics at the reference station.
struct StationOutputs {
  double alpha = 0.0;        ///< quarter-chord angle of attack (rad)
  double alpha_rate = 0.0;   ///< d alpha / d tau
  double theta = 0.0;        ///< pitch (rad), root angle included
  double h_elastic_axis = 0.0;  ///< plunge of the elastic axis / b (up)
  double cl = 0.0, cm = 0.0;    ///< total lift and quarter-chord moment coefficients
  double cl2 = 0.0, cm2 = 0.0;  ///< their stall parts
};

/// Event functions, in this order.
enum AeroelasticEvent : int {
  kEventNodeBelow = 0,   ///< alpha_ref - (node below the current region)
  kEventNodeAbove = 1,   ///< alpha_ref - (node above the current region)
  kEventSection = 2,     ///< Poincare section: rate of the section coordinate (max at -1 crossing)
  kEventAlphaLimit = 3,  ///< alpha_limit^2 - alpha_ref^2 (diverged at -1 crossing)
  kEventModalLimit = 4,  ///< modal_limit^2 - |q|^2 (diverged at -1 crossing)
  kEventCount = 5,
  // Only with pitch freeplay (after the others, so that their numbering holds):
  kEventFreeplayBelow = 5,  ///< q2 - (corner below the current freeplay region)
  kEventFreeplayAbove = 6,  ///< q2 - (corner above the current freeplay region)
  kEventCountWithFreeplay = 7,
};

class AeroelasticSystem final : public OdeSystem {
 public:
  /// `definition` must pass ModelDefinition::Validate; speed > 0.
  AeroelasticSystem(const ModelDefinition& definition, double speed_m_s);

  // OdeSystem
  [[nodiscard]] std::size_t state_size() const override { return size_; }
  bool rhs(double tau, std::span<const double> y, std::span<double> ydot) override;
  [[nodiscard]] std::size_t event_count() const override {
    return pitch_freeplay_ ? kEventCountWithFreeplay : kEventCount;
  }
  void events(double tau, std::span<const double> y, std::span<double> g) override;
  /// d rhs / d y at (tau, y) with the regions held, in closed form: n x n, column-major, into
  /// `jacobian` (n^2 values). Everything is linear in y but the polynomial springs and the stall
  /// oscillators' coefficients r1, r2, r3 (quadratic in dCz, which is linear in y on a region):
  /// their derivatives are written out. The Floquet computations use it instead of 2n
  /// differenced right-hand sides (stability/variational_block.hpp).
  void jacobian(double tau, std::span<const double> y, std::span<double> jacobian) const;
  /// The reference-station lags zr[k]: they feed only the outputs (no other derivative and no
  /// event uses them), and zr[k]' = -p_k zr[k] + c_k w. Their PiecewiseOdeSystem::PassiveState
  /// (index, rate -p_k per unit tau): the Floquet computations leave them out of the directions.
  [[nodiscard]] std::vector<PiecewiseOdeSystem::PassiveState> passive_states() const;

  // Layout
  [[nodiscard]] std::size_t lag_poles() const { return lag_.pole_count(); }
  [[nodiscard]] std::size_t index_q(int i) const { return static_cast<std::size_t>(i); }
  [[nodiscard]] std::size_t index_rate(int i) const { return 2 + static_cast<std::size_t>(i); }
  [[nodiscard]] std::size_t index_lag(std::size_t pole, int i) const { return 4 + 2 * pole + i; }
  [[nodiscard]] std::size_t index_reference_lag(std::size_t pole) const { return 4 + 2 * lag_poles() + pole; }
  [[nodiscard]] std::size_t index_cl2() const { return 4 + 3 * lag_poles(); }
  [[nodiscard]] std::size_t index_cm2() const { return index_cl2() + 2; }

  // Region of the static deviation held by the right-hand side.
  [[nodiscard]] int region() const { return region_; }
  void set_region(int region) {
    region_ = region;
    segment_ = deviation_.segment(region);
  }
  /// Region after an event of the node functions crossed in `direction`.
  void update_region_after_event(int event, int direction, double alpha_ref);

  // Pitch freeplay (structure().pitch_freeplay): the region of F held by the right-hand side
  // (0 below the gap, 1 inside, 2 above; Freeplay::region).
  [[nodiscard]] bool pitch_freeplay() const { return pitch_freeplay_; }
  [[nodiscard]] int freeplay_region() const { return freeplay_region_; }
  void set_freeplay_region(int region);
  /// The switch at a crossing of event `event` (kEventFreeplayBelow / Above) in `direction`,
  /// q2 = theta the elastic pitch there.
  void update_freeplay_region_after_event(int event, int direction, double theta);
  /// Both regions (dCz at alpha_ref, freeplay at q2) from the state at (tau, y): what every
  /// (re)start of an integration sets.
  void set_regions_from_state(double tau, std::span<const double> y);
  /// Switches the region of every region event (node or freeplay corner) that `directions`
  /// (the integrator's, per event function) says crossed; true if any did (a restart).
  bool switch_crossed_regions(std::span<const int> directions, double tau, std::span<const double> y);
  /// d g / d y of the freeplay corner events (g = q2 - corner: e_{q2}, exact), written into
  /// `gradient` (state_size()); d g / d tau is 0.
  void freeplay_event_gradient(std::span<double> gradient) const;

  void set_gust(const Gust& gust);
  /// Poincare section on the rate of modal coordinate `mode` (0 or 1).
  void set_section_mode(int mode) { section_mode_ = mode; }
  void set_limits(double alpha_limit_rad, double modal_limit) {
    alpha_limit_ = alpha_limit_rad;
    modal_limit_ = modal_limit;
  }

  /// Reference-station outputs at (tau, y); evaluates the accelerations internally.
  [[nodiscard]] StationOutputs outputs(double tau, std::span<const double> y) const;
  [[nodiscard]] double alpha_reference(double tau, std::span<const double> y) const;

  /// State at rest with modal displacement q (lags and
  /// stall parts at their steady values for the region of alpha there). Sets the region.
  std::vector<double> steady_state(const Eigen::Vector2d& q);

  /// State matrix of the unstalled (linear) system, dCz = 0: y' = A y + forcing. Assembled
  /// from the modal matrices directly, not by differencing rhs(). With a polynomial spring it
  /// is the linearisation about q = 0 (the linear stiffness K(U)); with pitch freeplay, the
  /// pitch stiffness of the freeplay region held (set_freeplay_region: 0 inside the gap).
  [[nodiscard]] Eigen::MatrixXd linear_state_matrix() const;
  /// The same linearised about the modal displacement q0 (an equilibrium): a polynomial spring's
  /// tangent stiffness there, K (1 + 2 c2 q0 + 3 c3 q0^2) per mode, instead of K.
  [[nodiscard]] Eigen::MatrixXd linear_state_matrix(const Eigen::Vector2d& q0) const;
  /// K(U) linearised about q0: K diag(1 + 2 c2 q0 + 3 c3 q0^2) with a polynomial spring, the
  /// pitch stiffness of the freeplay region held with freeplay; K(U) otherwise.
  [[nodiscard]] Eigen::Matrix2d tangent_stiffness(const Eigen::Vector2d& q0) const;

  // Quantities the static and linear analyses use.
  [[nodiscard]] const Eigen::Matrix2d& stiffness() const { return stiffness_; }  ///< K(U)
  /// Static aerodynamic stiffness int G Theta^T (generalised static load per q).
  [[nodiscard]] const Eigen::Matrix2d& static_aero_stiffness() const { return g_theta_; }
  [[nodiscard]] const Eigen::Vector2d& static_aero_forcing() const { return g_int_; }  ///< per rad of uniform alpha
  /// Frequency-domain pieces of the linear loads, Q_lin = [A_q + A_v s + A_a s^2] q + lag terms:
  [[nodiscard]] const Eigen::Matrix2d& apparent_mass() const { return apparent_mass_; }  ///< A_a
  [[nodiscard]] const Eigen::Matrix2d& aero_rate_matrix() const { return a_v_; }         ///< A_v
  [[nodiscard]] const Eigen::Matrix2d& aero_displacement_matrix() const { return a_q_; } ///< A_q
  /// Lag input per q' (G Theta - G H); per q it is static_aero_stiffness().
  [[nodiscard]] const Eigen::Matrix2d& lag_rate_input() const { return g_theta_minus_h_; }
  [[nodiscard]] const LagModel& lag() const { return lag_; }
  [[nodiscard]] const Eigen::Matrix2d& structural_damping() const { return damping_; }  ///< D(U)
  [[nodiscard]] const Eigen::Vector2d& stall_lift_vector() const { return lift_nl_; }
  [[nodiscard]] const Eigen::Vector2d& stall_moment_vector() const { return moment_nl_; }
  [[nodiscard]] const StructuralModel& structure() const { return structure_; }
  [[nodiscard]] const StaticDeviation& deviation() const { return deviation_; }
  [[nodiscard]] const OneraStallCoefficients& stall() const { return stall_; }
  [[nodiscard]] double root_angle() const { return root_angle_; }
  [[nodiscard]] double speed_m_s() const { return speed_; }
  [[nodiscard]] double semi_chord_m() const { return semi_chord_; }
  /// Seconds per unit of tau: t = tau * b / U.
  [[nodiscard]] double seconds_per_tau() const { return semi_chord_ / speed_; }
  [[nodiscard]] std::uint64_t rhs_evaluations() const { return rhs_calls_; }

 private:
  struct Derived;  // accelerations and intermediate quantities of one evaluation
  void evaluate(double tau, std::span<const double> y, Derived& out) const;
  [[nodiscard]] double uniform_alpha(double tau) const;       // root angle + gust
  [[nodiscard]] double uniform_alpha_rate(double tau) const;  // gust rate

  StructuralModel structure_;
  OneraLoadCoefficients lift_, moment_;
  LagModel lag_;
  OneraStallCoefficients stall_;
  StaticDeviation deviation_;
  double root_angle_ = 0.0, speed_ = 1.0, semi_chord_ = 1.0;
  std::size_t size_ = 0;
  int region_ = 0;
  StaticDeviation::Segment segment_;  // of region_
  int section_mode_ = 0;
  double alpha_limit_ = 1.0, modal_limit_ = 1e3;
  GustAngle gust_;

  Eigen::Matrix2d stiffness_, damping_, apparent_mass_, effective_mass_inverse_;
  Eigen::Matrix2d a_q_, a_v_;            // linear aero loads per q and per q'
  Eigen::Matrix2d g_theta_, g_theta_minus_h_;  // lag inputs per q and per q'
  Eigen::Vector2d g_int_;                // uniform-alpha load (steady) per rad
  Eigen::Vector2d s1_int_;               // apparent-mass load per uniform alpha'
  Eigen::Vector2d lift_nl_, moment_nl_;  // int H, 2 int Theta
  Eigen::Matrix2d acc_per_q_, acc_per_v_;  // (M - M_a)^-1 times the loads per input
  Eigen::Vector2d acc_per_alpha_u_, acc_per_alpha_u_rate_, acc_per_cl2_, acc_per_cm2_;
  bool nonlinear_stiffness_ = false;       // structure_.nonlinear_stiffness
  Eigen::Matrix2d acc_per_restoring_;      // (M - M_a)^-1 diag(K(U)): per unit c2 q^2 + c3 q^3
  bool pitch_freeplay_ = false;            // structure_.pitch_freeplay
  bool structural_branch_ = false;         // nonlinear_stiffness_ || pitch_freeplay_
  int freeplay_region_ = 1;
  // The freeplay's pitch force beyond the linear spring, K_22 (F(q2) - q2) = K_22 (slope - 1) q2
  // + K_22 offset on the region held, as accelerations: acc -= acc_per_restoring_.col(1) (this).
  double freeplay_extra_slope_ = 0.0, freeplay_extra_offset_ = 0.0;
  mutable std::uint64_t rhs_calls_ = 0;
};

}  // namespace stallflutter
