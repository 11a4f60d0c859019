#include "model/model_definition.hpp"

#include <fmt/format.h>

#include <cmath>
#include <initializer_list>
#include <numbers>
#include <utility>
#include <string_view>

#include "model/modal_model.hpp"
#include "model/static_deviation.hpp"
#include "model/strip_structure.hpp"
#include "numerics/option_checks.hpp"

namespace stallflutter {

std::string ValueRange::text() const {
  const double inf = std::numeric_limits<double>::infinity();
  if (lo == -inf && hi == inf) return "must be finite";
  if (hi == inf) return fmt::format("must be {} {}", lo_open ? ">" : ">=", lo);
  if (lo == -inf) return fmt::format("must be {} {}", hi_open ? "<" : "<=", hi);
  return fmt::format("must be in {}{}, {}{}", lo_open ? '(' : '[', lo, hi, hi_open ? ')' : ']');
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr ValueRange kFinite{};
constexpr ValueRange kPositive{0.0, kInf, true, true};
constexpr ValueRange kDampingRatio{0.0, 1.0, false, true};
constexpr ValueRange kNonNegative{0.0, kInf, false, true};
constexpr ValueRange kAtLeastOne{1.0, kInf, false, true};
constexpr ValueRange kClosedUnit{0.0, 1.0, false, false};
constexpr ValueRange kClosedSymmetric{-1.0, 1.0, false, false};
constexpr ValueRange kOpenSymmetric{-1.0, 1.0, true, true};
constexpr ValueRange kIncidenceDeg{-90.0, 90.0, true, true};
constexpr ValueRange kStallAngleDeg{0.0, 90.0, true, true};

// Checks the rules in order and keeps the first refusal, worded as the case file states the
// value: "key = value: must be ... (unit)".
class Rules {
 public:
  Rules(std::string* why, std::string* key) : why_(why), key_(key) {}

  // A value in its SI unit; `unit` is that of the case-file key, as the message shows it.
  void in(std::string_view key, double value, const ValueRange& range, std::string_view unit = "") {
    if (ok_ && !range.contains(value)) {
      fail(key, fmt::format("{} = {}: {}{}", key, value, range.text(), unit_note(unit)));
    }
  }
  // An angle in radians whose key is in degrees: the range and the message are in degrees.
  void angle_in(std::string_view key, double value_rad, const ValueRange& range_deg) {
    const ValueRange range_rad{range_deg.lo * kRadPerDeg, range_deg.hi * kRadPerDeg,
                               range_deg.lo_open, range_deg.hi_open};
    if (ok_ && !range_rad.contains(value_rad)) {
      // 12 digits: the degrees the file gave, without the round trip's last-bit noise.
      fail(key, fmt::format("{} = {:.12g}: {} (deg)", key, value_rad * kDegPerRad, range_deg.text()));
    }
  }
  void fail(std::string_view key, std::string message) {
    if (!ok_) return;
    ok_ = false;
    if (key_ != nullptr) *key_ = std::string(key);
    refuse(why_, std::move(message));
  }
  [[nodiscard]] bool ok() const { return ok_; }

 private:
  static std::string unit_note(std::string_view unit) {
    return unit.empty() ? std::string() : fmt::format(" ({})", unit);
  }
  std::string* why_;
  std::string* key_;
  bool ok_ = true;
};

void check_cantilever(const CantileverWing& w, Rules& r) {
  r.in("structure.cantilever.span_m", w.span_m, kPositive, "m");
  r.in("structure.cantilever.mass_per_length_kg_m", w.mass_per_length_kg_m, kPositive, "kg/m");
  r.in("structure.cantilever.inertia_per_length_kg_m", w.inertia_per_length_kg_m, kPositive, "kg m");
  r.in("structure.cantilever.bending_frequency_rad_s", w.bending_frequency_rad_s, kPositive, "rad/s");
  r.in("structure.cantilever.torsion_frequency_rad_s", w.torsion_frequency_rad_s, kPositive, "rad/s");
  r.in("structure.cantilever.bending_damping_ratio", w.bending_damping_ratio, kDampingRatio);
  r.in("structure.cantilever.torsion_damping_ratio", w.torsion_damping_ratio, kDampingRatio);
  r.in("structure.cantilever.reference_station", w.reference_station, kClosedUnit,
       "fraction of the span");
  if (w.reference_phi_h) r.in("structure.cantilever.reference_phi_h", *w.reference_phi_h, kFinite);
  if (w.reference_phi_a) r.in("structure.cantilever.reference_phi_a", *w.reference_phi_a, kFinite);
  for (const auto& [key, count] : {std::pair{"structure.cantilever.bending_modes", w.bending_modes},
                                   std::pair{"structure.cantilever.torsion_modes", w.torsion_modes}}) {
    if (r.ok() && !(count >= 0 && count <= kMaxCantileverModesPerKind)) {
      r.fail(key, fmt::format("{} = {}: must be an integer in [0, {}]", key, count, kMaxCantileverModesPerKind));
    }
  }
  if (r.ok() && w.bending_modes + w.torsion_modes < 1) {
    r.fail("structure.cantilever.bending_modes",
           "structure.cantilever.bending_modes = 0 and structure.cantilever.torsion_modes = 0: the wing needs at "
           "least one mode");
  }
  r.in("structure.cantilever.elastic_axis_a_h", w.elastic_axis_a_h, kClosedSymmetric, "semi-chords");
  r.in("structure.cantilever.mass_axis_x_alpha", w.mass_axis_x_alpha, kFinite, "semi-chords");
}

// r_alpha^2 = I_alpha / (m b^2) > x_alpha^2: the Ritz mass matrix is positive definite.
void check_cantilever_axes(const CantileverWing& w, double semi_chord_m, Rules& r) {
  const double r2 = w.inertia_per_length_kg_m / (w.mass_per_length_kg_m * semi_chord_m * semi_chord_m);
  if (r.ok() && !(r2 > w.mass_axis_x_alpha * w.mass_axis_x_alpha)) {
    r.fail("structure.cantilever.mass_axis_x_alpha",
           fmt::format("structure.cantilever.mass_axis_x_alpha = {}: |x_alpha| must be below the radius of gyration "
                       "r_alpha = sqrt(I_alpha / (m b^2)) = {:.6g} (else the mass matrix is not positive definite)",
                       w.mass_axis_x_alpha, std::sqrt(r2)));
  }
}

void check_modal(const ModalStructureDefinition& m, Rules& r) {
  if (!r.ok()) return;
  if (m.model == nullptr) {
    r.fail("structure.modal.file", "structure.modal.file: no modal model is loaded (structure.kind = \"modal\" "
                                   "needs the modal CSV of docs/cases.md)");
    return;
  }
  if (std::string why; !m.model->Validate(&why)) {
    r.fail("structure.modal.file", fmt::format("structure.modal.file {}: {}", m.source, why));
    return;
  }
  r.in("structure.modal.elastic_axis_a_h", m.elastic_axis_a_h, kClosedSymmetric, "semi-chords");
  // A chord_m column may vary along the span: geometry.chord_m is the reference chord of tau and of
  // the nondimensional groups, each station's chord its own (strip_structure_from_modal); the
  // column's positive, finite values are ModalModel::Validate's.
}

// Which aerodynamics along the span the structure allows.
void check_spanwise(const ModelDefinition& d, Rules& r) {
  if (!r.ok()) return;
  const AerodynamicsDefinition& a = d.aero;
  const StructureKind kind = d.structure.kind;
  if (d.strip_theory()) {
    if (kind == StructureKind::kTypicalSection) {
      r.fail("aero.spanwise", "aero.spanwise = \"strip\": a typical section (structure.kind = \"typical_section\") has "
                              "no span to put strips on; strip theory needs structure.kind = \"cantilever\" or "
                              "\"modal\"");
      return;
    }
    if (!(a.strip_stations >= 1 && a.strip_stations <= kMaxStripStations)) {
      r.fail("aero.strip_stations", fmt::format("aero.strip_stations = {}: must be an integer in [1, {}]", a.strip_stations, kMaxStripStations));
    }
    r.in("aero.strip_monitor_xi", a.strip_monitor_xi, kClosedUnit, "fraction of the span");
    return;
  }
  constexpr std::string_view kNeedsStrip =
      "the report's reference-station aerodynamics (aero.spanwise = \"reference_station\", the default) is the "
      "two-mode model of a 1 + 1-mode wing with both axes at mid-chord; set aero.spanwise = \"strip\"";
  if (kind == StructureKind::kModal) {
    r.fail("structure.kind", fmt::format("structure.kind = \"modal\": {}", kNeedsStrip));
  } else if (kind == StructureKind::kCantilever && !d.structure.cantilever.report_structure()) {
    const CantileverWing& w = d.structure.cantilever;
    const auto [key, value] = w.bending_modes != 1 ? std::pair{"bending_modes", double(w.bending_modes)}
                              : w.torsion_modes != 1 ? std::pair{"torsion_modes", double(w.torsion_modes)}
                              : w.elastic_axis_a_h != 0.0 ? std::pair{"elastic_axis_a_h", w.elastic_axis_a_h}
                                                          : std::pair{"mass_axis_x_alpha", w.mass_axis_x_alpha};
    const std::string full = fmt::format("structure.cantilever.{}", key);
    r.fail(full, fmt::format("{} = {}: {}", full, value, kNeedsStrip));
  }
}

// Pitch freeplay: a gap >= 0 (deg in the file) and a finite offset; with a gap, no pitch
// polynomial (the two are exclusive: which stiffness acts inside and beyond the gap would be a
// modelling choice the case does not state). `polynomial_keys` names the polynomial's keys.
void check_freeplay(double gap_rad, double offset_rad, bool pitch_polynomial, std::string_view polynomial_keys,
                    Rules& r) {
  constexpr std::string_view gap_key = "structure.typical_section.pitch_freeplay_gap_deg";
  r.angle_in(gap_key, gap_rad, kNonNegative);
  r.angle_in("structure.typical_section.pitch_freeplay_offset_deg", offset_rad, kFinite);
  if (r.ok() && gap_rad > 0.0 && pitch_polynomial) {
    r.fail(gap_key, fmt::format("{} = {:.12g} and {} are both given: pitch freeplay and the polynomial pitch "
                                "spring are exclusive (give one or the other)",
                                gap_key, gap_rad * kDegPerRad, polynomial_keys));
  }
}

void check_section(const TypicalSection& s, Rules& r) {
  r.in("structure.typical_section.elastic_axis_a_h", s.elastic_axis_a_h, kClosedSymmetric,
       "semi-chords");
  r.in("structure.typical_section.static_unbalance_x_alpha", s.static_unbalance_x_alpha,
       kOpenSymmetric, "semi-chords");
  r.in("structure.typical_section.radius_of_gyration_r_alpha", s.radius_of_gyration_r_alpha,
       kPositive, "semi-chords");
  r.in("structure.typical_section.frequency_ratio", s.frequency_ratio, kPositive);
  r.in("structure.typical_section.mass_ratio_mu", s.mass_ratio_mu, kPositive);
  r.in("structure.typical_section.pitch_frequency_rad_s", s.pitch_frequency_rad_s, kPositive, "rad/s");
  r.in("structure.typical_section.plunge_damping_ratio", s.plunge_damping_ratio, kDampingRatio);
  r.in("structure.typical_section.pitch_damping_ratio", s.pitch_damping_ratio, kDampingRatio);
  r.in("structure.typical_section.heave_mass_ratio", s.heave_mass_ratio, kAtLeastOne,
       "m_T / m: the heave mass includes the wing's");
  r.in("structure.typical_section.plunge_c2", s.plunge_c2, kFinite);
  r.in("structure.typical_section.plunge_c3", s.plunge_c3, kFinite);
  r.in("structure.typical_section.pitch_c2_per_rad", s.pitch_c2_per_rad, kFinite, "1/rad");
  r.in("structure.typical_section.pitch_c3_per_rad2", s.pitch_c3_per_rad2, kFinite, "1/rad^2");
  check_freeplay(s.pitch_freeplay_gap_rad, s.pitch_freeplay_offset_rad,
                 s.pitch_c2_per_rad != 0.0 || s.pitch_c3_per_rad2 != 0.0,
                 "structure.typical_section.pitch_c2_per_rad / pitch_c3_per_rad2", r);
  // The mass matrix mu pi [[m_T/m, -x], [-x, r^2]] is positive definite only if
  // r^2 m_T/m > x^2, i.e. r > |x| when the heave mass is the wing's.
  const double ratio = s.heave_mass_ratio;
  if (r.ok() && ratio == 1.0 && !(s.radius_of_gyration_r_alpha > std::abs(s.static_unbalance_x_alpha))) {
    const std::string_view key = "structure.typical_section.radius_of_gyration_r_alpha";
    r.fail(key, fmt::format("{} = {}: must exceed |structure.typical_section.static_unbalance_x_alpha| "
                            "= {} (else the mass matrix is not positive definite)",
                            key, s.radius_of_gyration_r_alpha, std::abs(s.static_unbalance_x_alpha)));
  } else if (r.ok() && !(s.radius_of_gyration_r_alpha * s.radius_of_gyration_r_alpha * ratio >
                         s.static_unbalance_x_alpha * s.static_unbalance_x_alpha)) {
    const std::string_view key = "structure.typical_section.radius_of_gyration_r_alpha";
    r.fail(key, fmt::format("{} = {}: must exceed |structure.typical_section.static_unbalance_x_alpha| / "
                            "sqrt(structure.typical_section.heave_mass_ratio) = {} (else the mass matrix "
                            "is not positive definite)",
                            key, s.radius_of_gyration_r_alpha,
                            std::abs(s.static_unbalance_x_alpha) / std::sqrt(ratio)));
  }
}

// The SI form's own rules, named by its keys; the groups it resolves to are then checked by
// check_section (only the positive-definite mass matrix can still fail there, and is worded
// for the SI keys here first).
void check_section_si(const TypicalSectionSi& s, double semi_chord_m, Rules& r) {
  constexpr std::string_view p = "structure.typical_section.";
  auto key = [&](std::string_view k) { return fmt::format("{}{}", p, k); };
  r.in(key("span_m"), s.span_m, kPositive, "m");
  r.in(key("elastic_axis_a_h"), s.elastic_axis_a_h, kClosedSymmetric, "semi-chords");
  r.in(key("static_unbalance_x_alpha"), s.static_unbalance_x_alpha, kOpenSymmetric, "semi-chords");
  r.in(key("pitch_inertia_kg_m2"), s.pitch_inertia_kg_m2, kPositive, "kg m^2");
  r.in(key("wing_mass_kg"), s.wing_mass_kg, kPositive, "kg");
  r.in(key("heave_mass_kg"), s.heave_mass_kg, kPositive, "kg");
  if (r.ok() && !(s.heave_mass_kg >= s.wing_mass_kg)) {
    r.fail(key("heave_mass_kg"),
           fmt::format("{} = {}: must be >= {} = {} (kg; the mass moving in heave includes the wing's)",
                       key("heave_mass_kg"), s.heave_mass_kg, key("wing_mass_kg"), s.wing_mass_kg));
  }
  r.in(key("plunge_stiffness_n_m"), s.plunge_stiffness_n_m, kPositive, "N/m");
  r.in(key("pitch_stiffness_n_m_rad"), s.pitch_stiffness_n_m_rad, kPositive, "N m/rad");
  r.in(key("plunge_stiffness2_n_m2"), s.plunge_stiffness2_n_m2, kFinite, "N/m^2");
  r.in(key("plunge_stiffness3_n_m3"), s.plunge_stiffness3_n_m3, kFinite, "N/m^3");
  r.in(key("pitch_stiffness2_n_m_rad2"), s.pitch_stiffness2_n_m_rad2, kFinite, "N m/rad^2");
  r.in(key("pitch_stiffness3_n_m_rad3"), s.pitch_stiffness3_n_m_rad3, kFinite, "N m/rad^3");
  check_freeplay(s.pitch_freeplay_gap_rad, s.pitch_freeplay_offset_rad,
                 s.pitch_stiffness2_n_m_rad2 != 0.0 || s.pitch_stiffness3_n_m_rad3 != 0.0,
                 "structure.typical_section.pitch_stiffness2_n_m_rad2 / pitch_stiffness3_n_m_rad3", r);
  if (s.plunge_damping_n_s_m) r.in(key("plunge_damping_n_s_m"), *s.plunge_damping_n_s_m, kNonNegative, "N s/m");
  if (s.pitch_damping_n_m_s_rad) {
    r.in(key("pitch_damping_n_m_s_rad"), *s.pitch_damping_n_m_s_rad, kNonNegative, "N m s/rad");
  }
  r.in(key("plunge_damping_ratio"), s.plunge_damping_ratio, kDampingRatio);
  r.in(key("pitch_damping_ratio"), s.pitch_damping_ratio, kDampingRatio);
  // I_alpha m_T > (m_w x_alpha b)^2: the mass matrix is positive definite.
  const double unbalance = s.wing_mass_kg * s.static_unbalance_x_alpha * semi_chord_m;
  if (r.ok() && !(s.pitch_inertia_kg_m2 * s.heave_mass_kg > unbalance * unbalance)) {
    r.fail(key("pitch_inertia_kg_m2"),
           fmt::format("{} = {}: must exceed (m_w x_alpha b)^2 / m_T = {} (kg m^2; else the mass matrix is "
                       "not positive definite)",
                       key("pitch_inertia_kg_m2"), s.pitch_inertia_kg_m2, unbalance * unbalance / s.heave_mass_kg));
  }
}

void check_load_coefficients(std::string_view table, const OneraLoadCoefficients& c, Rules& r) {
  r.in(fmt::format("aero.{}.s1", table), c.s1, kFinite);
  r.in(fmt::format("aero.{}.s2", table), c.s2, kFinite);
  r.in(fmt::format("aero.{}.s3", table), c.s3, kFinite);
  r.in(fmt::format("aero.{}.a0_per_rad", table), c.a0, kFinite, "1/rad");
}

void check_aero(const AerodynamicsDefinition& a, Rules& r) {
  check_load_coefficients("lift", a.lift, r);
  check_load_coefficients("moment", a.moment, r);
  if (a.lag == LagKind::kOnera) {
    // lambda1 is the lag's pole: > 0 for a lag that decays.
    r.in("aero.lag.lambda1", a.lambda1, kPositive);
    r.in("aero.lag.lambda2", a.lambda2, kFinite);
  }
  const OneraStallCoefficients& s = a.stall;
  r.in("aero.stall.r10", s.r10, kFinite);
  r.in("aero.stall.r12", s.r12, kFinite);
  r.in("aero.stall.r20", s.r20, kFinite);
  r.in("aero.stall.r22", s.r22, kFinite);
  r.in("aero.stall.r30", s.r30, kFinite);
  r.in("aero.stall.r32", s.r32, kFinite);
  const PolarDefinition& p = a.polar;
  if (p.kind == PolarDefinition::Kind::kLinear) {
    // attached flow: nothing to check
  } else if (p.kind == PolarDefinition::Kind::kBreakPoint) {
    r.angle_in("aero.polar.stall_angle_deg", p.stall_angle_rad, kStallAngleDeg);
    r.in("aero.polar.lift_deviation_slope_per_rad", p.lift_deviation_slope, kFinite, "1/rad");
    r.in("aero.polar.moment_deviation_slope_per_rad", p.moment_deviation_slope, kFinite, "1/rad");
  } else if (std::string why; r.ok() && !StaticDeviation::check_table(p.table_alpha_rad, p.table_cl,
                                                                        p.table_cm, &why)) {
    r.fail("aero.polar.table_file", "aero.polar.table_file: " + why);
  }
}

// One factor of a group, as the case file names it.
struct Factor {
  std::string_view key;
  double value;
};

// The group `value` (named `name` = `formula`) must lie in kGroupWindow; the message lists its
// factors and names, as the key, the factor farthest from 1 (the one most likely mistyped).
void check_group(std::string_view name, std::string_view formula, double value,
                 std::initializer_list<Factor> factors, Rules& r) {
  if (!r.ok() || kGroupWindow.contains(value)) return;
  const Factor* worst = factors.begin();
  std::string listed;
  for (const Factor& f : factors) {
    if (std::abs(std::log10(std::abs(f.value))) > std::abs(std::log10(std::abs(worst->value)))) worst = &f;
    listed += fmt::format("{}{} = {}", listed.empty() ? "" : ", ", f.key, f.value);
  }
  r.fail(worst->key, fmt::format("{} = {}: the {} {} = {:.4g} (from {}) lies outside [{:g}, {:g}], where the "
                                 "equations' terms no longer add in double precision",
                                 worst->key, worst->value, name, formula, value, listed, kGroupWindow.lo,
                                 kGroupWindow.hi));
}

void check_groups(const ModelDefinition& d, Rules& r) {
  const double b = d.semi_chord_m();
  if (d.structure.kind == StructureKind::kModal) {
    // The modal model's own checks (ModalModel::Validate) stand for its groups.
  } else if (d.structure.kind == StructureKind::kCantilever) {
    const CantileverWing& w = d.structure.cantilever;
    const Factor m{"structure.cantilever.mass_per_length_kg_m", w.mass_per_length_kg_m};
    const Factor chord{"geometry.chord_m", d.chord_m};
    check_group("mass ratio", "mu = m / (pi rho b^2)",
                w.mass_per_length_kg_m / (std::numbers::pi * d.air_density_kg_m3 * b * b),
                {m, {"flow.density_kg_m3", d.air_density_kg_m3}, chord}, r);
    check_group("inertia ratio", "I_alpha / (m b^2)", w.inertia_per_length_kg_m / (w.mass_per_length_kg_m * b * b),
                {{"structure.cantilever.inertia_per_length_kg_m", w.inertia_per_length_kg_m}, m, chord}, r);
    check_group("frequency ratio", "omega_h / omega_alpha", w.bending_frequency_rad_s / w.torsion_frequency_rad_s,
                {{"structure.cantilever.bending_frequency_rad_s", w.bending_frequency_rad_s},
                 {"structure.cantilever.torsion_frequency_rad_s", w.torsion_frequency_rad_s}},
                r);
  } else {
    const TypicalSection s = d.typical_section();
    check_group("mass ratio", "mu", s.mass_ratio_mu, {{"structure.typical_section.mass_ratio_mu", s.mass_ratio_mu}}, r);
    check_group("frequency ratio", "omega_h / omega_alpha", s.frequency_ratio,
                {{"structure.typical_section.frequency_ratio", s.frequency_ratio}}, r);
  }
}

// The lowest positive natural frequency of a modal model (a rigid-body mode has none to scale
// the reduced frequency with); that of the highest mode if all are zero.
double lowest_elastic_frequency(const ModalModel& m) {
  const Eigen::VectorXd omega = undamped_natural_frequencies_rad_s(m.mass, m.stiffness);
  for (Eigen::Index k = 0; k < omega.size(); ++k) {
    if (omega(k) > 0.0) return omega(k);
  }
  return omega.size() > 0 ? omega(omega.size() - 1) : 1.0;
}

}  // namespace

TypicalSection resolve_typical_section(const TypicalSectionSi& si, double semi_chord_m,
                                       double air_density_kg_m3) {
  const double b = semi_chord_m, l = si.span_m;
  const double m = si.wing_mass_kg / l, m_t = si.heave_mass_kg / l, i_a = si.pitch_inertia_kg_m2 / l;
  const double k_h = si.plunge_stiffness_n_m / l, k_a = si.pitch_stiffness_n_m_rad / l;
  const double omega_a = std::sqrt(k_a / i_a), omega_h = std::sqrt(k_h / m_t);
  TypicalSection t;
  t.elastic_axis_a_h = si.elastic_axis_a_h;
  t.static_unbalance_x_alpha = si.static_unbalance_x_alpha;
  t.radius_of_gyration_r_alpha = std::sqrt(i_a / (m * b * b));
  t.frequency_ratio = omega_h / omega_a;
  t.mass_ratio_mu = m / (std::numbers::pi * air_density_kg_m3 * b * b);
  t.pitch_frequency_rad_s = omega_a;
  t.heave_mass_ratio = m_t / m;
  t.plunge_damping_ratio = si.plunge_damping_n_s_m ? *si.plunge_damping_n_s_m / l / (2.0 * m_t * omega_h)
                                                   : si.plunge_damping_ratio;
  t.pitch_damping_ratio = si.pitch_damping_n_m_s_rad ? *si.pitch_damping_n_m_s_rad / l / (2.0 * i_a * omega_a)
                                                     : si.pitch_damping_ratio;
  // The span cancels in these ratios.
  t.plunge_c2 = si.plunge_stiffness2_n_m2 * b / si.plunge_stiffness_n_m;
  t.plunge_c3 = si.plunge_stiffness3_n_m3 * b * b / si.plunge_stiffness_n_m;
  t.pitch_c2_per_rad = si.pitch_stiffness2_n_m_rad2 / si.pitch_stiffness_n_m_rad;
  t.pitch_c3_per_rad2 = si.pitch_stiffness3_n_m_rad3 / si.pitch_stiffness_n_m_rad;
  t.pitch_freeplay_gap_rad = si.pitch_freeplay_gap_rad;
  t.pitch_freeplay_offset_rad = si.pitch_freeplay_offset_rad;
  return t;
}

TypicalSection ModelDefinition::typical_section() const {
  return structure.section_si ? resolve_typical_section(*structure.section_si, semi_chord_m(), air_density_kg_m3)
                              : structure.section;
}

bool ModelDefinition::ValidateSpeed(double speed_m_s, std::string* why) const {
  if (!(speed_m_s > 0.0 && std::isfinite(speed_m_s))) {
    return refuse(why, fmt::format("speed {} m/s: must be positive and finite", speed_m_s));
  }
  const double omega_alpha = torsion_frequency_rad_s();
  const double omega_h = structure.kind == StructureKind::kCantilever ? structure.cantilever.bending_frequency_rad_s
                         : structure.kind == StructureKind::kModal ? lowest_elastic_frequency(*structure.modal.model)
                                                                   : typical_section().frequency_ratio * omega_alpha;
  for (const auto& [name, omega] : {std::pair{"omega_h b / U", omega_h}, std::pair{"omega_alpha b / U", omega_alpha}}) {
    const double k = omega * semi_chord_m() / speed_m_s;
    if (!kGroupWindow.contains(k)) {
      return refuse(why, fmt::format("speed {} m/s: the reduced frequency {} = {:.4g} (b = {} m) lies outside "
                                     "[{:g}, {:g}], where the equations' terms no longer add in double precision",
                                     speed_m_s, name, k, semi_chord_m(), kGroupWindow.lo, kGroupWindow.hi));
    }
  }
  return true;
}

bool ModelDefinition::Validate(std::string* why, std::string* key) const {
  Rules r(why, key);
  r.in("flow.density_kg_m3", air_density_kg_m3, kPositive, "kg/m^3");
  r.in("geometry.chord_m", chord_m, kPositive, "m");
  r.angle_in("geometry.root_angle_deg", root_angle_rad, kIncidenceDeg);
  if (structure.kind == StructureKind::kCantilever) {
    check_cantilever(structure.cantilever, r);
    if (r.ok() && strip_theory()) check_cantilever_axes(structure.cantilever, semi_chord_m(), r);
  } else if (structure.kind == StructureKind::kModal) {
    check_modal(structure.modal, r);
  } else if (structure.section_si) {
    check_section_si(*structure.section_si, semi_chord_m(), r);
    if (r.ok()) check_section(typical_section(), r);
  } else {
    check_section(structure.section, r);
  }
  check_aero(aero, r);
  check_spanwise(*this, r);
  check_groups(*this, r);
  return r.ok();
}

double ModelDefinition::torsion_frequency_rad_s() const {
  if (structure.kind == StructureKind::kCantilever) return structure.cantilever.torsion_frequency_rad_s;
  if (structure.kind == StructureKind::kTypicalSection) return typical_section().pitch_frequency_rad_s;
  // Modal: the natural modes' frequencies, each mode's twist content measured in its eigenvector.
  const ModalModel& m = *structure.modal.model;
  const Eigen::VectorXd omega = undamped_natural_frequencies_rad_s(m.mass, m.stiffness);
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eig(m.stiffness, m.mass);
  if (eig.info() != Eigen::Success || omega.size() == 0) return 1.0;
  const double b = semi_chord_m();
  for (Eigen::Index k = 0; k < omega.size(); ++k) {
    const Eigen::VectorXd plunge = m.plunge_m * eig.eigenvectors().col(k);
    const Eigen::VectorXd twist = m.twist_rad * eig.eigenvectors().col(k);
    if (b * twist.cwiseAbs().maxCoeff() > plunge.cwiseAbs().maxCoeff()) return omega(k);
  }
  return omega(omega.size() - 1);
}

}  // namespace stallflutter
