#include "model/structural_model.hpp"

#include <cmath>
#include <numbers>

#include "model/mode_shapes.hpp"
#include "numerics/quadrature.hpp"

namespace stallflutter {

ModeIntegrals compute_mode_integrals() {
  ModeIntegrals m;
  m.i1 = integrate([](double x) { return bending_mode(x) * bending_mode(x); }, 0.0, 1.0);
  m.i2 = integrate([](double x) { return bending_mode(x) * torsion_mode(x); }, 0.0, 1.0);
  m.i3 = integrate([](double x) { return torsion_mode(x) * torsion_mode(x); }, 0.0, 1.0);
  m.i4 = integrate([](double x) { return bending_mode(x); }, 0.0, 1.0);
  m.i5 = integrate([](double x) { return torsion_mode(x); }, 0.0, 1.0);
  return m;
}

namespace {

// Cantilever: q1 the bending amplitude (h_ea = b phi_h q1), q2 the report's torsion coordinate
// (theta = phi_a q2 / 2, the mode gamma = phi_a y / c); so H = (phi_h, phi_a / 4), Theta = (0, phi_a / 2).
StructuralModel cantilever_model(const ModelDefinition& d) {
  const CantileverWing& w = d.structure.cantilever;
  const double b = d.semi_chord_m();
  const double mu = w.mass_per_length_kg_m / (std::numbers::pi * d.air_density_kg_m3 * b * b);
  const double r2 = w.inertia_per_length_kg_m / (w.mass_per_length_kg_m * b * b);
  const ModeIntegrals I = compute_mode_integrals();
  StructuralModel s;
  s.mass.diagonal() << mu * std::numbers::pi * I.i1, mu * std::numbers::pi * r2 * I.i3 / 4.0;
  const double wh = w.bending_frequency_rad_s, wa = w.torsion_frequency_rad_s;
  s.natural_frequencies_rad_s << wh, wa;
  s.stiffness_omega.diagonal() << s.mass(0, 0) * wh * wh, s.mass(1, 1) * wa * wa;
  s.damping_omega.diagonal() << 2.0 * w.bending_damping_ratio * wh * s.mass(0, 0),
      2.0 * w.torsion_damping_ratio * wa * s.mass(1, 1);
  ShapeIntegrals& g = s.shapes;
  g.hh << I.i1, 0.25 * I.i2, 0.25 * I.i2, I.i3 / 16.0;
  g.ht << 0.0, 0.5 * I.i2, 0.0, I.i3 / 8.0;
  g.th = g.ht.transpose();
  g.tt << 0.0, 0.0, 0.0, I.i3 / 4.0;
  g.h << I.i4, 0.25 * I.i5;
  g.t << 0.0, 0.5 * I.i5;
  const double phi_h = w.reference_phi_h.value_or(bending_mode(w.reference_station));
  const double phi_a = w.reference_phi_a.value_or(torsion_mode(w.reference_station));
  s.h_reference << phi_h, 0.25 * phi_a;
  s.theta_reference << 0.0, 0.5 * phi_a;
  s.elastic_axis_a_h = 0.0;
  return s;
}

// Typical section: q1 = h_ea / b (up), q2 = theta (nose-up). The quarter chord lies
// (1/2 + a_h) b ahead of the elastic axis, so H = (1, 1/2 + a_h), Theta = (0, 1); per unit span
// there is nothing to integrate. Centre of mass x_alpha b aft of the axis: it moves down under
// nose-up pitch, hence the negative coupling in the mass matrix (h up).
StructuralModel section_model(const ModelDefinition& d) {
  const TypicalSection t = d.typical_section();
  const double mp = t.mass_ratio_mu * std::numbers::pi;
  const double mp_heave = mp * t.heave_mass_ratio;  // m_T / (rho b^2)
  const double r2 = t.radius_of_gyration_r_alpha * t.radius_of_gyration_r_alpha;
  StructuralModel s;
  s.mass << mp_heave, -mp * t.static_unbalance_x_alpha, -mp * t.static_unbalance_x_alpha, mp * r2;
  const double wa = t.pitch_frequency_rad_s, wh = t.frequency_ratio * wa;
  s.natural_frequencies_rad_s << wh, wa;
  s.stiffness_omega.diagonal() << mp_heave * wh * wh, mp * r2 * wa * wa;
  s.damping_omega.diagonal() << 2.0 * t.plunge_damping_ratio * wh * mp_heave,
      2.0 * t.pitch_damping_ratio * wa * mp * r2;
  s.quadratic_stiffness << t.plunge_c2, t.pitch_c2_per_rad;
  s.cubic_stiffness << t.plunge_c3, t.pitch_c3_per_rad2;
  s.nonlinear_stiffness = t.nonlinear_stiffness();
  s.pitch_freeplay = t.pitch_freeplay();
  s.freeplay = Freeplay::of(t.pitch_freeplay_gap_rad, t.pitch_freeplay_offset_rad);
  const Eigen::Vector2d H(1.0, 0.5 + t.elastic_axis_a_h);
  const Eigen::Vector2d T(0.0, 1.0);
  ShapeIntegrals& g = s.shapes;
  g.hh = H * H.transpose();
  g.ht = H * T.transpose();
  g.th = T * H.transpose();
  g.tt = T * T.transpose();
  g.h = H;
  g.t = T;
  s.h_reference = H;
  s.theta_reference = T;
  s.elastic_axis_a_h = t.elastic_axis_a_h;
  return s;
}

}  // namespace

StructuralModel build_structural_model(const ModelDefinition& definition) {
  return definition.structure.kind == StructureKind::kCantilever ? cantilever_model(definition)
                                                                 : section_model(definition);
}

}  // namespace stallflutter
