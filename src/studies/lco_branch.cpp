#include "studies/lco_branch.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <thread>

#include "numerics/angles.hpp"
#include "numerics/option_checks.hpp"
#include "model/static_equilibrium.hpp"
#include "stability/floquet.hpp"

namespace stallflutter {

bool LcoBranchOptions::IsValid(std::string* why) const {
  if (harmonics < 1) return refuse(why, fmt::format("LcoBranchOptions::harmonics = {} must be >= 1", harmonics));
  if (!std::isfinite(minimum_q2_amplitude) || minimum_q2_amplitude < 0.0) {
    return refuse(why, fmt::format("LcoBranchOptions::minimum_q2_amplitude = {} must be finite and >= 0",
                                   minimum_q2_amplitude));
  }
  if (!(alpha_limit_deg > 0.0 && alpha_limit_deg <= 90.0)) {
    return refuse(why, fmt::format("LcoBranchOptions::alpha_limit_deg = {} must be in (0, 90]", alpha_limit_deg));
  }
  for (const auto& [name, scale] : {std::pair{"q1_scale", q1_scale}, std::pair{"q2_scale", q2_scale}}) {
    if (!(scale > 0.0 && std::isfinite(scale))) {
      return refuse(why, fmt::format("LcoBranchOptions::{} = {} must be positive and finite", name, scale));
    }
  }
  return true;
}

const char* to_string(LcoBranchTermination termination) {
  switch (termination) {
    case LcoBranchTermination::kOnset: return "onset";
    case LcoBranchTermination::kEnded: return "ended";
    case LcoBranchTermination::kInvalidOptions: return "invalid_options";
  }
  return "unknown";
}

std::string LcoBranch::BriefReport() const {
  std::string s = fmt::format("LCO branch: {}: {} points", to_string(termination), points.size());
  if (onset_found) s += fmt::format(", onset {:.6g} m/s", onset_speed_m_s);
  if (!fold_speeds_m_s.empty()) s += fmt::format(", {} folds", fold_speeds_m_s.size());
  return s + "; " + message;
}

void run_both_ways(const std::function<void()>& down, const std::function<void()>& up, int threads) {
  if (threads <= 1) {
    down();
    up();
    return;
  }
  std::exception_ptr failure;
  {
    const std::jthread worker([&] {
      try {
        up();
      } catch (...) {
        failure = std::current_exception();
      }
    });
    down();
  }  // joined
  if (failure) std::rethrow_exception(failure);
}

AmplitudeBranch continue_amplitude_branch(const BranchResidual& residual, const Eigen::VectorXd& y0,
                                          const Eigen::VectorXd& scale, double direction,
                                          ContinuationOptions continuation, const BranchStability& stability,
                                          Eigen::Index sine_slot, double minimum_amplitude) {
  const double start_sign = y0[sine_slot] < 0.0 ? -1.0 : 1.0;
  // A step small next to the amplitude crosses zero amplitude without landing near it.
  continuation.stop = [sine_slot, start_sign, minimum_amplitude](const Eigen::VectorXd& y) {
    return std::abs(y[sine_slot]) < minimum_amplitude || start_sign * y[sine_slot] < 0.0;
  };
  AmplitudeBranch a;
  a.continuation = continue_branch(residual, y0, scale, direction, continuation, stability);
  const std::vector<ContinuationPoint>& points = a.continuation.points;
  // The last point past zero amplitude (not at it: that is the equilibrium, kept) is the mirror
  // image: left out, the onset before it.
  bool crossed = false;
  while (a.kept < points.size()) {
    if (start_sign * points[a.kept].y[sine_slot] <= -minimum_amplitude) {
      crossed = true;
      break;
    }
    ++a.kept;
  }
  auto amplitude = [&](std::size_t i) { return std::abs(points[i].y[sine_slot]); };
  auto speed = [&](std::size_t i) { return points[i].y[points[i].y.size() - 1]; };
  for (const Fold& f : a.continuation.folds) {
    if (f.after_point + 1 < a.kept) a.fold_speeds_m_s.push_back(f.parameter);
  }
  a.onset = crossed || (a.kept > 0 && amplitude(a.kept - 1) < minimum_amplitude);
  // The onset: amplitude -> 0, from the last three points that still oscillate.
  std::vector<std::size_t> live;
  for (std::size_t i = 0; i < a.kept; ++i) {
    if (amplitude(i) >= minimum_amplitude) live.push_back(i);
  }
  if (live.size() >= 3 && (crossed || live.size() < a.kept)) {
    const std::size_t i0 = live[live.size() - 3], i1 = live[live.size() - 2], i2 = live.back();
    // Speed as a quadratic in the amplitude, evaluated at zero amplitude (Neville).
    const double x0 = amplitude(i0), x1 = amplitude(i1), x2 = amplitude(i2);
    const double l0 = x1 * x2 / ((x0 - x1) * (x0 - x2)), l1 = x0 * x2 / ((x1 - x0) * (x1 - x2)),
                 l2 = x0 * x1 / ((x2 - x0) * (x2 - x1));
    a.onset_found = true;
    a.onset_speed_m_s = l0 * speed(i0) + l1 * speed(i1) + l2 * speed(i2);
  }
  return a;
}

LcoBranch continue_lco_branch(const ModelDefinition& definition, double speed_m_s, const HbnSolution& start,
                              double direction, const LcoBranchOptions& options) {
  auto refusal = [](std::string why) {
    LcoBranch refused;
    refused.termination = LcoBranchTermination::kInvalidOptions;
    refused.message = std::move(why);
    return refused;
  };
  if (std::string why; !options.IsValid(&why)) return refusal(why);
  HbnOptions hb_options;
  hb_options.harmonics = options.harmonics;
  // The residual's structure does not depend on the speed it was built at: U is an unknown.
  const HarmonicBalanceN hbn(definition, speed_m_s, hb_options);
  // LcoBranchOptions::IsValid covers what it sets; HbnOptions' own rules are HB-N's to state.
  if (std::string why; !hbn.valid(&why)) return refusal(why);
  const BranchResidual residual = [&hbn](const Eigen::VectorXd& y, Eigen::VectorXd& f, Eigen::MatrixXd* j) {
    hbn.residual_with_speed(y, f, j);
  };
  const Eigen::VectorXd x0 = hbn.pack_unknowns(start);
  Eigen::VectorXd y0(x0.size() + 1);
  y0 << x0, speed_m_s;
  // Arclength scales: q1's and q2's coefficients in q1_scale and q2_scale, the frequency (q2's
  // a1 slot) and the stall parts as they are, the speed in 1 m/s.
  const Eigen::Index width = 2 * options.harmonics + 1;
  Eigen::VectorXd scale = Eigen::VectorXd::Ones(y0.size());
  scale.head(width).setConstant(options.q1_scale);
  scale.segment(width, width).setConstant(options.q2_scale);
  scale[width + 1] = 1.0;

  const BranchStability floquet = [&](const Eigen::VectorXd& y, double& measure) {
    const double u = y[y.size() - 1];
    const HbnSolution x = hbn.unpack_unknowns(y.head(y.size() - 1));
    AeroelasticSystem system(definition, u);
    const HarmonicBalanceN at_speed(definition, u, hb_options);
    // Shooting's phase condition is q1' = 0: start at the maximum of q1.
    const std::vector<double> y0 = at_speed.state_at_phase(x, at_speed.phase_of_maximum(x, 0));
    const PeriodicOrbit orbit = find_periodic_orbit(system, y0, 2.0 * std::numbers::pi / x.omega);
    measure = orbit.converged() ? orbit.floquet.largest_nontrivial_modulus : NAN;
    return orbit.converged() && orbit.floquet.stable;
  };
  const Eigen::Index q2_sine = (2 * options.harmonics + 1) + 2;  // q2's b1 in the unknowns
  const AmplitudeBranch a =
      continue_amplitude_branch(residual, y0, scale, direction, options.continuation,
                                options.stability ? floquet : BranchStability{}, q2_sine, options.minimum_q2_amplitude);

  LcoBranch branch;
  branch.message = a.continuation.message;
  const double divergence_m_s = divergence_speed(definition);
  for (std::size_t i = 0; i < a.kept; ++i) {
    const ContinuationPoint& p = a.continuation.points[i];
    const double u = p.y[p.y.size() - 1];
    const HbnSolution solution = hbn.unpack_unknowns(p.y.head(p.y.size() - 1));
    LcoBranchPoint b;
    b.speed_m_s = u;
    b.frequency_hz = solution.omega * u / definition.semi_chord_m() / (2.0 * std::numbers::pi);
    b.q2_amplitude = solution.first_harmonic(solution.q2);
    // alpha_ref's harmonics follow from the modal coefficients alone: hbn serves every speed.
    const FourierCoefficients alpha = hbn.alpha_coefficients(solution);
    b.alpha_mean_deg = alpha[0] * kDegPerRad;
    b.alpha_amplitude_deg = std::hypot(alpha[1], alpha[2]) * kDegPerRad;
    b.stability_known = options.stability && std::isfinite(p.stability_measure);
    b.stable = p.stable;
    b.largest_multiplier = p.stability_measure;
    b.solution = solution;
    b.sanity = hb_sanity(u, b.alpha_mean_deg, divergence_m_s, options.alpha_limit_deg);
    branch.points.push_back(b);
  }
  branch.fold_speeds_m_s = a.fold_speeds_m_s;
  if (a.onset) branch.termination = LcoBranchTermination::kOnset;
  branch.onset_found = a.onset_found;
  branch.onset_speed_m_s = a.onset_speed_m_s;
  return branch;
}

LcoBranchPair continue_lco_branch_both_ways(const ModelDefinition& definition, double speed_m_s,
                                            const HbnSolution& start, const LcoBranchOptions& options, int threads) {
  LcoBranchPair b;
  run_both_ways([&] { b.down = continue_lco_branch(definition, speed_m_s, start, -1.0, options); },
                [&] { b.up = continue_lco_branch(definition, speed_m_s, start, 1.0, options); }, threads);
  b.points.assign(b.down.points.rbegin(), b.down.points.rend());
  if (!b.up.points.empty()) b.points.insert(b.points.end(), b.up.points.begin() + 1, b.up.points.end());
  return b;
}

HbnResult solve_hbn_from_cycle(const ModelDefinition& definition, double speed_m_s, const LimitCycle& cycle,
                               int harmonics, bool retry_from_first_harmonics) {
  HbnOptions options;
  options.harmonics = harmonics;
  const HarmonicBalanceN hbn(definition, speed_m_s, options);
  // All the cycle's harmonics first: a cycle rich in harmonics, whose first harmonics alone
  // would lead Newton to another solution.
  HbnResult r = hbn.solve(hbn.guess_from_samples(cycle.samples, cycle.reduced_frequency));
  if (!r.converged() && retry_from_first_harmonics) r = hbn.solve(hbn.guess_from_limit_cycle(cycle));
  if (r.converged()) return r;
  HbnOptions first = options;
  first.harmonics = 1;
  HbnSolution start = HarmonicBalanceN(definition, speed_m_s, first).guess_from_limit_cycle(cycle);
  for (int n = 1; n <= harmonics; n = n < harmonics ? std::min(2 * n, harmonics) : n + 1) {
    HbnOptions step = options;
    step.harmonics = n;
    r = HarmonicBalanceN(definition, speed_m_s, step).solve(start);
    if (!r.converged()) break;
    start = r.solution;
  }
  return r;
}

}  // namespace stallflutter
