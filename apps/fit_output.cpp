#include "fit_output.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

#include "identification/loop_fourier.hpp"
#include "numerics/angles.hpp"

namespace stallflutter {

using Json = nlohmann::ordered_json;

std::string fitted_case_header(const Case& c, const std::vector<std::string>& overrides, const FitSummary& s,
                               const std::vector<PreparedLoop>& loops) {
  std::string h = fmt::format("# Written by `stallflutter fit`: {}", c.source_path);
  for (const std::string& o : overrides) h += " --set " + o;
  h += "\n# with [aero.stall] replaced by the coefficients fitted to\n";
  for (const PreparedLoop& l : loops) h += fmt::format("#   {} ({} points; motion: {})\n", l.file.name, l.file.rows(), l.motion_source);
  h += fmt::format("# {} model{}; RMS CL residual {:.6g}{}; {}.\n# Standard errors:", to_string(s.model),
                   s.admissible ? fmt::format(", admissible over |dC| <= {:.6g}", s.dc_max) : "", s.rms_cl,
                   s.moment_points > 0 ? fmt::format(", RMS CM residual {:.6g}", s.rms_cm) : "", s.message);
  for (int j : s.parameters) {
    h += fmt::format(" {} {:.3g}", kStallCoefficientNames[static_cast<std::size_t>(j)], s.standard_errors[static_cast<std::size_t>(j)]);
  }
  h += "\n# [aero.stall.fit]: their covariance (`study` draws from it: from_fit, docs/studies.md).\n";
  if (s.model == LoopModel::kReport) {
    // The two listings' r3 differ; the set is written as fitted (docs/identification.md, 3.1).
    const OneraStallCoefficients& r = s.coefficients;
    h += "# The report model is the FIT listing's closed form (FUNCVN): r1, r2, r3 frozen at each loop's\n"
         "# mean deviation dCL0, and r3 = (r30 + r32 dC^2) r20. simulate, hb and sweep use the FLUTTER\n"
         "# listing's r3 = (r30 + r32 dC^2) (r20 + r22 dC^2)^2 at the instantaneous dC. The coefficients\n"
         "# below are as fitted, not converted, so r3 differs:\n";
    for (std::size_t l = 0; l < loops.size(); ++l) {
      const double d = s.loops[l].frozen_dc;
      h += fmt::format("#   {}: dCL0 = {:.6g}, r3 = {:.6g} as fitted, {:.6g} in simulate\n", loops[l].file.name, d,
                       (r.r30 + r.r32 * d * d) * r.r20, r.r3(d));
    }
  }
  return h + "\n";
}

StallFitCovariance stall_fit_of(const FitSummary& s) {
  StallFitCovariance fit;
  for (int p : s.parameters) fit.parameters.emplace_back(kStallCoefficientNames[static_cast<std::size_t>(p)]);
  for (Eigen::Index r = 0; r < s.covariance.rows(); ++r) {
    std::vector<double> row;
    for (Eigen::Index c = 0; c < s.covariance.cols(); ++c) row.push_back(s.covariance(r, c));
    fit.covariance.push_back(std::move(row));
  }
  fit.degrees_of_freedom = s.degrees_of_freedom;
  return fit;
}

/// "r10 = 0.49 +- 0.17, ..." (fixed coefficients without an error).
std::string fitted_coefficients_text(const FitSummary& s) {
  std::string text;
  const std::array<double, 6> r = to_array(s.coefficients);
  for (std::size_t j = 0; j < 6; ++j) {
    const bool free = std::find(s.parameters.begin(), s.parameters.end(), static_cast<int>(j)) != s.parameters.end();
    text += fmt::format("{}{} = {:.6g}{}", j == 0 ? "" : ", ", kStallCoefficientNames[j], r[j],
                        free ? fmt::format(" +- {:.2g}", s.standard_errors[j]) : std::string(" (fixed)"));
  }
  return text;
}

nlohmann::ordered_json fit_json(const FitSummary& s, const std::vector<PreparedLoop>& loops, const std::string& simulate_check,
              double simulate_dc_max) {
  const bool ok = s.converged();
  Json j;
  j["termination"] = to_string(s.termination);
  j["message"] = s.message;
  j["model"] = to_string(s.model);
  j["admissible"] = s.admissible;
  j["dc_max"] = s.dc_max;
  Json names = Json::array();
  for (int p : s.parameters) names.push_back(kStallCoefficientNames[static_cast<std::size_t>(p)]);
  j["parameters"] = names;
  Json coefficients = Json::object();
  const std::array<double, 6> start = to_array(s.initial), fitted = to_array(s.coefficients);
  for (std::size_t k = 0; k < 6; ++k) {
    const bool free = std::find(s.parameters.begin(), s.parameters.end(), static_cast<int>(k)) != s.parameters.end();
    coefficients[kStallCoefficientNames[k]] = Json{
        {"fitted", free},
        {"start", start[k]},
        {"value", free && !ok ? Json(nullptr) : Json(fitted[k])},
        {"standard_error", free ? (ok ? Json(s.standard_errors[k]) : Json(nullptr)) : Json(0.0)}};
  }
  j["coefficients"] = coefficients;
  const auto matrix = [ok](const Eigen::MatrixXd& m) {
    if (!ok) return Json(nullptr);
    Json rows = Json::array();
    for (Eigen::Index r = 0; r < m.rows(); ++r) {
      Json row = Json::array();
      for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
      rows.push_back(row);
    }
    return rows;
  };
  j["correlation"] = matrix(s.correlation);
  j["covariance"] = matrix(s.covariance);
  j["chi_square"] = s.chi_square;
  j["rms_residual_cl"] = s.rms_cl;
  j["rms_residual_cm"] = s.moment_points > 0 ? Json(s.rms_cm) : Json(nullptr);
  j["lift_points"] = s.lift_points;
  j["moment_points"] = s.moment_points;
  j["degrees_of_freedom"] = s.degrees_of_freedom;
  j["iterations"] = s.iterations;
  j["successful_steps"] = s.successful_steps;
  j["model_evaluations"] = s.model_evaluations;
  j["initial_cost"] = s.initial_cost;
  j["final_cost"] = s.final_cost;
  const Identifiability& id = s.identifiability;
  Json singular = Json::array(), determined = Json::array(), undetermined = Json::array();
  for (Eigen::Index k = 0; k < id.singular_values.size(); ++k) {
    singular.push_back(id.singular_values[k]);
    Json vector = Json::object();
    for (Eigen::Index r = 0; r < id.right_singular_vectors.rows(); ++r) {
      vector[kStallCoefficientNames[static_cast<std::size_t>(s.parameters[static_cast<std::size_t>(r)])]] =
          id.right_singular_vectors(r, k);
    }
    (k < id.determined ? determined : undetermined).push_back(Json{{"singular_value", id.singular_values[k]}, {"vector", vector}});
  }
  Json column_norms = Json::object();
  for (Eigen::Index r = 0; r < id.column_norms.size(); ++r) {
    column_norms[kStallCoefficientNames[static_cast<std::size_t>(s.parameters[static_cast<std::size_t>(r)])]] = id.column_norms[r];
  }
  j["identifiability"] = Json{{"singular_values", singular},
                              {"condition_number", std::isfinite(id.condition_number) ? Json(id.condition_number) : Json(nullptr)},
                              {"determined_count", id.determined},
                              {"column_norms", column_norms},
                              {"determined", determined},
                              {"undetermined", undetermined}};
  Json loop_array = Json::array();
  for (std::size_t l = 0; l < loops.size(); ++l) {
    const LoopFit& f = s.loops[l];
    const AlphaHarmonic a = alpha_harmonic(loops[l].observation.motion);
    loop_array.push_back(Json{{"file", f.name},
                              {"points", f.points},
                              {"motion", loops[l].motion_source},
                              {"phase", loops[l].phase_source},
                              {"mean_deg", a.mean * kDegPerRad},
                              {"amplitude_deg", a.amplitude() * kDegPerRad},
                              {"reduced_frequency", loops[l].observation.motion.reduced_frequency},
                              {"max_abs_dc", f.max_abs_dc},
                              {"rms_residual_cl", f.cl.empty() ? Json(nullptr) : Json(f.rms_cl)},
                              {"rms_residual_cm", f.cm.empty() ? Json(nullptr) : Json(f.rms_cm)},
                              {"lift_floquet_multiplier", s.model == LoopModel::kTimeDomain && !f.cl.empty() ? Json(f.lift_floquet) : Json(nullptr)}});
  }
  j["loops"] = loop_array;
  j["simulate_admissible"] = ok ? Json(simulate_check.empty()) : Json(nullptr);
  j["simulate_dc_max"] = simulate_dc_max;
  j["timing"] = Json{{"total_s", s.time_s}, {"model_s", s.model_time_s}};
  return j;
}

}  // namespace stallflutter
