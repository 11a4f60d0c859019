#pragma once
/// @file
/// `stallflutter study STUDY.toml [--out samples.csv] [--threads N] [--resume] [--json]
/// [--plot FILE.png|svg]`: an
/// uncertainty study (docs/studies.md is its reference).

#include <CLI/CLI.hpp>

#include "command_support.hpp"

namespace stallflutter {

Command add_study(CLI::App& app);

}  // namespace stallflutter
