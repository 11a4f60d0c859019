// Section 11: the Bristol pitch-and-plunge rig (issue 12): its linear flutter by two routes, the
// subcritical HB-N branch from the Hopf point through its fold with Floquet stability, the
// bistability in the time domain, HB-N's convergence in N, and the comparison with the LCO
// branches measured by control-based continuation (data/bristol-flutter-rig-cbc.csv).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "harmonic/harmonic_balance_n.hpp"
#include "model/lag_model.hpp"
#include "model/linear_stability.hpp"
#include "model/pk_method.hpp"
#include "numerics/angles.hpp"
#include "sections.hpp"
#include "simulation/time_simulation.hpp"
#include "stability/floquet.hpp"
#include "studies/bifurcation_study.hpp"

namespace stallflutter::validation {
namespace {

struct Measured {
  int model = 0;
  bool stable = false;
  double speed_m_s = 0.0, frequency_hz = 0.0, heave_m = 0.0;
  std::optional<double> pitch_deg;  // empty for Model2 (its pitch channel wraps)
};

std::vector<Measured> read_measured(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": cannot be read");
  std::vector<Measured> rows;
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header) {
      header = false;  // model,branch,file,wind_speed_m_s,frequency_hz,heave_amplitude_m,pitch_amplitude_deg
      continue;
    }
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) f.push_back(cell);
    if (f.size() < 6) throw std::runtime_error(fmt::format("{}: a row with {} fields: {}", file.string(), f.size(), line));
    Measured m;
    m.model = f[0] == "Model1" ? 1 : 2;
    m.stable = f[1] == "stable";
    m.speed_m_s = std::stod(f[3]);
    m.frequency_hz = std::stod(f[4]);
    m.heave_m = std::stod(f[5]);
    if (f.size() > 6 && !f[6].empty()) m.pitch_deg = std::stod(f[6]);
    rows.push_back(m);
  }
  return rows;
}

/// One cycle of the branch in the rig's units.
struct RigCycle {
  double speed_m_s, heave_m, pitch_deg, frequency_hz;
  bool stable, stability_known;
  double multiplier;
};

RigCycle rig_cycle(const LcoBranchPoint& p, double semi_chord_m) {
  return {p.speed_m_s,
          semi_chord_m * p.solution.first_harmonic(p.solution.q1),
          p.solution.first_harmonic(p.solution.q2) * kDegPerRad,
          p.frequency_hz,
          p.stable,
          p.stability_known,
          p.largest_multiplier};
}

/// The cycle of the stable (large, beyond the fold) or unstable (small) part of the branch at
/// `speed`, linearly interpolated between the two points that bracket it; none outside.
std::optional<RigCycle> on_branch(const std::vector<RigCycle>& branch, double fold_heave_m, bool stable, double speed) {
  for (std::size_t i = 1; i < branch.size(); ++i) {
    const RigCycle &a = branch[i - 1], &b = branch[i];
    if ((a.heave_m > fold_heave_m) != stable || (b.heave_m > fold_heave_m) != stable) continue;
    if ((a.speed_m_s - speed) * (b.speed_m_s - speed) > 0.0 || a.speed_m_s == b.speed_m_s) continue;
    const double w = (speed - a.speed_m_s) / (b.speed_m_s - a.speed_m_s);
    auto mix = [w](double x, double y) { return x + w * (y - x); };
    return RigCycle{speed, mix(a.heave_m, b.heave_m), mix(a.pitch_deg, b.pitch_deg),
                    mix(a.frequency_hz, b.frequency_hz), stable, true, mix(a.multiplier, b.multiplier)};
  }
  return std::nullopt;
}

/// Least squares of speed on powers of the heave amplitude: coefficients of 1, A^p1, A^p2, ...
Eigen::VectorXd fit_speed(const std::vector<Measured>& rows, const std::vector<int>& powers) {
  Eigen::MatrixXd a(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(powers.size()));
  Eigen::VectorXd u(a.rows());
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    const Measured& m = rows[static_cast<std::size_t>(i)];
    for (Eigen::Index j = 0; j < a.cols(); ++j) a(i, j) = std::pow(m.heave_m, powers[static_cast<std::size_t>(j)]);
    u[i] = m.speed_m_s;
  }
  return a.colPivHouseholderQr().solve(u);
}

