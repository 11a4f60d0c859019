// The validation suite: regenerates validation/REPORT.md and the data behind its figures.
// Each section states what it checks, its reference and its tolerance; the program exits
// non-zero if any check fails. Usage: stallflutter_validate SOURCE_DIR
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <vector>

#include "case_file.hpp"
#include "studies/crosscheck.hpp"
#include "stability/floquet.hpp"
#include "harmonic/harmonic_balance_n.hpp"
#include "studies/lco_branch.hpp"
#include "harmonic/report_harmonic_balance.hpp"
#include "model/linear_stability.hpp"
#include "model/pk_method.hpp"
#include "identification/prescribed_motion.hpp"
#include "model/static_equilibrium.hpp"
#include "model/structural_model.hpp"
#include "model/cantilever_structure.hpp"
#include "model/modal_model.hpp"
#include "model/strip_structure.hpp"
#include "output_files.hpp"
#include "numerics/angles.hpp"
#include "report.hpp"
#include "sections.hpp"

namespace fs = std::filesystem;
using namespace stallflutter;
using namespace stallflutter::validation;

namespace {



// ----------------------------------------------------------------------------------------
void mode_integrals(Report& r) {
  r.line("## 1. Mode integrals");
  r.line();
  r.line("Checks the Rayleigh-Ritz mode integrals computed by Gauss-Legendre quadrature of the");
  r.line("mode shapes against the FLUTTER listing's I1..I5. Tolerance: half a unit of the last digit");
  r.line("the listing prints.");
  r.line();
  r.line("| integral | quadrature | listing | difference | tolerance | |");
  r.line("| --- | --- | --- | --- | --- | --- |");
  const ModeIntegrals m = compute_mode_integrals();
  struct Row { const char* name; double value, listing, tol; };
  for (const Row& row : {Row{"I1 = int phi_h^2", m.i1, 1.0, 0.05}, Row{"I2 = int phi_h phi_a", m.i2, 0.6779, 5e-5},
                         Row{"I3 = int phi_a^2", m.i3, 0.5, 0.05}, Row{"I4 = int phi_h", m.i4, 0.783, 5e-4},
                         Row{"I5 = int phi_a", m.i5, 0.6366, 5e-5}}) {
    r.line(fmt::format("| {} | {:.8f} | {} | {:.2e} | {:.0e} | {} |", row.name, row.value, row.listing,
                       row.value - row.listing, row.tol, r.check(row.name, row.value - row.listing, row.tol)));
  }
  r.line();
}

// ----------------------------------------------------------------------------------------
void linear_boundary(Report& r, const fs::path& root) {
  r.line("## 2. Linear flutter boundary");
  r.line();
  r.line("Three independent routes to the unstalled flutter point: the eigenvalues of the linearised");
  r.line("time-domain state matrix (scan + bisection to 1e-12), the report's harmonic balance at a");
  r.line("vanishing amplitude (exact pi; tolerance 1e-6 relative), and the p-k method, once with the");
  r.line("model's own rational lag as C(k) (exact at the flutter point: tolerance 1e-8) and once with");
  r.line("Theodorsen's exact C(k) (an approximation difference, reported, not checked). The divergence");
  r.line("speed is checked against its closed form (tolerance 1e-9), and the Lee-Price-Wong section");
  r.line("against their published U* = 6.2851 (tolerance 1e-3). All at zero root angle, so that the");
  r.line("vanishing-amplitude cycle stays attached.");
  r.line();
  r.line("| case | eigenvalues U_F (m/s), f_F (Hz), U* | HB-1 at q2s = 1e-4: dU, df | p-k own lag: dU | p-k Theodorsen U_F (m/s), U* | divergence (m/s), closed form | |");
  r.line("| --- | --- | --- | --- | --- | --- | --- |");
  for (const std::string name : {"stall-flutter-lco", "seed-listing", "typical-section-lee-price-wong"}) {
    const Case c = load(root, name);
    ModelDefinition d = c.model;
    d.root_angle_rad = 0.0;  // the unstalled boundary: no mean incidence to stall the small cycle
    const double ub = d.semi_chord_m() * d.torsion_frequency_rad_s();
    const FlutterSearch eig = find_flutter_speed(d, 0.02 * ub, 40.0 * ub, {.samples = 400});
    const ReportHarmonicBalance hb(d);
    const Hb1Result guess = hb.linear_flutter_guess(1e-4);
    const Hb1Result hb1 = hb.solve_amplitude(1e-4, guess.state, HarmonicBalanceOptions{});
    const LagModel lag = d.aero.lag_model();
    const PkFlutter pk_own = pk_flutter(d, 0.02 * ub, 40.0 * ub, {.samples = 400, .relative_tolerance = 1e-12},
                                        [&](double k) { return lag.at_reduced_frequency(k); });
    const PkFlutter pk = pk_flutter(d, 0.02 * ub, 40.0 * ub, {.samples = 400, .relative_tolerance = 1e-10});
    const double ud = divergence_speed(d);
    double closed = std::numeric_limits<double>::infinity();
    const double b = d.semi_chord_m();
    if (d.structure.kind == StructureKind::kCantilever) {
      const CantileverWing& w = d.structure.cantilever;
      const double mu = w.mass_per_length_kg_m / (std::numbers::pi * d.air_density_kg_m3 * b * b);
      const double ra2 = w.inertia_per_length_kg_m / (w.mass_per_length_kg_m * b * b);
      closed = b * w.torsion_frequency_rad_s * std::sqrt(2.0 * mu * std::numbers::pi * ra2 / d.aero.lift.a0);
    } else {
      const TypicalSection& s = d.structure.section;
      const double e = 0.5 + s.elastic_axis_a_h;
      if (e > 0) closed = b * s.pitch_frequency_rad_s * std::sqrt(s.mass_ratio_mu * std::numbers::pi * s.radius_of_gyration_r_alpha * s.radius_of_gyration_r_alpha / (d.aero.lift.a0 * e));
    }
    const double du = relative(hb1.speed_m_s, eig.speed_m_s), df = relative(hb1.frequency_hz, eig.frequency_hz);
    const double dpk = relative(pk_own.speed_m_s, eig.speed_m_s);
    const double ddiv = std::isinf(closed) && std::isinf(ud) ? 0.0 : relative(ud, closed);
    std::string verdict = r.check(name + ": HB-1 vanishing amplitude", std::max(std::abs(du), std::abs(df)), 1e-6);
    verdict += ", " + r.check(name + ": p-k own lag", dpk, 1e-8);
    verdict += ", " + r.check(name + ": divergence closed form", ddiv, 1e-9);
    if (name == "typical-section-lee-price-wong") {
      verdict += ", " + r.check("Lee-Price-Wong U* = 6.2851", relative(eig.speed_m_s / ub, 6.2851), 1e-3);
    }
    r.line(fmt::format("| {} | {:.6f}, {:.6f}, {:.5f} | {:.1e}, {:.1e} | {:.1e} | {:.5f}, {:.5f} | {}, {} | {} |", name,
                       eig.speed_m_s, eig.frequency_hz, eig.speed_m_s / ub, du, df, dpk, pk.speed_m_s, pk.speed_m_s / ub,
                       std::isinf(ud) ? "none" : fmt::format("{:.6f}", ud),
                       std::isinf(closed) ? "none" : fmt::format("{:.6f}", closed), verdict));
  }
  r.line();
}

// ----------------------------------------------------------------------------------------
void report_method(Report& r, const fs::path& root, const fs::path& data) {
  r.line("## 3. The report's method reproduced");
  r.line();
  r.line("`cases/seed-listing.toml` through the report's HB-1 with the listing's constants (PI = 3.14159,");
  r.line("1.571 for pi/2): the listing's output columns for an amplitude sweep (AO and AV, which the");
  r.line("listing prints as garbage, computed properly). The equations are FUNCV's: a transcription of");
  r.line("FUNCV kept in `tests/report_harmonic_balance_test.cpp` agrees with them to 1e-11 at states");
  r.line("through every stall case. Each point is checked converged (residual <= 1e-10). The last");
  r.line("column is the speed with exact pi, relative to the listing's constants.");
  r.line();
  const Case c = load(root, "seed-listing");
  const ReportHarmonicBalance hb(c.model);
  HarmonicBalanceOptions listing;
  listing.listing_constants = true;
  const Hb1Result start = hb.linear_flutter_guess(0.1);
  const std::vector<Hb1Result> sweep = hb.sweep_amplitudes(0.1, 3.0, 30, start.state, listing);
  const std::vector<Hb1Result> exact = hb.sweep_amplitudes(0.1, 3.0, 30, start.state, HarmonicBalanceOptions{});
  r.line("| Q2S | Q10 | Q20 | Q1S | Q1C | K2 | K | FS (m/s) | W (Hz) | AO (deg) | AV (deg) | FS exact pi |");
  r.line("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |");
  std::vector<std::vector<double>> rows;
  int unconverged = 0;
  for (std::size_t i = 0; i < sweep.size(); ++i) {
    const Hb1Result& p = sweep[i];
    if (!p.converged() || !exact[i].converged()) {
      ++unconverged;
      continue;
    }
    const Hb1State& x = p.state;
    if (i % 3 == 0 || i + 1 == sweep.size()) {
      r.line(fmt::format("| {:.2f} | {:.4f} | {:.4f} | {:.4f} | {:.4f} | {:.4f} | {:.4f} | {:.4f} | {:.4f} | {:.3f} | {:.3f} | {:+.1e} |",
                         x.q2s, x.q10, x.q20, x.q1s, x.q1c, x.torsional_reduced_frequency, x.reduced_frequency,
                         p.speed_m_s, p.frequency_hz, p.alpha_mean_deg, p.alpha_amplitude_deg,
                         relative(exact[i].speed_m_s, p.speed_m_s)));
    }
    rows.push_back({x.q2s, p.speed_m_s, p.frequency_hz, p.alpha_amplitude_deg, exact[i].speed_m_s});
  }
  write_csv(data / "report_method_sweep.csv", "q2s,speed_m_s,frequency_hz,alpha_amplitude_deg,speed_exact_pi_m_s", rows);
  r.line();
  r.line(fmt::format("Every third row shown; all {} points: {} converged ({}). Figure:", sweep.size(),
                     sweep.size() - unconverged, r.check("seed-listing sweep converged", unconverged, 0)));
  r.line("`figures/report_method.png` (speed and frequency against the alpha amplitude: below stall the");
  r.line("speed is the flutter speed; past 10 deg the stall branch bends back to lower speeds).");
  r.line();
}

// ----------------------------------------------------------------------------------------
struct BranchPoint {
  double speed;
  SimulationSummary td;
  CrosscheckResult cross;
  FloquetResult floquet;
  std::vector<double> df, dq2;  // HB-N errors per N
  double td_uncertainty_frequency = 0.0, td_uncertainty_q2 = 0.0;
};

const std::vector<int> kOrders = {1, 2, 3, 5, 8, 12, 16};

void hbn_convergence(Report& r, const fs::path& root, const fs::path& data, std::vector<BranchPoint>& branch) {
  r.line("## 4. Time domain against HB-N");
  r.line();
  r.line("At several speeds of the stall-flutter branch of `cases/stall-flutter-lco.toml`, the settled");
  r.line("time-domain cycle (CVODE rtol 1e-11, settled to 1e-9 cycle to cycle, two periods sampled from");
  r.line("the dense output and transformed) against HB-N with the instantaneous ONERA law, N = 1 ... 16,");
  r.line("each started from the transformed cycle (N harmonics of q1, q2). Entries: relative differences in frequency / in the first");
  r.line("harmonic of q2. Check: by N = 16 below 1e-6 in frequency and 1e-4 in q2 amplitude, or below the");
  r.line("time domain's own uncertainty (its change from rtol 1e-10 / settle 1e-8 to rtol 1e-11 / settle");
  r.line("1e-9, column 'TD uncertainty'), whichever is larger.");
  r.line();
  const Case c = load(root, "stall-flutter-lco");
  std::string header = "| U (m/s) | TD f (Hz) | TD q2 amplitude | TD uncertainty f / q2 |";
  std::string rule = "| --- | --- | --- | --- |";
  for (int n : kOrders) {
    header += fmt::format(" N = {} |", n);
    rule += " --- |";
  }
  r.line(header + " |");
  r.line(rule + " --- |");
  std::vector<std::vector<double>> rows;
  for (double u : {10.5, 11.0, 12.0, 13.0, 14.0, 15.0, 16.0}) {
    BranchPoint p;
    p.speed = u;
    SimulationOptions fine = simulation_options_at(c, u);
    fine.cvode.tolerances.relative = 1e-11;
    fine.cvode.tolerances.absolute = 1e-13;
    fine.settle_tolerance = 1e-9;
    fine.harmonic_samples = 1024;
    fine.spectrum_periods = 2;
    fine.duration_s = 400.0;
    fine.record_history = false;
    p.td = simulate(c.model, u, c.disturbance, fine);
    if (p.td.outcome != Outcome::kLimitCycle) {
      r.line(fmt::format("| {} | {} | | | |", u, p.td.BriefReport()));
      r.check(fmt::format("limit cycle at {} m/s", u), 1.0, 0.0);
      continue;
    }
    SimulationOptions coarse = fine;
    coarse.cvode.tolerances.relative = 1e-10;
    coarse.cvode.tolerances.absolute = 1e-12;
    coarse.settle_tolerance = 1e-8;
    const SimulationSummary td2 = simulate(c.model, u, c.disturbance, coarse);
    p.td_uncertainty_frequency = std::abs(relative(td2.cycle.frequency_hz, p.td.cycle.frequency_hz));
    p.td_uncertainty_q2 = std::abs(relative(td2.cycle.q2.first_harmonic, p.td.cycle.q2.first_harmonic));
    std::string line = fmt::format("| {} | {:.8f} | {:.8f} | {:.1e} / {:.1e} |", u, p.td.cycle.frequency_hz,
                                   p.td.cycle.q2.first_harmonic, p.td_uncertainty_frequency, p.td_uncertainty_q2);
    std::vector<double> row = {u};
    for (int n : kOrders) {
      HbnOptions o;
      o.harmonics = n;
      const HarmonicBalanceN hbn(c.model, u, o);
      const HbnResult h = hbn.solve(hbn.guess_from_samples(p.td.cycle.samples, p.td.cycle.reduced_frequency));
      if (!h.converged()) {
        line += fmt::format(" {} |", to_string(h.termination));
        p.df.push_back(NAN);
        p.dq2.push_back(NAN);
        row.insert(row.end(), {static_cast<double>(n), NAN, NAN});
        continue;
      }
      p.df.push_back(relative(h.frequency_hz, p.td.cycle.frequency_hz));
      p.dq2.push_back(relative(h.q2_amplitude, p.td.cycle.q2.first_harmonic));
      line += fmt::format(" {:.1e} / {:.1e} |", p.df.back(), p.dq2.back());
      row.insert(row.end(), {static_cast<double>(n), p.df.back(), p.dq2.back()});
    }
    const double tol_f = std::max(1e-6, p.td_uncertainty_frequency);
    const double tol_q = std::max(1e-4, p.td_uncertainty_q2);
    const std::string v1 = r.check(fmt::format("HB-16 frequency at {} m/s", u), p.df.back(), tol_f);
    const std::string v2 = r.check(fmt::format("HB-16 q2 amplitude at {} m/s", u), p.dq2.back(), tol_q);
    r.line(line + fmt::format(" {}, {} |", v1, v2));
    rows.push_back(row);
    branch.push_back(std::move(p));
  }
  // One file per order for the log-log plot: N, |df|, |dq2| for each speed in turn.
  std::vector<std::vector<double>> errors;
  for (const BranchPoint& p : branch) {
    for (std::size_t i = 0; i < kOrders.size(); ++i) {
      errors.push_back({p.speed, static_cast<double>(kOrders[i]), std::abs(p.df[i]), std::abs(p.dq2[i])});
    }
  }
  write_csv(data / "hbn_convergence.csv", "speed_m_s,harmonics,frequency_error,q2_amplitude_error", errors);
  // Observed rate: least-squares slope of log(max error) against log N over N >= 3.
  std::vector<double> x, y;
  for (const BranchPoint& p : branch) {
    for (std::size_t i = 2; i < kOrders.size(); ++i) {
      const double e = std::max(std::abs(p.df[i]), std::abs(p.dq2[i]));
      if (e > 0 && std::isfinite(e)) {
        x.push_back(std::log(kOrders[i]));
        y.push_back(std::log(e));
      }
    }
  }
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) mx += x[i] / x.size(), my += y[i] / y.size();
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < x.size(); ++i) sxy += (x[i] - mx) * (y[i] - my), sxx += (x[i] - mx) * (x[i] - mx);
  r.line();
  r.line(fmt::format("Observed rate: the larger of the two errors falls like N^{:.2f} (least squares over N >= 3", sxy / sxx));
  r.line("and all speeds; figure `figures/hbn_convergence.png`). Why algebraic and not exponential: dCz has");
  r.line("kinks at +-alpha1, so dCz' jumps where alpha_ref crosses them, the stall parts' second derivatives");
  r.line("jump there and the harmonics of the cycle decay only like a power of n. The decrease is not");
  r.line("monotone either: the AFT samples (128 N per period) move relative to the crossings as N changes,");
  r.line("which leaves an aliasing error of the same algebraic order.");
  r.line();
}

