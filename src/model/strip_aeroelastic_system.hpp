#pragma once
/// @file
/// The ONERA aerodynamics at N span stations coupled to n structural modes (issue 11; docs/model.md
/// section 4.1): strip theory with the stall at every station, as a first-order system in the
/// nondimensional time tau = U t / b.
///
/// At station s (StripStructure: H_s, Theta_s, weight w_s, chord ratio rho_s = b_s / b), with
/// alpha_u = theta_R + alpha_g(tau), the ONERA model in the station's own time tau / rho_s:
///     alpha_s = alpha_u + Theta_s . q - H_s . q'          (quarter-chord angle of attack)
///     w_s     = alpha_s + rho_s Theta_s . q'              (three-quarter-chord downwash)
///     Cz_s    = s1z rho_s alpha_s' + s2z rho_s^2 Theta_s . q'' + s3z rho_s Theta_s . q'
///               + a0z [lam2 w_s + sum_k z_ks] + Cz2_s,     rho_s z_ks' = -p_k z_ks + c_k w_s
///     rho_s^2 Cz2_s'' + rho_s r1 Cz2_s' + r2 Cz2_s = -r2 dCz(alpha_s) - rho_s r3 dCz'(alpha_s)
///                                                         (lift and moment; dCz' = dCz_alpha alpha_s')
///     M q'' + D q' + K q = sum_s w_s [rho_s H_s CL_s + 2 rho_s^2 Theta_s CM_s].
/// The accelerations enter the loads through the apparent mass A_a = sum_s sum_z W_zs
/// (-s1z rho_s H_s + s2z rho_s^2 Theta_s)^T (W_L = w rho H, W_M = 2 w rho^2 Theta;
/// strip_apparent_mass), constant: (M - A_a) is factored once and
/// q'' is exact in every call. Each station holds its own region of the piecewise-linear dCz, so
/// stall can begin at one station and spread.
///
/// State layout (nondimensional), P the lag poles:
///     q (n), q' (n), z[s][k] (N x P, station-major), then per station CL2, CL2', CM2, CM2' (4 N).
/// Events: for each station s, 2 s: alpha_s - (node below its region), 2 s + 1: alpha_s - (node
/// above); then 2 N: the rate of the section mode (Poincare section, maxima at -1 crossings);
/// 2 N + 1: alpha_limit^2 - max_s alpha_s^2; 2 N + 2: modal_limit^2 - |q|^2 (both diverged at a
/// -1 crossing). rhs() costs O(n N + n^2) and allocates nothing.

#include <Eigen/Dense>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "model/aeroelastic_system.hpp"  // StationOutputs
#include "model/gust.hpp"
#include "model/lag_model.hpp"
#include "model/model_definition.hpp"
#include "model/onera_coefficients.hpp"
#include "model/static_deviation.hpp"
#include "model/static_equilibrium.hpp"  // StallOnset
#include "model/strip_structure.hpp"
#include "numerics/piecewise_ode_system.hpp"

namespace stallflutter {

/// Loads and kinematics at one station (as StationOutputs of the reference-station model).
struct StripStationOutputs {
  double alpha = 0.0;       ///< quarter-chord angle of attack (rad)
  double alpha_rate = 0.0;  ///< d alpha / d tau
  double cl = 0.0, cm = 0.0;    ///< total lift and quarter-chord moment coefficients
  double cl2 = 0.0, cm2 = 0.0;  ///< their stall parts
  bool stalled = false;     ///< alpha outside the region of dCz = 0 that contains 0 (past a node)
};

class StripAeroelasticSystem final : public PiecewiseOdeSystem {
 public:
  /// `structure` must pass StripStructure::Validate and `aero` the aerodynamic rules of
  /// ModelDefinition::Validate; speed > 0. The stall part uses the polar of `aero` at every station.
  StripAeroelasticSystem(const StripStructure& structure, const AerodynamicsDefinition& aero, double root_angle_rad,
                         double speed_m_s);

  // OdeSystem
  [[nodiscard]] std::size_t state_size() const override { return size_; }
  bool rhs(double tau, std::span<const double> y, std::span<double> ydot) override;
  [[nodiscard]] std::size_t event_count() const override { return 2 * stations_ + 3; }
  void events(double tau, std::span<const double> y, std::span<double> g) override;
  // PiecewiseOdeSystem: a node event switches its station's region; the gradient of alpha_s is exact.
  void cross(std::size_t event, int direction, double tau, std::span<const double> y) override;
  double switching_gradient(double tau, std::span<const double> y, std::size_t k, std::span<double> gradient) override;

  // Layout
  [[nodiscard]] int modes() const { return static_cast<int>(n_); }
  [[nodiscard]] int stations() const { return static_cast<int>(stations_); }
  [[nodiscard]] std::size_t lag_poles() const { return lag_.pole_count(); }
  [[nodiscard]] std::size_t index_q(std::size_t k) const { return k; }
  [[nodiscard]] std::size_t index_rate(std::size_t k) const { return n_ + k; }
  [[nodiscard]] std::size_t index_lag(std::size_t station, std::size_t pole) const {
    return 2 * n_ + station * lag_poles() + pole;
  }
  [[nodiscard]] std::size_t index_cl2(std::size_t station) const { return stall_base_ + 4 * station; }
  [[nodiscard]] std::size_t index_cm2(std::size_t station) const { return stall_base_ + 4 * station + 2; }
  [[nodiscard]] std::size_t event_section() const { return 2 * stations_; }
  [[nodiscard]] std::size_t event_alpha_limit() const { return 2 * stations_ + 1; }
  [[nodiscard]] std::size_t event_modal_limit() const { return 2 * stations_ + 2; }

