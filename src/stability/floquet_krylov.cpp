#include "stability/floquet_krylov.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fmt/format.h>

#include "numerics/option_checks.hpp"
#include "numerics/pseudo_random.hpp"
#include "stability/variational_block.hpp"

namespace stallflutter {

const char* to_string(SensitivityBackend backend) {
  switch (backend) {
    case SensitivityBackend::kAuto: return "auto";
    case SensitivityBackend::kCvode: return "cvode";
    case SensitivityBackend::kDopri5: return "dopri5";
    case SensitivityBackend::kFehlberg78: return "fehlberg78";
  }
  return "auto";
}

const char* to_string(DominantMultipliersTermination t) {
  switch (t) {
    case DominantMultipliersTermination::kConverged: return "converged";
    case DominantMultipliersTermination::kNotConverged: return "not_converged";
    case DominantMultipliersTermination::kIntegrationFailed: return "integration_failed";
    case DominantMultipliersTermination::kEigenvalueFailure: return "eigenvalue_failure";
    case DominantMultipliersTermination::kInvalidInput: return "invalid_input";
    case DominantMultipliersTermination::kInvalidOptions: return "invalid_options";
  }
  return "invalid_input";
}

std::string DominantMultipliers::BriefReport() const {
  return fmt::format("Dominant multipliers {}: {}", to_string(termination), message);
}

bool DominantMultipliersOptions::IsValid(std::string* why) const {
  if (count < 1) return refuse(why, fmt::format("DominantMultipliersOptions::count = {} must be at least 1", count));
  if (max_dimension < count) {
    return refuse(why, fmt::format("DominantMultipliersOptions::max_dimension = {} must be at least count = {}",
                                   max_dimension, count));
  }
  if (!(residual_tolerance > 0.0 && residual_tolerance < 1.0)) {
    return refuse(why, fmt::format("DominantMultipliersOptions::residual_tolerance = {} must lie in (0, 1)",
                                   residual_tolerance));
  }
  if (!tolerances.IsValid(why, "DominantMultipliersOptions")) return false;
  if (!(jacobian_step > 0.0 && jacobian_step < 1.0)) {
    return refuse(why, fmt::format("DominantMultipliersOptions::jacobian_step = {} must lie in (0, 1)", jacobian_step));
  }
  if (max_internal_steps < 1) {
    return refuse(why, fmt::format("DominantMultipliersOptions::max_internal_steps = {} must be at least 1",
                                   max_internal_steps));
  }
  if (max_crossings < 0) {
    return refuse(why, fmt::format("DominantMultipliersOptions::max_crossings = {} must not be negative", max_crossings));
  }
  if (one_pass_up_to < 0) {
    return refuse(why, fmt::format("DominantMultipliersOptions::one_pass_up_to = {} must not be negative", one_pass_up_to));
  }
  return true;
}

namespace {

variational::Backend resolve(SensitivityBackend backend) {
  switch (backend) {
    case SensitivityBackend::kCvode: return variational::Backend::kCvode;
    case SensitivityBackend::kDopri5: return variational::Backend::kDopri5;
    case SensitivityBackend::kAuto:
    case SensitivityBackend::kFehlberg78: return variational::Backend::kFehlberg78;
  }
  return variational::Backend::kFehlberg78;
}

bool by_modulus(const std::complex<double>& a, const std::complex<double>& b) {
  const double ma = std::abs(a), mb = std::abs(b);
  return ma != mb ? ma > mb : a.imag() > b.imag();
}

}  // namespace

DominantMultipliers dominant_multipliers(PiecewiseOdeSystem& system, std::span<const double> y0, double t0,
                                         double period, const DominantMultipliersOptions& options,
                                         const std::function<void()>& reset_region) {
  DominantMultipliers r;
  auto finish = [&r](DominantMultipliersTermination t, std::string why) {
    r.termination = t;
    r.message = std::move(why);
    return r;
  };
  if (std::string why; !options.IsValid(&why)) return finish(DominantMultipliersTermination::kInvalidOptions, why);
  const std::size_t n = system.state_size();
  if (y0.size() != n || n == 0) {
    return finish(DominantMultipliersTermination::kInvalidInput,
                  fmt::format("dominant_multipliers: the state has {} components, the system {}", y0.size(), n));
  }
  if (!(std::isfinite(period) && period > 0.0) || !std::isfinite(t0) ||
      !std::all_of(y0.begin(), y0.end(), [](double x) { return std::isfinite(x); })) {
    return finish(DominantMultipliersTermination::kInvalidInput,
                  fmt::format("dominant_multipliers: needs a finite start and a positive period, got t0 = {} and {}",
                              t0, period));
  }

  // The directions live on the active states: the passive ones' multipliers are exp(rate T)
  // (the monodromy is block-triangular in them), added to the Ritz values below.
  const std::vector<PiecewiseOdeSystem::PassiveState> passive = system.passive_states();
  std::vector<std::size_t> active;
  for (std::size_t i = 0, p = 0; i < n; ++i) {
    if (p < passive.size() && passive[p].index == i) {
      if (!std::isfinite(passive[p].rate)) {
        return finish(DominantMultipliersTermination::kInvalidInput,
                      fmt::format("dominant_multipliers: passive state {} has the rate {}", i, passive[p].rate));
      }
      ++p;
    } else {
      active.push_back(i);
    }
  }
  if (active.size() + passive.size() != n) {
    return finish(DominantMultipliersTermination::kInvalidInput,
                  "dominant_multipliers: the system's passive states are not distinct states in increasing order");
  }
  const std::size_t m = active.size();
  const auto mi = static_cast<Eigen::Index>(m);

  // The phase direction q0 = f(t0, y0) / |f(t0, y0)| (on the active states): the first basis vector.
  Eigen::VectorXd q0 = Eigen::VectorXd::Zero(mi);
  if (options.autonomous) {
    std::vector<double> f(n);
    if (!system.rhs(t0, y0, f)) {
      return finish(DominantMultipliersTermination::kInvalidInput, "dominant_multipliers: f rejected the start state");
    }
    for (std::size_t i = 0; i < m; ++i) q0(static_cast<Eigen::Index>(i)) = f[active[i]];
    const double norm = q0.norm();
    if (!(norm > 0.0) || !std::isfinite(norm)) {
      return finish(DominantMultipliersTermination::kInvalidInput,
                    "dominant_multipliers: f(y0) = 0 (an equilibrium): no phase direction; set "
                    "DominantMultipliersOptions::autonomous = false");
    }
    q0 /= norm;
  }
  const int phase = options.autonomous ? 1 : 0;  // basis vectors before the Krylov ones
  if (static_cast<int>(m) - phase < 1) {
    return finish(DominantMultipliersTermination::kInvalidInput,
                  "dominant_multipliers: a one-component autonomous system has no nontrivial multiplier");
  }

  variational::BlockSettings settings;
  settings.tolerances = options.tolerances;
  settings.jacobian_step = options.jacobian_step;
  settings.max_internal_steps = options.max_internal_steps;
  settings.max_crossings = options.max_crossings;
  settings.form = variational::JacobianForm::kDirectional;
  settings.backend = resolve(options.backend);
  settings.closed_form_jacobian = options.closed_form_jacobian;
  if (!passive.empty()) settings.active_states = active;
  auto product = [&](const Eigen::MatrixXd& directions, Eigen::MatrixXd& images) {
    if (reset_region) reset_region();
    variational::BlockFlow flow =
        variational::integrate_block(system, y0, directions, t0, period, settings, "dominant_multipliers");
    ++r.integrations;
    r.products += static_cast<int>(directions.cols());
    r.rhs_evaluations += flow.system_rhs_evaluations;
    r.steps += flow.steps;
    if (flow.termination != MonodromyTermination::kComputed) {
      r.message = std::move(flow.message);
      return false;
    }
    if (r.final_state.empty()) {
      r.final_state = std::move(flow.final_state);
      r.crossings = flow.crossings;
    }
    images = std::move(flow.block);
    return true;
  };

  // V: orthonormal basis (q0 first if autonomous), W = M V: every product kept, so that the
  // Ritz values are those of V^T M V and the residuals are computed, not estimated.
  const bool one_pass = static_cast<int>(m) <= options.one_pass_up_to;
  const int capacity = one_pass ? static_cast<int>(m) : std::min<int>(options.max_dimension + phase, static_cast<int>(m));
  Eigen::MatrixXd basis(mi, capacity), images(mi, capacity);
  std::uint64_t seed = 0x9E3779B97F4A7C15ULL;
  // Orthogonalises w against the first d basis vectors (modified Gram-Schmidt, twice:
  // "twice is enough"); returns its norm after, relative to before.
  auto orthogonalise = [&](Eigen::VectorXd& w, int d) {
    const double before = w.norm();
    for (int pass = 0; pass < 2; ++pass) {
      for (int i = 0; i < d; ++i) w -= basis.col(i).dot(w) * basis.col(i);
    }
    return before > 0.0 ? w.norm() / before : 0.0;
  };
  // The next basis vector from a candidate, or a fresh start vector where the candidate lies in
  // the space already (an invariant subspace: the Krylov sequence has nothing new to give).
  auto append = [&](Eigen::VectorXd w, int d) {
    if (!(orthogonalise(w, d) > 1e-10)) {
      for (int attempt = 0; attempt < 4; ++attempt) {
        w = pseudo_random_vector(mi, seed);
        if (orthogonalise(w, d) > 1e-3) break;
      }
    }
    basis.col(d) = w / w.norm();
  };

  int d = 0;  // basis vectors so far
  if (one_pass) {
    // The whole space in one integration: V = I, and V^T M V is the monodromy matrix itself.
    basis.setIdentity();
    d = static_cast<int>(m);
  } else {
    if (options.autonomous) basis.col(d++) = q0;
    append(pseudo_random_vector(mi, seed), d);
    ++d;
  }
  {
    Eigen::MatrixXd first;
    if (!product(basis.leftCols(d), first)) return finish(DominantMultipliersTermination::kIntegrationFailed, r.message);
    images.leftCols(d) = first;
  }
  for (;;) {
    // Rayleigh-Ritz on span(V): H = V^T M V; for a Ritz pair (mu, s), |s| = 1, the residual is
    // |M x - mu x| = |W s - mu V s| with x = V s.
    const Eigen::MatrixXd h = basis.leftCols(d).transpose() * images.leftCols(d);
    // The real solver: a real multiplier has an imaginary part of exactly 0 (as classify_multipliers gives it).
    const Eigen::EigenSolver<Eigen::MatrixXd> eigen(h, true);
    if (eigen.info() != Eigen::Success) {
      return finish(DominantMultipliersTermination::kEigenvalueFailure,
                    "dominant_multipliers: the eigenvalue iteration of the projected monodromy did not converge");
    }
    std::vector<std::complex<double>> values(eigen.eigenvalues().data(), eigen.eigenvalues().data() + d);
    std::vector<double> residual(static_cast<std::size_t>(d));
    for (int i = 0; i < d; ++i) {
      const Eigen::VectorXcd s = eigen.eigenvectors().col(i).normalized();
      const Eigen::VectorXcd x = basis.leftCols(d).cast<std::complex<double>>() * s;
      const Eigen::VectorXcd mx = images.leftCols(d).cast<std::complex<double>>() * s;
      residual[static_cast<std::size_t>(i)] = (mx - values[static_cast<std::size_t>(i)] * x).norm();
    }
    // The trivial one: the Ritz value nearest 1 (as classify_multipliers picks it).
    std::vector<int> order;
    int trivial = -1;
    for (int i = 0; i < d; ++i) {
      if (options.autonomous && (trivial < 0 || std::abs(values[static_cast<std::size_t>(i)] - 1.0) <
                                                    std::abs(values[static_cast<std::size_t>(trivial)] - 1.0))) {
        trivial = i;
      }
    }
    for (int i = 0; i < d; ++i) {
      if (i != trivial) order.push_back(i);
    }
    for (const PiecewiseOdeSystem::PassiveState& state : passive) {  // exact: no residual
      order.push_back(static_cast<int>(values.size()));
      values.emplace_back(std::exp(state.rate * period), 0.0);
      residual.push_back(0.0);
    }
    std::sort(order.begin(), order.end(), [&](int a, int b) {
      return by_modulus(values[static_cast<std::size_t>(a)], values[static_cast<std::size_t>(b)]);
    });
    r.multipliers.clear();
    r.residuals.clear();
    for (const int i : order) {
      r.multipliers.push_back(values[static_cast<std::size_t>(i)]);
      r.residuals.push_back(residual[static_cast<std::size_t>(i)]);
    }
    if (trivial >= 0) {
      r.trivial = values[static_cast<std::size_t>(trivial)];
      r.trivial_residual = residual[static_cast<std::size_t>(trivial)];
    }
    r.dimension = d;
    const int nontrivial = static_cast<int>(order.size());
    // The wanted ones: count, with the conjugate partner of the last if it is complex.
    int wanted = std::min(options.count, nontrivial);
    if (wanted > 0 && wanted < nontrivial) {
      const std::complex<double> last = r.multipliers[static_cast<std::size_t>(wanted - 1)];
      const std::complex<double> next = r.multipliers[static_cast<std::size_t>(wanted)];
      if (std::abs(last.imag()) > 0.0 && std::abs(next - std::conj(last)) <= 1e-8 * std::abs(last)) ++wanted;
    }
    r.wanted = wanted;
    double worst = 0.0;
    for (int i = 0; i < wanted; ++i) worst = std::max(worst, r.residuals[static_cast<std::size_t>(i)]);
    const bool whole_space = d == static_cast<int>(m);  // V^T M V is M_AA in another basis: exact
    if (wanted > 0 && (whole_space || (wanted >= options.count && worst <= options.residual_tolerance))) {
      return finish(DominantMultipliersTermination::kConverged,
                    fmt::format("{} dominant multipliers from {} of dimension {}{} ({} products, {} "
                                "integrations): largest nontrivial |mu| = {:.10g}, worst residual {:.1e}",
                                wanted, whole_space ? "the whole space" : "a Krylov space", d,
                                passive.empty() ? "" : fmt::format(" and {} passive states", passive.size()), r.products,
                                r.integrations, std::abs(r.multipliers.front()), worst));
    }
    if (d == capacity) {
      return finish(DominantMultipliersTermination::kNotConverged,
                    fmt::format("dominant_multipliers: not converged in a space of dimension {} (worst residual of "
                                "the {} wanted {:.1e} > {:.1e}): no verdict",
                                d, wanted, worst, options.residual_tolerance));
    }
    // Arnoldi: the next direction is the newest vector's image.
    append(images.col(d - 1), d);
    Eigen::MatrixXd image;
    if (!product(basis.col(d), image)) return finish(DominantMultipliersTermination::kIntegrationFailed, r.message);
    images.col(d) = image.col(0);
    ++d;
  }
}

}  // namespace stallflutter
