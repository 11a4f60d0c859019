#include "model/strip_aeroelastic_system.hpp"

#include "model/stall_onset_search.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "model/linear_stability.hpp"
#include "numerics/bracketing.hpp"
#include "numerics/damped_newton.hpp"
#include "numerics/finite.hpp"

namespace stallflutter {

StripAeroelasticSystem::StripAeroelasticSystem(const StripStructure& structure, const AerodynamicsDefinition& aero,
                                               double root_angle_rad, double speed_m_s)
    : structure_(structure),
      lift_(aero.lift),
      moment_(aero.moment),
      lag_(aero.lag_model()),
      stall_(aero.stall),
      deviation_(make_static_deviation(aero)),
      root_angle_(root_angle_rad),
      speed_(speed_m_s) {
  n_ = static_cast<std::size_t>(structure_.mode_count());
  stations_ = static_cast<std::size_t>(structure_.station_count());
  stall_base_ = 2 * n_ + stations_ * lag_poles();
  size_ = stall_base_ + 4 * stations_;
  const double b_over_u = structure_.semi_chord_m / speed_;
  stiffness_ = structure_.stiffness_omega * (b_over_u * b_over_u);
  damping_ = structure_.damping_omega * b_over_u;
  lift_weight_ = strip_lift_weights(structure_);
  moment_weight_ = strip_moment_weights(structure_);
  effective_mass_inverse_ = (structure_.mass - strip_apparent_mass(structure_, lift_, moment_)).inverse();
  rho_ = structure_.chord_ratios();
  inv_rho_ = rho_.cwiseInverse();
  inv_rho2_ = inv_rho_.cwiseProduct(inv_rho_);
  q_.resize(static_cast<Eigen::Index>(n_));
  v_.resize(static_cast<Eigen::Index>(n_));
  acc_.resize(static_cast<Eigen::Index>(n_));
  load_.resize(static_cast<Eigen::Index>(n_));
  for (Eigen::VectorXd* v : {&alpha_, &theta_rate_, &alpha_rate_, &cl_rest_, &cm_rest_}) {
    v->resize(static_cast<Eigen::Index>(stations_));
  }
  monitor_ = stations_ - 1;
  regions_.assign(stations_, deviation_.region(root_angle_));
  segments_.assign(stations_, deviation_.segment(regions_.front()));
}

void StripAeroelasticSystem::set_gust(const Gust& gust) { gust_ = GustAngle::of(gust, speed_, seconds_per_tau()); }

double StripAeroelasticSystem::uniform_alpha(double tau) const { return root_angle_ + gust_.angle(tau); }

double StripAeroelasticSystem::uniform_alpha_rate(double tau) const { return gust_.rate(tau); }

void StripAeroelasticSystem::station_alphas(double tau, std::span<const double> y, std::span<double> alpha) const {
  const auto n = static_cast<Eigen::Index>(n_);
  const Eigen::Map<const Eigen::VectorXd> q(y.data(), n), v(y.data() + n, n);
  Eigen::Map<Eigen::VectorXd> a(alpha.data(), static_cast<Eigen::Index>(stations_));
  a.setConstant(uniform_alpha(tau));
  for (Eigen::Index j = 0; j < n; ++j) a += structure_.theta.col(j) * q[j] - structure_.h_qc.col(j) * v[j];
}

// The kinematics and the loads of every station, then the accelerations: O(n N + n^2). The
// station vectors are built column by column (n is small, N the long, vectorised dimension): a
// general matrix-vector product per term cost half of rhs() in its set-up at these sizes.
void StripAeroelasticSystem::evaluate(double tau, std::span<const double> y) const {
  const auto n = static_cast<Eigen::Index>(n_);
  q_ = Eigen::Map<const Eigen::VectorXd>(y.data(), n);
  v_ = Eigen::Map<const Eigen::VectorXd>(y.data() + n, n);
  alpha_u_ = uniform_alpha(tau);
  alpha_u_rate_ = uniform_alpha_rate(tau);
  const Eigen::MatrixXd& theta = structure_.theta;
  const Eigen::MatrixXd& h = structure_.h_qc;
  alpha_.setConstant(alpha_u_);
  theta_rate_.setZero();
  for (Eigen::Index j = 0; j < n; ++j) {
    alpha_ += theta.col(j) * q_[j] - h.col(j) * v_[j];
    theta_rate_ += theta.col(j) * v_[j];
  }
  const std::size_t poles = lag_poles();
  // kScaled: a varying chord (rho_s != 1); a uniform chord (no chord_ratio) compiles without the
  // scalings, as fast as before they existed.
  auto station_loads = [&]<bool kScaled>() {
    for (std::size_t s = 0; s < stations_; ++s) {
      const auto i = static_cast<Eigen::Index>(s);
      const double r = kScaled ? rho_[i] : 1.0;
      const double pitch_rate = r * theta_rate_[i];  // d theta / d tau_s, the station's own time
      const double w = alpha_[i] + pitch_rate;
      double circulation = lag_.direct * w;
      for (std::size_t k = 0; k < poles; ++k) circulation += y[index_lag(s, k)];
      const double rate_part = r * (alpha_u_rate_ + theta_rate_[i]);  // d alpha_s / d tau_s without -H_s . q''
      cl_rest_[i] = lift_.s1 * rate_part + lift_.s3 * pitch_rate + lift_.a0 * circulation + y[index_cl2(s)];
      cm_rest_[i] = moment_.s1 * rate_part + moment_.s3 * pitch_rate + moment_.a0 * circulation + y[index_cm2(s)];
    }
  };
  if (structure_.chord_ratio.size() == 0) {
    station_loads.template operator()<false>();
  } else {
    station_loads.template operator()<true>();
  }
  for (Eigen::Index j = 0; j < n; ++j) {
    load_[j] = lift_weight_.col(j).dot(cl_rest_) + moment_weight_.col(j).dot(cm_rest_) - stiffness_.row(j).dot(q_) -
               damping_.row(j).dot(v_);
  }
  for (Eigen::Index j = 0; j < n; ++j) acc_[j] = effective_mass_inverse_.row(j).dot(load_);
  alpha_rate_ = theta_rate_;
  alpha_rate_.array() += alpha_u_rate_;
  for (Eigen::Index j = 0; j < n; ++j) alpha_rate_ -= h.col(j) * acc_[j];
}

bool StripAeroelasticSystem::rhs(double tau, std::span<const double> y, std::span<double> ydot) {
  ++rhs_calls_;
  evaluate(tau, y);
  for (std::size_t k = 0; k < n_; ++k) {
    ydot[k] = v_[static_cast<Eigen::Index>(k)];
    ydot[n_ + k] = acc_[static_cast<Eigen::Index>(k)];
  }
  const std::size_t poles = lag_poles();
  auto station_states = [&]<bool kScaled>() {  // as in evaluate: kScaled for a varying chord
    for (std::size_t s = 0; s < stations_; ++s) {
      const auto i = static_cast<Eigen::Index>(s);
      const double w = alpha_[i] + (kScaled ? rho_[i] : 1.0) * theta_rate_[i];
      const double per_rho = kScaled ? inv_rho_[i] : 1.0, per_rho2 = kScaled ? inv_rho2_[i] : 1.0;
      for (std::size_t k = 0; k < poles; ++k) {
        const std::size_t z = index_lag(s, k);
        ydot[z] = (-lag_.poles[k] * y[z] + lag_.residues[k] * w) * per_rho;
      }
      // Cz2'' + (r1 / rho) Cz2' + (r2 / rho^2) Cz2 = -(r2 / rho^2) dCz - (r3 / rho) dCz', the r's at
      // the station's instantaneous dCz (its own time tau / rho written in tau).
      const StaticDeviation::Segment& g = segments_[s];
      const double dcl = g.lift_slope * alpha_[i] + g.lift_at_zero, dcm = g.moment_slope * alpha_[i] + g.moment_at_zero;
      const double dcl_rate = g.lift_slope * alpha_rate_[i], dcm_rate = g.moment_slope * alpha_rate_[i];
      const std::size_t l = index_cl2(s), m = index_cm2(s);
      ydot[l] = y[l + 1];
      ydot[l + 1] = -stall_.r1(dcl) * y[l + 1] * per_rho - stall_.r2(dcl) * (y[l] + dcl) * per_rho2 -
                    stall_.r3(dcl) * dcl_rate * per_rho;
      ydot[m] = y[m + 1];
      ydot[m + 1] = -stall_.r1(dcm) * y[m + 1] * per_rho - stall_.r2(dcm) * (y[m] + dcm) * per_rho2 -
                    stall_.r3(dcm) * dcm_rate * per_rho;
    }
  };
  if (structure_.chord_ratio.size() == 0) {
    station_states.template operator()<false>();
  } else {
    station_states.template operator()<true>();
  }
  return all_finite(ydot.first(size_));
}

void StripAeroelasticSystem::events(double tau, std::span<const double> y, std::span<double> g) {
  station_alphas(tau, y, std::span<double>(alpha_.data(), stations_));
  const std::vector<double>& nodes = deviation_.nodes();
  const int last = static_cast<int>(nodes.size());
  double alpha_max_squared = 0.0;
  for (std::size_t s = 0; s < stations_; ++s) {
    const double a = alpha_[static_cast<Eigen::Index>(s)];
    const int r = regions_[s];
    // A region with no node on one side gets a function that never vanishes.
    g[2 * s] = r > 0 ? a - nodes[static_cast<std::size_t>(r - 1)] : 1.0;
    g[2 * s + 1] = r < last ? a - nodes[static_cast<std::size_t>(r)] : -1.0;
    alpha_max_squared = std::max(alpha_max_squared, a * a);
  }
  double q_squared = 0.0;
  for (std::size_t k = 0; k < n_; ++k) q_squared += y[k] * y[k];
  g[event_section()] = y[index_rate(section_mode_)];
  g[event_alpha_limit()] = alpha_limit_ * alpha_limit_ - alpha_max_squared;
  g[event_modal_limit()] = modal_limit_ * modal_limit_ - q_squared;
}

void StripAeroelasticSystem::cross(std::size_t event, int direction, double tau, std::span<const double> y) {
  if (event >= 2 * stations_) return;  // section and limits: observed, nothing switches
  const std::size_t s = event / 2;
  station_alphas(tau, y, std::span<double>(alpha_.data(), stations_));
  regions_[s] = deviation_.region_after_crossing(regions_[s], event % 2 == 1, direction,
                                                 alpha_[static_cast<Eigen::Index>(s)]);
  segments_[s] = deviation_.segment(regions_[s]);
}

double StripAeroelasticSystem::switching_gradient(double tau, std::span<const double> y, std::size_t k,
                                                  std::span<double> gradient) {
  if (k >= 2 * stations_) return PiecewiseOdeSystem::switching_gradient(tau, y, k, gradient);
  // g = alpha_s - node: linear in q and q', and in tau through the gust only.
  std::fill(gradient.begin(), gradient.end(), 0.0);
  const auto s = static_cast<Eigen::Index>(k / 2);
  for (std::size_t j = 0; j < n_; ++j) {
    gradient[j] = structure_.theta(s, static_cast<Eigen::Index>(j));
    gradient[n_ + j] = -structure_.h_qc(s, static_cast<Eigen::Index>(j));
  }
  return uniform_alpha_rate(tau);
}

void StripAeroelasticSystem::set_regions_from_state(double tau, std::span<const double> y) {
  station_alphas(tau, y, std::span<double>(alpha_.data(), stations_));
  for (std::size_t s = 0; s < stations_; ++s) {
    regions_[s] = deviation_.region(alpha_[static_cast<Eigen::Index>(s)]);
    segments_[s] = deviation_.segment(regions_[s]);
  }
}

std::vector<double> StripAeroelasticSystem::steady_state(const Eigen::VectorXd& q) {
  std::vector<double> y(size_, 0.0);
  for (std::size_t k = 0; k < n_; ++k) y[k] = q[static_cast<Eigen::Index>(k)];
  set_regions_from_state(0.0, y);
  for (std::size_t s = 0; s < stations_; ++s) {
    const double a = alpha_[static_cast<Eigen::Index>(s)];  // = w_s at rest
    for (std::size_t k = 0; k < lag_poles(); ++k) y[index_lag(s, k)] = lag_.residues[k] / lag_.poles[k] * a;
    y[index_cl2(s)] = -deviation_.lift(a, regions_[s]);
    y[index_cm2(s)] = -deviation_.moment(a, regions_[s]);
  }
  return y;
}

StripStationOutputs StripAeroelasticSystem::evaluated_station(std::size_t s, std::span<const double> y) const {
  const auto i = static_cast<Eigen::Index>(s);
  // Rates in the station's own time tau / rho_s (docs/model.md section 4.1).
  const double r = rho_[i], pitch_rate = r * theta_rate_[i], alpha_rate = r * alpha_rate_[i];
  double circulation = lag_.direct * (alpha_[i] + pitch_rate);
  for (std::size_t k = 0; k < lag_poles(); ++k) circulation += y[index_lag(s, k)];
  StripStationOutputs o;
  o.alpha = alpha_[i];
  o.alpha_rate = alpha_rate_[i];
  o.cl2 = y[index_cl2(s)];
  o.cm2 = y[index_cm2(s)];
  const double pitch_acc = r * r * structure_.theta.row(i).dot(acc_);
  o.cl = lift_.s1 * alpha_rate + lift_.s2 * pitch_acc + lift_.s3 * pitch_rate + lift_.a0 * circulation + o.cl2;
  o.cm = moment_.s1 * alpha_rate + moment_.s2 * pitch_acc + moment_.s3 * pitch_rate + moment_.a0 * circulation +
         o.cm2;
  o.stalled = deviation_.region(o.alpha) != deviation_.region(0.0);
  return o;
}

void StripAeroelasticSystem::station_outputs(double tau, std::span<const double> y,
                                             std::span<StripStationOutputs> out) const {
  evaluate(tau, y);
  for (std::size_t s = 0; s < stations_; ++s) out[s] = evaluated_station(s, y);
}

StationOutputs StripAeroelasticSystem::outputs(double tau, std::span<const double> y) const {
  evaluate(tau, y);
  const StripStationOutputs station = evaluated_station(monitor_, y);
  const auto i = static_cast<Eigen::Index>(monitor_);
  const double theta = structure_.theta.row(i).dot(q_);
  StationOutputs o;
  o.alpha = station.alpha;
  o.alpha_rate = station.alpha_rate;
  o.theta = root_angle_ + theta;
  // The quarter chord is (1/2 + a_h) b_s = (1/2 + a_h) rho_s b ahead of the elastic axis.
  o.h_elastic_axis = structure_.h_qc.row(i).dot(q_) - (0.5 + structure_.elastic_axis_a_h[i]) * rho_[i] * theta;
  o.cl = station.cl;
  o.cm = station.cm;
  o.cl2 = station.cl2;
  o.cm2 = station.cm2;
  return o;
}

double StripAeroelasticSystem::alpha_reference(double tau, std::span<const double> y) const {
  const auto i = static_cast<Eigen::Index>(monitor_);
  const auto n = static_cast<Eigen::Index>(n_);
  return uniform_alpha(tau) + structure_.theta.row(i).dot(Eigen::Map<const Eigen::VectorXd>(y.data(), n)) -
         structure_.h_qc.row(i).dot(Eigen::Map<const Eigen::VectorXd>(y.data() + n, n));
}

Eigen::MatrixXd StripAeroelasticSystem::linear_state_matrix() const {
  // With dCz = 0 at every station the right-hand side is affine in y, so its columns are
  // differences of rhs() at unit vectors: exact to rounding. Done on a copy (rhs() holds state).
  StripAeroelasticSystem linear = *this;
  linear.segments_.assign(stations_, StaticDeviation::Segment{});
  linear.gust_ = {};
  const auto size = static_cast<Eigen::Index>(size_);
  Eigen::MatrixXd a(size, size);
  std::vector<double> y(size_, 0.0), f0(size_), f1(size_);
  linear.rhs(0.0, y, f0);
  for (std::size_t j = 0; j < size_; ++j) {
    y[j] = 1.0;
    linear.rhs(0.0, y, f1);
    y[j] = 0.0;
    for (std::size_t i = 0; i < size_; ++i) a(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = f1[i] - f0[i];
  }
  return a;
}

StripEquilibrium strip_static_equilibrium(StripAeroelasticSystem& system, const Eigen::VectorXd& start) {
  const Eigen::Index n = system.modes();
  std::vector<double> ydot(system.state_size());
  auto residual = [&](const Eigen::VectorXd& q, Eigen::VectorXd& f) {
    const std::vector<double> y = system.steady_state(q);
    if (!system.rhs(0.0, y, ydot)) return false;
    f = Eigen::Map<const Eigen::VectorXd>(ydot.data() + n, n);
    return f.allFinite();
  };
  DampedNewtonProblem problem;
  problem.residual = residual;
  problem.jacobian = [&](const Eigen::VectorXd& q, Eigen::MatrixXd& j) {
    j.resize(n, n);
    Eigen::VectorXd plus, minus, x = q;
    for (Eigen::Index k = 0; k < n; ++k) {
      const double h = 1e-6 * (1.0 + std::abs(q[k]));
      x[k] = q[k] + h;
      if (!residual(x, plus)) return false;
      x[k] = q[k] - h;
      if (!residual(x, minus)) return false;
      x[k] = q[k];
      j.col(k) = (plus - minus) / (2.0 * h);
    }
    return true;
  };
  DampedNewtonOptions options;
  options.residual_tolerance = 1e-12;
  options.step_tolerance = 1e-12;
  StripEquilibrium out;
  out.q = start;
  const DampedNewtonSummary summary = solve_damped_newton(options, problem, out.q);
  out.found = summary.converged();
  out.iterations = summary.iterations;
  out.message = summary.BriefReport();
  system.steady_state(out.q);  // the regions of the result
  return out;
}

StallOnset strip_stall_onset_speed(const StripStructure& structure, const AerodynamicsDefinition& aero,
                                   double root_angle_rad, double speed_max_m_s, const BracketingOptions& options) {
  const double stall = make_static_deviation(aero).stall_angle();
  const double top = std::min(speed_max_m_s, divergence_speed(structure, aero));
  const Eigen::Index n = structure.mode_count();
  std::vector<double> alpha(static_cast<std::size_t>(structure.station_count()));
  // max_s |alpha_s| - stall at speed u, or +1 (past) where no equilibrium exists.
  auto excess = [&](double u) {
    StripAeroelasticSystem system(structure, aero, root_angle_rad, u);
    const StripEquilibrium eq = strip_static_equilibrium(system, Eigen::VectorXd::Zero(n));
    if (!eq.found) return 1.0;
    system.station_alphas(0.0, system.steady_state(eq.q), alpha);
    double largest = 0.0;
    for (double a : alpha) largest = std::max(largest, std::abs(a));
    return largest - stall;
  };
  return search_stall_onset(excess, root_angle_rad, stall, top, options, "the largest static angle of attack");
}

}  // namespace stallflutter