  [[nodiscard]] const std::vector<int>& regions() const { return regions_; }
  void set_regions_from_state(double tau, std::span<const double> y);
  void set_section_mode(std::size_t mode) { section_mode_ = mode; }
  void set_limits(double alpha_limit_rad, double modal_limit) {
    alpha_limit_ = alpha_limit_rad;
    modal_limit_ = modal_limit;
  }
  void set_gust(const Gust& gust);

  /// The state at rest with modal displacement q: lags at their steady values, stall parts at
  /// -dCz of each station's alpha; sets the regions.
  std::vector<double> steady_state(const Eigen::VectorXd& q);

  /// alpha_s at (tau, y), all stations (no accelerations needed).
  void station_alphas(double tau, std::span<const double> y, std::span<double> alpha) const;
  /// Every station's outputs at (tau, y); out.size() == stations().
  void station_outputs(double tau, std::span<const double> y, std::span<StripStationOutputs> out) const;

  /// The station whose kinematics and loads stand for the wing in a run's history and cycle
  /// statistics (the time domain's "reference station"); the last one, nearest the tip, unless set.
  [[nodiscard]] std::size_t monitor_station() const { return monitor_; }
  void set_monitor_station(std::size_t station) { monitor_ = station < stations_ ? station : stations_ - 1; }
  /// The monitor station's outputs (as the two-mode model's reference station's: h_elastic_axis
  /// is the elastic axis's plunge / b there, theta its pitch with the root angle).
  [[nodiscard]] StationOutputs outputs(double tau, std::span<const double> y) const;
  [[nodiscard]] double alpha_reference(double tau, std::span<const double> y) const;

  /// State matrix of the unstalled system (dCz = 0 at every station): y' = A y + forcing.
  [[nodiscard]] Eigen::MatrixXd linear_state_matrix() const;

  [[nodiscard]] const StripStructure& structure() const { return structure_; }
  [[nodiscard]] const StaticDeviation& deviation() const { return deviation_; }
  [[nodiscard]] double speed_m_s() const { return speed_; }
  [[nodiscard]] double semi_chord_m() const { return structure_.semi_chord_m; }
  [[nodiscard]] double seconds_per_tau() const { return structure_.semi_chord_m / speed_; }
  [[nodiscard]] std::uint64_t rhs_evaluations() const { return rhs_calls_; }

 private:
  // Everything of one evaluation that the outputs reuse; members, so that rhs() allocates nothing.
  void evaluate(double tau, std::span<const double> y) const;
  // Station s's loads from the last evaluate().
  [[nodiscard]] StripStationOutputs evaluated_station(std::size_t s, std::span<const double> y) const;
  [[nodiscard]] double uniform_alpha(double tau) const;
  [[nodiscard]] double uniform_alpha_rate(double tau) const;

  StripStructure structure_;
  OneraLoadCoefficients lift_, moment_;
  LagModel lag_;
  OneraStallCoefficients stall_;
  StaticDeviation deviation_;
  double root_angle_ = 0.0, speed_ = 1.0;
  std::size_t n_ = 0, stations_ = 0, size_ = 0, stall_base_ = 0;
  std::vector<int> regions_;
  std::vector<StaticDeviation::Segment> segments_;  // of regions_
  std::size_t section_mode_ = 0;
  std::size_t monitor_ = 0;
  double alpha_limit_ = 1.0, modal_limit_ = 1e3;
  GustAngle gust_;

  Eigen::MatrixXd stiffness_, damping_;          // K(U), D(U)
  Eigen::MatrixXd lift_weight_, moment_weight_;  // N x n: w_s rho_s H_s and 2 w_s rho_s^2 Theta_s (rows)
  Eigen::MatrixXd effective_mass_inverse_;       // (M - A_a)^-1, n x n
  Eigen::VectorXd rho_, inv_rho_, inv_rho2_;     // N: rho_s, 1 / rho_s, 1 / rho_s^2

  // Scratch of evaluate(), sized once.
  mutable Eigen::VectorXd q_, v_, acc_, load_;
  mutable Eigen::VectorXd alpha_, theta_rate_, alpha_rate_, cl_rest_, cm_rest_;
  mutable double alpha_u_ = 0.0, alpha_u_rate_ = 0.0;
  mutable std::uint64_t rhs_calls_ = 0;
};

/// The static equilibrium of strip theory at the system's speed: the modal displacement q at
/// which the state at rest, steady_state(q) (lags and stall parts at their steady values of each
/// station's alpha), has no acceleration: K(U) q = sum_s w_s [H_s CL_s + 2 Theta_s CM_s] with the
/// static loads CL_s = a0L alpha_s - dCL(alpha_s), CM_s likewise (the stall part included, so
/// that stalled stations sit on the polar). Damped Newton (numerics/damped_newton.hpp) on the
/// n accelerations, from `start`, with a central-difference Jacobian (the residual is piecewise
/// linear in q: exact but across a node). On return the system's regions are those of q.
struct StripEquilibrium {
  bool found = false;
  std::string message;  ///< one sentence: how it converged, or why not
  Eigen::VectorXd q;    ///< the equilibrium (the last iterate if not found)
  int iterations = 0;
};
StripEquilibrium strip_static_equilibrium(StripAeroelasticSystem& system, const Eigen::VectorXd& start);

/// The speed at which the largest static angle of attack over the stations (strip_static_equilibrium)
/// reaches the stall angle: stall_onset_speed's search (a scan of [1e-3, 0.999] times the
/// divergence speed, or `speed_max_m_s` if lower, then bisection) for strip theory.
StallOnset strip_stall_onset_speed(const StripStructure& structure, const AerodynamicsDefinition& aero,
                                   double root_angle_rad, double speed_max_m_s,
                                   const BracketingOptions& options = {.samples = 400});

}  // namespace stallflutter
