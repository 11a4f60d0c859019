#pragma once
// The sections of the validation report that live in their own files (validate.cpp has the rest).
#include <filesystem>

#include "report.hpp"

namespace stallflutter::validation {

/// Section 11: the Bristol pitch-and-plunge rig (issue 12) against its measured LCO branches.
void bristol_rig(Report& r, const fs::path& root, const fs::path& data);

}  // namespace stallflutter::validation