struct RigSetting {
  int model;
  double low_m_s, high_m_s;  // the study's range, around the measured speeds
  double bistable_m_s;       // a speed between the fold and the Hopf point for the time domain
};

/// Pitch freeplay: HB-N's convergence in N on the shipped freeplay section's cycle, against
/// the tightly settled time-domain cycle, and its Floquet stability by both methods.
void freeplay(Report& r, const fs::path& root) {
  const Case c = load(root, "freeplay-section");
  const double speed = *c.speed_m_s;
  SimulationOptions o = c.simulation;
  o.record_history = false;
  o.settle_tolerance = 1e-9;
  o.spectrum_periods = 2;
  o.harmonic_samples = 512;
  o.cvode.tolerances.relative = 1e-10;
  o.cvode.tolerances.absolute = 1e-12;
  const SimulationSummary td = simulate(c.model, speed, c.disturbance, o);
  r.line("**Freeplay in pitch** (`cases/freeplay-section.toml`: the Lee-Price-Wong section with a 1 deg gap and no");
  r.line(fmt::format("stiffness inside it, a synthetic case; {:.1f} m/s = U / (b omega_alpha), below the gapless section's", speed));
  r.line("flutter speed 6.2851). The cycle crosses the gap's corners four times a period; the pitch spring's force has");
  r.line("corners there, so the harmonics of the motion fall algebraically and so does HB-N's error (here against the");
  r.line("time-domain cycle settled to 1e-9 with CVODE at rtol 1e-10: its own error is below 1e-8). The observed");
  r.line("order is log2 of the error's ratio between N and 2N. Checks: HB-32 within 1e-6 of the time domain in");
  r.line("frequency and in q2's first harmonic; the order between 2 and 6 (algebraic: the smooth spring's section");
  r.line("above gains orders of magnitude per doubling).");
  r.line();
  r.line("| N | frequency - TD (relative) | order | q2 first harmonic - TD (relative) | order |");
  r.line("| --- | --- | --- | --- | --- |");
  if (td.outcome != Outcome::kLimitCycle) {
    r.line(fmt::format("| the time domain did not settle: {} | | | | **FAIL** |", td.termination));
    r.check("freeplay time-domain cycle", NAN, 0.0);
    return;
  }
  double last_f = NAN, last_a = NAN, order_f = NAN, f32 = NAN, a32 = NAN;
  HbnSolution guess;
  for (const int n : {4, 8, 16, 32}) {
    HbnOptions ho;
    ho.harmonics = n;
    const HarmonicBalanceN hbn(c.model, speed, ho);
    const HbnResult x = hbn.solve(n == 4 ? hbn.guess_from_samples(td.cycle.samples, td.cycle.reduced_frequency)
                                         : guess.resized(n));
    if (!x.converged()) {
      r.line(fmt::format("| {} | {} | | | |", n, x.BriefReport()));
      continue;
    }
    guess = x.solution;
    const double ef = std::abs(relative(x.frequency_hz, td.cycle.frequency_hz));
    const double ea = std::abs(relative(x.q2_amplitude, td.cycle.q2.first_harmonic));
    const double of = std::log2(last_f / ef), oa = std::log2(last_a / ea);
    r.line(fmt::format("| {} | {:.2e} | {} | {:.2e} | {} |", n, ef, std::isfinite(of) ? fmt::format("{:.2f}", of) : "",
                       ea, std::isfinite(oa) ? fmt::format("{:.2f}", oa) : ""));
    if (n == 32) {
      f32 = ef;
      a32 = ea;
      order_f = of;
    }
    last_f = ef;
    last_a = ea;
  }
  r.line();
  const FloquetResult full = floquet_multipliers(c.model, speed, td.cycle, FloquetOptions{.method = FloquetMethod::kFullMonodromy});
  const FloquetResult krylov = floquet_multipliers(c.model, speed, td.cycle, FloquetOptions{});
  r.line(fmt::format("HB-32 against the time domain: frequency {:.1e} ({}), q2 {:.1e} ({}); observed order from 16 to 32 "
                     "{:.2f} ({}). Floquet (saltation at every corner crossing; the field is continuous there, so it is the "
                     "identity): the largest nontrivial multiplier {:.8f} (full monodromy), {:.8f} (Krylov), {:.1e} apart ({}).",
                     f32, r.check("freeplay HB-32 frequency", f32, 1e-6), a32, r.check("freeplay HB-32 amplitude", a32, 1e-6),
                     order_f, r.check("freeplay algebraic order", order_f >= 2.0 && order_f <= 6.0 ? 0.0 : 1.0, 0.0),
                     full.largest_nontrivial_modulus, krylov.largest_nontrivial_modulus,
                     krylov.largest_nontrivial_modulus - full.largest_nontrivial_modulus,
                     r.check("freeplay Floquet methods", krylov.largest_nontrivial_modulus - full.largest_nontrivial_modulus, 1e-7)));
  r.line();
}

}  // namespace

