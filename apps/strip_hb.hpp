#pragma once
/// @file
/// `hb --method hbn --speed U` on a strip-theory case (aero.spanwise = "strip"; docs/commands.md):
/// the case's strip run at U (simulate_strip_case: the static equilibrium disturbed as `simulate`
/// does), then the library's climb from it (strip_hbn_from_run, studies/strip_harmonic.hpp: the
/// settled cycle sampled again over one period, HB-N with AFT at every station climbing
/// N = 1, 2, 4, ... to the asked harmonics, each solve started from the previous solution padded).

#include <string>

#include "case_file.hpp"
#include "command_support.hpp"
#include "harmonic/strip_harmonic_balance.hpp"

namespace stallflutter {

struct StripHbRequest {
  double speed_m_s = 0.0;
  int harmonics = 8;
  int max_iterations = 50;
  bool allow_unstable_aero = false;
  bool json = false;
};

/// Runs the strip HB-N, prints the report (or the JSON) and writes `out` (one row per station:
/// station,xi,alpha_mean_deg,alpha_amplitude_deg). SolverFailure (exit 3) when the time domain
/// gives no limit cycle to start from or a solve does not converge (nothing written).
int run_strip_hb(const Case& c, const StripHbRequest& request, const FileOption& out);

}  // namespace stallflutter
