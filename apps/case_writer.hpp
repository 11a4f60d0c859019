#pragma once
/// @file
/// Writing a case file back: the case as it was loaded (its file with the `--set` overrides
/// applied by the case reader itself) with its ONERA stall coefficients replaced, as TOML text
/// that load_case reads back to the same values (floats as the shortest text that round-trips).

#include <string>
#include <vector>

#include "case_file.hpp"

namespace stallflutter {

/// `header`, then the case file of `c` with `overrides` applied and [aero.stall] replaced by
/// `stall` and, when `fit` is given, the table [aero.stall.fit] (its parameters, covariance,
/// one row a line, and degrees_of_freedom if > 0; docs/cases.md); without `fit` the case's
/// [aero.stall.fit], which belonged to the replaced set, is dropped. A relative
/// aero.polar.table_file is renamed relative to the directory of `out_path`, where the text will
/// be written. Throws CaseError as load_case does.
std::string case_text_with_stall(const Case& c, const std::vector<std::string>& overrides,
                                 const OneraStallCoefficients& stall, const std::string& out_path,
                                 const std::string& header, const StallFitCovariance* fit = nullptr);

}  // namespace stallflutter
