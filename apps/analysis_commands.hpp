#pragma once
/// @file
/// The frequency-domain and static subcommands: `hb` (the report's first-harmonic harmonic
/// balance; with --method hbn, HB-N of a strip-theory case: apps/strip_hb.hpp), `linear`
/// (unstalled flutter and divergence) and `static` (the static equilibrium with stall over a
/// range of speeds). docs/commands.md is their reference.

#include <CLI/CLI.hpp>

#include "command_support.hpp"

namespace stallflutter {

Command add_hb(CLI::App& app);
Command add_linear(CLI::App& app);
Command add_static(CLI::App& app);

}  // namespace stallflutter
