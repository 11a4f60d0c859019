#include "model/aeroelastic_system.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace stallflutter {


struct AeroelasticSystem::Derived {
  Eigen::Vector2d q, v, acc;
  double alpha_u = 0.0, alpha_u_rate = 0.0;
  double alpha = 0.0, alpha_rate = 0.0, w = 0.0;
};

AeroelasticSystem::AeroelasticSystem(const ModelDefinition& d, double speed_m_s)
    : structure_(build_structural_model(d)),
      lift_(d.aero.lift),
      moment_(d.aero.moment),
      lag_(d.aero.lag_model()),
      stall_(d.aero.stall),
      deviation_(make_static_deviation(d.aero)),
      root_angle_(d.root_angle_rad),
      speed_(speed_m_s),
      semi_chord_(d.semi_chord_m()) {
  size_ = 4 + 3 * lag_.pole_count() + 4;
  set_region(deviation_.region(root_angle_));
  const double b_over_u = semi_chord_ / speed_;
  stiffness_ = structure_.stiffness_omega * b_over_u * b_over_u;
  damping_ = structure_.damping_omega * b_over_u;

  // Loads are weighted by W = H for lift and W = 2 Theta for the moment (virtual work of CL at
  // the quarter chord and CM about it).
  const ShapeIntegrals& s = structure_.shapes;
  const Eigen::Matrix2d lift_wh = s.hh, lift_wt = s.ht;
  const Eigen::Matrix2d moment_wh = 2.0 * s.th, moment_wt = 2.0 * s.tt;
  const Eigen::Vector2d lift_w = s.h, moment_w = 2.0 * s.t;
  const double d_direct = lag_.direct;

  apparent_mass_ = -lift_.s1 * lift_wh + lift_.s2 * lift_wt - moment_.s1 * moment_wh +
                   moment_.s2 * moment_wt;
  effective_mass_inverse_ = (structure_.mass - apparent_mass_).inverse();
  g_theta_ = lift_.a0 * lift_wt + moment_.a0 * moment_wt;
  const Eigen::Matrix2d g_h = lift_.a0 * lift_wh + moment_.a0 * moment_wh;
  g_theta_minus_h_ = g_theta_ - g_h;
  g_int_ = lift_.a0 * lift_w + moment_.a0 * moment_w;
  a_q_ = d_direct * g_theta_;
  a_v_ = (lift_.s1 + lift_.s3) * lift_wt + (moment_.s1 + moment_.s3) * moment_wt +
         d_direct * g_theta_minus_h_;
  s1_int_ = lift_.s1 * lift_w + moment_.s1 * moment_w;
  lift_nl_ = s.h;
  moment_nl_ = 2.0 * s.t;

  // The accelerations per input, so that rhs() does one product per input and no solve.
  acc_per_q_ = effective_mass_inverse_ * (a_q_ - stiffness_);
  acc_per_v_ = effective_mass_inverse_ * (a_v_ - damping_);
  acc_per_alpha_u_ = effective_mass_inverse_ * (d_direct * g_int_);
  acc_per_alpha_u_rate_ = effective_mass_inverse_ * s1_int_;
  acc_per_cl2_ = effective_mass_inverse_ * lift_nl_;
  acc_per_cm2_ = effective_mass_inverse_ * moment_nl_;
  nonlinear_stiffness_ = structure_.nonlinear_stiffness;
  acc_per_restoring_ = effective_mass_inverse_ * stiffness_.diagonal().asDiagonal();
  pitch_freeplay_ = structure_.pitch_freeplay;
  structural_branch_ = nonlinear_stiffness_ || pitch_freeplay_;
  set_freeplay_region(structure_.freeplay.region(0.0));  // at rest, q = 0
}

void AeroelasticSystem::set_freeplay_region(int region) {
  freeplay_region_ = region;
  freeplay_extra_slope_ = Freeplay::slope(region) - 1.0;
  freeplay_extra_offset_ = structure_.freeplay.offset(region);
}

