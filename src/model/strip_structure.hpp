#pragma once
/// @file
/// The structure as strip theory sees it (issue 11; docs/model.md section 4.1): n modes in the
/// nondimensional modal form of section 3.1, and the quarter-chord plunge and the pitch of each
/// mode at N span stations with their quadrature weights.
///
/// With q the n modal coordinates and tau = U t / b (b the reference semi-chord), at station s
/// of semi-chord b_s = rho_s b (rho_s the chord ratio)
///     h_qc / b = H_s . q,   theta = theta_R + Theta_s . q,
///     M q'' + D(U) q' + K(U) q = Q,   Q = sum_s w_s [rho_s H_s CL_s + 2 rho_s^2 Theta_s CM_s],
/// K = K_omega (b/U)^2, D = D_omega (b/U); M, K_omega and D_omega are the SI matrices divided by
/// rho b^4 l (l the aerodynamic span), and the weights w_s integrate over xi = (y - y_0) / l in
/// [0, 1]. CL_s and CM_s (about the quarter chord) are the station's load coefficients, per its
/// own chord (L = rho U^2 b_s CL, M = 2 rho U^2 b_s^2 CM; docs/model.md section 4.1).

#include <Eigen/Dense>

#include <string>
#include <vector>

#include "model/modal_model.hpp"
#include "model/model_definition.hpp"
#include "model/onera_coefficients.hpp"
#include "model/structural_model.hpp"

namespace stallflutter {

/// The most strip stations (a bound on the state size 2 n + (P + 4) N, P lag poles).
inline constexpr int kMaxStripStations = 256;

struct StripStructure {
  Eigen::MatrixXd mass;             ///< n x n, nondimensional (SI / (rho b^4 l))
  Eigen::MatrixXd stiffness_omega;  ///< n x n: K(U) = this (b/U)^2, rad^2/s^2 times the mass scale
  Eigen::MatrixXd damping_omega;    ///< n x n: D(U) = this (b/U), rad/s times the mass scale
  Eigen::MatrixXd h_qc;             ///< N x n: quarter-chord plunge / b per unit q_k, up
  Eigen::MatrixXd theta;            ///< N x n: pitch per unit q_k (rad), nose-up
  Eigen::VectorXd xi;               ///< N stations, (y - y_0) / l, ascending in [0, 1]
  Eigen::VectorXd weights;          ///< N quadrature weights on xi in [0, 1], positive, sum 1
  Eigen::VectorXd elastic_axis_a_h; ///< N: a_h at each station, in its own semi-chords
  /// N: rho_s = b_s / b, the station's semi-chord over the reference one (> 0), or empty: all 1
  /// (a constant chord, b). H_s puts the quarter chord (1/2 + a_h,s) b_s ahead of the elastic axis.
  Eigen::VectorXd chord_ratio;
  double span_m = 1.0;              ///< l (outputs only)
  double semi_chord_m = 1.0;        ///< b, the reference semi-chord of tau and of the mass scale

  [[nodiscard]] int mode_count() const { return static_cast<int>(mass.rows()); }
  [[nodiscard]] int station_count() const { return static_cast<int>(xi.size()); }
  /// rho_s at every station (N values: chord_ratio, or all 1 where it is empty).
  [[nodiscard]] Eigen::VectorXd chord_ratios() const;

  /// 1 <= n <= kMaxModalModes, 1 <= N <= kMaxStripStations; consistent sizes; finite entries;
  /// M symmetric positive definite; weights positive; chord ratios positive; b, l > 0. On refusal
  /// *why names the field.
  [[nodiscard]] bool Validate(std::string* why) const;
};

struct StripOptions {
  /// Gauss-Legendre stations over the span, in [1, kMaxStripStations]. The station loads are
  /// smooth in xi between the points where stall begins, so the error of the generalised forces
  /// falls spectrally while the flow is attached and algebraically (the stall front) past it.
  int stations = 16;

  [[nodiscard]] bool IsValid(std::string* why) const;
};

enum class StripStructureTermination {
  kBuilt,
  kInvalidModel,    ///< the modal model fails ModalModel::Validate
  kInvalidInput,    ///< a non-positive density or semi-chord
  kInvalidOptions,  ///< StripOptions::IsValid refused them
  kNotStripTheory,  ///< strip_structure_of: the definition does not ask for strip theory
  kUnusableModes,   ///< strip_structure_of: the cantilever's Ritz modes or modal model did not build
};
const char* to_string(StripStructureTermination termination);

struct StripStructureResult {
  StripStructureTermination termination = StripStructureTermination::kInvalidOptions;
  std::string message;  ///< one sentence: why it ended
  StripStructure structure;

