#include "studies/strip_sweep.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <vector>

#include "model/linear_stability.hpp"
#include "model/strip_aeroelastic_system.hpp"
#include "numerics/angles.hpp"
#include "studies/speed_sweep.hpp"

namespace stallflutter {

namespace {
// `linear`'s default range on a strip case (apps/analysis_commands.cpp), in b omega_alpha.
constexpr double kStripFlutterLow = 0.1, kStripFlutterHigh = 40.0;
constexpr int kFlutterSamples = 400;
}  // namespace

BifurcationStudy strip_sweep_study(const ModelDefinition& definition, const StripStructure& structure,
                                   const BifurcationStudyOptions& options) {
  BifurcationStudy study;
  if (std::string why; !options.IsValid(&why)) {
    study.termination = BifurcationTermination::kInvalidOptions;
    study.message = why;
    return study;
  }
  if (options.method != BifurcationMethod::kTimeDomain) {
    study.termination = BifurcationTermination::kInvalidOptions;
    study.message = fmt::format("BifurcationStudyOptions::method = {} must be td with strip theory (the HB-N branch of "
                                "strip theory is not continued by the sweep)",
                                to_string(options.method));
    return study;
  }
  const double ub = definition.semi_chord_m() * definition.torsion_frequency_rad_s();
  study.flutter = find_flutter_speed(structure, definition.aero, kStripFlutterLow * ub, kStripFlutterHigh * ub,
                                     {.samples = kFlutterSamples});
  study.divergence_speed_m_s = divergence_speed(structure, definition.aero);

  std::vector<double> speeds = options.speeds();
  if (options.descending) std::reverse(speeds.begin(), speeds.end());
  const std::vector<double> angles = options.root_angles_deg.empty()
                                         ? std::vector<double>{definition.root_angle_rad * kDegPerRad}
                                         : options.root_angles_deg;
  for (const double angle : angles) {
    BifurcationAngle a;
    a.root_angle_deg = angle;
    ModelDefinition model = definition;
    model.root_angle_rad = angle / kDegPerRad;
    a.stall_onset = strip_stall_onset_speed(structure, model.aero, model.root_angle_rad, 10.0 * options.speed_max_m_s);
    SweepOptions sweep = options.sweep;
    sweep.stability = true;
    if (options.stage) options.stage(BifurcationStage::kTimeDomain, angle);
    SpeedSweepResult td = sweep_time_domain(model, structure, speeds, options.disturbance, options.simulation, sweep);
    if (options.descending) std::reverse(td.points.begin(), td.points.end());  // increasing speed
    a.td = std::move(td.points);
    a.message = fmt::format("{} time-domain runs, no branch asked for", a.td.size());
    study.angles.push_back(std::move(a));
  }
  study.message = fmt::format("{} root angles", study.angles.size());
  return study;
}

}  // namespace stallflutter