void AeroelasticSystem::update_freeplay_region_after_event(int event, int direction, double theta) {
  set_freeplay_region(structure_.freeplay.region_after_crossing(freeplay_region_, event == kEventFreeplayAbove,
                                                                direction, theta));
}

void AeroelasticSystem::set_regions_from_state(double tau, std::span<const double> y) {
  set_region(deviation_.region(alpha_reference(tau, y)));
  if (pitch_freeplay_) set_freeplay_region(structure_.freeplay.region(y[1]));
}

bool AeroelasticSystem::switch_crossed_regions(std::span<const int> dirs, double tau, std::span<const double> y) {
  bool switched = false;
  for (int e : {kEventNodeBelow, kEventNodeAbove}) {
    if (dirs[e] != 0) {
      update_region_after_event(e, dirs[e], alpha_reference(tau, y));
      switched = true;
    }
  }
  if (pitch_freeplay_) {
    for (int e : {kEventFreeplayBelow, kEventFreeplayAbove}) {
      if (dirs[e] != 0) {
        update_freeplay_region_after_event(e, dirs[e], y[1]);
        switched = true;
      }
    }
  }
  return switched;
}

void AeroelasticSystem::freeplay_event_gradient(std::span<double> gradient) const {
  std::fill(gradient.begin(), gradient.end(), 0.0);
  gradient[index_q(1)] = 1.0;
}
void AeroelasticSystem::set_gust(const Gust& gust) { gust_ = GustAngle::of(gust, speed_, seconds_per_tau()); }

double AeroelasticSystem::uniform_alpha(double tau) const { return root_angle_ + gust_.angle(tau); }

double AeroelasticSystem::uniform_alpha_rate(double tau) const { return gust_.rate(tau); }

// Inlined: as a call, with Derived passed through memory, it cost a quarter of rhs().
[[gnu::always_inline]] inline void AeroelasticSystem::evaluate(double tau, std::span<const double> y,
                                                              Derived& r) const {
  r.q << y[0], y[1];
  r.v << y[2], y[3];
  // Without a gust (the usual case) one test, not the gust window's twice.
  r.alpha_u = root_angle_;
  r.alpha_u_rate = 0.0;
  if (gust_.length_tau > 0.0) [[unlikely]] {
    r.alpha_u = uniform_alpha(tau);
    r.alpha_u_rate = uniform_alpha_rate(tau);
  }
  Eigen::Vector2d lag_load(y[index_lag(0, 0)], y[index_lag(0, 1)]);
  for (std::size_t k = 1; k < lag_poles(); ++k) lag_load += Eigen::Vector2d(y[index_lag(k, 0)], y[index_lag(k, 1)]);
  r.acc = acc_per_q_ * r.q + acc_per_v_ * r.v + acc_per_alpha_u_ * r.alpha_u +
          acc_per_alpha_u_rate_ * r.alpha_u_rate + acc_per_cl2_ * y[index_cl2()] +
          acc_per_cm2_ * y[index_cm2()] + effective_mass_inverse_ * lag_load;
  // The polynomial springs' K_ii (c2_i q_i^2 + c3_i q_i^3): one predictable branch, so that a
  // linear structure pays nothing for it.
  // Freeplay: K_22 (F(q2) - q2) on the region held, linear there (one more test in the same branch).
  if (structural_branch_) {
    if (nonlinear_stiffness_) {
      const StructuralModel& st = structure_;
      r.acc -= acc_per_restoring_ *
               r.q.cwiseProduct(r.q).cwiseProduct(st.quadratic_stiffness + st.cubic_stiffness.cwiseProduct(r.q));
    }
    if (pitch_freeplay_) {
      r.acc -= acc_per_restoring_.col(1) * (freeplay_extra_slope_ * r.q[1] + freeplay_extra_offset_);
    }
  }
  const Eigen::Vector2d& hr = structure_.h_reference;
  const Eigen::Vector2d& tr = structure_.theta_reference;
  r.alpha = r.alpha_u + tr.dot(r.q) - hr.dot(r.v);
  r.alpha_rate = r.alpha_u_rate + tr.dot(r.v) - hr.dot(r.acc);
  r.w = r.alpha + tr.dot(r.v);
}