// ----------------------------------------------------------------------------------------
void report_error(Report& r, const fs::path& root, const fs::path& data, const std::vector<BranchPoint>& branch) {
  r.line("## 5. The report's method's error along the branch");
  r.line();
  r.line("HB-1 as the report does it (one harmonic, r1, r2, r3 frozen at the cycle-mean deviation, closed-form");
  r.line("describing functions), solved at the speed of each settled time-domain cycle above and started from");
  r.line("it, against that cycle. Measured, not checked: the point is how far the cheap answer is off.");
  r.line();
  r.line("| U (m/s) | TD f (Hz) | HB-1 f | TD q2 amplitude | HB-1 q2 | TD alpha amplitude (deg) | HB-1 alpha | HB-16 alpha |");
  r.line("| --- | --- | --- | --- | --- | --- | --- | --- |");
  const Case c = load(root, "stall-flutter-lco");
  const ReportHarmonicBalance hb(c.model);
  std::vector<std::vector<double>> dots;
  double worst_q2 = 0, worst_f = 0;
  for (const BranchPoint& p : branch) {
    const Hb1Result h = hb.solve_speed(p.speed, hb.state_from_limit_cycle(p.td.cycle, p.speed), HarmonicBalanceOptions{});
    HbnOptions o;
    o.harmonics = 16;
    const HarmonicBalanceN n16(c.model, p.speed, o);
    const HbnResult h16 = n16.solve(n16.guess_from_samples(p.td.cycle.samples, p.td.cycle.reduced_frequency));
    if (!h.converged()) {
      r.line(fmt::format("| {} | {:.5f} | {} | | | | | |", p.speed, p.td.cycle.frequency_hz, h.BriefReport()));
      continue;
    }
    const double df = relative(h.frequency_hz, p.td.cycle.frequency_hz);
    const double dq = relative(h.state.q2s, p.td.cycle.q2.first_harmonic);
    worst_q2 = std::max(worst_q2, std::abs(dq));
    worst_f = std::max(worst_f, std::abs(df));
    r.line(fmt::format("| {} | {:.5f} | {:.5f} ({:+.2f} %) | {:.5f} | {:.5f} ({:+.1f} %) | {:.4f} | {:.4f} | {:.4f} |", p.speed,
                       p.td.cycle.frequency_hz, h.frequency_hz, 100 * df, p.td.cycle.q2.first_harmonic, h.state.q2s,
                       100 * dq, p.td.cycle.alpha_deg.first_harmonic, h.alpha_amplitude_deg,
                       h16.converged() ? h16.alpha_amplitude_deg : NAN));
    dots.push_back({p.speed, p.td.cycle.alpha_deg.first_harmonic, p.td.cycle.alpha_deg.mean});
  }
  write_csv(data / "branch_time_domain.csv", "speed_m_s,alpha_amplitude_deg,alpha_mean_deg", dots);
  // Continuous branches: HB-1 and HB-8 stepped in speed from the first settled cycle.
  std::vector<std::vector<double>> lines;
  if (!branch.empty()) {
    Hb1State s1 = hb.state_from_limit_cycle(branch.front().td.cycle, branch.front().speed);
    HbnOptions o8;
    o8.harmonics = 8;
    HbnSolution s8 = HarmonicBalanceN(c.model, branch.front().speed, o8).guess_from_limit_cycle(branch.front().td.cycle);
    for (int sweep_direction : {-1, 1}) {
      Hb1State a = s1;
      HbnSolution b8 = s8;
      for (double u = branch.front().speed; u > 9.4 && u < 16.95; u += 0.1 * sweep_direction) {
        const Hb1Result h = hb.solve_speed(u, a, HarmonicBalanceOptions{});
        const HbnResult n = HarmonicBalanceN(c.model, u, o8).solve(b8);
        if (h.converged()) a = h.state;
        if (n.converged()) b8 = n.solution;
        if (!h.converged() && !n.converged()) break;
        lines.push_back({u, h.converged() ? h.alpha_amplitude_deg : NAN, n.converged() ? n.alpha_amplitude_deg : NAN});
      }
    }
    std::sort(lines.begin(), lines.end());
  }
  write_csv(data / "branch_harmonic_balance.csv", "speed_m_s,hb1_alpha_amplitude_deg,hb8_alpha_amplitude_deg", lines);
  r.line();
  r.line(fmt::format("The report's method is off by up to {:.1f} % in the q2 amplitude and {:.2f} % in frequency", 100 * worst_q2, 100 * worst_f));
  r.line("on this branch, always overestimating the amplitude; HB-16 is on the time domain to plotting accuracy.");
  r.line("Figure `figures/branch.png`: alpha amplitude against speed (time-domain dots, HB-1 and HB-8 lines).");
  r.line();
}

