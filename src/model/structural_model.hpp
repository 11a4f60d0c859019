#pragma once
/// @file
/// Two-mode structural model in the report's nondimensional modal form, together with the
/// spanwise integrals of the aerodynamic shape functions.
///
/// Modal coordinates q = (q1, q2) are nondimensional. At a span station xi the quarter-chord
/// plunge (up, per semi-chord) and the pitch (nose-up, rad) are
///     h_qc / b = H(xi) . q,     theta = theta_R + Theta(xi) . q.
/// The equations of motion in tau = U t / b read
///     M q'' + D(U) q' + K(U) q = Q,   Q_i = int_0^1 [H_i CL + 2 Theta_i CM] dxi,
/// with CL, CM the local load coefficients (CM about the quarter chord), K = K_omega (b/U)^2 and
/// D = D_omega (b/U); all matrices are divided by rho b^2 l (cantilever) or rho b^2 (section),
/// so that for instance the cantilever's M11 = mu pi I1 with mu = m / (pi rho b^2).

#include <Eigen/Dense>

#include "model/freeplay.hpp"
#include "model/model_definition.hpp"

namespace stallflutter {

/// Spanwise integrals of products of the shape functions H and Theta.
struct ShapeIntegrals {
  Eigen::Matrix2d hh = Eigen::Matrix2d::Zero();  ///< int H_i H_j
  Eigen::Matrix2d ht = Eigen::Matrix2d::Zero();  ///< int H_i Theta_j
  Eigen::Matrix2d th = Eigen::Matrix2d::Zero();  ///< int Theta_i H_j
  Eigen::Matrix2d tt = Eigen::Matrix2d::Zero();  ///< int Theta_i Theta_j
  Eigen::Vector2d h = Eigen::Vector2d::Zero();   ///< int H_i
  Eigen::Vector2d t = Eigen::Vector2d::Zero();   ///< int Theta_i
};

/// The report's mode integrals of the cantilever (xi in [0, 1]).
struct ModeIntegrals {
  double i1 = 0, i2 = 0, i3 = 0, i4 = 0, i5 = 0;  ///< phi_h^2, phi_h phi_a, phi_a^2, phi_h, phi_a
};

/// Mode integrals by Gauss-Legendre quadrature of the mode shapes.
ModeIntegrals compute_mode_integrals();

struct StructuralModel {
  Eigen::Matrix2d mass = Eigen::Matrix2d::Zero();
  Eigen::Matrix2d stiffness_omega = Eigen::Matrix2d::Zero();  ///< K(U) = this * (b/U)^2 (rad^2/s^2)
  Eigen::Matrix2d damping_omega = Eigen::Matrix2d::Zero();    ///< D(U) = this * (b/U) (rad/s)
  ShapeIntegrals shapes;
  Eigen::Vector2d h_reference = Eigen::Vector2d::Zero();      ///< H at the reference station
  Eigen::Vector2d theta_reference = Eigen::Vector2d::Zero();  ///< Theta at the reference station
  double elastic_axis_a_h = 0.0;  ///< to recover the elastic-axis plunge from h_qc
  Eigen::Vector2d natural_frequencies_rad_s = Eigen::Vector2d::Zero();  ///< uncoupled
  /// Polynomial restoring force (typical section only; zero for the cantilever): the modal
  /// stiffness force is K(U) q + diag(K(U)) (quadratic .* q.^2 + cubic .* q.^3), i.e.
  /// K_ii (q_i + c2_i q_i^2 + c3_i q_i^3) per mode, with q1 = h / b and q2 = theta.
  Eigen::Vector2d quadratic_stiffness = Eigen::Vector2d::Zero();  ///< (c2_h, c2_a)
  Eigen::Vector2d cubic_stiffness = Eigen::Vector2d::Zero();      ///< (c3_h, c3_a)
  bool nonlinear_stiffness = false;  ///< any of them nonzero
  /// Pitch freeplay (typical section only, model/freeplay.hpp): the pitch spring's force is
  /// K_22 F(q2) instead of K_22 q2; exclusive with the pitch polynomial.
  bool pitch_freeplay = false;
  Freeplay freeplay;  ///< its corners in q2 = theta (rad), if pitch_freeplay

  /// The generalised restoring force beyond the linear one, K_omega-scaled: the nonlinear part
  /// f_nl(q) = diag(K_omega) (c2 .* q.^2 + c3 .* q.^3) (times (b/U)^2 for K(U)), and its
  /// Jacobian diag(K_omega) diag(2 c2 .* q + 3 c3 .* q.^2).
  [[nodiscard]] Eigen::Vector2d nonlinear_restoring_omega(const Eigen::Vector2d& q) const {
    return stiffness_omega.diagonal().cwiseProduct(
        q.cwiseProduct(q).cwiseProduct(quadratic_stiffness + cubic_stiffness.cwiseProduct(q)));
  }
  [[nodiscard]] Eigen::Vector2d nonlinear_restoring_slope_omega(const Eigen::Vector2d& q) const {
    return stiffness_omega.diagonal().cwiseProduct(
        q.cwiseProduct(2.0 * quadratic_stiffness + 3.0 * cubic_stiffness.cwiseProduct(q)));
  }
};

/// Builds the modal model of a definition that passes ModelDefinition::Validate (positive
/// masses and r_alpha > |x_alpha|: the mass matrix is positive definite).
StructuralModel build_structural_model(const ModelDefinition& definition);

}  // namespace stallflutter
