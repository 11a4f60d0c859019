#pragma once
/// @file
/// The physical definition of an aeroelastic case, in SI units (angles in radians).
/// This is what a case file describes; everything nondimensional is derived from it.
///
/// Sign convention (one for the whole project, see docs/model.md): plunge h positive up,
/// pitch theta positive nose-up, lift positive up, moment positive nose-up about the quarter
/// chord; the elastic axis of the cantilever is at mid-chord (the report's), that of the typical
/// section at a_h semi-chords aft of mid-chord.

#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "model/lag_model.hpp"
#include "model/onera_coefficients.hpp"
#include "numerics/angles.hpp"

namespace stallflutter {

struct ModalModel;  // model/modal_model.hpp

/// An interval of allowed values of one field; infinite ends are unbounded. The physics rules
/// of ModelDefinition::Validate are stated with it, and so are the case reader's own ranges.
struct ValueRange {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = true, hi_open = true;

  /// False for NaN.
  [[nodiscard]] constexpr bool contains(double v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  /// "must be finite", "must be > 0", "must be in [0, 1)", ...
  [[nodiscard]] std::string text() const;
};

/// The window every nondimensional group of the equations must lie in, [1e-12, 1e12]: the
/// modal equations add terms scaled by such groups and their squares (mu k^2 against the unit
/// aerodynamic terms), and beyond 1e12 the smaller of two terms falls below the double
/// precision of the larger (or the product overflows, or underflows to 0): the answers would
/// be rounding (a "singular" stiffness at any speed), not physics.
inline constexpr ValueRange kGroupWindow{1e-12, 1e12, false, false};

/// The report's Rayleigh-Ritz cantilever: first bending mode phi_h and first torsion mode phi_a
/// (model/mode_shapes.hpp), uniform along the span, elastic axis and centre of mass at mid-chord.
/// With strip theory (AerodynamicsDefinition::spanwise) it is the n-mode Rayleigh-Ritz wing of
/// model/cantilever_structure.hpp: bending_modes + torsion_modes assumed modes, the axes where
/// elastic_axis_a_h and mass_axis_x_alpha say, EI and GJ from the two frequencies (the uncoupled
/// first bending and first torsion frequencies: bending_stiffness_for_frequency and
/// torsion_stiffness_for_frequency).
struct CantileverWing {
  double span_m = 0.559;                        ///< l
  double mass_per_length_kg_m = 0.283;          ///< m (the listing's M)
  double inertia_per_length_kg_m = 0.343e-3;    ///< I_alpha about the elastic axis (IA)
  double bending_frequency_rad_s = 27.02;       ///< uncoupled bending frequency (WH)
  double torsion_frequency_rad_s = 154.6;       ///< uncoupled torsion frequency (WA)
  double bending_damping_ratio = 0.0;
  double torsion_damping_ratio = 0.0;
  /// Span station xi = x / l at which the angle of attack that drives the stall part is taken.
  double reference_station = 0.75;
  /// Overrides of phi_h and phi_a at that station (the listing's PHIH, PHIA, which belong to two
  /// different stations); unset means the mode shapes evaluated at reference_station.
  std::optional<double> reference_phi_h;
  std::optional<double> reference_phi_a;
  /// Rayleigh-Ritz modes (model/cantilever_structure.hpp), each in [0, 12], at least one in
  /// all; other than the report's 1 + 1 needs strip theory.
  int bending_modes = 1;
  int torsion_modes = 1;
  /// Elastic axis, semi-chords aft of mid-chord, in [-1, 1], and centre of mass, semi-chords aft
  /// of the elastic axis (r_alpha^2 = I_alpha / (m b^2) > x_alpha^2): the report's are both 0;
  /// others need strip theory.
  double elastic_axis_a_h = 0.0;
  double mass_axis_x_alpha = 0.0;

