#include "studies/strip_lco_branch.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>

#include "model/strip_aeroelastic_system.hpp"
#include "numerics/angles.hpp"
#include "numerics/option_checks.hpp"
#include "studies/strip_simulation.hpp"  // strip_floquet_defaults

namespace stallflutter {

namespace {
// A Hill multiplier this close to 1 is checked by the time domain (the trivial one is 1 to the
// HB-N's own error, below 1e-5 from HB-4 on: docs/model.md 9a).
constexpr double kNearTrivial = 1e-3;
}  // namespace

const char* to_string(StripBranchStability method) {
  return method == StripBranchStability::kHill ? "hill" : "time_domain";
}

StripLcoBranchOptions::StripLcoBranchOptions() : floquet(strip_floquet_defaults()) {}

bool StripLcoBranchOptions::IsValid(std::string* why) const {
  if (harmonics < 1) return refuse(why, fmt::format("StripLcoBranchOptions::harmonics = {} must be >= 1", harmonics));
  if (!std::isfinite(minimum_amplitude) || minimum_amplitude < 0.0) {
    return refuse(why, fmt::format("StripLcoBranchOptions::minimum_amplitude = {} must be finite and >= 0",
                                   minimum_amplitude));
  }
  if (!(modal_scale > 0.0 && std::isfinite(modal_scale))) {
    return refuse(why, fmt::format("StripLcoBranchOptions::modal_scale = {} must be positive and finite", modal_scale));
  }
  if (monitor_station < -1) {
    return refuse(why, fmt::format("StripLcoBranchOptions::monitor_station = {} must be a station (0-based) or -1 "
                                   "(the outermost)",
                                   monitor_station));
  }
  if (stability && stability_method == StripBranchStability::kHill && !hill.IsValid(why)) return false;
  if (stability) return floquet.IsValid(why);
  return true;
}

std::string StripLcoBranch::BriefReport() const {
  std::string s = fmt::format("strip LCO branch: {}: {} points", to_string(termination), points.size());
  if (onset_found) s += fmt::format(", onset {:.6g} m/s", onset_speed_m_s);
  if (!fold_speeds_m_s.empty()) s += fmt::format(", {} folds", fold_speeds_m_s.size());
  return s + "; " + message;
}

StripLcoBranch continue_strip_lco_branch(const ModelDefinition& definition, const StripStructure& structure,
                                         double speed_m_s, const StripHbnSolution& start, double direction,
                                         const StripLcoBranchOptions& options) {
  auto refusal = [](std::string why) {
    StripLcoBranch refused;
    refused.termination = LcoBranchTermination::kInvalidOptions;
    refused.message = std::move(why);
    return refused;
  };
  if (std::string why; !options.IsValid(&why)) return refusal(why);
  if (options.monitor_station >= structure.station_count()) {
    return refusal(fmt::format("StripLcoBranchOptions::monitor_station = {} must be below the {} stations",
                               options.monitor_station, structure.station_count()));
  }
  HbnOptions hb_options;
  hb_options.harmonics = options.harmonics;
  hb_options.samples = options.samples;
  // The residual's structure does not depend on the speed it was built at: U is an unknown.
  StripHarmonicBalance hb(structure, definition.aero, definition.root_angle_rad, speed_m_s, hb_options);
  if (std::string why; !hb.valid(&why)) return refusal(why);
  if (static_cast<int>(start.q.size()) != hb.modes() || start.phase_mode < 0 || start.phase_mode >= hb.modes()) {
    return refusal(fmt::format("the starting solution has {} modes (phase mode {}) for a structure of {}",
                               start.q.size(), start.phase_mode, hb.modes()));
  }
  const int monitor = options.monitor_station < 0 ? hb.stations() - 1 : options.monitor_station;
  const int phase_mode = start.phase_mode;
  const BranchResidual residual = [&](const Eigen::VectorXd& y, Eigen::VectorXd& f, Eigen::MatrixXd* j) {
    hb.residual_with_speed(y, phase_mode, f, j);
  };
  const Eigen::VectorXd x0 = hb.pack_unknowns(start);
  Eigen::VectorXd y0(x0.size() + 1);
  y0 << x0, speed_m_s;
  const Eigen::Index width = 2 * options.harmonics + 1;
  Eigen::VectorXd scale = Eigen::VectorXd::Ones(y0.size());
  scale.head(hb.modes() * width).setConstant(options.modal_scale);
  scale[phase_mode * width + 1] = 1.0;  // omega's slot

  // Hill's exponents of the previous point (per tau), its seeds at the next; empty: none yet.
  std::vector<std::complex<double>> tracked;
  const BranchStability floquet = [&](const Eigen::VectorXd& y, double& measure) {
    const double u = y[y.size() - 1];
    const StripHbnSolution x = hb.unpack_unknowns(y.head(y.size() - 1), phase_mode);
    const double period = 2.0 * std::numbers::pi / x.omega;
    const double threshold = 1.0 - options.floquet.stability_tolerance;
    if (options.stability_method == StripBranchStability::kHill && !tracked.empty()) {
      const std::vector<HillExponent> e = hb.hill_exponents(x, u, tracked, options.hill);
      // Near 1 a tracked exponent may have slid onto the trivial one (0 modulo i omega), which
      // Newton cannot tell from a real multiplier crossing 1 (a fold): the time domain decides there.
      const auto tracked_well = [](const HillExponent& h) {
        return h.converged() && std::abs(h.multiplier - 1.0) > kNearTrivial;
      };
      if (std::all_of(e.begin(), e.end(), tracked_well)) {
        measure = 0.0;
        for (std::size_t i = 0; i < e.size(); ++i) {
          tracked[i] = e[i].exponent;
          measure = std::max(measure, std::abs(e[i].multiplier));
        }
        return measure < threshold;
      }
    }
    StripAeroelasticSystem system(structure, definition.aero, definition.root_angle_rad, u);
    // state_at_phase is in reduced time, independent of the speed: hb serves every speed.
    const FloquetResult f = floquet_multipliers(system, hb.state_at_phase(x, 0.0), period, options.floquet);
    measure = f.usable() ? f.largest_nontrivial_modulus : NAN;
    tracked.clear();
    if (f.usable() && options.stability_method == StripBranchStability::kHill) {
      for (const std::complex<double>& mu : f.multipliers) {
        if (mu != f.trivial) tracked.push_back(std::log(mu) / period);
      }
    }
    return f.usable() && f.stable;
  };
  const Eigen::Index sine_slot = phase_mode * width + 2;
  const AmplitudeBranch a =
      continue_amplitude_branch(residual, y0, scale, direction, options.continuation,
                                options.stability ? floquet : BranchStability{}, sine_slot, options.minimum_amplitude);

  StripLcoBranch branch;
  branch.message = a.continuation.message;
  branch.monitor_station = monitor;
  for (std::size_t i = 0; i < a.kept; ++i) {
    const ContinuationPoint& p = a.continuation.points[i];
    const double u = p.y[p.y.size() - 1];
    StripLcoBranchPoint b;
    b.solution = hb.unpack_unknowns(p.y.head(p.y.size() - 1), phase_mode);
    b.speed_m_s = u;
    b.frequency_hz = b.solution.omega * u / structure.semi_chord_m / (2.0 * std::numbers::pi);
    for (const FourierCoefficients& c : b.solution.q) b.modal_amplitudes.push_back(std::hypot(c[1], c[2]));
    // alpha_s's harmonics follow from the modal coefficients alone (speed-free).
    const FourierCoefficients alpha = hb.alpha_coefficients(b.solution)[static_cast<std::size_t>(monitor)];
    b.monitor_alpha_mean_deg = alpha[0] * kDegPerRad;
    b.monitor_alpha_amplitude_deg = std::hypot(alpha[1], alpha[2]) * kDegPerRad;
    b.stability_known = options.stability && std::isfinite(p.stability_measure);
    b.stable = p.stable;
    b.largest_multiplier = p.stability_measure;
    branch.points.push_back(std::move(b));
  }
  branch.fold_speeds_m_s = a.fold_speeds_m_s;
  if (a.onset) branch.termination = LcoBranchTermination::kOnset;
  branch.onset_found = a.onset_found;
  branch.onset_speed_m_s = a.onset_speed_m_s;
  return branch;
}

StripLcoBranchPair continue_strip_lco_branch_both_ways(const ModelDefinition& definition,
                                                       const StripStructure& structure, double speed_m_s,
                                                       const StripHbnSolution& start,
                                                       const StripLcoBranchOptions& options, int threads) {
  StripLcoBranchPair b;
  run_both_ways([&] { b.down = continue_strip_lco_branch(definition, structure, speed_m_s, start, -1.0, options); },
                [&] { b.up = continue_strip_lco_branch(definition, structure, speed_m_s, start, 1.0, options); },
                threads);
  b.points.assign(b.down.points.rbegin(), b.down.points.rend());
  if (!b.up.points.empty()) b.points.insert(b.points.end(), b.up.points.begin() + 1, b.up.points.end());
  return b;
}

}  // namespace stallflutter