// ----------------------------------------------------------------------------------------
void floquet_section(Report& r, const fs::path& root, std::vector<BranchPoint>& branch) {
  r.line("## 6. Stability of the limit cycles (Floquet)");
  r.line();
  r.line("Monodromy matrix of each settled cycle from the variational equations integrated region by region");
  r.line("with saltation matrices at the kinks. Checks: the trivial multiplier is 1 to 1e-6, and every cycle the");
  r.line("time domain settles into is stable (all other |mu| < 1).");
  r.line();
  r.line("| U (m/s) | trivial multiplier - 1 | largest other multiplier (modulus, angle deg) | stable | |");
  r.line("| --- | --- | --- | --- | --- |");
  const Case c = load(root, "stall-flutter-lco");
  FloquetOptions full;  // all multipliers, the reference; the Krylov default is compared below
  full.method = FloquetMethod::kFullMonodromy;
  for (BranchPoint& p : branch) {
    p.floquet = floquet_multipliers(c.model, p.speed, p.td.cycle, full);
    if (!p.floquet.usable()) {
      r.line(fmt::format("| {} | {} | | | **FAIL** |", p.speed, p.floquet.message));
      r.check("floquet", 1, 0);
      continue;
    }
    std::complex<double> largest = 0;
    for (const auto& m : p.floquet.multipliers) {
      if (m != p.floquet.trivial && std::abs(m) > std::abs(largest)) largest = m;
    }
    const std::string v = r.check(fmt::format("trivial multiplier at {} m/s", p.speed), std::abs(p.floquet.trivial - 1.0), 1e-6) +
                          ", " + r.check(fmt::format("stable at {} m/s", p.speed), p.floquet.stable ? 0.0 : 1.0, 0.0);
    r.line(fmt::format("| {} | {:.1e} | {:.6f}, {:.1f} | {} | {} |", p.speed, std::abs(p.floquet.trivial - 1.0),
                       std::abs(largest), std::arg(largest) * kDegPerRad, p.floquet.stable ? "yes" : "no", v));
  }
  // The default, dominant multipliers by Krylov, against the full monodromy.
  r.line();
  r.line("Krylov vs full: the dominant multipliers by Arnoldi on the monodromy operator (the default of");
  r.line("`floquet_multipliers`), against the full monodromy above. Checks: the largest nontrivial |mu| to 1e-8,");
  r.line("the same verdict.");
  r.line();
  r.line("| U (m/s) | largest nontrivial abs(mu), Krylov | difference to full | products | f evaluations, Krylov / full | |");
  r.line("| --- | --- | --- | --- | --- | --- |");
  for (const BranchPoint& p : branch) {
    if (!p.floquet.usable()) continue;
    const FloquetResult k = floquet_multipliers(c.model, p.speed, p.td.cycle);
    if (!k.usable()) {
      r.line(fmt::format("| {} | {} | | | | **FAIL** |", p.speed, k.message));
      r.check("krylov", 1, 0);
      continue;
    }
    const double difference = k.largest_nontrivial_modulus - p.floquet.largest_nontrivial_modulus;
    const std::string v = r.check(fmt::format("Krylov vs full at {} m/s", p.speed), difference, 1e-8) + ", " +
                          r.check(fmt::format("Krylov verdict at {} m/s", p.speed), k.stable == p.floquet.stable ? 0.0 : 1.0, 0.0);
    r.line(fmt::format("| {} | {:.8f} | {:.1e} | {} | {:.2f} | {} |", p.speed, k.largest_nontrivial_modulus, difference,
                       k.products, static_cast<double>(k.rhs_evaluations) / static_cast<double>(p.floquet.rhs_evaluations), v));
  }
  // Near the top of the branch: continue the periodic orbit past where the time domain stops settling.
  r.line();
  r.line("Towards the top of the branch (the time domain diverges at 17 m/s), the orbit continued by shooting");
  r.line("from the last settled cycle:");
  r.line();
  r.line("| U (m/s) | converged | largest nontrivial multipliers | stable | time domain from the equilibrium |");
  r.line("| --- | --- | --- | --- | --- |");
  if (!branch.empty()) {
    const BranchPoint& last = branch.back();
    std::vector<double> y = last.td.cycle.samples.state_at_tau0;
    double period = last.td.cycle.samples.period_tau;
    double last_stable = last.speed, first_unstable = NAN;
    std::complex<double> crossing_pair = 0;
    double worst_krylov = 0.0;
    int verdicts_differ = 0, krylov_orbits = 0;
    for (double u = last.speed + 0.05; u <= 17.001; u += 0.05) {
      AeroelasticSystem system(c.model, u);
      const PeriodicOrbit orbit = find_periodic_orbit(system, y, period);
      if (!orbit.converged()) {
        r.line(fmt::format("| {:.2f} | no: {} | | | |", u, orbit.message));
        break;
      }
      y = orbit.state;
      period = orbit.period_tau;
      {
        // Against a full monodromy at rtol 1e-12: the shooting's own (1e-10) is within 8e-9 of it
        // here, so that the two 1e-10-class errors could add up past 1e-8.
        FloquetOptions fine = full;
        fine.tolerances = {1e-12, 1e-14};
        const FloquetResult reference = floquet_multipliers(system, orbit.state, orbit.period_tau, fine);
        const FloquetResult k = floquet_multipliers(system, orbit.state, orbit.period_tau);
        worst_krylov = std::max(worst_krylov, k.usable() && reference.usable()
                                                  ? std::abs(k.largest_nontrivial_modulus -
                                                             reference.largest_nontrivial_modulus)
                                                  : 1.0);
        verdicts_differ += !k.usable() || k.stable != orbit.floquet.stable ? 1 : 0;
        ++krylov_orbits;
      }
      std::string mus;
      std::complex<double> leading = 0;
      int shown = 0;
      for (const auto& m : orbit.floquet.multipliers) {
        if (m == orbit.floquet.trivial || shown == 2) continue;
        if (shown == 0) leading = m;
        mus += fmt::format("{}{:.4f}{:+.4f}i (|mu| = {:.4f})", shown ? ", " : "", m.real(), m.imag(), std::abs(m));
        ++shown;
      }
      if (orbit.floquet.stable) {
        last_stable = u;
      } else if (std::isnan(first_unstable)) {
        first_unstable = u;
        crossing_pair = leading;
      }
      SimulationOptions td_options = simulation_options_at(c, u);
      td_options.record_history = false;
      const SimulationSummary td = simulate(c.model, u, c.disturbance, td_options);
      r.line(fmt::format("| {:.2f} | yes | {} | {} | {} |", u, mus, orbit.floquet.stable ? "yes" : "no",
                         td.outcome == Outcome::kDiverged ? fmt::format("diverged at t = {:.2f} s", td.event_time_s)
                                                          : std::string(to_string(td.outcome))));
    }
    r.line();
    if (!std::isnan(first_unstable)) {
      r.line(fmt::format("The cycle loses stability between {:.2f} and {:.2f} m/s, where {} leave the unit circle", last_stable,
                         first_unstable,
                         std::abs(crossing_pair.imag()) > 1e-6
                             ? fmt::format("a complex pair of multipliers (angle {:.0f} deg: a Neimark-Sacker, torus, loss of stability)",
                                           std::abs(std::arg(crossing_pair)) * kDegPerRad)
                             : fmt::format("a real multiplier through {:+.0f}", crossing_pair.real() > 0 ? 1.0 : -1.0)));
      r.line("Last column: from the static equilibrium with the case's disturbance the time domain diverges");
      r.line("(alpha reaches 45 deg) already just below the loss of stability, where the cycle is stable but so");
      r.line("weakly damped (|mu| > 0.94) that the transient leaves its basin; past it no cycle can be settled into.");
    }
    if (krylov_orbits > 0) {
      r.line();
      // 1e-7, not the settled cycles' 1e-8: past the bifurcation the issue asks for the verdict;
      // the Krylov default (fehlberg78 at rtol 1e-9) is within about 2e-8 there.
      r.line(fmt::format("Krylov vs full on these {} orbits: largest difference in the largest nontrivial |mu| to the full "
                         "monodromy at rtol 1e-12 {:.1e} ({} at 1e-7), verdicts that differ from the table's: {} ({}).",
                         krylov_orbits, worst_krylov, r.check("Krylov vs full on the shooting orbits", worst_krylov, 1e-7),
                         verdicts_differ, r.check("Krylov verdicts on the shooting orbits", verdicts_differ, 0.0)));
    }
  }
  r.line();
}