  /// The report's structure: 1 + 1 modes, both axes at mid-chord (what the reference-station
  /// model of AeroelasticSystem describes).
  [[nodiscard]] bool report_structure() const {
    return bending_modes == 1 && torsion_modes == 1 && elastic_axis_a_h == 0.0 && mass_axis_x_alpha == 0.0;
  }
};

/// A structure given by its modes (model/modal_model.hpp), as a finite-element code exports
/// them; the case reader loads the modal CSV (the library does no I/O). Strip theory only.
struct ModalStructureDefinition {
  std::shared_ptr<const ModalModel> model;  ///< must be set and pass ModalModel::Validate
  /// a_h (semi-chords aft of mid-chord, [-1, 1]) where the model has no elastic_axis_a_h column.
  double elastic_axis_a_h = 0.0;
  /// Where the model came from, for messages (e.g. the file as the case names it).
  std::string source;
};

/// The classical two-degree-of-freedom typical section (per unit span), nondimensional: the
/// groups the solvers use. m is the wing's mass (pitch, unbalance), m_T = heave_mass_ratio m
/// the whole mass moving in heave (wing + carriage, m_T >= m). The restoring forces are
///     plunge  F_h = k_h b (eta + c2_h eta^2 + c3_h eta^3),  eta = h / b (up),
///     pitch   M_a = k_alpha (theta + c2_a theta^2 + c3_a theta^3),  theta the elastic pitch (rad),
/// with k_h = m_T omega_h^2 and k_alpha = I_alpha omega_alpha^2 (docs/model.md, typical section).
/// Freeplay in pitch (gap delta > 0, centred at theta_f) replaces the pitch spring by
///     M_a = k_alpha F(theta),  F = theta - (theta_f + delta/2) above the gap, 0 inside
///     |theta - theta_f| <= delta/2, theta - (theta_f - delta/2) below
/// (model/freeplay.hpp); it excludes the pitch polynomial (ModelDefinition::Validate).
struct TypicalSection {
  double elastic_axis_a_h = -0.5;         ///< elastic axis, semi-chords aft of mid-chord
  double static_unbalance_x_alpha = 0.25; ///< centre of mass aft of the elastic axis / b
  double radius_of_gyration_r_alpha = 0.5;///< about the elastic axis / b (of the wing's mass m)
  double frequency_ratio = 0.2;           ///< omega_h / omega_alpha, omega_h = sqrt(k_h / m_T)
  double mass_ratio_mu = 100.0;           ///< m / (pi rho b^2), m the wing's mass per span
  double pitch_frequency_rad_s = 100.0;   ///< omega_alpha = sqrt(k_alpha / I_alpha)
  double plunge_damping_ratio = 0.0;      ///< c_h / (2 m_T omega_h)
  double pitch_damping_ratio = 0.0;       ///< c_alpha / (2 I_alpha omega_alpha)
  double heave_mass_ratio = 1.0;          ///< m_T / m, >= 1
  double plunge_c2 = 0.0;                 ///< c2_h: per (h/b) (dimensionless)
  double plunge_c3 = 0.0;                 ///< c3_h: per (h/b)^2
  double pitch_c2_per_rad = 0.0;          ///< c2_a (1/rad)
  double pitch_c3_per_rad2 = 0.0;         ///< c3_a (1/rad^2)
  double pitch_freeplay_gap_rad = 0.0;    ///< delta, total width of the pitch gap (rad); 0: none
  double pitch_freeplay_offset_rad = 0.0; ///< theta_f, the gap's centre in elastic pitch (rad)

