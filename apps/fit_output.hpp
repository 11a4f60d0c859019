#pragma once
/// @file
/// What `fit` writes of a fit: the fitted case file's header comment, the one-line coefficient
/// summary and the JSON document (docs/commands.md, "fit").

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "case_file.hpp"
#include "fit_loops.hpp"
#include "identification/onera_fit.hpp"

namespace stallflutter {

/// The comment block that heads the fitted case: the source case and its overrides, the loops,
/// the model, the residuals and standard errors (and, for the report model, how its r3 differs
/// from simulate's).
std::string fitted_case_header(const Case& c, const std::vector<std::string>& overrides, const FitSummary& s,
                               const std::vector<PreparedLoop>& loops);

/// The fitted file's [aero.stall.fit]: the names of `parameters`, their covariance and the
/// residual degrees of freedom (for a converged fit).
StallFitCovariance stall_fit_of(const FitSummary& s);

/// "r10 = 0.49 +- 0.17, ..." (fixed coefficients without an error).
std::string fitted_coefficients_text(const FitSummary& s);

/// The `fit --json` document. A fit that did not converge withholds its fitted values, errors,
/// correlation and covariance (null). simulate_check is empty when simulate's instantaneous dC stays admissible.
nlohmann::ordered_json fit_json(const FitSummary& s, const std::vector<PreparedLoop>& loops,
                                const std::string& simulate_check, double simulate_dc_max);

}  // namespace stallflutter