// ----------------------------------------------------------------------------------------
void loops(Report& r, const fs::path& root, const fs::path& data) {
  r.line("## 7. Prescribed-motion hysteresis loops");
  r.line();
  r.line("The ONERA lift of a NACA 0012-like aerofoil pitching about its quarter chord at the report's Table 3.1");
  r.line("motions (case 1: 0 +- 5 deg; case 2: 9.97 +- 9.88 deg; k = 0.145), drawn as the report's figures 3.1 and");
  r.line("3.2 draw them: the total loop, its linear part CL1 and its stall part CL2, with the static polar.");
  r.line("Qualitative: the report's fitted ONERA sets are not self-damped and cannot be integrated, so the");
  r.line("admissible set of `cases/stall-flutter-lco.toml` is used. Case 1 stays below stall: CL2 = 0 and the");
  r.line("loop is the linear ellipse; case 2 stalls on the upstroke and recovers late on the downstroke.");
  r.line();
  const Case c = load(root, "stall-flutter-lco");
  int index = 1;
  for (const auto& [mean, amp] : {std::pair{0.0, 5.0}, std::pair{9.97, 9.88}}) {
    PrescribedMotion m{mean / kDegPerRad, amp / kDegPerRad, 0.145, 0.0, 0.0, 0.25};
    LoopOptions o;
    o.cycles = 8;
    o.samples_per_cycle = 360;
    const LoopResult loop = compute_loop(c.model.aero, m, o);
    r.line(fmt::format("Case {}: {} ({}).", index, loop.usable() ? "computed" : loop.message,
                       r.check(fmt::format("loop {}", index), loop.usable() ? 0 : 1, 0)));
    const StaticDeviation dev = make_static_deviation(c.model.aero);
    std::vector<std::vector<double>> rows;
    for (const LoopSample& s : loop.samples) {
      rows.push_back({s.phase_rad, s.alpha_rad * kDegPerRad, s.cl, s.cl1, s.cl2, c.model.aero.lift.a0 * s.alpha_rad - dev.lift(s.alpha_rad)});
    }
    if (!rows.empty()) rows.push_back(rows.front());  // close the loop for the plot
    write_csv(data / fmt::format("loop_case_{}.csv", index), "phase_rad,alpha_deg,cl,cl1,cl2,cl_static", rows);
    ++index;
  }
  r.line();
  r.line("Figures: `figures/loop_case_1.png`, `figures/loop_case_2.png`.");
  r.line();
}


