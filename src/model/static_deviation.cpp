#include "model/static_deviation.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>

#include "numerics/option_checks.hpp"

namespace stallflutter {

StaticDeviation StaticDeviation::break_point(double stall_angle, double lift_slope,
                                             double moment_slope) {
  StaticDeviation d;
  d.nodes_ = {-stall_angle, stall_angle};
  d.lift_values_ = {0.0, 0.0};
  d.moment_values_ = {0.0, 0.0};
  d.left_lift_slope_ = d.right_lift_slope_ = lift_slope;
  d.left_moment_slope_ = d.right_moment_slope_ = moment_slope;
  d.finish();
  return d;
}

bool StaticDeviation::check_table(const std::vector<double>& alpha, const std::vector<double>& cl,
                                  const std::vector<double>& cm, std::string* why) {
  if (alpha.size() < 2) {
    return refuse(why, fmt::format("a polar table needs at least 2 rows, found {}", alpha.size()));
  }
  if (cl.size() != alpha.size() || cm.size() != alpha.size()) {
    return refuse(why, fmt::format("a polar table needs as many CL and CM as angles, found {} "
                                   "angles, {} CL and {} CM",
                                   alpha.size(), cl.size(), cm.size()));
  }
  for (std::size_t i = 0; i < alpha.size(); ++i) {
    if (!(std::isfinite(alpha[i]) && std::isfinite(cl[i]) && std::isfinite(cm[i]))) {
      return refuse(why, fmt::format("row {} (alpha = {} rad, CL = {}, CM = {}) must be finite", i,
                                     alpha[i], cl[i], cm[i]));
    }
    if (i > 0 && !(alpha[i] > alpha[i - 1])) {
      return refuse(why, fmt::format("alpha[{}] = {} rad must exceed alpha[{}] = {} rad (the "
                                     "angles must be strictly increasing)",
                                     i, alpha[i], i - 1, alpha[i - 1]));
    }
  }
  return true;
}

std::optional<StaticDeviation> StaticDeviation::tabulated(std::vector<double> alpha,
                                                          const std::vector<double>& cl,
                                                          const std::vector<double>& cm,
                                                          double lift_slope_a0,
                                                          double moment_slope_a0,
                                                          std::string* why) {
  if (!check_table(alpha, cl, cm, why)) return std::nullopt;
  StaticDeviation d;
  d.nodes_ = std::move(alpha);
  for (std::size_t i = 0; i < d.nodes_.size(); ++i) {
    d.lift_values_.push_back(lift_slope_a0 * d.nodes_[i] - cl[i]);
    d.moment_values_.push_back(moment_slope_a0 * d.nodes_[i] - cm[i]);
  }
  const std::size_t n = d.nodes_.size();
  auto end_slope = [&](const std::vector<double>& v, std::size_t i0, std::size_t i1) {
    return (v[i1] - v[i0]) / (d.nodes_[i1] - d.nodes_[i0]);
  };
  d.left_lift_slope_ = end_slope(d.lift_values_, 0, 1);
  d.right_lift_slope_ = end_slope(d.lift_values_, n - 2, n - 1);
  d.left_moment_slope_ = end_slope(d.moment_values_, 0, 1);
  d.right_moment_slope_ = end_slope(d.moment_values_, n - 2, n - 1);
  d.finish();
  return d;
}

void StaticDeviation::finish() {
  const std::size_t n = nodes_.size();
  lift_slopes_.assign(n + 1, 0.0);
  moment_slopes_.assign(n + 1, 0.0);
  lift_slopes_.front() = left_lift_slope_;
  lift_slopes_.back() = right_lift_slope_;
  moment_slopes_.front() = left_moment_slope_;
  moment_slopes_.back() = right_moment_slope_;
  for (std::size_t r = 1; r < n; ++r) {
    const double dx = nodes_[r] - nodes_[r - 1];
    lift_slopes_[r] = (lift_values_[r] - lift_values_[r - 1]) / dx;
    moment_slopes_[r] = (moment_values_[r] - moment_values_[r - 1]) / dx;
  }
}

int StaticDeviation::region(double alpha) const {
  return static_cast<int>(std::upper_bound(nodes_.begin(), nodes_.end(), alpha) - nodes_.begin());
}

double StaticDeviation::evaluate(double alpha, int region, const std::vector<double>& nodes,
                                 const std::vector<double>& values,
                                 const std::vector<double>& slopes) {
  // Anchor each region at a node it touches so the branch extends linearly past its ends.
  const int anchor = region == 0 ? 0 : region - 1;
  return values[anchor] + slopes[region] * (alpha - nodes[anchor]);
}

double StaticDeviation::lift(double alpha, int region) const {
  return evaluate(alpha, region, nodes_, lift_values_, lift_slopes_);
}

double StaticDeviation::moment(double alpha, int region) const {
  return evaluate(alpha, region, nodes_, moment_values_, moment_slopes_);
}

int StaticDeviation::region_after_crossing(int region, bool node_above, int direction, double alpha) const {
  const int last = static_cast<int>(nodes_.size());
  if (node_above && direction > 0 && region < last) return region + 1;
  if (!node_above && direction < 0 && region > 0) return region - 1;
  return this->region(alpha);
}

StaticDeviation::Segment StaticDeviation::segment(int region) const {
  return {lift_slopes_[region], lift(0.0, region), moment_slopes_[region], moment(0.0, region)};
}

namespace {
template <class F>
double max_abs_on(const std::vector<double>& nodes, double alpha_max, F f) {
  double m = std::max(std::abs(f(alpha_max)), std::abs(f(-alpha_max)));
  for (double x : nodes) {
    if (std::abs(x) <= alpha_max) m = std::max(m, std::abs(f(x)));
  }
  return m;
}
}  // namespace

double StaticDeviation::max_abs_lift(double alpha_max) const {
  return max_abs_on(nodes_, alpha_max, [this](double a) { return lift(a); });
}

double StaticDeviation::max_abs_moment(double alpha_max) const {
  return max_abs_on(nodes_, alpha_max, [this](double a) { return moment(a); });
}

double StaticDeviation::stall_angle(double threshold) const {
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    if (nodes_[i] <= 0.0) continue;
    // The first positive node after which the deviation grows.
    const int r = static_cast<int>(i) + 1;
    if (std::abs(lift_values_[i]) <= threshold && std::abs(lift_slopes_[r]) > threshold) {
      return nodes_[i];
    }
    if (std::abs(lift_values_[i]) > threshold) return nodes_[i];
  }
  return nodes_.back();
}

StaticDeviation make_static_deviation(const AerodynamicsDefinition& aero) {
  const PolarDefinition& p = aero.polar;
  // Attached flow: no deviation anywhere (nodes at +-90 deg that no analysis reaches).
  if (p.kind == PolarDefinition::Kind::kLinear) return StaticDeviation::break_point(0.5 * std::numbers::pi, 0.0, 0.0);
  if (p.kind == PolarDefinition::Kind::kTable) {
    std::string why;
    std::optional<StaticDeviation> table = StaticDeviation::tabulated(
        p.table_alpha_rad, p.table_cl, p.table_cm, aero.lift.a0, aero.moment.a0, &why);
    if (!table) throw std::invalid_argument("make_static_deviation: " + why);
    return *std::move(table);
  }
  return StaticDeviation::break_point(p.stall_angle_rad, p.lift_deviation_slope,
                                      p.moment_deviation_slope);
}

}  // namespace stallflutter
