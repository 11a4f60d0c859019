#include "studies/crosscheck.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "numerics/angles.hpp"
#include "numerics/option_checks.hpp"
#include "studies/lco_branch.hpp"

namespace stallflutter {

namespace {

// Harmonics of x with the time origin moved so that q2 = A sin(psi): harmonic n turns by
// -n phase_q2.
HarmonicSummary summarize(const SignalSpectrum& x, double phase_q2_rad) {
  HarmonicSummary h;
  h.mean = x.mean;
  h.amplitude1 = x.harmonics[0].amplitude;
  h.phase1_deg = wrap_deg((x.harmonics[0].phase_rad - phase_q2_rad) * kDegPerRad);
  if (x.harmonics.size() > 1) {
    h.amplitude2 = x.harmonics[1].amplitude;
    h.phase2_deg = wrap_deg((x.harmonics[1].phase_rad - 2.0 * phase_q2_rad) * kDegPerRad);
  }
  return h;
}

// A Fourier coefficient vector [a0, a1, b1, a2, b2, ...] as a spectrum.
SignalSpectrum spectrum_of(const FourierCoefficients& c) {
  SignalSpectrum s;
  s.termination = SpectrumTermination::kComputed;
  s.mean = c[0];
  for (Eigen::Index n = 1; 2 * n < c.size(); ++n) {
    Harmonic h;
    h.cosine = c[2 * n - 1];
    h.sine = c[2 * n];
    h.amplitude = std::hypot(h.cosine, h.sine);
    h.phase_rad = std::atan2(h.cosine, h.sine);
    s.harmonics.push_back(h);
  }
  return s;
}

double relative(double value, double reference) { return (value - reference) / reference; }

}  // namespace

bool CrosscheckOptions::IsValid(std::string* why) const {
  if (harmonics < 1) return refuse(why, fmt::format("CrosscheckOptions::harmonics = {} must be >= 1", harmonics));
  if (spectrum_periods < 1) {
    return refuse(why, fmt::format("CrosscheckOptions::spectrum_periods = {} must be >= 1", spectrum_periods));
  }
  return true;
}

const char* to_string(CrosscheckTermination termination) {
  switch (termination) {
    case CrosscheckTermination::kCompared: return "compared";
    case CrosscheckTermination::kNoLimitCycle: return "no_limit_cycle";
    case CrosscheckTermination::kInvalidOptions: return "invalid_options";
  }
  return "unknown";
}

std::string CrosscheckResult::BriefReport() const {
  if (!usable()) return fmt::format("Cross-check: {}: {}", to_string(termination), message);
  auto method = [](bool available, double df, double dq2) {
    return available ? fmt::format("{:+.2e} in frequency, {:+.2e} in q2", df, dq2) : std::string("unavailable");
  };
  return fmt::format("Cross-check: {} at {:.6g} m/s: HB-N {}; HB-1 {}", to_string(termination), td.speed_m_s,
                     method(hb.available, hb_frequency_difference, hb_q2_amplitude_difference),
                     method(hb_report.available, report_frequency_difference, report_q2_amplitude_difference));
}

SimulationOptions crosscheck_simulation_options(SimulationOptions s) {
  s.cvode.tolerances.relative = std::min(s.cvode.tolerances.relative, 1e-10);
  s.cvode.tolerances.absolute = std::min(s.cvode.tolerances.absolute, 1e-12);
  s.settle_tolerance = std::min(s.settle_tolerance, 1e-9);
  s.harmonic_samples = std::max(s.harmonic_samples, 512);
  s.record_history = false;
  return s;
}

CycleDescription describe_hbn(const HarmonicBalanceN& hbn, const HbnResult& r) {
  CycleDescription d;
  if (!r.converged()) return d;
  d.available = true;
  d.frequency_hz = r.frequency_hz;
  d.reduced_frequency = r.solution.omega;
  const SignalSpectrum q2 = spectrum_of(r.solution.q2);
  const double phase_q2 = q2.harmonics[0].phase_rad;  // pi/2 - ... : q2's a1 is zero, so 0
  d.q1 = summarize(spectrum_of(r.solution.q1), phase_q2);
  d.q2 = summarize(q2, phase_q2);
  std::vector<double> alpha = hbn.alpha_samples(r.solution);
  for (double& a : alpha) a *= kDegPerRad;
  const SignalSpectrum alpha_spectrum = periodic_spectrum(alpha, 1, 2);
  if (!alpha_spectrum.usable()) return {};
  d.alpha_deg = summarize(alpha_spectrum, phase_q2);
  return d;
}

CrosscheckResult run_crosscheck(const ModelDefinition& definition, double speed_m_s,
                                const Disturbance& disturbance, const CrosscheckOptions& options) {
  CrosscheckResult out;
  if (std::string why; !options.IsValid(&why)) {
    out.termination = CrosscheckTermination::kInvalidOptions;
    out.message = why;
    return out;
  }
  SimulationOptions sim = crosscheck_simulation_options(options.simulation);
  sim.spectrum_periods = options.spectrum_periods;
  out.td = simulate(definition, speed_m_s, disturbance, sim);
  if (out.td.outcome != Outcome::kLimitCycle) {
    out.termination = CrosscheckTermination::kNoLimitCycle;
    out.message = fmt::format("no limit cycle at {:.6g} m/s to cross-check: the time domain {} ({})",
                              speed_m_s, to_string(out.td.outcome), out.td.termination);
    return out;
  }
  const SettledSamples& s = out.td.cycle.samples;
  const SignalSpectrum q1 = periodic_spectrum(s.q1, s.periods, 2);
  const SignalSpectrum q2 = periodic_spectrum(s.q2, s.periods, 2);
  const SignalSpectrum alpha = periodic_spectrum(s.alpha_deg, s.periods, 2);
  for (const SignalSpectrum* spectrum : {&q1, &q2, &alpha}) {
    if (!spectrum->usable()) {
      out.termination = CrosscheckTermination::kNoLimitCycle;
      out.message = fmt::format("the limit cycle at {:.6g} m/s cannot be described: {}", speed_m_s, spectrum->message);
      return out;
    }
  }
  const double phase_q2 = q2.harmonics[0].phase_rad;
  out.td_leakage = q2.leakage;
  out.time_domain.available = true;
  out.time_domain.frequency_hz = out.td.cycle.frequency_hz;
  out.time_domain.reduced_frequency = out.td.cycle.reduced_frequency;
  out.time_domain.q1 = summarize(q1, phase_q2);
  out.time_domain.q2 = summarize(q2, phase_q2);
  out.time_domain.alpha_deg = summarize(alpha, phase_q2);
  if (options.stability) out.stability = floquet_multipliers(definition, speed_m_s, out.td.cycle);

  // HB-N from the transformed cycle, all its harmonics; failing that from its first harmonics;
  // failing that by steps in N.
  out.hbn = solve_hbn_from_cycle(definition, speed_m_s, out.td.cycle, options.harmonics, true);
  HbnOptions hb_options;
  hb_options.harmonics = options.harmonics;
  out.hb = describe_hbn(HarmonicBalanceN(definition, speed_m_s, hb_options), out.hbn);
  if (out.hb.available) {
    out.hb_frequency_difference = relative(out.hb.frequency_hz, out.time_domain.frequency_hz);
    out.hb_q2_amplitude_difference = relative(out.hb.q2.amplitude1, out.time_domain.q2.amplitude1);
  }

  // The report's method, where it applies (break-point polar).
  if (definition.aero.polar.kind == PolarDefinition::Kind::kBreakPoint && !definition.nonlinear_structure()) {
    const ReportHarmonicBalance report(definition);
    out.hb1 = report.solve_speed(speed_m_s, report.state_from_limit_cycle(out.td.cycle, speed_m_s), options.report);
    if (out.hb1.converged()) {
      const Hb1State& x = out.hb1.state;
      CycleDescription& d = out.hb_report;
      d.available = true;
      d.frequency_hz = out.hb1.frequency_hz;
      d.reduced_frequency = x.reduced_frequency;
      d.q1 = {x.q10, std::hypot(x.q1s, x.q1c), wrap_deg(std::atan2(x.q1c, x.q1s) * kDegPerRad), 0.0, 0.0};
      d.q2 = {x.q20, std::hypot(x.q2s, x.q2c), 0.0, 0.0, 0.0};
      const AeroelasticSystem system(definition, speed_m_s);
      const StructuralModel& st = system.structure();
      const Eigen::Vector2d qs(x.q1s, x.q2s), qc(x.q1c, x.q2c);
      const double as = st.theta_reference.dot(qs) + x.reduced_frequency * st.h_reference.dot(qc);
      const double ac = st.theta_reference.dot(qc) - x.reduced_frequency * st.h_reference.dot(qs);
      d.alpha_deg = {out.hb1.alpha_mean_deg, out.hb1.alpha_amplitude_deg, wrap_deg(std::atan2(ac, as) * kDegPerRad), 0.0, 0.0};
      out.report_frequency_difference = relative(d.frequency_hz, out.time_domain.frequency_hz);
      out.report_q2_amplitude_difference = relative(d.q2.amplitude1, out.time_domain.q2.amplitude1);
    }
  }
  out.termination = CrosscheckTermination::kCompared;
  out.message = out.hb.available ? "" : "HB-N did not converge: " + out.hbn.message;
  return out;
}

}  // namespace stallflutter