  /// True with a pitch gap (delta > 0).
  [[nodiscard]] bool pitch_freeplay() const { return pitch_freeplay_gap_rad > 0.0; }
  /// True if any polynomial coefficient is nonzero (the right-hand side's one branch).
  [[nodiscard]] bool nonlinear_stiffness() const {
    return plunge_c2 != 0.0 || plunge_c3 != 0.0 || pitch_c2_per_rad != 0.0 || pitch_c3_per_rad2 != 0.0;
  }
};

/// The same section in SI, as a rig is identified (e.g. cases/bristol-rig-model-1.toml): the
/// masses, inertia, stiffnesses and dampers of the whole rig, for `span_m` of wing (the loads
/// are strip loads per metre of span, so span_m = 1 means the values are per metre). h in
/// metres, up; theta in rad, nose-up. resolve_typical_section turns it into TypicalSection.
struct TypicalSectionSi {
  double span_m = 1.0;                      ///< span the masses and stiffnesses are for (m)
  double elastic_axis_a_h = -0.5;           ///< semi-chords aft of mid-chord
  double static_unbalance_x_alpha = 0.25;   ///< wing's centre of mass aft of the axis / b
  double pitch_inertia_kg_m2 = 1.0;         ///< I_alpha about the elastic axis (kg m^2)
  double wing_mass_kg = 1.0;                ///< m_w (pitch and unbalance)
  double heave_mass_kg = 1.0;               ///< m_T (wing + carriage), >= m_w
  double plunge_stiffness_n_m = 1.0;        ///< k_h (N/m)
  double pitch_stiffness_n_m_rad = 1.0;     ///< k_alpha (N m/rad)
  double plunge_stiffness2_n_m2 = 0.0;      ///< k_h2 (N/m^2)
  double plunge_stiffness3_n_m3 = 0.0;      ///< k_h3 (N/m^3)
  double pitch_stiffness2_n_m_rad2 = 0.0;   ///< k_alpha2 (N m/rad^2)
  double pitch_stiffness3_n_m_rad3 = 0.0;   ///< k_alpha3 (N m/rad^3)
  double pitch_freeplay_gap_rad = 0.0;      ///< delta (rad), as TypicalSection's
  double pitch_freeplay_offset_rad = 0.0;   ///< theta_f (rad), as TypicalSection's
  /// Viscous dampers c_h (N s/m) and c_alpha (N m s/rad); unset: the damping ratios below.
  std::optional<double> plunge_damping_n_s_m, pitch_damping_n_m_s_rad;
  double plunge_damping_ratio = 0.0;
  double pitch_damping_ratio = 0.0;
};

/// The nondimensional groups of an SI section (per unit span: every mass, inertia, stiffness
/// and damper divided by span_m), at semi-chord b and density rho:
///   mu = m_w / (pi rho b^2 span), heave_mass_ratio = m_T / m_w, r_alpha^2 = I_alpha / (m_w b^2),
///   omega_alpha^2 = k_alpha / I_alpha, omega_h^2 = k_h / m_T, zeta_h = c_h / (2 m_T omega_h),
///   zeta_alpha = c_alpha / (2 I_alpha omega_alpha), c2_a = k_alpha2 / k_alpha,
///   c3_a = k_alpha3 / k_alpha, c2_h = k_h2 b / k_h, c3_h = k_h3 b^2 / k_h; the freeplay angles as they are.
/// Assumes positive masses, inertia and linear stiffnesses (ModelDefinition::Validate).
TypicalSection resolve_typical_section(const TypicalSectionSi& si, double semi_chord_m,
                                       double air_density_kg_m3);

enum class StructureKind { kCantilever, kTypicalSection, kModal };

struct StructureDefinition {
  StructureKind kind = StructureKind::kCantilever;
  CantileverWing cantilever;
  TypicalSection section;
  ModalStructureDefinition modal;
  /// Set: the section is given in SI and `section` is ignored (ModelDefinition::typical_section).
  std::optional<TypicalSectionSi> section_si;
};

/// Static polar: the report's single break point, or a table.
struct PolarDefinition {
  /// kLinear: attached flow only, dCz = 0 everywhere (the stall states are never driven).
  enum class Kind { kBreakPoint, kTable, kLinear };
  Kind kind = Kind::kBreakPoint;
  double stall_angle_rad = 10.0 * kRadPerDeg;  ///< ALPHA1D
  double lift_deviation_slope = 8.6;                          ///< B1 (1/rad)
  double moment_deviation_slope = 0.4;                        ///< B2 (1/rad)
  std::vector<double> table_alpha_rad, table_cl, table_cm;    ///< kTable: CM at quarter chord
};

/// How the loads vary along the span (docs/model.md sections 3.2 and 4.1).
enum class SpanwiseKind {
  /// The report's shortcut: the stall part from the angle of attack at one reference station,
  /// applied along the whole span (AeroelasticSystem; the 1 + 1 cantilever and the section).
  kReferenceStation,
  /// Strip theory at Gauss-Legendre stations, the ONERA stall at every one of them
  /// (StripAeroelasticSystem; any cantilever, the modal structure).
  kStrip,
};

struct AerodynamicsDefinition {
  /// Defaults: the listing's (lift slope AOL = 5.73; the text's 6.28 is 2 pi).
  OneraLoadCoefficients lift{std::numbers::pi, std::numbers::pi / 2.0, 0.0, 5.73};
  OneraLoadCoefficients moment{-std::numbers::pi / 4.0, -3.0 * std::numbers::pi / 16.0,
                               -std::numbers::pi / 4.0, 0.0};
  LagKind lag = LagKind::kOnera;
  double lambda1 = 0.15;
  double lambda2 = 0.55;
  OneraStallCoefficients stall{0.25, 0.1, 0.2, 0.1, 0.0, -0.6};
  PolarDefinition polar;
  SpanwiseKind spanwise = SpanwiseKind::kReferenceStation;
  int strip_stations = 16;  ///< kStrip: Gauss-Legendre stations, in [1, 256] (kMaxStripStations)
  /// kStrip: the station nearest this span fraction xi = y / l (in [0, 1]) stands for the wing
  /// in a run's history and cycle (its alpha, CL, CM): by default the outermost, nearest the tip.
  double strip_monitor_xi = 1.0;