bool AeroelasticSystem::rhs(double tau, std::span<const double> y, std::span<double> ydot) {
  ++rhs_calls_;
  Derived r;
  evaluate(tau, y, r);
  ydot[0] = r.v[0];
  ydot[1] = r.v[1];
  ydot[2] = r.acc[0];
  ydot[3] = r.acc[1];
  const Eigen::Vector2d lag_input = g_int_ * r.alpha_u + g_theta_ * r.q + g_theta_minus_h_ * r.v;
  for (std::size_t k = 0; k < lag_poles(); ++k) {
    const double p = lag_.poles[k], c = lag_.residues[k];
    for (int i = 0; i < 2; ++i) ydot[index_lag(k, i)] = -p * y[index_lag(k, i)] + c * lag_input[i];
    ydot[index_reference_lag(k)] = -p * y[index_reference_lag(k)] + c * r.w;
  }
  // Stall parts: Cz2'' + r1 Cz2' + r2 Cz2 = -r2 dCz - r3 dCz', r's at the instantaneous dCz.
  const double dcl = segment_.lift_slope * r.alpha + segment_.lift_at_zero;
  const double dcm = segment_.moment_slope * r.alpha + segment_.moment_at_zero;
  const double dcl_rate = segment_.lift_slope * r.alpha_rate;
  const double dcm_rate = segment_.moment_slope * r.alpha_rate;
  const std::size_t l = index_cl2(), m = index_cm2();
  ydot[l] = y[l + 1];
  ydot[l + 1] = -stall_.r1(dcl) * y[l + 1] - stall_.r2(dcl) * (y[l] + dcl) - stall_.r3(dcl) * dcl_rate;
  ydot[m] = y[m + 1];
  ydot[m + 1] = -stall_.r1(dcm) * y[m + 1] - stall_.r2(dcm) * (y[m] + dcm) - stall_.r3(dcm) * dcm_rate;
  // Vectorised and branch-free (a branch per component cost a quarter of this function).
  return Eigen::Map<const Eigen::VectorXd>(ydot.data(), static_cast<Eigen::Index>(size_)).allFinite();
}

