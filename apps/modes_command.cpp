#include "modes_command.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "command_context.hpp"
#include "json_output.hpp"
#include "modal_file.hpp"
#include "model/cantilever_structure.hpp"
#include "model/modal_model.hpp"
#include "model/strip_structure.hpp"
#include "model/structural_model.hpp"

namespace stallflutter {

namespace {

struct ModesArguments {
  CaseInput input;
  FileOption out;
  int stations = CantileverModalOptions{}.stations;
  std::string basis = "coupled";
  bool json = false;
};

/// One natural mode as printed: its name ("bending 1", "torsion 1", "plunge", "pitch", "1"),
/// frequency and, where the structure has one in SI units, its generalised mass.
struct ModeLineOut {
  std::string name;
  double frequency_rad_s = 0.0;
  std::optional<double> generalised_mass_kg_m2;
};

struct StructureModes {
  std::string structure;  ///< "cantilever" or "typical_section"
  std::string description;
  std::vector<ModeLineOut> uncoupled, coupled;
};

double hz(double rad_s) { return rad_s / (2.0 * std::numbers::pi); }

StructureModes typical_section_modes(const Case& c) {
  // The nondimensional M and K_omega (rad^2/s^2) of the section: their eigenvalues are omega^2.
  const StructuralModel s = build_structural_model(c.model);
  const Eigen::VectorXd coupled = undamped_natural_frequencies_rad_s(s.mass, s.stiffness_omega);
  if (coupled.size() != 2) throw SolverFailure("the typical section's coupled frequencies did not solve");
  StructureModes m{"typical_section", "typical section (per unit span: no span, no mode shapes)", {}, {}};
  m.uncoupled = {{"plunge", s.natural_frequencies_rad_s(0), {}}, {"pitch", s.natural_frequencies_rad_s(1), {}}};
  m.coupled = {{"1", coupled(0), {}}, {"2", coupled(1), {}}};
  return m;
}

StructureModes cantilever_modes(const CantileverModes& modes) {
  const CantileverProperties& p = modes.properties;
  StructureModes m{"cantilever",
                   fmt::format("cantilever, {} bending + {} torsion modes (Rayleigh-Ritz), span {:.6g} m, chord "
                               "{:.6g} m, a_h = {:.6g}, x_alpha = {:.6g}",
                               modes.bending_modes, modes.torsion_modes, p.semi_span_m, p.chord_m, p.elastic_axis_a_h,
                               p.mass_axis_x_alpha),
                   {},
                   {}};
  for (int i = 0; i < modes.mode_count(); ++i) {
    const bool bending = i < modes.bending_modes;
    m.uncoupled.push_back({fmt::format("{} {}", bending ? "bending" : "torsion",
                                       bending ? i + 1 : i - modes.bending_modes + 1),
                           std::sqrt(modes.stiffness(i, i) / modes.mass(i, i)), modes.mass(i, i)});
  }
  for (int k = 0; k < modes.mode_count(); ++k) {
    m.coupled.push_back({std::to_string(k + 1), modes.frequencies_rad_s(k), modes.generalised_masses(k)});
  }
  return m;
}

/// A modal structure: its modes as given (uncoupled: sqrt(K_kk / M_kk) with M_kk) and the
/// natural modes of M and K.
StructureModes modal_modes(const Case& c) {
  const ModalModel& model = *c.model.structure.modal.model;
  const Eigen::VectorXd coupled = undamped_natural_frequencies_rad_s(model.mass, model.stiffness);
  if (coupled.size() != model.mode_count()) throw SolverFailure("the modal model's natural frequencies did not solve");
  StructureModes m{"modal",
                   fmt::format("modal, {} modes at {} stations from {}", model.mode_count(), model.station_count(),
                               c.model.structure.modal.source),
                   {},
                   {}};
  for (int k = 0; k < model.mode_count(); ++k) {
    m.uncoupled.push_back(
        {std::to_string(k + 1), std::sqrt(std::max(0.0, model.stiffness(k, k)) / model.mass(k, k)), model.mass(k, k)});
    m.coupled.push_back({std::to_string(k + 1), coupled(k), {}});
  }
  return m;
}

std::string modes_table(const StructureModes& m) {
  std::string s = fmt::format("Structure         {}\n", m.description);
  const bool masses = m.structure != "typical_section";
  auto table = [&](const char* title, const std::vector<ModeLineOut>& lines) {
    s += fmt::format("{}\n  {:<10} {:>16} {:>16}{}\n", title, "mode", "frequency_hz", "frequency_rad_s",
                     masses ? fmt::format(" {:>22}", "generalised_mass_kg_m2") : "");
    for (const ModeLineOut& l : lines) {
      s += fmt::format("  {:<10} {:>16.10g} {:>16.10g}{}\n", l.name, hz(l.frequency_rad_s), l.frequency_rad_s,
                       l.generalised_mass_kg_m2 ? fmt::format(" {:>22.10g}", *l.generalised_mass_kg_m2) : "");
    }
  };
  const bool modal = m.structure == "modal";
  table(modal ? "Modes as given (sqrt(K_kk / M_kk), M_kk)"
        : masses ? "Uncoupled modes (the assumed modes alone)"
                 : "Uncoupled modes",
        m.uncoupled);
  table(modal ? "Natural modes of M and K" : masses ? "Coupled modes (unit-norm mode vectors)" : "Coupled modes",
        m.coupled);
  return s;
}

nlohmann::ordered_json modes_json(const StructureModes& m) {
  auto lines = [](const std::vector<ModeLineOut>& ls) {
    nlohmann::ordered_json a = nlohmann::ordered_json::array();
    for (const ModeLineOut& l : ls) {
      a.push_back({{"mode", l.name},
                   {"frequency_hz", hz(l.frequency_rad_s)},
                   {"frequency_rad_s", l.frequency_rad_s},
                   {"generalised_mass_kg_m2", json_value(l.generalised_mass_kg_m2)}});
    }
    return a;
  };
  return {{"structure", m.structure}, {"uncoupled_modes", lines(m.uncoupled)}, {"coupled_modes", lines(m.coupled)}};
}

int run_modes(const ModesArguments& a) {
  const Case c = a.input.load();
  const bool cantilever = c.model.structure.kind == StructureKind::kCantilever;
  const bool modal = c.model.structure.kind == StructureKind::kModal;
  if (modal && a.out.given()) {
    throw UsageError(fmt::format("--out '{}': {} is already a modal structure (structure.modal.file = {}); there is "
                                 "nothing to tabulate",
                                 a.out.path, a.input.path, c.model.structure.modal.source));
  }
  if (!cantilever && !modal && a.out.given()) {
    throw UsageError(fmt::format("--out '{}': {} is a typical section, which has no span and so no mode shapes to "
                                 "tabulate; the modal CSV is written for cantilever cases",
                                 a.out.path, a.input.path));
  }
  CantileverModalOptions options;
  options.stations = a.stations;
  options.basis = a.basis == "assumed" ? CantileverModalBasis::kAssumed : CantileverModalBasis::kCoupled;
  if (cantilever) {
    options.bending_damping_ratio = c.model.structure.cantilever.bending_damping_ratio;
    options.torsion_damping_ratio = c.model.structure.cantilever.torsion_damping_ratio;
  }
  if (a.stations < 2 || a.stations > kMaxCantileverModalStations) {
    throw UsageError(fmt::format("--stations {}: must lie in [2, {}] (the span stations of the modal CSV)", a.stations,
                                 kMaxCantileverModalStations));
  }
  check_outputs({{"CASE", a.input.path}}, {a.out.named()});

  StructureModes printed;
  if (cantilever) {
    // The case's Ritz modes (by default the report's 1 + 1 with both axes at mid-chord).
    const CantileverWing& wing = c.model.structure.cantilever;
    const CantileverModes modes =
        compute_cantilever_modes(cantilever_properties_of(c.model), {wing.bending_modes, wing.torsion_modes});
    if (!modes.usable()) throw SolverFailure(modes.BriefReport());
    printed = cantilever_modes(modes);
    if (a.out.given()) {
      const CantileverModalModel modal = modal_model_from_cantilever(modes, options);
      if (!modal.usable()) throw SolverFailure(modal.BriefReport());
      const std::string title =
          fmt::format("stallflutter modes of {}: the {} modes of the cantilever ({} bending + {} torsion), {} stations",
                      case_title(c), to_string(options.basis), modes.bending_modes, modes.torsion_modes,
                      options.stations);
      a.out.write([&](std::ostream& os) { write_modal_csv(os, modal.model, title); });
    }
  } else if (modal) {
    printed = modal_modes(c);
  } else {
    printed = typical_section_modes(c);
  }
  if (a.json) {
    print_json(modes_json(printed));
  } else {
    command_output() << modes_table(printed);
  }
  return kExitOk;
}

}  // namespace

Command add_modes(CLI::App& app) {
  auto args = std::make_shared<ModesArguments>();
  CLI::App* cmd = app.add_subcommand(
      "modes",
      "The natural frequencies of the case's structure (uncoupled and coupled, with the generalised masses) "
      "and, for a cantilever, its mode shapes in the modal CSV");
  args->input.add_to(*cmd);
  args->out.add_to(*cmd, "Write the modes as a modal CSV (docs/cases.md) to this file ('-': standard output)");
  cmd->add_option("--stations", args->stations,
                  "Span stations of the modal CSV, evenly spaced from root to tip (2 to 100000; default 201)")
      ->type_name("N");
  cmd->add_option("--basis", args->basis,
                  "Modes written: coupled (the natural modes, diagonal matrices; default) or assumed (the "
                  "Rayleigh-Ritz modes and matrices)")
      ->check(CLI::IsMember({"coupled", "assumed"}))
      ->type_name("NAME");
  cmd->add_flag("--json", args->json, "Print the frequencies as one JSON object");
  return {cmd, [args] { return run_modes(*args); }};
}

}  // namespace stallflutter