  [[nodiscard]] LagModel lag_model() const {
    return lag == LagKind::kJones ? LagModel::jones() : LagModel::onera(lambda1, lambda2);
  }
};

struct ModelDefinition {
  std::string name;
  double chord_m = 0.14;             ///< c = 2 b
  double air_density_kg_m3 = 1.23;   ///< rho
  double root_angle_rad = 0.0;       ///< theta_R: rigid incidence of the whole wing
  StructureDefinition structure;
  AerodynamicsDefinition aero;

  /// The physics rules every analysis of the library assumes (docs/cases.md lists them per key):
  /// positive density, chord, masses, inertias, lengths and frequencies; damping ratios in [0, 1);
  /// incidence in (-90, 90) deg; the cantilever's reference station in [0, 1]; the section's
  /// a_h in [-1, 1], x_alpha in (-1, 1), heave_mass_ratio >= 1 and r_alpha^2 heave_mass_ratio
  /// > x_alpha^2 (a positive definite mass matrix; r_alpha > |x_alpha| when the ratio is 1),
  /// finite polynomial stiffness coefficients; a pitch freeplay gap >= 0 and offset finite, a gap
/// > 0 only without the pitch polynomial (c2_a = c3_a = 0: the two are exclusive); in the SI form positive masses, inertia, span and
  /// linear stiffnesses, heave_mass_kg >= wing_mass_kg, dampers >= 0; finite ONERA coefficients; the ONERA lag's lambda1 > 0 (a stable pole); a break
  /// point's stall angle in (0, 90) deg; a polar table of >= 2 rows with strictly increasing
  /// angles and finite values (StaticDeviation::check_table). Only the selected structure, lag
  /// and polar are checked. On refusal, *why (if given) is one sentence that starts with the
  /// dotted case-file key, in the file's units (angles in degrees), e.g.
  /// "structure.typical_section.radius_of_gyration_r_alpha = 0.4: must exceed
  /// |structure.typical_section.static_unbalance_x_alpha| = 0.5 (...)", and *key (if given)
  /// that key, so that a case reader can prefix where the value came from.
  /// The builders (AeroelasticSystem, build_structural_model, make_static_deviation) assume a
  /// definition this accepts.
  /// It also refuses nondimensional groups outside kGroupWindow (see there): the mass ratio
  /// mu = m / (pi rho b^2), the cantilever's I_alpha / (m b^2) and both structures' omega_h /
  /// omega_alpha; the key it names is the one of the group's factors farthest from 1 (a chord of
  /// 1e-12 m names geometry.chord_m, a density of 1e308 kg/m^3 flow.density_kg_m3).
  [[nodiscard]] bool Validate(std::string* why, std::string* key = nullptr) const;

  /// The speed-dependent groups at `speed_m_s`: > 0 and finite, and the reduced frequencies
  /// omega_h b / U and omega_alpha b / U inside kGroupWindow. On refusal *why starts with
  /// "speed U m/s: ..." and names the group. Assumes a definition Validate accepts.
  [[nodiscard]] bool ValidateSpeed(double speed_m_s, std::string* why) const;

  [[nodiscard]] double semi_chord_m() const { return 0.5 * chord_m; }
  /// Strip theory (aero.spanwise = "strip"): the analyses run StripAeroelasticSystem on
  /// strip_structure_of(*this) (model/strip_structure.hpp); the two-mode ones do not apply.
  [[nodiscard]] bool strip_theory() const { return aero.spanwise == SpanwiseKind::kStrip; }
  /// The nondimensional typical section the solvers use: structure.section, or the SI form
  /// resolved (resolve_typical_section) when structure.section_si is set.
  [[nodiscard]] TypicalSection typical_section() const;
  /// A typical section with a polynomial spring (TypicalSection::nonlinear_stiffness) or pitch
  /// freeplay: the report's HB-1, whose describing functions know only the stall, does not apply.
  [[nodiscard]] bool nonlinear_structure() const {
    if (structure.kind != StructureKind::kTypicalSection) return false;
    const TypicalSection t = typical_section();
    return t.nonlinear_stiffness() || t.pitch_freeplay();
  }
  /// Torsion (pitch) frequency, the reference for U / (b omega_alpha). For a modal structure,
  /// the natural frequency of its first twist-dominated mode (the largest |b theta_k| over the
  /// stations exceeds the largest |h_k|), else of its highest mode.
  [[nodiscard]] double torsion_frequency_rad_s() const;
};

}  // namespace stallflutter