void bristol_rig(Report& r, const fs::path& root, const fs::path& data) {
  constexpr int kHarmonics = 8;
  const std::vector<Measured> measured = read_measured(root / "data" / "bristol-flutter-rig-cbc.csv");
  r.line("## 11. A real flutter rig: the Bristol pitch-and-plunge rig against its measured LCO branches");
  r.line();
  r.line("`cases/bristol-rig-model-1.toml` and `-2.toml`: the rig of K. H. Lee (University of Bristol, 2022), with the");
  r.line("identified model of the data package in dawbarton/AeroelasticCBC.jl (`src/model.jl`): attached flow with");
  r.line("Jones' lag, a quadratic + cubic pitch spring, a heave carriage three times the wing's mass. The measured");
  r.line("stable and unstable limit cycles come from control-based continuation (`data/bristol-flutter-rig-cbc.csv`,");
  r.line("its header gives the reduction). The model was identified by others; its error against their rig is the");
  r.line("finding, reported as it comes out.");
  r.line();
  r.line("**Linear flutter (the Hopf point), two routes.** The eigenvalues of the linear state matrix (Jones' lag as");
  r.line("two augmented states) and p-k with Jones' C(k) solve the same linear equations at the flutter point (p = ik):");
  r.line("they must agree to their bisections' tolerance (1e-8 relative).");
  r.line();
  r.line("| model | eigenvalues: speed (m/s), frequency (Hz) | p-k with Jones' C(k): speed (m/s), frequency (Hz) | difference (relative) | |");
  r.line("| --- | --- | --- | --- | --- |");
  const LagModel jones = LagModel::jones();
  const std::vector<RigSetting> settings = {{1, 13.0, 19.0, 16.0}, {2, 15.0, 27.0, 20.0}};
  std::vector<FlutterSearch> hopf;
  for (const RigSetting& s : settings) {
    const Case c = load(root, fmt::format("bristol-rig-model-{}", s.model));
    const FlutterSearch eig = find_flutter_speed(c.model, 5.0, 60.0);
    const PkFlutter pk = pk_flutter(c.model, 5.0, 60.0, {.relative_tolerance = 1e-10},
                                    [&](double k) { return jones.at_reduced_frequency(k); });
    const double d = pk.found() && eig.found() ? relative(pk.speed_m_s, eig.speed_m_s) : NAN;
    r.line(fmt::format("| {} | {:.6f}, {:.6f} | {:.6f}, {:.6f} | {:.1e} | {} |", s.model, eig.speed_m_s, eig.frequency_hz,
                       pk.speed_m_s, pk.frequency_hz, d, r.check(fmt::format("rig {} flutter routes", s.model), d, 1e-8)));
    hopf.push_back(eig);
  }
  r.line();
  r.line(fmt::format("**The HB-{} branch from the Hopf point, with Floquet stability.** `run_bifurcation_study` (what", kHarmonics));
  r.line("`stallflutter sweep --method hb` runs) at speeds below the Hopf point, where the time domain from the case's");
  r.line("small disturbance decays everywhere, starts the branch at the Hopf point: HB-N at a small pitch amplitude with");
  r.line("the speed unknown, from the flutter mode (`harmonic/hbn_at_amplitude.hpp`), then pseudo-arclength");
  r.line("continuation with the stability of each cycle from shooting. Over the full range the same study starts from");
  r.line("a settled time-domain cycle above the Hopf point instead. Checks: both starts turn at the same fold (1e-4");
  r.line("m/s: the fold is interpolated quadratically from points up to 0.05 m/s apart), the branch's onset (its amplitude");
  r.line("extrapolated to zero) is the eigenvalues' Hopf speed (1e-4 m/s), and the branch is subcritical: every cycle");
  r.line("smaller than the fold's is unstable, every larger one stable (points within 0.01 m/s of the fold, where the");
  r.line("multiplier passes through 1, not judged).");
  r.line();
  r.line("| model | fold from the Hopf start (m/s) | fold from a TD cycle (m/s) | | onset (m/s) | Hopf (m/s) | | cycles judged, stability against amplitude wrong | |");
  r.line("| --- | --- | --- | --- | --- | --- | --- | --- | --- |");
  struct Predicted {
    std::vector<RigCycle> branch;
    double fold_m_s = NAN, fold_heave_m = NAN, onset_m_s = NAN;
  };
  std::vector<Predicted> predicted;
  std::vector<std::string> bistability, convergence;
  for (std::size_t k = 0; k < settings.size(); ++k) {
    const RigSetting& s = settings[k];
    const Case c = load(root, fmt::format("bristol-rig-model-{}", s.model));
    const double b = c.model.semi_chord_m();
    BifurcationStudyOptions o;
    o.method = BifurcationMethod::kHarmonicBalance;
    o.harmonics = kHarmonics;
    o.simulation = simulation_options_at(c, s.low_m_s);
    o.disturbance = c.disturbance;
    o.speed_min_m_s = s.low_m_s;
    o.speed_max_m_s = std::floor(10.0 * hopf[k].speed_m_s) / 10.0 - 0.1;
    o.speed_count = 5;
    const BifurcationStudy from_hopf = run_bifurcation_study(c.model, o);
    o.speed_max_m_s = s.high_m_s;
    o.speed_count = static_cast<int>(std::lround(2.0 * (s.high_m_s - s.low_m_s))) + 1;
    const BifurcationStudy full = run_bifurcation_study(c.model, o);
    auto folds_of = [](const BifurcationStudy& st) {
      std::vector<double> f;
      if (st.angles.empty()) return f;
      const BifurcationBranch& br = st.angles[0].branch;
      f = br.down.fold_speeds_m_s;
      f.insert(f.end(), br.up.fold_speeds_m_s.begin(), br.up.fold_speeds_m_s.end());
      return f;
    };
    const std::vector<double> f_hopf = folds_of(from_hopf), f_full = folds_of(full);
    const bool started_at_hopf = !from_hopf.angles.empty() &&
                                 from_hopf.angles[0].branch.start.find("linear flutter point") != std::string::npos;
    Predicted p;
    if (full.usable() && !full.angles.empty()) {
      for (const LcoBranchPoint& q : full.angles[0].branch.points) p.branch.push_back(rig_cycle(q, b));
      if (full.angles[0].branch.onset_speed_m_s) p.onset_m_s = *full.angles[0].branch.onset_speed_m_s;
    }
    if (f_full.size() == 1) p.fold_m_s = f_full[0];
    const auto lowest = std::min_element(p.branch.begin(), p.branch.end(),
                                         [](const RigCycle& x, const RigCycle& y) { return x.speed_m_s < y.speed_m_s; });
    if (lowest != p.branch.end()) p.fold_heave_m = lowest->heave_m;
    int judged = 0, wrong = 0;
    for (const RigCycle& q : p.branch) {
      if (!q.stability_known || q.speed_m_s < p.fold_m_s + 0.01) continue;
      ++judged;
      wrong += q.stable != (q.heave_m > p.fold_heave_m) ? 1 : 0;
    }
    const double d_fold = started_at_hopf && f_hopf.size() == 1 && f_full.size() == 1 ? f_hopf[0] - f_full[0] : NAN;
    const double d_onset = p.onset_m_s - hopf[k].speed_m_s;
    r.line(fmt::format("| {} | {:.6f} | {:.6f} | {} | {:.6f} | {:.6f} | {} | {}, {} | {} |", s.model,
                       f_hopf.size() == 1 ? f_hopf[0] : NAN, p.fold_m_s,
                       r.check(fmt::format("rig {} fold from both starts", s.model), d_fold, 1e-4), p.onset_m_s,
                       hopf[k].speed_m_s, r.check(fmt::format("rig {} onset at the Hopf point", s.model), d_onset, 1e-4),
                       judged, wrong,
                       r.check(fmt::format("rig {} subcritical stability", s.model), judged >= 20 ? wrong : NAN, 0)));
    std::vector<std::vector<double>> rows;
    for (const RigCycle& q : p.branch) {
      rows.push_back({q.speed_m_s, q.heave_m, q.pitch_deg, q.frequency_hz, q.stable ? 1.0 : 0.0, q.multiplier});
    }
    write_csv(data / fmt::format("bristol_model_{}_branch.csv", s.model),
              "speed_m_s,heave_amplitude_m,pitch_amplitude_deg,frequency_hz,stable,largest_multiplier", rows);

    // Bistability: the case's small disturbance decays, a large one settles on the stable cycle,
    // which HB-N at that speed (from the branch's cycle there) must reproduce to the
    // cross-check's tolerances.
    const SimulationOptions at = simulation_options_at(c, s.bistable_m_s);
    const SimulationSummary small = simulate(c.model, s.bistable_m_s, c.disturbance, at);
    Disturbance large;
    large.q[1] = 0.12;
    const SimulationSummary settled = simulate(c.model, s.bistable_m_s, large, at);
    const LcoBranchPoint* near = nullptr;
    const std::vector<LcoBranchPoint> none;
    for (const LcoBranchPoint& q : full.angles.empty() ? none : full.angles[0].branch.points) {
      if (b * q.solution.first_harmonic(q.solution.q1) <= p.fold_heave_m) continue;
      if (near == nullptr || std::abs(q.speed_m_s - s.bistable_m_s) < std::abs(near->speed_m_s - s.bistable_m_s)) near = &q;
    }
    double df = NAN, da = NAN;
    HbnOptions hbo;
    hbo.harmonics = kHarmonics;
    if (near != nullptr && settled.outcome == Outcome::kLimitCycle) {
      const HbnResult hb = HarmonicBalanceN(c.model, s.bistable_m_s, hbo).solve(near->solution);
      if (hb.converged()) {
        df = relative(hb.frequency_hz, settled.cycle.frequency_hz);
        da = relative(hb.q2_amplitude, settled.cycle.q2.first_harmonic);
      }
      // HB-N's convergence in N on this cycle: against N = 24.
      HbnOptions ref_options = hbo;
      ref_options.harmonics = 24;
      const HbnResult ref = HarmonicBalanceN(c.model, s.bistable_m_s, ref_options).solve(near->solution);
      if (s.model == 1 && !ref.converged()) convergence.push_back("| 24 | " + ref.BriefReport() + " | |");
      if (s.model == 1 && ref.converged()) {
        double e8 = NAN, e12 = NAN;
        for (int n : {1, 2, 3, 4, 6, 8, 12}) {
          HbnOptions on = hbo;
          on.harmonics = n;
          const HbnResult x = HarmonicBalanceN(c.model, s.bistable_m_s, on).solve(ref.solution.resized(n));
          const double e = x.converged() ? std::abs(relative(x.q2_amplitude, ref.q2_amplitude)) : NAN;
          convergence.push_back(fmt::format("| {} | {:.3e} | {:.3e} |", n,
                                            x.converged() ? std::abs(relative(x.frequency_hz, ref.frequency_hz)) : NAN,
                                            e));
          if (n == 8) e8 = e;
          if (n == 12) e12 = e;
        }
        convergence.push_back(fmt::format("\nHB-12 against HB-24: {:.1e} ({}); HB-8's error over HB-12's: {:.1e} ({}: "
                                          "geometric; an algebraic N^-3 would give (12/8)^3 = 3.4).",
                                          e12, r.check("rig 1 HB-12 converged to 1e-11", e12, 1e-11), e8 / e12,
                                          r.check("rig 1 HB-N converges geometrically", e8 / e12 > 1e3 ? 0.0 : 1.0, 0.0)));
      }
    }
    const bool all_pass =
        (r.check(fmt::format("rig {} bistable: small decays", s.model), small.outcome == Outcome::kDecayed ? 0.0 : 1.0,
                 0.0) == "pass") &
        (r.check(fmt::format("rig {} bistable: TD and HB-N frequency", s.model), df, 1e-6) == "pass") &
        (r.check(fmt::format("rig {} bistable: TD and HB-N amplitude", s.model), da, 1e-4) == "pass");
    bistability.push_back(fmt::format("| {} | {:.1f} | {} | {} | {:.6f} | {:.6f} | {:.1e}, {:.1e} | {} |", s.model,
                                      s.bistable_m_s, to_string(small.outcome), to_string(settled.outcome),
                                      settled.cycle.frequency_hz, b * settled.cycle.q1.first_harmonic, df, da,
                                      all_pass ? "pass" : "**FAIL**"));
    predicted.push_back(std::move(p));
  }
  r.line();
  r.line("**Bistability in the time domain** (CVODE at the cases' tolerances, 60 s): between the fold and the Hopf");
  r.line("point the case's small disturbance (q2 = 0.02) decays and a large one (q2 = 0.12) settles on the stable");
  r.line(fmt::format("cycle, which HB-{} at that speed reproduces to the cross-check's tolerances (1e-6 in frequency, 1e-4", kHarmonics));
  r.line("in q2's first harmonic, relative).");
  r.line();
  r.line("| model | speed (m/s) | small disturbance | large disturbance | TD frequency (Hz) | TD heave amplitude (m) | HB-N - TD: frequency, q2 | |");
  r.line("| --- | --- | --- | --- | --- | --- | --- | --- |");
  for (const std::string& row : bistability) r.line(row);
  r.line();
  r.line("**HB-N's convergence in N** on model 1's stable cycle at 16 m/s, against N = 24: the nonlinearity is a");
  r.line("polynomial and the attached-flow loads are smooth, so the cycle is analytic and the error falls geometrically");
  r.line("(spectrally) with N, unlike the stall's kinks (section 4), where it falls algebraically. Checks: HB-12 within");
  r.line("1e-11 of HB-24 in q2's first harmonic, and HB-8's error over HB-12's above 1e3.");
  r.line();
  r.line("| N | frequency (relative to N = 24) | q2 first harmonic (relative) |");
  r.line("| --- | --- | --- |");
  for (const std::string& row : convergence) r.line(row);
  r.line();

  r.line("**Against the measurements.** Each measured cycle against the predicted cycle of the same branch (stable:");
  r.line("beyond the fold; unstable: between the fold and the Hopf point) at its speed, interpolated along the branch;");
  r.line("\"none\" where the predicted branch does not reach that speed. Heave amplitudes are first harmonics (m),");
  r.line("pitch first harmonics (deg).");
  r.line();
  r.line("| model | branch | speed (m/s) | measured: heave (m), pitch (deg), frequency (Hz) | predicted: heave, pitch, frequency | predicted - measured: heave (%), frequency (%) |");
  r.line("| --- | --- | --- | --- | --- | --- |");
  for (const Measured& m : measured) {
    const Predicted& p = predicted[static_cast<std::size_t>(m.model - 1)];
    const std::optional<RigCycle> q = on_branch(p.branch, p.fold_heave_m, m.stable, m.speed_m_s);
    const std::string meas = fmt::format("{:.4f}, {}, {:.4f}", m.heave_m, m.pitch_deg ? fmt::format("{:.2f}", *m.pitch_deg) : "-",
                                         m.frequency_hz);
    if (!q) {
      r.line(fmt::format("| {} | {} | {:.1f} | {} | none | |", m.model, m.stable ? "stable" : "unstable", m.speed_m_s, meas));
      continue;
    }
    r.line(fmt::format("| {} | {} | {:.1f} | {} | {:.4f}, {:.2f}, {:.4f} | {:+.0f}, {:+.1f} |", m.model,
                       m.stable ? "stable" : "unstable", m.speed_m_s, meas, q->heave_m, q->pitch_deg, q->frequency_hz,
                       100.0 * relative(q->heave_m, m.heave_m), 100.0 * relative(q->frequency_hz, m.frequency_hz)));
  }
  r.line();
  r.line("The measured fold and Hopf speeds are not measured directly; they are estimated from the measured points:");
  r.line("the fold as the minimum of the quadratic U = c0 + c1 A + c2 A^2 fitted (least squares) through the two");
  r.line("lowest-speed cycles of each branch (A the heave amplitude), or the lowest measured speed where that is lower");
  r.line("(cycles measured there bound the fold from above); the Hopf speed as c0 of U = c0 + c2 A^2 fitted through the");
  r.line("unstable cycles (U(A) is even in A near the Hopf point).");
  r.line();
  r.line("| model | fold: predicted, measured (m/s) | difference (m/s) | Hopf: predicted, measured (m/s) | difference (m/s) |");
  r.line("| --- | --- | --- | --- | --- |");
  for (const RigSetting& s : settings) {
    std::vector<Measured> stable, unstable;
    for (const Measured& m : measured) {
      if (m.model == s.model) (m.stable ? stable : unstable).push_back(m);
    }
    auto by_speed = [](const Measured& x, const Measured& y) { return x.speed_m_s < y.speed_m_s; };
    std::sort(stable.begin(), stable.end(), by_speed);
    std::sort(unstable.begin(), unstable.end(), by_speed);
    const std::vector<Measured> near_fold = {stable.at(0), stable.at(1), unstable.at(0), unstable.at(1)};
    const double lowest = std::min(stable[0].speed_m_s, unstable[0].speed_m_s);
    const Eigen::VectorXd q = fit_speed(near_fold, {0, 1, 2});
    const double fold_fit = q[2] > 0.0 ? q[0] - q[1] * q[1] / (4.0 * q[2]) : NAN;
    const double fold_meas = std::min(fold_fit, lowest);
    const double hopf_meas = fit_speed(unstable, {0, 2})[0];
    const Predicted& p = predicted[static_cast<std::size_t>(s.model - 1)];
    const double hopf_pred = hopf[static_cast<std::size_t>(s.model - 1)].speed_m_s;
    r.line(fmt::format("| {} | {:.2f}, {:.2f} (fit {:.2f}, cycles measured from {:.1f}) | {:+.2f} | {:.2f}, {:.2f} | {:+.2f} |",
                       s.model, p.fold_m_s, fold_meas, fold_fit, lowest, p.fold_m_s - fold_meas, hopf_pred, hopf_meas,
                       hopf_pred - hopf_meas));
  }
  r.line();
  freeplay(r, root);
  r.line("![Bristol rig model 1](figures/bristol_model_1.png)");
  r.line();
  r.line("![Bristol rig model 2](figures/bristol_model_2.png)");
  r.line();
}

}  // namespace stallflutter::validation
