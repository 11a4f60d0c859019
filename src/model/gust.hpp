#pragma once
/// @file
/// A 1-cos vertical gust, and the angle of attack it adds in the nondimensional time
/// tau = U t / b, shared by the aeroelastic systems.

#include <cmath>
#include <numbers>

namespace stallflutter {

/// A 1-cos vertical gust, uniform over the wing (no penetration effect), positive upwards
/// (it raises the angle of attack by w_g / U).
struct Gust {
  double peak_velocity_m_s = 0.0;
  double start_s = 0.0;
  double duration_s = 0.0;
};

/// The gust's angle alpha_g(tau) = (w_peak / 2U) (1 - cos(2 pi (tau - tau_0) / T)) inside
/// (tau_0, tau_0 + T), zero outside, and its rate d alpha_g / d tau.
struct GustAngle {
  double peak_rad = 0.0;  ///< w_peak / U
  double start_tau = 0.0, length_tau = 0.0;

  [[nodiscard]] static GustAngle of(const Gust& gust, double speed_m_s, double seconds_per_tau) {
    return {gust.peak_velocity_m_s / speed_m_s, gust.start_s / seconds_per_tau, gust.duration_s / seconds_per_tau};
  }
  [[nodiscard]] bool acting(double tau) const {
    return length_tau > 0.0 && tau > start_tau && tau < start_tau + length_tau;
  }
  [[nodiscard]] double angle(double tau) const {
    if (!acting(tau)) return 0.0;
    return 0.5 * peak_rad * (1.0 - std::cos(2.0 * std::numbers::pi * (tau - start_tau) / length_tau));
  }
  [[nodiscard]] double rate(double tau) const {
    if (!acting(tau)) return 0.0;
    const double omega = 2.0 * std::numbers::pi / length_tau;
    return 0.5 * peak_rad * omega * std::sin(omega * (tau - start_tau));
  }
};

}  // namespace stallflutter