void AeroelasticSystem::jacobian(double tau, std::span<const double> y, std::span<double> jacobian) const {
  // Called at every stage of the sensitivity integrations: the matrix is written in place, with
  // no heap temporary (rows 2-3, the accelerations, serve for alpha' below).
  Derived r;
  evaluate(tau, y, r);
  const auto n = static_cast<Eigen::Index>(size_);
  Eigen::Map<Eigen::MatrixXd> j(jacobian.data(), n, n);
  j.setZero();
  const std::size_t l = index_cl2(), m = index_cm2();
  // q' = v.
  j(0, 2) = 1.0;
  j(1, 3) = 1.0;
  // The accelerations: linear in q, v, the lag loads and the stall parts, plus the springs'
  // K_ii (c2 q_i^2 + c3 q_i^3) (derivative 2 c2 q_i + 3 c3 q_i^2) and freeplay's linear term.
  auto acc = j.middleRows(2, 2);
  acc.block<2, 2>(0, 0) = acc_per_q_;
  acc.block<2, 2>(0, 2) = acc_per_v_;
  for (std::size_t k = 0; k < lag_poles(); ++k) {
    for (int i = 0; i < 2; ++i) acc.col(static_cast<Eigen::Index>(index_lag(k, i))) = effective_mass_inverse_.col(i);
  }
  acc.col(static_cast<Eigen::Index>(l)) = acc_per_cl2_;
  acc.col(static_cast<Eigen::Index>(m)) = acc_per_cm2_;
  if (nonlinear_stiffness_) {
    const StructuralModel& st = structure_;
    const Eigen::Vector2d slope = (2.0 * st.quadratic_stiffness + 3.0 * st.cubic_stiffness.cwiseProduct(r.q)).cwiseProduct(r.q);
    acc.block<2, 2>(0, 0) -= acc_per_restoring_ * slope.asDiagonal();
  }
  if (pitch_freeplay_) acc.col(1) -= acc_per_restoring_.col(1) * freeplay_extra_slope_;
  // alpha = alpha_u + theta_r . q - h_r . v and w = alpha + theta_r . v touch q and v only (the
  // first four columns); alpha' = theta_r . v - h_r . a has a's row of every column.
  const Eigen::Vector2d& hr = structure_.h_reference;
  const Eigen::Vector2d& tr = structure_.theta_reference;
  Eigen::Matrix<double, 1, 4> alpha, w;
  alpha << tr.transpose(), -hr.transpose();
  w << tr.transpose(), (tr - hr).transpose();
  // -h_r . a: evaluated where used (rows 2 and 3 are final); alpha' adds theta_r on v to it.
  auto minus_h_acc = -hr[0] * j.row(2) - hr[1] * j.row(3);
  // The lags: linear.
  for (std::size_t k = 0; k < lag_poles(); ++k) {
    const double p = lag_.poles[k], c = lag_.residues[k];
    for (int i = 0; i < 2; ++i) {
      const auto row = static_cast<Eigen::Index>(index_lag(k, i));
      j.row(row).segment<2>(0) = c * g_theta_.row(i);
      j.row(row).segment<2>(2) = c * g_theta_minus_h_.row(i);
      j(row, row) = -p;
    }
    const auto row = static_cast<Eigen::Index>(index_reference_lag(k));
    j.row(row).head<4>() = c * w;
    j(row, row) = -p;
  }
  // The stall oscillators, Cz2'' = -r1 Cz2' - r2 (Cz2 + dCz) - r3 dCz', dCz = s alpha + c on the
  // region, r's of dCz: r1' = 2 r12 dC, r2 = root^2 with root = r20 + r22 dC^2 (r2' = 4 r22 dC
  // root), r3 = (r30 + r32 dC^2) r2 (r3' = 2 r32 dC r2 + (r30 + r32 dC^2) r2').
  const OneraStallCoefficients& st = stall_;
  auto oscillator = [&](std::size_t index, double slope, double at_zero) {
    const double dc = slope * r.alpha + at_zero, dc_rate = slope * r.alpha_rate;
    const double root = st.r20 + st.r22 * dc * dc, r2 = root * root, r3_factor = st.r30 + st.r32 * dc * dc;
    const double r1 = st.r10 + st.r12 * dc * dc, r3 = r3_factor * r2;
    const double r1_prime = 2.0 * st.r12 * dc, r2_prime = 4.0 * st.r22 * dc * root;
    const double r3_prime = 2.0 * st.r32 * dc * r2 + r3_factor * r2_prime;
    const double z = y[index], z_rate = y[index + 1];
    const auto row = static_cast<Eigen::Index>(index + 1);
    j(row - 1, row) = 1.0;
    j.row(row) = -(r3 * slope) * minus_h_acc;
    j.row(row).segment<2>(2) -= (r3 * slope) * tr.transpose();
    j.row(row).head<4>() -= (r2 * slope + (r1_prime * z_rate + r2_prime * (z + dc) + r3_prime * dc_rate) * slope) * alpha;
    j(row, row) -= r1;
    j(row, row - 1) -= r2;
  };
  oscillator(l, segment_.lift_slope, segment_.lift_at_zero);
  oscillator(m, segment_.moment_slope, segment_.moment_at_zero);
}

