#pragma once
/// @file
/// The frequency-domain and static subcommands: `hb` (the report's first-harmonic harmonic
/// balance; with --method hbn, HB-N of a strip-theory case: apps/strip_hb.hpp), `linear`
/// (unstalled flutter and divergence) and `static` (the static equilibrium with stall over a
/// range of speeds). docs/commands.md is their reference.

#include <CLI/CLI.hpp>

#include "command_support.hpp"
#include "json_output.hpp"

namespace stallflutter {

Command add_hb(CLI::App& app);
Command add_linear(CLI::App& app);
Command add_static(CLI::App& app);

/// `linear`'s default --speed-range: 0.02 (strip theory: 0.1) to 40 b omega_alpha, m/s.
Interval linear_default_range(const Case& c);

/// What `linear` computes on `range` (m/s), for its report and its JSON (linear_stability_json);
/// throws UsageError "--speed-range A:B: ..." if the case cannot be analysed at an end of it.
LinearAnalysis linear_analysis(const Case& c, const Interval& range);

}  // namespace stallflutter
