#pragma once
/// @file
/// A fixed pseudo-random vector for the start of an eigenvector iteration: generic (a part along
/// every eigenvector, with probability 1) and reproducible run to run.

#include <Eigen/Core>
#include <cstdint>

namespace stallflutter {

/// n components uniform in [-1, 1] from a 64-bit linear congruential generator (Knuth's MMIX
/// constants), advancing `state`.
inline Eigen::VectorXd pseudo_random_vector(Eigen::Index n, std::uint64_t& state) {
  Eigen::VectorXd v(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    v[i] = static_cast<double>(state >> 11) * (2.0 / 9007199254740992.0) - 1.0;
  }
  return v;
}

}  // namespace stallflutter