double AeroelasticSystem::alpha_reference(double tau, std::span<const double> y) const {
  return uniform_alpha(tau) + structure_.theta_reference[0] * y[0] +
         structure_.theta_reference[1] * y[1] - structure_.h_reference[0] * y[2] -
         structure_.h_reference[1] * y[3];
}

void AeroelasticSystem::events(double tau, std::span<const double> y, std::span<double> g) {
  const double alpha = alpha_reference(tau, y);
  const std::vector<double>& nodes = deviation_.nodes();
  // A region with no node on one side gets a function that never vanishes.
  g[kEventNodeBelow] = region_ > 0 ? alpha - nodes[region_ - 1] : 1.0;
  g[kEventNodeAbove] = region_ < static_cast<int>(nodes.size()) ? alpha - nodes[region_] : -1.0;
  g[kEventSection] = y[index_rate(section_mode_)];
  g[kEventAlphaLimit] = alpha_limit_ * alpha_limit_ - alpha * alpha;
  g[kEventModalLimit] = modal_limit_ * modal_limit_ - (y[0] * y[0] + y[1] * y[1]);
  if (pitch_freeplay_) {
    const Freeplay& f = structure_.freeplay;
    g[kEventFreeplayBelow] = freeplay_region_ > 0 ? y[1] - (freeplay_region_ == 1 ? f.lower : f.upper) : 1.0;
    g[kEventFreeplayAbove] = freeplay_region_ < 2 ? y[1] - (freeplay_region_ == 0 ? f.lower : f.upper) : -1.0;
  }
}

void AeroelasticSystem::update_region_after_event(int event, int direction, double alpha_ref) {
  set_region(deviation_.region_after_crossing(region_, event == kEventNodeAbove, direction, alpha_ref));
}

std::vector<PiecewiseOdeSystem::PassiveState> AeroelasticSystem::passive_states() const {
  std::vector<PiecewiseOdeSystem::PassiveState> passive;
  for (std::size_t k = 0; k < lag_poles(); ++k) passive.push_back({index_reference_lag(k), -lag_.poles[k]});
  return passive;
}

StationOutputs AeroelasticSystem::outputs(double tau, std::span<const double> y) const {
  Derived r;
  evaluate(tau, y, r);
  const Eigen::Vector2d& tr = structure_.theta_reference;
  const Eigen::Vector2d& hr = structure_.h_reference;
  double lag_sum = lag_.direct * r.w;
  for (std::size_t k = 0; k < lag_poles(); ++k) lag_sum += y[index_reference_lag(k)];
  const double theta_rate = tr.dot(r.v), theta_acc = tr.dot(r.acc);
  StationOutputs o;
  o.alpha = r.alpha;
  o.alpha_rate = r.alpha_rate;
  o.theta = root_angle_ + tr.dot(r.q);
  o.h_elastic_axis = hr.dot(r.q) - (0.5 + structure_.elastic_axis_a_h) * tr.dot(r.q);
  o.cl2 = y[index_cl2()];
  o.cm2 = y[index_cm2()];
  o.cl = lift_.s1 * r.alpha_rate + lift_.s2 * theta_acc + lift_.s3 * theta_rate + lift_.a0 * lag_sum + o.cl2;
  o.cm = moment_.s1 * r.alpha_rate + moment_.s2 * theta_acc + moment_.s3 * theta_rate +
         moment_.a0 * lag_sum + o.cm2;
  return o;
}

