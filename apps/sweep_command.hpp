#pragma once
/// @file
/// The `sweep` subcommand: the wing over a range of airspeeds (and root angles), in the time
/// domain (a parallel sweep of simulations, each limit cycle with its Floquet stability) and/or
/// along the HB-N limit-cycle branch continued in airspeed; a table, CSV, JSON and a
/// bifurcation diagram. docs/commands.md is its reference.

#include <CLI/CLI.hpp>

#include <optional>
#include <string>

#include "case_file.hpp"
#include "command_support.hpp"
#include "studies/bifurcation_study.hpp"
#include "sweep_output.hpp"

namespace stallflutter {

Command add_sweep(CLI::App& app);

/// What `sweep` is asked, as the texts and values of its options (docs/commands.md), for the
/// command line and the Python module alike.
struct SweepRequest {
  std::string speeds;                          ///< --speeds A:B:N (m/s)
  std::optional<std::string> root_angles_deg;  ///< --root-angles-deg a,b,... (default: the case's)
  std::string method = "td";                   ///< --method td|hb|both
  std::string integrator = "fehlberg78";       ///< --integrator
  std::optional<int> threads;                  ///< --threads N (default: the hardware's)
  bool continue_runs = false;                  ///< --continue
  bool descending = false;                     ///< --descending
  int harmonics = 8;                           ///< --harmonics N
  bool allow_unstable_aero = false;            ///< --allow-unstable-aero
  int max_speeds = kDefaultMaxSpeeds;          ///< --max-speeds N
};

/// The study's options of `request`, checked before the case is read: UsageError naming the
/// option otherwise. The case's run options are added by run_sweep.
BifurcationStudyOptions sweep_options(const SweepRequest& request);

/// The sweep of `c` (two-mode or strip theory) with `options` from sweep_options (its progress
/// callbacks may be set): the case's simulation options, disturbance and max_step_s, the study,
/// its report. Throws UsageError for options the study refuses; failed runs are rows of the
/// report (sweep_failures).
SweepReport run_sweep(const Case& c, BifurcationStudyOptions options);

}  // namespace stallflutter