// ----------------------------------------------------------------------------------------
// The branch continued from the HB-N solution `start` at `speed` both ways, down to where its
// amplitude vanishes (or `speed_min`) and up to `speed_max`, in speed order of the points.
LcoBranchPair continue_both_ways(const ModelDefinition& d, double speed, const HbnSolution& start, int harmonics,
                                 double step, double speed_min, double speed_max, int max_points) {
  LcoBranchOptions bo;
  bo.harmonics = harmonics;
  bo.continuation.initial_step = step;
  bo.continuation.max_step = step;
  bo.continuation.max_points = max_points;
  bo.continuation.parameter_min = speed_min;
  bo.continuation.parameter_max = speed_max;
  return continue_lco_branch_both_ways(d, speed, start, bo);
}

void write_branch(const fs::path& file, const std::vector<LcoBranchPoint>& points) {
  std::vector<std::vector<double>> rows;
  for (const LcoBranchPoint& p : points) {
    rows.push_back({p.speed_m_s, p.alpha_amplitude_deg, p.alpha_mean_deg, p.q2_amplitude,
                    p.stability_known ? (p.stable ? 1.0 : 0.0) : NAN, p.largest_multiplier, p.frequency_hz});
  }
  write_csv(file, "speed_m_s,alpha_amplitude_deg,alpha_mean_deg,q2_amplitude,stable,largest_multiplier,frequency_hz", rows);
}

// The branch's solution at exactly `speed`: its point nearest in speed, corrected there.
HbnResult branch_at(const ModelDefinition& d, const std::vector<LcoBranchPoint>& points, double speed, int harmonics) {
  const LcoBranchPoint* nearest = nullptr;
  for (const LcoBranchPoint& p : points) {
    if (nearest == nullptr || std::abs(p.speed_m_s - speed) < std::abs(nearest->speed_m_s - speed)) nearest = &p;
  }
  HbnOptions o;
  o.harmonics = harmonics;
  const HarmonicBalanceN hbn(d, speed, o);
  return nearest == nullptr ? HbnResult{} : hbn.solve(nearest->solution);
}

// The largest Floquet multiplier's modulus at the branch point nearest in speed.
double branch_stability_modulus(const std::vector<LcoBranchPoint>& points, double speed) {
  const LcoBranchPoint* nearest = nullptr;
  for (const LcoBranchPoint& p : points) {
    if (nearest == nullptr || std::abs(p.speed_m_s - speed) < std::abs(nearest->speed_m_s - speed)) nearest = &p;
  }
  return nearest == nullptr ? NAN : nearest->largest_multiplier;
}

