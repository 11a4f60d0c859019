#pragma once
/// @file
/// `static` on a strip-theory case (docs/commands.md): at each speed the static equilibrium of
/// strip theory (strip_static_equilibrium, the stall part of every station included, started
/// from the previous speed's solution), its twist and angle of attack at the tip and the monitor
/// station, and which stations are stalled; the linear divergence speed of strip theory.

#include <string>

#include "case_file.hpp"
#include "command_support.hpp"

namespace stallflutter {

/// Runs the sweep over `speeds`, writes `out` (if given) and prints the table or the JSON.
int run_strip_static(const Case& c, const Range& speeds, const FileOption& out, bool json);

}  // namespace stallflutter
