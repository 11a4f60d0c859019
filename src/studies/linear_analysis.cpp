#include "studies/linear_analysis.hpp"

#include <fmt/format.h>

#include <cmath>

#include "model/strip_aeroelastic_system.hpp"
#include "numerics/option_checks.hpp"

namespace stallflutter {

bool LinearAnalysisOptions::IsValid(std::string* why) const {
  if (!(speed_low_m_s > 0.0) || !(speed_high_m_s > speed_low_m_s) || !std::isfinite(speed_high_m_s)) {
    return refuse(why, fmt::format("LinearAnalysisOptions::speed_low_m_s = {} and speed_high_m_s = {} must satisfy "
                                   "0 < low < high, both finite",
                                   speed_low_m_s, speed_high_m_s));
  }
  if (eigenvalue_samples < 2) {
    return refuse(why, fmt::format("LinearAnalysisOptions::eigenvalue_samples = {} must be at least 2", eigenvalue_samples));
  }
  if (pk_samples < 2) return refuse(why, fmt::format("LinearAnalysisOptions::pk_samples = {} must be at least 2", pk_samples));
  return true;
}

LinearAnalysisOptions default_linear_analysis_options(const ModelDefinition& definition, bool strip_theory) {
  const double ub = definition.semi_chord_m() * definition.torsion_frequency_rad_s();
  LinearAnalysisOptions o;
  o.speed_low_m_s = (strip_theory ? 0.1 : 0.02) * ub;
  o.speed_high_m_s = 40.0 * ub;
  return o;
}

namespace {

constexpr const char* kPkNotAsked = "p-k was not asked for (LinearAnalysisOptions::pk = false)";

// Every part not found, with the refusal as its message.
LinearAnalysis refused(const std::string& why) {
  LinearAnalysis a;
  a.eigenvalue.message = a.pk.message = why;
  a.divergence_speed_m_s = NAN;
  a.stall_onset.message = why;
  return a;
}

}  // namespace

LinearAnalysis analyse_linear(const ModelDefinition& m, const LinearAnalysisOptions& o) {
  if (std::string why; !o.IsValid(&why)) return refused(why);
  LinearAnalysis a;
  a.eigenvalue =
      FlutterPoint::from(find_flutter_speed(m, o.speed_low_m_s, o.speed_high_m_s, {.samples = o.eigenvalue_samples}));
  if (o.pk) {
    a.pk = FlutterPoint::from(
        pk_flutter(m, o.speed_low_m_s, o.speed_high_m_s, {.samples = o.pk_samples, .relative_tolerance = 1e-10}));
  } else {
    a.pk.message = kPkNotAsked;
  }
  a.divergence_speed_m_s = divergence_speed(m);
  a.stall_onset = stall_onset_speed(m, o.speed_high_m_s);
  a.semi_chord_m = m.semi_chord_m();
  a.torsion_frequency_rad_s = m.torsion_frequency_rad_s();
  return a;
}

LinearAnalysis analyse_linear(const ModelDefinition& m, const StripStructure& structure, const LinearAnalysisOptions& o) {
  if (std::string why; !o.IsValid(&why)) return refused(why);
  LinearAnalysis a;
  a.eigenvalue = FlutterPoint::from(
      find_flutter_speed(structure, m.aero, o.speed_low_m_s, o.speed_high_m_s, {.samples = o.eigenvalue_samples}));
  if (o.pk) {
    a.pk = FlutterPoint::from(pk_flutter(structure, m.aero, o.speed_low_m_s, o.speed_high_m_s,
                                         {.samples = o.pk_samples, .relative_tolerance = 1e-10}));
  } else {
    a.pk.message = kPkNotAsked;
  }
  a.divergence_speed_m_s = divergence_speed(structure, m.aero);
  a.stall_onset = strip_stall_onset_speed(structure, m.aero, m.root_angle_rad, o.speed_high_m_s);
  a.semi_chord_m = m.semi_chord_m();
  a.torsion_frequency_rad_s = m.torsion_frequency_rad_s();
  a.strip_modes = structure.mode_count();
  a.strip_stations = structure.station_count();
  return a;
}

}  // namespace stallflutter