// A closed branch followed round more than once, cut where it first comes back to its start
// (within `closeness` in speed, m/s, and relatively in q2) and closed with the start point.
std::vector<LcoBranchPoint> one_lap(const std::vector<LcoBranchPoint>& points, double closeness) {
  if (points.size() < 3) return points;
  const LcoBranchPoint& s = points.front();
  bool left = false;
  for (std::size_t i = 1; i < points.size(); ++i) {
    const bool near = std::abs(points[i].speed_m_s - s.speed_m_s) < closeness &&
                      std::abs(points[i].q2_amplitude / s.q2_amplitude - 1.0) < 0.01;
    if (!near) left = true;
    if (left && near) {
      std::vector<LcoBranchPoint> lap(points.begin(), points.begin() + static_cast<std::ptrdiff_t>(i));
      lap.push_back(s);
      return lap;
    }
  }
  return points;
}

void bifurcation(Report& r, const fs::path& root, const fs::path& data) {
  // The cross-check's tolerances (section 4), and the harmonics that meet them: 16 on the
  // main branch; the isola's cycles are rich in harmonics (q2's half range is nearly four
  // times its first harmonic) and need 32.
  constexpr double kFrequencyTolerance = 1e-6, kAmplitudeTolerance = 1e-4;
  constexpr int kMainHarmonics = 16, kIsolaHarmonics = 32;
  r.line("## 8. Bifurcation diagrams: the LCO branch for three root angles");
  r.line();
  r.line(fmt::format("The HB-{} branch continued in airspeed by pseudo-arclength from a settled time-domain cycle, down to",
                     kMainHarmonics));
  r.line("where its amplitude vanishes and up towards divergence, each point's stability from the Floquet");
  r.line("multipliers of the orbit found by shooting from the HB state; the time domain at a grid of speeds.");
  r.line("Checks: the branch's onset (amplitude -> 0, extrapolated from the last three points 0.05 m/s apart)");
  r.line("equals the static stall-onset speed to 1e-4, and every settled time-domain cycle lies on a branch:");
  r.line("the branch's solution at the cycle's speed (its nearest point corrected there) agrees with it to the");
  r.line(fmt::format("cross-check's tolerances, {:.0e} in frequency and {:.0e} in q2's first harmonic (relative). A cycle",
                     kFrequencyTolerance, kAmplitudeTolerance));
  r.line(fmt::format("that is not on the main branch is solved with HB-{} from its own samples and its branch continued.",
                     kIsolaHarmonics));
  r.line();
  r.line("| root angle | static stall onset (m/s) | branch onset (m/s) | | TD cycles: on the main branch, on another | worst frequency, q2 difference | | main branch stable up to (m/s) |");
  r.line("| --- | --- | --- | --- | --- | --- | --- | --- |");
  const Case base = load(root, "stall-flutter-lco");
  std::vector<std::string> other_branches;
  for (double theta_deg : {6.0, 7.0, 8.0}) {
    ModelDefinition d = base.model;
    d.root_angle_rad = theta_deg / kDegPerRad;
    const StallOnset onset = stall_onset_speed(d, 100.0);
    const double start_speed = onset.speed_m_s + 2.0;
    SimulationOptions o = simulation_options_at(base, start_speed);
    o.record_history = false;
    o.settle_tolerance = 1e-9;
    o.spectrum_periods = 2;
    o.harmonic_samples = 512;
    const SimulationSummary td = simulate(d, start_speed, base.disturbance, o);
    if (td.outcome != Outcome::kLimitCycle) {
      r.line(fmt::format("| {} deg | {:.6f} | no cycle to start from: {} | **FAIL** | | | | |", theta_deg, onset.speed_m_s,
                         td.BriefReport()));
      r.check("branch start", 1, 0);
      continue;
    }
    const HbnResult start = solve_hbn_from_cycle(d, start_speed, td.cycle, kMainHarmonics);
    const LcoBranchPair main = continue_both_ways(d, start_speed, start.solution, kMainHarmonics, 0.05,
                                              0.5 * onset.speed_m_s, 17.5, 120);
    double stable_to = NAN;
    for (const LcoBranchPoint& p : main.points) {
      if (p.stability_known && p.stable) stable_to = p.speed_m_s;
    }
    write_branch(data / fmt::format("bifurcation_{:.0f}deg_hb.csv", theta_deg), main.points);

    // The time domain at a grid of speeds (and at 17 m/s), each cycle placed on a branch.
    std::vector<std::vector<double>> dots;
    std::vector<LcoBranchPoint> isola;
    double worst_frequency = 0.0, worst_q2 = 0.0;
    int on_main = 0, on_other = 0, placed_nowhere = 0;
    std::vector<double> grid;
    for (double u = onset.speed_m_s + 0.3; u < 17.0; u += 0.6) grid.push_back(u);
    grid.push_back(17.0);
    for (const double u : grid) {
      SimulationOptions t = simulation_options_at(base, u);
      t.record_history = false;
      t.settle_tolerance = 1e-9;
      t.spectrum_periods = 2;
      t.harmonic_samples = 1024;
      const SimulationSummary s = simulate(d, u, base.disturbance, t);
      if (s.outcome != Outcome::kLimitCycle) continue;
      dots.push_back({u, s.cycle.alpha_deg.first_harmonic, s.cycle.q2.first_harmonic, s.cycle.frequency_hz});
      auto differences = [&](const HbnResult& h) {
        return std::pair{std::abs(relative(h.frequency_hz, s.cycle.frequency_hz)),
                         std::abs(relative(h.q2_amplitude, s.cycle.q2.first_harmonic))};
      };
      auto within = [&](std::pair<double, double> e) {
        return e.first <= kFrequencyTolerance && e.second <= kAmplitudeTolerance;
      };
      const HbnResult on_branch = branch_at(d, main.points, u, kMainHarmonics);
      std::pair<double, double> e{INFINITY, INFINITY};
      if (on_branch.converged()) e = differences(on_branch);
      if (within(e)) {
        ++on_main;
      } else {
        // Another periodic solution: from the cycle's own harmonics, then its branch (once).
        const HbnResult h = solve_hbn_from_cycle(d, u, s.cycle, kIsolaHarmonics);
        e = h.converged() ? differences(h) : std::pair<double, double>{INFINITY, INFINITY};
        if (!within(e)) {
          ++placed_nowhere;
        } else {
          ++on_other;
          if (isola.empty()) {
            const LcoBranchPair other = continue_both_ways(d, u, h.solution, kIsolaHarmonics, 0.03, 10.0, 19.0, 100);
            isola = one_lap(other.up.points, 0.01);  // a closed curve: one way round is all of it
            std::vector<double> folds;  // once round: each fold once
            for (const double f : other.up.fold_speeds_m_s) {
              if (std::none_of(folds.begin(), folds.end(), [f](double g) { return std::abs(f - g) < 1e-3; })) folds.push_back(f);
            }
            double lo = INFINITY, hi = -INFINITY;
            for (const LcoBranchPoint& p : isola) {
              lo = std::min(lo, p.speed_m_s);
              hi = std::max(hi, p.speed_m_s);
            }
            std::string fold_list;
            for (double f : folds) fold_list += fmt::format("{}{:.4f}", fold_list.empty() ? "" : ", ", f);
            other_branches.push_back(fmt::format(
                "At {} deg the time domain's cycle at {:.4g} m/s ({:.5g} Hz, q2 first harmonic {:.4g}, half range {:.4g}) is "
                "not on the main branch (whose solution there is unstable: |mu| = {:.3g}): HB-{} from its samples "
                "reproduces it ({:.1e} in frequency, {:.1e} in q2), and its branch, continued, is an isola: a closed curve "
                "between {:.4f} and {:.4f} m/s, folds at {} m/s, stable on one side and unstable on the other. Figure "
                "`figures/bifurcation.png`, inset.",
                theta_deg, u, s.cycle.frequency_hz, s.cycle.q2.first_harmonic, s.cycle.q2.half_range,
                branch_stability_modulus(main.points, u), kIsolaHarmonics, e.first, e.second, lo, hi, fold_list));
            write_branch(data / fmt::format("bifurcation_{:.0f}deg_isola.csv", theta_deg), isola);
          }
        }
      }
      if (std::isfinite(e.first)) {
        worst_frequency = std::max(worst_frequency, e.first);
        worst_q2 = std::max(worst_q2, e.second);
      }
    }
    write_csv(data / fmt::format("bifurcation_{:.0f}deg_td.csv", theta_deg),
              "speed_m_s,alpha_amplitude_deg,q2_amplitude,frequency_hz", dots);
    const double onset_error = main.down.onset_found ? main.down.onset_speed_m_s / onset.speed_m_s - 1.0 : NAN;
    const double placed = placed_nowhere == 0 ? std::max(worst_frequency / kFrequencyTolerance, worst_q2 / kAmplitudeTolerance) : INFINITY;
    r.line(fmt::format("| {} deg | {:.6f} | {:.6f} ({:+.1e}) | {} | {}, {}{} | {:.1e}, {:.1e} | {} | {:.2f} |", theta_deg,
                       onset.speed_m_s, main.down.onset_speed_m_s, onset_error,
                       r.check(fmt::format("onset at {} deg", theta_deg), onset_error, 1e-4), on_main, on_other,
                       placed_nowhere > 0 ? fmt::format(" ({} on none)", placed_nowhere) : "", worst_frequency, worst_q2,
                       r.check(fmt::format("every TD cycle on a branch at {} deg", theta_deg), placed, 1.0), stable_to));
  }
  r.line();
  for (const std::string& s : other_branches) {
    r.line(s);
    r.line();
  }
  r.line("Figure `figures/bifurcation.png`: alpha amplitude against speed, the stable part of each branch solid, the");
  r.line("unstable part dashed, the time domain's settled cycles as dots; the stall onsets, the linear flutter speed");
  r.line("and the divergence speed marked. Every main branch loses stability at its top through a complex pair of");
  r.line("Floquet multipliers (section 6), before the static divergence speed.");
  r.line();
}

