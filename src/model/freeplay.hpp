#pragma once
/// @file
/// Freeplay in pitch: a gap of total width delta > 0 centred at theta_f, outside which the
/// spring acts with its full stiffness (Conner, Tang, Dowell and Strganac 1997, J. Fluids
/// Struct. 11, with no stiffness inside the gap):
///     F(theta) = theta - theta_u   above the gap  (theta >= theta_u = theta_f + delta/2),
///              = 0                 inside         (theta_l <= theta <= theta_u),
///              = theta - theta_l   below          (theta <= theta_l = theta_f - delta/2),
/// the restoring moment being k_alpha F(theta). F is continuous and piecewise linear: on region
/// r (0 below, 1 inside, 2 above) F = slope(r) theta + offset(r). The region index follows
/// StaticDeviation's: the number of corners at or below theta, held fixed between events by a
/// right-hand side and switched at the corner crossings.

#include <cmath>

namespace stallflutter {

struct Freeplay {
  double lower = 0.0;  ///< theta_l (rad)
  double upper = 0.0;  ///< theta_u (rad)

  [[nodiscard]] static Freeplay of(double gap_rad, double offset_rad) {
    return {offset_rad - 0.5 * gap_rad, offset_rad + 0.5 * gap_rad};
  }
  [[nodiscard]] int region(double theta) const { return theta < lower ? 0 : (theta < upper ? 1 : 2); }
  /// The region after the corner below (corner_above false) or above the current region
  /// crossed in `direction`: one region on; a grazing or reversed report falls back to region(theta).
  [[nodiscard]] int region_after_crossing(int current, bool corner_above, int direction, double theta) const {
    if (corner_above && direction > 0 && current < 2) return current + 1;
    if (!corner_above && direction < 0 && current > 0) return current - 1;
    return region(theta);
  }
  [[nodiscard]] static double slope(int region) { return region == 1 ? 0.0 : 1.0; }
  [[nodiscard]] double offset(int region) const { return region == 0 ? -lower : (region == 2 ? -upper : 0.0); }
  /// F on the branch of `region` (extended linearly beyond its ends), and F itself.
  [[nodiscard]] double force(double theta, int region) const { return slope(region) * theta + offset(region); }
  [[nodiscard]] double force(double theta) const { return force(theta, region(theta)); }
  /// True if theta is on a corner (to `tolerance`), where F has no derivative.
  [[nodiscard]] bool on_corner(double theta, double tolerance) const {
    return std::abs(theta - lower) <= tolerance || std::abs(theta - upper) <= tolerance;
  }
};

}  // namespace stallflutter
