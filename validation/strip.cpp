// Section 12: strip theory with the stall at every station (issue 11): the stall-flutter LCO of
// the report's wing converged in stations and in modes, the cost of the report's
// reference-station shortcut (at two speeds and in the outcome map), and the cross-check of the
// strip time domain with the strip HB-N.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <memory>
#include <numbers>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "harmonic/spectrum.hpp"
#include "harmonic/strip_harmonic_balance.hpp"
#include "modal_file.hpp"
#include "model/linear_stability.hpp"
#include "model/modal_model.hpp"
#include "model/strip_structure.hpp"
#include "numerics/angles.hpp"
#include "sections.hpp"
#include "simulation/time_simulation.hpp"
#include "stability/floquet.hpp"
#include "studies/strip_harmonic.hpp"
#include "studies/strip_simulation.hpp"

namespace stallflutter::validation {
namespace {

// A settled strip LCO described from the time domain alone: the frequency from the settled
// period, the first harmonics of every mode from one more period sampled at 256 points
// (periodic_spectrum: exact up to aliasing of harmonics 255 and above), the tip station's alpha amplitude from
// those of q and q' (alpha_s = alpha_u + Theta_s q - H_s q', so its first harmonic is linear in
// the modal ones).
struct StripLco {
  bool settled = false;
  std::string outcome;
  double frequency_hz = 0.0;
  std::vector<double> modal;  // first-harmonic amplitudes, q1..qn
  Eigen::VectorXd a, b;       // first-harmonic cosine and sine coefficients of q1..qn
  double k = 0.0;             // reduced frequency (per tau)
  StripCycleSamples samples;  // the settled period, 256 samples of every mode
  double tip_alpha_deg = 0.0;  // first-harmonic amplitude of alpha at the tip, xi = 1
  double reference_alpha_deg = 0.0;  // the same at the report's reference station, xi = 0.75
};

// The first-harmonic amplitude of alpha at span fraction xi of the wing whose modes are
// `shapes` (the cantilever's modal table, from which the strip structure was built):
// alpha = alpha_u + Theta q - H q', H = (h + (1/2 + a_h) b theta) / b at xi.
double alpha_amplitude_deg(const ModalModel& shapes, double semi_chord_m, double xi, const StripLco& l) {
  const double y = shapes.y_m.front() + xi * (shapes.y_m.back() - shapes.y_m.front());
  const double a_h = shapes.elastic_axis_a_h.empty() ? 0.0 : shapes.elastic_axis_a_h_at(y);
  const Eigen::Index n = l.a.size();
  Eigen::VectorXd theta(n), h(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const SpanwiseDeflection d = shapes.mode(static_cast<int>(k), y);
    theta[k] = d.twist_rad;
    h[k] = (d.plunge_m + (0.5 + a_h) * semi_chord_m * d.twist_rad) / semi_chord_m;
  }
  // q' per tau = k dq/dpsi: its cosine coefficient is k b, its sine coefficient -k a.
  const double cosine = theta.dot(l.a) - h.dot(l.k * l.b), sine = theta.dot(l.b) + h.dot(l.k * l.a);
  return std::hypot(cosine, sine) * kDegPerRad;
}

SimulationOptions tight(SimulationOptions o) {
  o.integrator = IntegratorKind::kCvode;
  o.cvode.tolerances = {1e-10, 1e-12};
  o.duration_s = 200.0;
  o.settle_tolerance = 1e-8;
  o.output_interval_s = 0.01;
  return o;
}

// The cycle of a settled run described from its samples (see StripLco).
StripLco describe(const ModelDefinition& d, const StripRun& run, const StripCycleSamples& samples) {
  StripLco l;
  l.outcome = to_string(run.summary.outcome);
  if (run.summary.outcome != Outcome::kLimitCycle || !samples.usable) return l;
  l.samples = samples;
  l.frequency_hz = run.summary.cycle.frequency_hz;
  const Eigen::Index n = samples.q.cols();
  Eigen::VectorXd a(n), b(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const SignalSpectrum spectrum =
        periodic_spectrum(std::span<const double>(samples.q.col(k).data(), static_cast<std::size_t>(samples.q.rows())), 1, 1);
    if (!spectrum.usable()) return l;
    a[k] = spectrum.harmonics[0].cosine;
    b[k] = spectrum.harmonics[0].sine;
    l.modal.push_back(spectrum.harmonics[0].amplitude);
  }
  l.settled = true;
  l.a = a;
  l.b = b;
  l.k = samples.reduced_frequency;
  const ModalModel shapes = cantilever_modal_model_of(d).model;
  l.tip_alpha_deg = alpha_amplitude_deg(shapes, d.semi_chord_m(), 1.0, l);
  l.reference_alpha_deg = alpha_amplitude_deg(shapes, d.semi_chord_m(), 0.75, l);
  return l;
}

StripLco strip_lco(const ModelDefinition& d, const Disturbance& disturbance, const StripStructure& s, double speed,
                   const SimulationOptions& options) {
  const StripRun run = simulate_strip(d, s, speed, disturbance, options, {.stability = false});
  if (run.summary.outcome != Outcome::kLimitCycle) return describe(d, run, {});
  StripAeroelasticSystem system(s, d.aero, d.root_angle_rad, speed);
  return describe(d, run, strip_cycle_samples(system, run.summary.cycle.samples, options, 256));
}

// HB-N from the settled cycle up to `harmonics` (the library's climb N = 1, 2, 4, ...).
StripHbnClimb climb_to(const ModelDefinition& d, const Disturbance& disturbance, const StripStructure& s, double speed,
                       const SimulationOptions& options, int harmonics) {
  StripHbnClimbOptions o;
  o.harmonics = harmonics;
  o.run.stability = false;
  return strip_hbn_from_time_domain(d, s, speed, disturbance, options, o);
}

ModelDefinition with_modes(ModelDefinition d, int modes, int stations) {
  d.structure.cantilever.bending_modes = modes;
  d.structure.cantilever.torsion_modes = modes;
  d.aero.strip_stations = stations;
  return d;
}

// Observed order of convergence from three results at N, 2N, 4N.
double observed_order(double coarse, double middle, double fine) {
  return std::log2(std::abs(coarse - middle) / std::abs(middle - fine));
}

}  // namespace

void strip_stall(Report& r, const fs::path& root, const fs::path& data) {
  r.line("## 12. Any wing: the stall at every station");
  r.line();
  r.line("`cases/stall-flutter-strip.toml`: the report's wing (`cases/stall-flutter-lco.toml`, root angle 8 deg)");
  r.line("with 2 + 2 coupled Ritz modes and the ONERA lag and stall states at every Gauss-Legendre station");
  r.line("(docs/model.md sections 4.1 and 4.2). Each limit cycle is settled in the time domain (CVODE,");
  r.line("rtol 1e-10, atol 1e-12, cycle-to-cycle change below 1e-8); its frequency is that of the settled period,");
  r.line("the modal amplitudes are the first harmonics of one more period sampled at 256 points, and the alpha");
  r.line("amplitudes (first harmonics) at the tip (xi = 1) and at the report's reference station (xi = 0.75) follow");
  r.line("from them and the modal table's shapes there.");
  r.line();
  const Case c = load(root, "stall-flutter-strip");
  const SimulationOptions options = tight(c.simulation);

  r.line("**Convergence in stations** (2 + 2 modes). The observed order p = log2(|X_N/2 - X_N| / |X_N - X_2N|):");
  r.line("the stall boundary crosses the span between stations, so the quadrature of the stall loads is not");
  r.line("smooth and the order is algebraic, not spectral as it is for the attached flow (section 10).");
  r.line();
  r.line("| speed (m/s) | stations | f (Hz) | q1 | q2 | q3 | q4 | tip alpha (deg) | alpha at 0.75 (deg) |");
  r.line("| --- | --- | --- | --- | --- | --- | --- | --- | --- |");
  const std::vector<int> station_counts{2, 4, 8, 16, 32};
  std::vector<std::vector<StripLco>> by_speed;
  for (double speed : {12.0, 14.0}) {
    std::vector<StripLco> row;
    for (int n : station_counts) {
      const ModelDefinition d = with_modes(c.model, 2, n);
      const StripLco l = strip_lco(d, c.disturbance, strip_structure_of(d).structure, speed, options);
      row.push_back(l);
      if (!l.settled) {
        r.line(fmt::format("| {} | {} | {} | | | | | | |", speed, n, l.outcome));
        continue;
      }
      r.line(fmt::format("| {} | {} | {:.8f} | {:.6e} | {:.6e} | {:.6e} | {:.6e} | {:.6f} | {:.6f} |", speed, n,
                         l.frequency_hz, l.modal[0], l.modal[1], l.modal[2], l.modal[3], l.tip_alpha_deg,
                         l.reference_alpha_deg));
    }
    by_speed.push_back(row);
  }
  r.line();
  // The span-wise picture of the 16-station cycles: HB-8's alpha mean and first harmonic at every station.
  {
    const ModelDefinition d = with_modes(c.model, 2, 16);
    const StripStructure s = strip_structure_of(d).structure;
    std::vector<std::vector<double>> rows(static_cast<std::size_t>(s.station_count()));
    for (int i = 0; i < s.station_count(); ++i) rows[static_cast<std::size_t>(i)] = {s.xi[i]};
    for (std::size_t v = 0; v < by_speed.size(); ++v) {
      const StripHbnClimb climb = climb_to(d, c.disturbance, s, v == 0 ? 12.0 : 14.0, options, 8);
      for (int i = 0; i < s.station_count(); ++i) {
        const auto k = static_cast<std::size_t>(i);
        rows[k].push_back(climb.converged() ? climb.final().station_alpha_mean_deg[k] : std::nan(""));
        rows[k].push_back(climb.converged() ? climb.final().station_alpha_amplitude_deg[k] : std::nan(""));
      }
    }
    write_csv(data / "strip_stations.csv", "xi,alpha_mean_12_deg,alpha_amplitude_12_deg,alpha_mean_14_deg,alpha_amplitude_14_deg",
              rows);
  }
  r.line("The 16-station cycles along the span (HB-8; the band is the mean plus and minus the first harmonic of");
  r.line("alpha, the dashed line the polar's stall angle, 10 deg): the root stations stay attached; outboard of");
  r.line("xi = 0.3 (12 m/s) or 0.25 (14 m/s) every station crosses the stall angle in each cycle, and beyond about");
  r.line("xi = 0.4 its mean is stalled. The reference-station shortcut applies the stall of xi = 0.75 to all of them.");
  r.line();
  r.line("![The strip cycles along the span](figures/strip_stations.png)");
  r.line();
  r.line("| speed (m/s) | p of f (4, 8, 16) | p of f (8, 16, 32) | p of q1 (8, 16, 32) | p of tip alpha (8, 16, 32) | f: 16 vs 32 stations | |");
  r.line("| --- | --- | --- | --- | --- | --- | --- |");
  for (std::size_t i = 0; i < by_speed.size(); ++i) {
    const std::vector<StripLco>& v = by_speed[i];
    const bool all = std::all_of(v.begin(), v.end(), [](const StripLco& l) { return l.settled; });
    if (!all) {
      r.line(fmt::format("| {} | not every station count settled | | | | | {} |", i == 0 ? 12 : 14,
                         r.check("strip LCO settles at every station count", 1.0, 0.0)));
      continue;
    }
    const double d16 = relative(v[3].frequency_hz, v[4].frequency_hz);
    r.line(fmt::format("| {} | {:.2f} | {:.2f} | {:.2f} | {:.2f} | {:.1e} | {} |", i == 0 ? 12 : 14,
                       observed_order(v[1].frequency_hz, v[2].frequency_hz, v[3].frequency_hz),
                       observed_order(v[2].frequency_hz, v[3].frequency_hz, v[4].frequency_hz),
                       observed_order(v[2].modal[0], v[3].modal[0], v[4].modal[0]),
                       observed_order(v[2].tip_alpha_deg, v[3].tip_alpha_deg, v[4].tip_alpha_deg), d16,
                       r.check(fmt::format("strip LCO at {} m/s: 16 stations within 1e-3 of 32 in frequency", i == 0 ? 12 : 14),
                               std::abs(d16), 1e-3)));
  }
  r.line();

  // The shortcut: the same wing, 1 + 1 modes, the stall from the reference station's alpha.
  r.line("**The report's shortcut** (the stall of one reference station applied along the span, section 4): the same");
  r.line("wing with 1 + 1 modes and the reference station at xi = 0.75 (its own mode values; the shipped");
  r.line("`stall-flutter-lco.toml` takes the listing's pair, PHIH at 0.75 and PHIA at 0.64, also shown), against strip");
  r.line("theory with 1 + 1 modes (the same structure: the difference is the span-wise stall alone) and with 2 + 2,");
  r.line("both at 32 stations.");
  r.line();
  r.line("| speed (m/s) | model | f (Hz) | alpha at 0.75 (deg) | tip alpha (deg) | f vs strip 2 + 2 | alpha at 0.75 vs strip 2 + 2 |");
  r.line("| --- | --- | --- | --- | --- | --- | --- |");
  ModelDefinition shortcut = with_modes(c.model, 1, 16);
  shortcut.aero.spanwise = SpanwiseKind::kReferenceStation;
  const Case listing = load(root, "stall-flutter-lco");
  for (double speed : {12.0, 14.0}) {
    const StripLco strip2 = by_speed[speed == 12.0 ? 0 : 1].back();
    const ModelDefinition d1 = with_modes(c.model, 1, 32);
    const StripLco strip1 = strip_lco(d1, c.disturbance, strip_structure_of(d1).structure, speed, options);
    auto row = [&](const std::string& model, bool settled, double f, double alpha_ref, const std::string& tip) {
      if (!settled || !strip2.settled) {
        r.line(fmt::format("| {} | {} | no limit cycle | | | | |", speed, model));
        return;
      }
      r.line(fmt::format("| {} | {} | {:.6f} | {:.4f} | {} | {:+.2e} | {:+.2e} |", speed, model, f, alpha_ref, tip,
                         relative(f, strip2.frequency_hz), relative(alpha_ref, strip2.reference_alpha_deg)));
    };
    for (const auto& [name, d] : {std::pair<std::string, const ModelDefinition*>{"shortcut, xi_r = 0.75", &shortcut},
                                  {"shortcut, the listing's pair", &listing.model}}) {
      const SimulationSummary two = simulate(*d, speed, c.disturbance, options);
      const bool ok = two.outcome == Outcome::kLimitCycle;
      row(name, ok, ok ? two.cycle.frequency_hz : 0.0, ok ? two.cycle.alpha_deg.first_harmonic : 0.0, "");
    }
    row("strip, 1 + 1 modes", strip1.settled, strip1.frequency_hz, strip1.reference_alpha_deg,
        fmt::format("{:.4f}", strip1.tip_alpha_deg));
    row("strip, 2 + 2 modes", strip2.settled, strip2.frequency_hz, strip2.reference_alpha_deg,
        fmt::format("{:.4f}", strip2.tip_alpha_deg));
  }
  r.line();

  // The outcome map: what each model predicts from 8 to 17 m/s.
  r.line("**The outcome map**, 8 to 17 m/s (the case's disturbance and run, fehlberg78 at rtol 1e-8): decayed (D),");
  r.line("limit cycle (L, with its frequency in Hz), diverged (X), unsettled (U).");
  r.line();
  r.line("| speed (m/s) | shortcut, xi_r = 0.75 | shortcut, the listing's pair | strip, 2 + 2 modes, 16 stations |");
  r.line("| --- | --- | --- | --- |");
  SimulationOptions map_options = c.simulation;
  map_options.integrator = IntegratorKind::kFehlberg78;
  map_options.record_history = false;
  const ModelDefinition strip16 = with_modes(c.model, 2, 16);
  const StripStructure strip16_structure = strip_structure_of(strip16).structure;
  int differ = 0, lco_strip = 0, lco_shortcut = 0;
  auto mark = [](Outcome o, double f) {
    switch (o) {
      case Outcome::kDecayed: return std::string("D");
      case Outcome::kLimitCycle: return fmt::format("L {:.3f}", f);
      case Outcome::kDiverged: return std::string("X");
      case Outcome::kUnsettled: return std::string("U");
      case Outcome::kFailed: break;
    }
    return std::string("failed");
  };
  for (int i = 0; i <= 18; ++i) {
    const double speed = 8.0 + 0.5 * i;
    const SimulationSummary a = simulate(shortcut, speed, c.disturbance, map_options);
    const SimulationSummary b = simulate(listing.model, speed, c.disturbance, map_options);
    const StripRun s16 = simulate_strip(strip16, strip16_structure, speed, c.disturbance, map_options, {.stability = false});
    differ += a.outcome != s16.summary.outcome;
    lco_strip += s16.summary.outcome == Outcome::kLimitCycle;
    lco_shortcut += a.outcome == Outcome::kLimitCycle;
    r.line(fmt::format("| {:.1f} | {} | {} | {} |", speed, mark(a.outcome, a.cycle.frequency_hz),
                       mark(b.outcome, b.cycle.frequency_hz), mark(s16.summary.outcome, s16.summary.cycle.frequency_hz)));
  }
  r.line();
  r.line(fmt::format("Limit cycles at {} of the 19 speeds with strip theory and {} with the shortcut (xi_r = 0.75); the two "
                     "outcomes differ at {} of them.",
                     lco_strip, lco_shortcut, differ));
  r.line();

  // Convergence in modes at 16 stations.
  r.line("**Convergence in modes** (16 stations): the linear flutter speed (eigenvalues, ONERA lag, section 10's");
  r.line("search) and the stall-flutter LCO at 12 m/s.");
  r.line();
  r.line("| modes | U_F (m/s) | f_F (Hz) | LCO f (Hz) | q1 | tip alpha (deg) | alpha at 0.75 (deg) |");
  r.line("| --- | --- | --- | --- | --- | --- | --- |");
  const double ub = c.model.semi_chord_m() * c.model.torsion_frequency_rad_s();
  for (int modes = 1; modes <= 3; ++modes) {
    const ModelDefinition d = with_modes(c.model, modes, 16);
    const StripStructure s = strip_structure_of(d).structure;
    const FlutterSearch f = find_flutter_speed(s, d.aero, 0.1 * ub, 40.0 * ub, {.samples = 400});
    const StripLco l = strip_lco(d, c.disturbance, s, 12.0, options);
    if (!l.settled) {
      r.line(fmt::format("| {0} + {0} | {1:.6f} | {2:.6f} | {3} | | | |", modes, f.speed_m_s, f.frequency_hz, l.outcome));
      continue;
    }
    r.line(fmt::format("| {0} + {0} | {1:.6f} | {2:.6f} | {3:.8f} | {4:.6e} | {5:.6f} | {6:.6f} |", modes, f.speed_m_s,
                       f.frequency_hz, l.frequency_hz, l.modal[0], l.tip_alpha_deg, l.reference_alpha_deg));
  }

  // The modal round trip: the cantilever's table written as `modes --out` writes it, read back as
  // a `kind = "modal"` structure.
  r.line("**The modal round trip** (2 + 2 modes, 16 stations): the cantilever's modal table written as `modes --out`");
  r.line("writes it and read back as `structure.kind = \"modal\"` (apps/modal_file: 17 significant digits); the");
  r.line("multipliers from the full monodromy matrix.");
  r.line();
  r.line("| quantity | cantilever | modal, read back | relative difference | |");
  r.line("| --- | --- | --- | --- | --- |");
  {
    const ModelDefinition d = with_modes(c.model, 2, 16);
    std::stringstream table;
    write_modal_csv(table, cantilever_modal_model_of(d).model, "round trip");
    ModelDefinition m = d;
    m.structure.kind = StructureKind::kModal;
    m.structure.modal.model = std::make_shared<const ModalModel>(parse_modal(table, "round trip"));
    const StripStructure sc = strip_structure_of(d).structure, sm = strip_structure_of(m).structure;
    const FlutterSearch fc = find_flutter_speed(sc, d.aero, 0.1 * ub, 40.0 * ub, {.samples = 400});
    const FlutterSearch fm = find_flutter_speed(sm, m.aero, 0.1 * ub, 40.0 * ub, {.samples = 400});
    // The full monodromy (the Krylov default stops at residual 1e-8: about 1e-9 in |mu|).
    StripRunOptions full;
    full.floquet.method = FloquetMethod::kFullMonodromy;
    const StripRun rc = simulate_strip(d, sc, 12.0, c.disturbance, options, full);
    const StripRun rm = simulate_strip(m, sm, 12.0, c.disturbance, options, full);
    auto row = [&](const std::string& what, double a, double b) {
      r.line(fmt::format("| {} | {:.12g} | {:.12g} | {:.1e} | {} |", what, a, b, relative(b, a),
                         r.check("modal round trip: " + what, std::abs(relative(b, a)), 1e-9)));
    };
    row("linear flutter speed (m/s)", fc.speed_m_s, fm.speed_m_s);
    if (rc.summary.outcome == Outcome::kLimitCycle && rm.summary.outcome == Outcome::kLimitCycle && rc.stability &&
        rm.stability) {
      row("LCO frequency at 12 m/s (Hz)", rc.summary.cycle.frequency_hz, rm.summary.cycle.frequency_hz);
      row("LCO q1 first harmonic", rc.summary.cycle.q1.first_harmonic, rm.summary.cycle.q1.first_harmonic);
      row("largest nontrivial Floquet multiplier, modulus", rc.stability->largest_nontrivial_modulus,
          rm.stability->largest_nontrivial_modulus);
    } else {
      r.line(fmt::format("| LCO at 12 m/s | {} | {} | | {} |", to_string(rc.summary.outcome), to_string(rm.summary.outcome),
                         r.check("modal round trip: both settle with multipliers", 1.0, 0.0)));
    }
  }

  // The cross-check: the settled strip cycle against the strip HB-N (AFT at every station).
  r.line("**Time domain against HB-N** (2 + 2 modes, 8 stations; docs/model.md section 4.2): the settled cycle above");
  r.line("(its 256 samples of one period) against HB-N with AFT at every station for N = 1, 2, 4, 8, 16, each");
  r.line("solve started from the previous one padded. Relative differences; the modal one is the worst over the");
  r.line("four modes (q3, the second bending mode, whose first harmonic is about 1e-4 of q1's, is the worst).");
  r.line();
  r.line("| speed (m/s) | N = 1 | N = 2 | N = 4 | N = 8 | N = 16 | |");
  r.line("| --- | --- | --- | --- | --- | --- | --- |");
  for (double speed : {12.0, 14.0}) {
    const ModelDefinition d = with_modes(c.model, 2, 8);
    const StripStructure s = strip_structure_of(d).structure;
    const StripHbnClimb climb = climb_to(d, c.disturbance, s, speed, options, 16);
    const StripLco td = describe(d, climb.run, climb.samples);
    std::string frequency = fmt::format("| {} f", speed), modal = "| modal";
    for (const StripHbnResult& h : climb.climb) {
      double worst = 0.0;
      for (std::size_t k = 0; k < td.modal.size(); ++k) {
        worst = std::max(worst, std::abs(relative(h.modal_amplitudes[k], td.modal[k])));
      }
      frequency += fmt::format(" | {:.1e}", std::abs(relative(h.frequency_hz, td.frequency_hz)));
      modal += fmt::format(" | {:.1e}", worst);
    }
    const StripHbnResult* last = climb.converged() && td.settled ? &climb.final() : nullptr;
    double worst = 1.0;
    if (last) {
      worst = 0.0;
      for (std::size_t k = 0; k < td.modal.size(); ++k) {
        worst = std::max(worst, std::abs(relative(last->modal_amplitudes[k], td.modal[k])));
      }
    }
    r.line(frequency + " | " +
           r.check(fmt::format("strip HB-16 vs TD at {} m/s: frequency", speed),
                   last ? std::abs(relative(last->frequency_hz, td.frequency_hz)) : 1.0, 1e-6) +
           " |");
    r.line(modal + " | " + r.check(fmt::format("strip HB-16 vs TD at {} m/s: modal amplitudes", speed), worst, 1e-4) +
           " |");
  }
  r.line();

  // Hill's method on the HB-N cycles against the full monodromy of the settled one.
  r.line("**Floquet multipliers by Hill's method** (2 + 2 modes, 16 stations, 12 m/s; docs/model.md 9a): the HB-N");
  r.line("climb above, each cycle's trivial and largest nontrivial exponents by Newton from log(mu) / T of the full");
  r.line("monodromy of the settled cycle (CVODE 1e-10), against that monodromy's multipliers. The trivial one's");
  r.line("distance from 1 measures Hill's own error (the AFT quadrature of the kinks and the truncation).");
  r.line();
  r.line("| N | trivial, abs(mu) - 1 | largest nontrivial abs(mu) | difference to the full monodromy | Newton steps | |");
  r.line("| --- | --- | --- | --- | --- | --- |");
  {
    const ModelDefinition d = with_modes(c.model, 2, 16);
    const StripStructure s = strip_structure_of(d).structure;
    const StripHbnClimb climb = climb_to(d, c.disturbance, s, 12.0, options, 16);
    const SettledSamples& cycle = climb.run.summary.cycle.samples;
    FloquetOptions full;
    full.method = FloquetMethod::kFullMonodromy;
    full.start_tau = cycle.tau0;
    StripAeroelasticSystem system(s, d.aero, d.root_angle_rad, 12.0);
    const FloquetResult f = climb.run.summary.outcome == Outcome::kLimitCycle
                                ? floquet_multipliers(system, cycle.state_at_tau0, cycle.period_tau, full)
                                : FloquetResult{};
    std::vector<std::complex<double>> seeds;
    if (f.usable()) {
      seeds.push_back(std::log(f.trivial) / cycle.period_tau);
      for (const std::complex<double>& mu : f.multipliers) {
        if (mu != f.trivial) {
          seeds.push_back(std::log(mu) / cycle.period_tau);
          break;
        }
      }
    }
    double last_trivial = 1.0, last_difference = 1.0;
    for (const StripHbnResult& h : climb.climb) {
      if (h.solution.harmonics < 4 || seeds.size() != 2) continue;
      HbnOptions o;
      o.harmonics = h.solution.harmonics;
      const StripHarmonicBalance hb(s, d.aero, d.root_angle_rad, 12.0, o);
      const std::vector<HillExponent> e = hb.hill_exponents(h.solution, seeds);
      if (!e[0].converged() || !e[1].converged()) {
        r.line(fmt::format("| {} | {} | {} | | | |", o.harmonics, e[0].message, e[1].message));
        continue;
      }
      last_trivial = std::abs(std::abs(e[0].multiplier) - 1.0);
      last_difference = std::abs(std::abs(e[1].multiplier) - f.largest_nontrivial_modulus);
      r.line(fmt::format("| {} | {:.1e} | {:.9f} | {:.1e} | {} | {} |", o.harmonics, std::abs(e[0].multiplier) - 1.0,
                         std::abs(e[1].multiplier), std::abs(e[1].multiplier) - f.largest_nontrivial_modulus,
                         e[1].iterations,
                         o.harmonics == 16 ? r.check("strip Hill HB-16: trivial multiplier", last_trivial, 1e-6) : ""));
    }
    r.line(fmt::format("| full monodromy | {:.1e} | {:.9f} | | | {} |", f.usable() ? std::abs(f.trivial) - 1.0 : 1.0,
                       f.largest_nontrivial_modulus,
                       r.check("strip Hill HB-16: largest multiplier vs the full monodromy", last_difference, 1e-5)));
  }
  r.line();
}

}  // namespace stallflutter::validation