std::vector<double> AeroelasticSystem::steady_state(const Eigen::Vector2d& q) {
  std::vector<double> y(size_, 0.0);
  y[0] = q[0];
  y[1] = q[1];
  const double alpha = alpha_reference(0.0, y);
  set_regions_from_state(0.0, y);
  const Eigen::Vector2d lag_input = g_int_ * uniform_alpha(0.0) + g_theta_ * q;
  for (std::size_t k = 0; k < lag_poles(); ++k) {
    const double gain = lag_.residues[k] / lag_.poles[k];
    y[index_lag(k, 0)] = gain * lag_input[0];
    y[index_lag(k, 1)] = gain * lag_input[1];
    y[index_reference_lag(k)] = gain * alpha;
  }
  y[index_cl2()] = -deviation_.lift(alpha, region_);
  y[index_cm2()] = -deviation_.moment(alpha, region_);
  return y;
}

Eigen::MatrixXd AeroelasticSystem::linear_state_matrix() const {
  const Eigen::Index n = static_cast<Eigen::Index>(size_);
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
  a.block<2, 2>(0, 2).setIdentity();
  a.block<2, 2>(2, 0) = acc_per_q_;
  if (pitch_freeplay_) a.block<2, 1>(2, 1) -= acc_per_restoring_.col(1) * freeplay_extra_slope_;
  a.block<2, 2>(2, 2) = acc_per_v_;
  const auto cl2 = static_cast<Eigen::Index>(index_cl2());
  const auto cm2 = static_cast<Eigen::Index>(index_cm2());
  a.block<2, 1>(2, cl2) = acc_per_cl2_;
  a.block<2, 1>(2, cm2) = acc_per_cm2_;
  const Eigen::RowVector2d tr = structure_.theta_reference.transpose();
  const Eigen::RowVector2d hr = structure_.h_reference.transpose();
  for (std::size_t k = 0; k < lag_poles(); ++k) {
    const double p = lag_.poles[k], c = lag_.residues[k];
    const auto z = static_cast<Eigen::Index>(index_lag(k, 0));
    a.block<2, 2>(2, z) += effective_mass_inverse_;
    a.block<2, 2>(z, 0) = c * g_theta_;
    a.block<2, 2>(z, 2) = c * g_theta_minus_h_;
    a.block<2, 2>(z, z) = -p * Eigen::Matrix2d::Identity();
    const auto zr = static_cast<Eigen::Index>(index_reference_lag(k));
    a.block<1, 2>(zr, 0) = c * tr;
    a.block<1, 2>(zr, 2) = c * (tr - hr);
    a(zr, zr) = -p;
  }
  for (const Eigen::Index i : {cl2, cm2}) {
    a(i, i + 1) = 1.0;
    a(i + 1, i) = -stall_.r2(0.0);
    a(i + 1, i + 1) = -stall_.r1(0.0);
  }
  return a;
}

Eigen::Matrix2d AeroelasticSystem::tangent_stiffness(const Eigen::Vector2d& q0) const {
  // The restoring force beyond K q is diag(K) (c2 q^2 + c3 q^3), or K_22 times the freeplay
  // region's extra slope (-1 inside the gap, 0 beyond) in pitch. K(U) = K_omega (b / U)^2.
  Eigen::Matrix2d k = stiffness_;
  const double b_over_u = seconds_per_tau();
  if (nonlinear_stiffness_) k.diagonal() += structure_.nonlinear_restoring_slope_omega(q0) * (b_over_u * b_over_u);
  if (pitch_freeplay_) k(1, 1) += stiffness_(1, 1) * freeplay_extra_slope_;
  return k;
}

Eigen::MatrixXd AeroelasticSystem::linear_state_matrix(const Eigen::Vector2d& q0) const {
  // linear_state_matrix() has K(U) and the freeplay region's slope; the polynomial's tangent
  // adds (M - M_a)^-1 (K_t - K) in the displacement columns.
  Eigen::MatrixXd a = linear_state_matrix();
  if (nonlinear_stiffness_) {
    const double b_over_u = seconds_per_tau();
    a.block<2, 2>(2, 0) -= effective_mass_inverse_ *
                           (structure_.nonlinear_restoring_slope_omega(q0) * (b_over_u * b_over_u)).asDiagonal();
  }
  return a;
}

}  // namespace stallflutter