  [[nodiscard]] bool usable() const { return termination == StripStructureTermination::kBuilt; }
  [[nodiscard]] std::string BriefReport() const;
};

/// Strip theory on a modal model (SI, docs/model.md section 3.5): Gauss-Legendre stations on
/// [y_0, y_last] (l = y_last - y_0), the shapes interpolated there (ModalModel::mode), the
/// quarter chord (1/2 + a_h) b_s ahead of the elastic axis: H = (h_k + (1/2 + a_h) b_s theta_k) / b,
/// Theta = theta_k; M, K, C divided by rho b^4 l. The reference semi-chord b is `semi_chord_m`;
/// where that is 0 and the model has a chord column, its first station's chord / 2 (a table of
/// one chord, as modal_model_from_cantilever writes, needs no b). The station's semi-chord b_s is
/// the column's chord / 2 interpolated linearly (ModalModel::chord_at), chord_ratio = b_s / b (left
/// empty where every ratio is 1, so that the systems skip the scalings);
/// without the column b_s = b. a_h is the model's where it has the column, else `elastic_axis_a_h`.
StripStructureResult strip_structure_from_modal(const ModalModel& model, double air_density_kg_m3,
                                                double semi_chord_m, double elastic_axis_a_h,
                                                const StripOptions& options = {});

/// The cantilever of a definition (structure.kind = cantilever) as properties:
/// cantilever_properties (EI and GJ from the two uncoupled frequencies) with the definition's
/// elastic axis and centre of mass (CantileverWing::elastic_axis_a_h, mass_axis_x_alpha).
CantileverProperties cantilever_properties_of(const ModelDefinition& definition);

/// The modal model strip theory uses for a cantilever definition: its bending_modes +
/// torsion_modes Ritz modes (compute_cantilever_modes), tabulated by modal_model_from_cantilever
/// with its defaults (the coupled modes at 201 stations: Hermite interpolation error about
/// 4e-11 b in the first bending mode) and the cantilever's damping ratios. This is the table
/// `stallflutter modes --out` writes, so a case on that table is the same wing.
CantileverModalModel cantilever_modal_model_of(const ModelDefinition& definition);

/// The StripStructure of a definition with strip theory (ModelDefinition::strip_theory(), and
/// a definition ModelDefinition::Validate accepts): the cantilever through
/// cantilever_modal_model_of, the modal structure's model as loaded, both by
/// strip_structure_from_modal at aero.strip_stations Gauss-Legendre stations (b the geometry's
/// semi-chord; a_h the model's column, else structure.modal.elastic_axis_a_h). Refuses a
/// definition without strip theory (kNotStripTheory) and passes on every refusal of the
/// builders, with their sentence as message. A chord column may vary: chord_ratio = chord / c.
StripStructureResult strip_structure_of(const ModelDefinition& definition);

/// The station nearest xi (the first of two equally near): what
/// AerodynamicsDefinition::strip_monitor_xi selects.
int nearest_strip_station(const StripStructure& structure, double xi);

/// The weights of the station loads in the generalised forces (docs/model.md section 4.1),
/// Q = W_L^T CL + W_M^T CM: W_L = diag(w rho) H and W_M = diag(2 w rho^2) Theta (N x n).
Eigen::MatrixXd strip_lift_weights(const StripStructure& structure);
Eigen::MatrixXd strip_moment_weights(const StripStructure& structure);

/// The apparent mass of the station loads, A_a = sum_z W_z^T (-s1z diag(rho) H + s2z diag(rho^2)
/// Theta) (n x n): the generalised force per q'' (docs/model.md section 4.1).
Eigen::MatrixXd strip_apparent_mass(const StripStructure& structure, const OneraLoadCoefficients& lift,
                                    const OneraLoadCoefficients& moment);

/// The circulatory loads of the stations of one chord ratio, for the frequency domain, where
/// station s sees the reduced frequency rho_s k and so the lag C(i rho_s k): with
/// g_s = a0L W_L,s + a0M W_M,s, on_theta = sum g_s^T Theta_s and on_h = sum g_s^T H_s (n x n)
/// over the stations whose chord_ratio equals `chord_ratio`.
struct StripCirculationGroup {
  double chord_ratio = 1.0;
  Eigen::MatrixXd on_theta, on_h;
};
/// One group per distinct chord ratio (exactly equal ratios share one), in station order: one
/// group for a constant chord, so that C is evaluated once per frequency there.
std::vector<StripCirculationGroup> strip_circulation_groups(const StripStructure& structure, double lift_slope,
                                                            double moment_slope);

/// Strip theory on a two-mode StructuralModel whose shapes are the same at every station:
/// H_s = h_reference, Theta_s = theta_reference, N equal weights, a_h the model's. Every station
/// then sees the reference station's angle of attack. For the typical section (whose shape
/// integrals are those of its one station) this is AeroelasticSystem's model exactly, stall part
/// included: the reduction the tests check. (For the cantilever it is not: its linear loads use
/// the mode integrals, not the reference station's shapes.)
StripStructure uniform_strip_structure(const StructuralModel& model, double semi_chord_m, int stations);

}  // namespace stallflutter