// ----------------------------------------------------------------------------------------
void mcalister(Report& r, const fs::path& root) {
  r.line("## 9. The measured NACA 0012 loop fitted (McAlister et al. 1982, frame 10022)");
  r.line();
  r.line("`data/mcalister-frame-10022-cl.csv` (12 +- 9.9 deg, k = 0.098) fitted with `stallflutter fit ... --admissible`");
  r.line("exactly as `docs/identification.md` documents it (lift slope 2 pi, break point at 14 deg, deviation slope");
  r.line("10 /rad, the six stall coefficients fitted in the parametrisation that keeps r1 > 0 and r2 > 0). Checks:");
  r.line("the fit converges, the set is admissible, and the RMS lift residual is below 0.1 (the ONERA model with a");
  r.line("single break point cannot follow the measured vortex-shedding detail; measured 0.067 when written).");
  r.line();
  std::ifstream in(root / "validation" / "data" / "mcalister-fit.json");
  if (!in) {
    r.line("The fit's output is missing (validation/generate.sh runs it): **FAIL**.");
    r.check("McAlister fit ran", 1, 0);
    return;
  }
  const nlohmann::json j = nlohmann::json::parse(in);
  const bool converged = j["termination"] == "converged";
  const double rms = j["rms_residual_cl"].get<double>();
  r.line("| coefficient | fitted | standard error |");
  r.line("| --- | --- | --- |");
  for (const char* name : {"r10", "r12", "r20", "r22", "r30", "r32"}) {
    const nlohmann::json& c = j["coefficients"][name];
    r.line(fmt::format("| {} | {:.4f} | {:.4f} |", name, c["value"].get<double>(), c["standard_error"].get<double>()));
  }
  r.line();
  r.line(fmt::format("Termination {} ({}), RMS lift residual {:.4f} over {} points ({}), condition number {:.3g}, admissible for",
                     j["termination"].get<std::string>(), r.check("McAlister fit converged", converged ? 0 : 1, 0), rms,
                     j["lift_points"].get<int>(), r.check("McAlister RMS", rms, 0.1),
                     j["identifiability"]["condition_number"].get<double>()));
  r.line(fmt::format("`simulate`: {} ({}). Figure `figures/mcalister.png`: measured and fitted loops.",
                     j["simulate_admissible"].get<bool>() ? "yes" : "no",
                     r.check("McAlister set admissible", j["simulate_admissible"].get<bool>() ? 0 : 1, 0)));
  r.line();
}
}  // namespace

// ----------------------------------------------------------------------------------------
// Strip theory on `modes` + `modes` coupled Ritz modes of a cantilever at `stations` stations.
StripStructure cantilever_strip(const CantileverProperties& p, int modes, int stations, double density) {
  const CantileverModes m = compute_cantilever_modes(p, CantileverModesOptions{modes, modes});
  StripOptions options;
  options.stations = stations;
  return strip_structure_from_modal(modal_model_from_cantilever(m).model, density, 0.0, 0.0, options).structure;
}

