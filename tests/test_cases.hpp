#pragma once
// Model definitions shared by the physics tests, built in code so that the physics tests do
// not depend on the case-file loader.

#include <numbers>

#include "model/model_definition.hpp"

namespace stallflutter::testing {

inline constexpr double kDegree = std::numbers::pi / 180.0;

/// The report's wing with the admissible ONERA set of cases/stall-flutter-lco.toml.
inline ModelDefinition stall_flutter_wing(double root_angle_deg = 8.0) {
  ModelDefinition d;
  d.name = "stall-flutter-lco";
  d.root_angle_rad = root_angle_deg * kDegree;
  d.structure.cantilever.reference_phi_h = 1.31538;
  d.structure.cantilever.reference_phi_a = 0.8446;
  d.aero.stall = {0.25, 0.1, 0.2, 0.1, 0.0, -0.6};
  return d;
}

/// Lee, Price and Wong's typical section with Jones' lag (Theodorsen-like aerodynamics).
inline ModelDefinition lee_price_wong_section() {
  ModelDefinition d;
  d.chord_m = 2.0;  // b = 1 m: U* = U / omega_alpha
  d.structure.kind = StructureKind::kTypicalSection;
  d.structure.section = TypicalSection{-0.5, 0.25, 0.5, 0.2, 100.0, 1.0, 0.0, 0.0};
  d.aero.lift = {std::numbers::pi, std::numbers::pi / 2.0, 0.0, 2.0 * std::numbers::pi};
  d.aero.lag = LagKind::kJones;
  return d;
}

/// The default typical section at an 8 deg root angle: a pitch-rate kick stalls it and it
/// reattaches (the strip model's reductions to the reference-station model use it).
inline ModelDefinition stalling_section() {
  ModelDefinition d;
  d.structure.kind = StructureKind::kTypicalSection;
  d.root_angle_rad = 8.0 * kDegree;
  return d;
}

}  // namespace stallflutter::testing
