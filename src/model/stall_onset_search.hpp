#pragma once
/// @file
/// The static stall-onset search shared by the two-mode and the strip systems: the first speed
/// at which excess(U) = |alpha| - alpha_stall of the static equilibrium turns positive (excess
/// +1 where there is no equilibrium), scanned on [1e-3, 0.999] times `top_m_s` and bisected
/// (numerics/bracketing.hpp). `where` names the angle in the message ("the static angle of
/// attack", "the largest static angle of attack").
#include <functional>

#include "model/static_equilibrium.hpp"
#include "numerics/bracketing.hpp"

namespace stallflutter {

StallOnset search_stall_onset(const std::function<double(double)>& excess, double root_angle_rad,
                              double stall_angle_rad, double top_m_s, const BracketingOptions& options,
                              const char* where);

}  // namespace stallflutter
