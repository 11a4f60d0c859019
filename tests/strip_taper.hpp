#pragma once
// A wing of a case as strip theory with its chord column changed (issue 11, a chord that varies
// along the span): the definition's cantilever tabulated as the modal model `modes` writes
// (cantilever_modal_model_of), its chord column replaced, then strip_structure_from_modal with
// the definition's semi-chord as the reference b.

#include <functional>

#include "model/model_definition.hpp"
#include "model/modal_model.hpp"
#include "model/strip_structure.hpp"

namespace stallflutter::testing {

/// The cantilever of `d` as a modal model with the chord chord_m(y) at every station.
inline ModalModel modal_wing_with_chord(const ModelDefinition& d, const std::function<double(double)>& chord_m) {
  ModalModel m = cantilever_modal_model_of(d).model;
  for (std::size_t i = 0; i < m.y_m.size(); ++i) m.chord_m[i] = chord_m(m.y_m[i]);
  return m;
}

/// The chord of `d` at the root falling linearly to `tip_ratio` times it at the tip.
inline std::function<double(double)> linear_taper(const ModelDefinition& d, double tip_ratio) {
  const double root = d.chord_m, span = d.structure.cantilever.span_m;
  return [=](double y) { return root * (1.0 + (tip_ratio - 1.0) * y / span); };
}

/// strip_structure_from_modal of `model` at `stations` stations with reference semi-chord
/// `semi_chord_m` and the definition's density and a_h.
inline StripStructure strip_of(const ModalModel& model, const ModelDefinition& d, double semi_chord_m, int stations) {
  StripOptions options;
  options.stations = stations;
  return strip_structure_from_modal(model, d.air_density_kg_m3, semi_chord_m, d.structure.cantilever.elastic_axis_a_h,
                                    options)
      .structure;
}

}  // namespace stallflutter::testing
