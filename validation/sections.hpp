#pragma once
// The sections of the validation report that live in their own files (validate.cpp has the rest).
#include <filesystem>

#include "report.hpp"

namespace stallflutter::validation {

/// Section 11: the Bristol pitch-and-plunge rig (issue 12) against its measured LCO branches.
void bristol_rig(Report& r, const fs::path& root, const fs::path& data);

/// Section 12: strip theory with the stall at every station (issue 11): the LCO converged in
/// stations and modes, the reference-station shortcut's cost, the strip TD against the strip HB-N.
void strip_stall(Report& r, const fs::path& root, const fs::path& data);

}  // namespace stallflutter::validation