void any_wing(Report& r, const fs::path& root) {
  r.line("## 10. Any wing: n modes and strip theory (linear)");
  r.line();
  r.line("Strip theory (docs/model.md section 4.1) on the coupled Ritz modes of a cantilever (section 3.4),");
  r.line("through the modal model a finite-element code would export (201 stations, Hermite interpolation),");
  r.line("at Gauss-Legendre stations. The stall at every station is in section 12.");
  r.line();
  r.line("**The Goland wing** (Goland 1945, J. Appl. Mech. 12, A197: semi-span 6.096 m, chord 1.8288 m,");
  r.line("elastic axis at 33 % and centre of mass at 43 % chord, 35.71 kg/m, 8.64 kg m, EI = 9.77e6 N m^2,");
  r.line("GJ = 0.99e6 N m^2, sea level, lift slope 2 pi, 16 stations). Goland's exact solution with Theodorsen's");
  r.line("C(k): 137.2 m/s (450 ft/s) at 70.7 rad/s, as the later literature quotes it. Checked: p-k with");
  r.line("Theodorsen's C(k) against it (0.5 % in speed, 1 % in frequency: the Ritz beam against his exact one);");
  r.line("p-k with Jones' lag as C(k) against the eigenvalues with Jones' lag (exact at the flutter point: 1e-8; both");
  r.line("bisections take the same midpoints where their signs agree, so dU can be exactly 0);");
  r.line("the divergence speed against the closed form of a uniform wing in torsion,");
  r.line("U_D^2 = pi^2 GJ / (2 rho l^2 c e a0), e = (1/2 + a_h) b (1e-10: its mode is the first torsion function).");
  r.line();
  r.line("| modes | first three frequencies (rad/s) | eigenvalues, Jones: U_F (m/s), omega_F (rad/s) | p-k Jones: dU, df | p-k Theodorsen: U_F (m/s), omega_F (rad/s) | divergence (m/s) | |");
  r.line("| --- | --- | --- | --- | --- | --- | --- |");
  const CantileverProperties goland;
  AerodynamicsDefinition aero;
  aero.lift.a0 = 2.0 * std::numbers::pi;
  aero.lag = LagKind::kJones;
  const LagModel lag = aero.lag_model();
  const double e = (0.5 + goland.elastic_axis_a_h) * goland.semi_chord_m();
  const double closed = std::sqrt(std::pow(std::numbers::pi, 2) * goland.torsion_stiffness_n_m2 /
                                  (2.0 * 1.225 * std::pow(goland.semi_span_m, 2) * goland.chord_m * e * aero.lift.a0));
  const double two_pi = 2.0 * std::numbers::pi;
  for (int modes = 1; modes <= 4; ++modes) {
    const StripStructure wing = cantilever_strip(goland, modes, 16, 1.225);
    const Eigen::VectorXd omega = compute_cantilever_modes(goland, CantileverModesOptions{modes, modes}).frequencies_rad_s;
    const FlutterSearch eig = find_flutter_speed(wing, aero, 50.0, 400.0, {.relative_tolerance = 1e-12});
    const PkFlutter pk_jones = pk_flutter(wing, aero, 50.0, 400.0, {.relative_tolerance = 1e-12},
                                          [&](double k) { return lag.at_reduced_frequency(k); });
    const PkFlutter pk = pk_flutter(wing, aero, 50.0, 400.0);
    const double ud = divergence_speed(wing, aero);
    const double dpk = relative(pk_jones.speed_m_s, eig.speed_m_s);
    std::string verdict = r.check(fmt::format("Goland {0}+{0}: p-k Jones vs eigenvalues", modes),
                                  std::max(std::abs(dpk), std::abs(relative(pk_jones.frequency_hz, eig.frequency_hz))), 1e-8);
    verdict += ", " + r.check(fmt::format("Goland {0}+{0}: divergence closed form", modes), relative(ud, closed), 1e-10);
    if (modes >= 2) {
      verdict += ", " + r.check(fmt::format("Goland {0}+{0}: U_F vs Goland 137.2 m/s", modes), relative(pk.speed_m_s, 137.2), 5e-3);
      verdict += ", " + r.check(fmt::format("Goland {0}+{0}: omega_F vs Goland 70.7 rad/s", modes),
                                relative(two_pi * pk.frequency_hz, 70.7), 1e-2);
    }
    std::string frequencies;
    for (Eigen::Index i = 0; i < std::min<Eigen::Index>(3, omega.size()); ++i) {
      frequencies += fmt::format("{}{:.3f}", i ? ", " : "", omega[i]);
    }
    r.line(fmt::format("| {0} + {0} | {1} | {2:.4f}, {3:.3f} | {4:.1e}, {10:.1e} | {5:.4f}, {6:.3f} | {7:.4f} (closed form {8:.4f}) | {9} |",
                       modes, frequencies, eig.speed_m_s, two_pi * eig.frequency_hz, dpk, pk.speed_m_s,
                       two_pi * pk.frequency_hz, ud, closed, verdict, relative(pk_jones.frequency_hz, eig.frequency_hz)));
  }
  r.line();

  r.line("**The report's wing, in modes and stations** (`cases/stall-flutter-lco.toml` at zero root angle, both");
  r.line("axes at mid-chord, the ONERA lag). 1 + 1 modes are the report's two-mode model in other coordinates:");
  r.line("checked against its eigenvalue flutter point (1e-9: the modal table's interpolation). More modes and");
  r.line("stations, reported: the stations converge spectrally while the flow is attached.");
  r.line();
  const Case c = load(root, "stall-flutter-lco");
  ModelDefinition d = c.model;
  d.root_angle_rad = 0.0;
  const double ub = d.semi_chord_m() * d.torsion_frequency_rad_s();
  const FlutterSearch two_mode = find_flutter_speed(d, 0.02 * ub, 40.0 * ub, {.samples = 400});
  const CantileverProperties wing = cantilever_properties(d.structure.cantilever, d.chord_m);
  r.line("| modes | stations | U_F (m/s) | f_F (Hz) | U_F - two-mode model (m/s) | |");
  r.line("| --- | --- | --- | --- | --- | --- |");
  for (const auto& [modes, stations] : std::vector<std::pair<int, int>>{{1, 16}, {2, 2}, {2, 4}, {2, 8}, {2, 16}, {2, 32}, {3, 16}}) {
    const StripStructure s = cantilever_strip(wing, modes, stations, d.air_density_kg_m3);
    const FlutterSearch f = find_flutter_speed(s, d.aero, 0.02 * ub, 40.0 * ub, {.samples = 400});
    const std::string verdict =
        modes == 1 ? r.check("report's wing 1+1 modes vs the two-mode model", relative(f.speed_m_s, two_mode.speed_m_s), 1e-9) : "";
    r.line(fmt::format("| {0} + {0} | {1} | {2:.6f} | {3:.6f} | {4:.2e} | {5} |", modes, stations, f.speed_m_s,
                       f.frequency_hz, f.speed_m_s - two_mode.speed_m_s, verdict));
  }
  r.line();
}

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: stallflutter_validate SOURCE_DIR\n";
    return 2;
  }
  try {
    const fs::path root = argv[1];
    const fs::path out = root / "validation";
    const fs::path data = out / "data";
    fs::create_directories(data);
    const auto start = std::chrono::steady_clock::now();
    Report r;
    std::vector<BranchPoint> branch;
    mode_integrals(r);
    linear_boundary(r, root);
    report_method(r, root, data);
    hbn_convergence(r, root, data, branch);
    report_error(r, root, data, branch);
    floquet_section(r, root, branch);
    loops(r, root, data);
    bifurcation(r, root, data);
    mcalister(r, root);
    any_wing(r, root);
    bristol_rig(r, root, data);
    strip_stall(r, root, data);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::string head = "# stallflutter validation report\n\n";
    head += "Regenerated by `validation/run.sh` (CTest label `validation`). ";
    head += fmt::format("{} checks, {} failed; computed in {:.0f} s.\n\n", r.checks, r.failures, seconds);
    for (const std::string& f : r.failed) head += "- failed: " + f + "\n";
    write_file_atomically(out / "REPORT.md", [&](std::ostream& os) { os << head << (r.failed.empty() ? "" : "\n") << r.text; });
    std::cout << fmt::format("validation: {} checks, {} failed ({:.0f} s)\n", r.checks, r.failures, seconds);
    return r.failures == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << '\n';
    return 2;
  }
}
