#pragma once
/// @file
/// Case files: a TOML description of one aeroelastic case (model, default speed, disturbance,
/// simulation options), read, overridden with `--set key=value` and validated here, so that the
/// physics library only ever sees complete, checked definitions in SI units and radians. The
/// reader checks what is about the file (syntax, types, unknown keys, units); the model's
/// physics rules are ModelDefinition::Validate's, whose sentence it prefixes with the file or
/// the --set argument the key came from.
/// docs/cases.md is the reference for the keys.

#include <iosfwd>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "simulation/time_simulation.hpp"
#include "model/model_definition.hpp"
#include "model/strip_structure.hpp"

namespace stallflutter {

/// A case that cannot be used as given. The message is one line that names where the value came
/// from (the file or the --set argument), the dotted key, the value and what is allowed.
class CaseError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// [aero.stall.fit], which `fit --out` writes: the covariance of the fitted stall coefficients
/// (docs/cases.md). The analyses ignore it; `study` draws from it (`from_fit`).
struct StallFitCovariance {
  std::vector<std::string> parameters;          ///< the fitted coefficients ("r10", ...), in the covariance's order
  std::vector<std::vector<double>> covariance;  ///< symmetric, positive semi-definite (studies/sampling.hpp)
  int degrees_of_freedom = 0;                   ///< residuals - fitted coefficients; 0: not given
};

/// A loaded, validated case. Every field not given in the file keeps the ModelDefinition /
/// SimulationOptions / Disturbance default.
struct Case {
  ModelDefinition model;
  std::optional<double> speed_m_s;  ///< flow.speed_m_s: the default speed of `simulate`
  /// The run options, except cvode.max_step: CvodeOptions counts it in tau = U t / b, so it
  /// depends on the speed of the run; see simulation_options_at().
  SimulationOptions simulation;
  Disturbance disturbance;
  std::string source_path;  ///< the case file as given on the command line
  std::string description;  ///< free text, not used by the analyses
  double max_step_s = 0.0;  ///< simulation.max_step_s (0: no bound)
  /// With strip theory (model.strip_theory()): strip_structure_of(model), built once by the
  /// reader (so that whatever it refuses is a case error); null otherwise.
  std::shared_ptr<const StripStructure> strip;
  /// [aero.stall.fit], if the file has it (a fitted case).
  std::optional<StallFitCovariance> stall_fit;
};

/// Reads the case file at `path`, applies the `key=value` overrides in order and validates the
/// result. Throws CaseError.
Case load_case(const std::string& path, const std::vector<std::string>& set_overrides = {});

/// The case whose file text is `text`, read as if from the file `source_path` (named in the
/// messages; relative file keys are from its folder): load_case without the file (a case built
/// in Python). Throws CaseError.
Case load_case_text(const std::string& text, const std::string& source_path,
                    const std::vector<std::string>& set_overrides = {});

/// The case's simulation options for a run at `speed_m_s` (> 0), with max_step_s converted to
/// the integrator's tau.
SimulationOptions simulation_options_at(const Case& c, double speed_m_s);

/// Every key of the schema as a dotted path (e.g. "structure.cantilever.span_m"), in the
/// order of docs/cases.md.
std::vector<std::string> known_keys();

/// A static polar table as read from CSV: alpha in degrees as in the file.
struct PolarTable {
  std::vector<double> alpha_deg, cl, cm;
};

/// Parses polar table CSV text (header with alpha_deg, cl, cm among its columns, '#' comment
/// lines, >= 2 rows, alpha strictly increasing). `name` is the file name used in messages,
/// which carry its line and column. Throws CaseError.
PolarTable parse_polar_table(std::istream& in, const std::string& name);

}  // namespace stallflutter
