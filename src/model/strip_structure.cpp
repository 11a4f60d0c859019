#include "model/strip_structure.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "numerics/option_checks.hpp"
#include "numerics/quadrature.hpp"

namespace stallflutter {

bool StripOptions::IsValid(std::string* why) const {
  if (stations < 1 || stations > kMaxStripStations) {
    return refuse(why, fmt::format("StripOptions::stations = {} must be in [1, {}]", stations, kMaxStripStations));
  }
  return true;
}

bool StripStructure::Validate(std::string* why) const {
  const Eigen::Index n = mass.rows(), stations = xi.size();
  if (n < 1 || n > kMaxModalModes) {
    return refuse(why, fmt::format("StripStructure::mass has {} modes; allowed: 1 to {}", n, kMaxModalModes));
  }
  if (stations < 1 || stations > kMaxStripStations) {
    return refuse(why, fmt::format("StripStructure::xi has {} stations; allowed: 1 to {}", stations, kMaxStripStations));
  }
  const bool square = mass.cols() == n && stiffness_omega.rows() == n && stiffness_omega.cols() == n &&
                      damping_omega.rows() == n && damping_omega.cols() == n;
  const bool shapes = h_qc.rows() == stations && h_qc.cols() == n && theta.rows() == stations && theta.cols() == n &&
                      weights.size() == stations && elastic_axis_a_h.size() == stations;
  if (!square || !shapes) {
    return refuse(why, fmt::format("StripStructure: the sizes disagree (M {}x{}, K {}x{}, D {}x{}, H {}x{}, Theta {}x{}, "
                                   "{} stations, {} weights, {} a_h)",
                                   mass.rows(), mass.cols(), stiffness_omega.rows(), stiffness_omega.cols(),
                                   damping_omega.rows(), damping_omega.cols(), h_qc.rows(), h_qc.cols(), theta.rows(),
                                   theta.cols(), stations, weights.size(), elastic_axis_a_h.size()));
  }
  if (!mass.allFinite() || !stiffness_omega.allFinite() || !damping_omega.allFinite() || !h_qc.allFinite() ||
      !theta.allFinite() || !xi.allFinite() || !weights.allFinite() || !elastic_axis_a_h.allFinite()) {
    return refuse(why, "StripStructure: a matrix or a station table has a non-finite entry");
  }
  if ((weights.array() <= 0.0).any()) return refuse(why, "StripStructure::weights must all be positive");
  if (chord_ratio.size() != 0) {
    if (chord_ratio.size() != stations) {
      return refuse(why, fmt::format("StripStructure::chord_ratio has {} values for {} stations: it must be empty "
                                     "(all 1) or have one per station",
                                     chord_ratio.size(), stations));
    }
    for (Eigen::Index i = 0; i < stations; ++i) {
      if (!(chord_ratio[i] > 0.0 && std::isfinite(chord_ratio[i]))) {
        return refuse(why, fmt::format("StripStructure::chord_ratio[{}] = {} must be positive and finite (the "
                                       "station's semi-chord over the reference one)",
                                       i, chord_ratio[i]));
      }
    }
  }
  if (!(semi_chord_m > 0.0 && std::isfinite(semi_chord_m)) || !(span_m > 0.0 && std::isfinite(span_m))) {
    return refuse(why, fmt::format("StripStructure: semi_chord_m = {} and span_m = {} must be positive and finite",
                                   semi_chord_m, span_m));
  }
  if ((mass - mass.transpose()).cwiseAbs().maxCoeff() > kModalSymmetryTolerance * mass.cwiseAbs().maxCoeff()) {
    return refuse(why, "StripStructure::mass is not symmetric");
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(mass, Eigen::EigenvaluesOnly);
  if (eigen.info() != Eigen::Success ||
      !(eigen.eigenvalues().minCoeff() > kModalDefinitenessTolerance * eigen.eigenvalues().maxCoeff())) {
    return refuse(why, "StripStructure::mass is not positive definite");
  }
  return true;
}

const char* to_string(StripStructureTermination termination) {
  switch (termination) {
    case StripStructureTermination::kBuilt: return "built";
    case StripStructureTermination::kInvalidModel: return "invalid_model";
    case StripStructureTermination::kInvalidInput: return "invalid_input";
    case StripStructureTermination::kInvalidOptions: return "invalid_options";
    case StripStructureTermination::kNotStripTheory: return "not_strip_theory";
    case StripStructureTermination::kUnusableModes: return "unusable_modes";
  }
  return "invalid_options";
}

std::string StripStructureResult::BriefReport() const {
  return fmt::format("{}: {} modes, {} stations: {}", to_string(termination), structure.mode_count(),
                     structure.station_count(), message);
}

StripStructureResult strip_structure_from_modal(const ModalModel& model, double air_density_kg_m3,
                                                double semi_chord_m, double elastic_axis_a_h,
                                                const StripOptions& options) {
  StripStructureResult out;
  if (!options.IsValid(&out.message)) return out;
  out.termination = StripStructureTermination::kInvalidModel;
  if (!model.Validate(&out.message)) return out;
  out.termination = StripStructureTermination::kInvalidInput;
  // The reference semi-chord: the caller's, or (0) the table's first chord / 2.
  const double b = semi_chord_m == 0.0 && !model.chord_m.empty() ? 0.5 * model.chord_m.front() : semi_chord_m;
  if (!(b > 0.0 && std::isfinite(b)) || !(air_density_kg_m3 > 0.0 && std::isfinite(air_density_kg_m3)) ||
      !(std::abs(elastic_axis_a_h) <= 1.0)) {
    out.message = fmt::format("the semi-chord {} m and the air density {} kg/m^3 must be positive and finite, a_h = {} "
                              "in [-1, 1]",
                              b, air_density_kg_m3, elastic_axis_a_h);
    return out;
  }
  const int n = model.mode_count();
  const double y0 = model.y_m.front(), span = model.y_m.back() - y0;
  const QuadratureRule rule = gauss_legendre_rule(options.stations, 0.0, 1.0);
  StripStructure& s = out.structure;
  s.span_m = span;
  s.semi_chord_m = b;
  const double scale = air_density_kg_m3 * b * b * b * b * span;  // rho b^4 l
  s.mass = model.mass / scale;
  s.stiffness_omega = model.stiffness / scale;
  s.damping_omega = model.damping / scale;
  s.xi = Eigen::Map<const Eigen::VectorXd>(rule.nodes.data(), options.stations);
  s.weights = Eigen::Map<const Eigen::VectorXd>(rule.weights.data(), options.stations);
  s.h_qc.resize(options.stations, n);
  s.theta.resize(options.stations, n);
  s.elastic_axis_a_h.resize(options.stations);
  s.chord_ratio = Eigen::VectorXd::Ones(options.stations);
  // A constant column is taken as it is (its linear interpolation could round off it by an ulp,
  // and one chord ratio keeps the frequency domain at one evaluation of C per frequency).
  const bool one_chord = std::all_of(model.chord_m.begin(), model.chord_m.end(),
                                     [&](double c) { return c == model.chord_m.front(); });
  for (int i = 0; i < options.stations; ++i) {
    const double y = y0 + span * s.xi[i];
    const double a_h = model.elastic_axis_a_h.empty() ? elastic_axis_a_h : model.elastic_axis_a_h_at(y);
    const double b_s = model.chord_m.empty() ? b : 0.5 * (one_chord ? model.chord_m.front() : model.chord_at(y));
    s.elastic_axis_a_h[i] = a_h;
    s.chord_ratio[i] = b_s / b;
    for (int k = 0; k < n; ++k) {
      const SpanwiseDeflection d = model.mode(k, y);
      s.h_qc(i, k) = (d.plunge_m + (0.5 + a_h) * b_s * d.twist_rad) / b;
      s.theta(i, k) = d.twist_rad;
    }
  }
  // Every station at the reference chord: no chord ratio (the systems then skip the scalings).
  if ((s.chord_ratio.array() == 1.0).all()) s.chord_ratio.resize(0);
  out.termination = StripStructureTermination::kBuilt;
  out.message = fmt::format("{} modes at {} Gauss-Legendre stations over {} m", n, options.stations, span);
  return out;
}

CantileverProperties cantilever_properties_of(const ModelDefinition& definition) {
  const CantileverWing& wing = definition.structure.cantilever;
  CantileverProperties p = cantilever_properties(wing, definition.chord_m);
  p.elastic_axis_a_h = wing.elastic_axis_a_h;
  p.mass_axis_x_alpha = wing.mass_axis_x_alpha;
  return p;
}

CantileverModalModel cantilever_modal_model_of(const ModelDefinition& definition) {
  const CantileverWing& wing = definition.structure.cantilever;
  const CantileverModes modes = compute_cantilever_modes(cantilever_properties_of(definition),
                                                         {wing.bending_modes, wing.torsion_modes});
  if (!modes.usable()) {
    CantileverModalModel out;
    out.termination = CantileverModalTermination::kUnusableModes;
    out.message = modes.BriefReport();
    return out;
  }
  CantileverModalOptions options;
  options.bending_damping_ratio = wing.bending_damping_ratio;
  options.torsion_damping_ratio = wing.torsion_damping_ratio;
  return modal_model_from_cantilever(modes, options);
}

StripStructureResult strip_structure_of(const ModelDefinition& definition) {
  StripStructureResult out;
  if (!definition.strip_theory() || definition.structure.kind == StructureKind::kTypicalSection) {
    out.termination = StripStructureTermination::kNotStripTheory;
    out.message = "the definition does not ask for strip theory (aero.spanwise = \"strip\" on a cantilever or a modal "
                  "structure)";
    return out;
  }
  StripOptions options;
  options.stations = definition.aero.strip_stations;
  const double rho = definition.air_density_kg_m3, b = definition.semi_chord_m();
  if (definition.structure.kind == StructureKind::kModal) {
    const ModalStructureDefinition& modal = definition.structure.modal;
    if (modal.model == nullptr) {
      out.termination = StripStructureTermination::kInvalidModel;
      out.message = "the modal structure has no model loaded";
      return out;
    }
    return strip_structure_from_modal(*modal.model, rho, b, modal.elastic_axis_a_h, options);
  }
  const CantileverModalModel modal = cantilever_modal_model_of(definition);
  if (!modal.usable()) {
    out.termination = StripStructureTermination::kUnusableModes;
    out.message = modal.BriefReport();
    return out;
  }
  return strip_structure_from_modal(modal.model, rho, b, definition.structure.cantilever.elastic_axis_a_h, options);
}

Eigen::VectorXd StripStructure::chord_ratios() const {
  return chord_ratio.size() == 0 ? Eigen::VectorXd::Ones(xi.size()) : chord_ratio;
}

Eigen::MatrixXd strip_lift_weights(const StripStructure& structure) {
  return (structure.weights.array() * structure.chord_ratios().array()).matrix().asDiagonal() * structure.h_qc;
}

Eigen::MatrixXd strip_moment_weights(const StripStructure& structure) {
  const Eigen::ArrayXd rho = structure.chord_ratios().array();
  return (2.0 * structure.weights.array() * rho * rho).matrix().asDiagonal() * structure.theta;
}

Eigen::MatrixXd strip_apparent_mass(const StripStructure& structure, const OneraLoadCoefficients& lift,
                                    const OneraLoadCoefficients& moment) {
  // The loads per q'': s1 rho alpha' carries -s1 rho H q'', s2 rho^2 theta'' carries s2 rho^2 Theta q''.
  const Eigen::VectorXd rho = structure.chord_ratios();
  const Eigen::MatrixXd rho_h = rho.asDiagonal() * structure.h_qc;
  const Eigen::MatrixXd rho2_theta = rho.array().square().matrix().asDiagonal() * structure.theta;
  return strip_lift_weights(structure).transpose() * (-lift.s1 * rho_h + lift.s2 * rho2_theta) +
         strip_moment_weights(structure).transpose() * (-moment.s1 * rho_h + moment.s2 * rho2_theta);
}

std::vector<StripCirculationGroup> strip_circulation_groups(const StripStructure& structure, double lift_slope,
                                                            double moment_slope) {
  const Eigen::VectorXd rho = structure.chord_ratios();
  const Eigen::MatrixXd g = lift_slope * strip_lift_weights(structure) + moment_slope * strip_moment_weights(structure);
  const Eigen::Index n = structure.mode_count();
  std::vector<StripCirculationGroup> groups;
  for (Eigen::Index s = 0; s < rho.size(); ++s) {
    auto group = std::find_if(groups.begin(), groups.end(),
                              [&](const StripCirculationGroup& x) { return x.chord_ratio == rho[s]; });
    if (group == groups.end()) {
      groups.push_back({rho[s], Eigen::MatrixXd::Zero(n, n), Eigen::MatrixXd::Zero(n, n)});
      group = groups.end() - 1;
    }
    group->on_theta += g.row(s).transpose() * structure.theta.row(s);
    group->on_h += g.row(s).transpose() * structure.h_qc.row(s);
  }
  return groups;
}

int nearest_strip_station(const StripStructure& structure, double xi) {
  Eigen::Index best = 0;
  (structure.xi.array() - xi).abs().minCoeff(&best);
  return static_cast<int>(best);
}

StripStructure uniform_strip_structure(const StructuralModel& model, double semi_chord_m, int stations) {
  StripStructure s;
  s.mass = model.mass;
  s.stiffness_omega = model.stiffness_omega;
  s.damping_omega = model.damping_omega;
  s.h_qc = model.h_reference.transpose().replicate(stations, 1);
  s.theta = model.theta_reference.transpose().replicate(stations, 1);
  s.xi = Eigen::VectorXd::LinSpaced(stations, 0.5 / stations, 1.0 - 0.5 / stations);
  s.weights = Eigen::VectorXd::Constant(stations, 1.0 / stations);
  s.elastic_axis_a_h = Eigen::VectorXd::Constant(stations, model.elastic_axis_a_h);
  s.semi_chord_m = semi_chord_m;  // one chord: chord_ratio stays empty (all 1)
  return s;
}

}  // namespace stallflutter
