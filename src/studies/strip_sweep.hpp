#pragma once
/// @file
/// `sweep` on a strip-theory case (aero.spanwise = "strip"; docs/commands.md): the time-domain
/// runs of the strip sweep (sweep_time_domain's strip overload, speed_sweep.hpp) at every root
/// angle, with the linear flutter point of strip theory (find_flutter_speed of the structure,
/// searched over 0.1 to 40 b omega_alpha as `linear` searches it on a strip case), its static
/// divergence speed and, per angle, its stall onset (strip_stall_onset_speed up to ten times the
/// highest speed, as the two-mode study). The result is a BifurcationStudy without branch, so
/// that `sweep` reports both systems alike. No I/O.

#include "model/model_definition.hpp"
#include "model/strip_structure.hpp"
#include "studies/bifurcation_study.hpp"

namespace stallflutter {

/// With options.wants_branch(): the strip HB-N branch (strip_lco_branch.hpp) from the first
/// settled cycles of the range (at most three tried; HB-N from the cycle's samples, then padded
/// N = 2, 4, ..., harmonics), continued down and up over the range with the two-mode study's
/// steps and Floquet at every point; its points as LcoBranchPoint (q2_amplitude the second
/// mode's, alpha the monitor station's, no HbnSolution). No settled cycle: kNoStart (strip
/// theory has no start at the flutter point). When options.IsValid refuses: kInvalidOptions and
/// nothing runs.
BifurcationStudy strip_sweep_study(const ModelDefinition& definition, const StripStructure& structure,
                                   const BifurcationStudyOptions& options);

}  // namespace stallflutter
