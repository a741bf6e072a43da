// Hand-written user laws: every one of the seven members written out, as a user would.
#pragma once

#include <cmath>

#include "lans/core/random.hpp"

namespace lans_test {

// P(Δ > k) = (k + 1)^-3: the long-tailed law whose exact thinning recursion takes 66 s. μ = ζ(3).
struct heavy_tail {
  static constexpr double zeta3 = 1.2020569031595942;
  double survival(int k) const { return k < 1 ? 1.0 : std::pow(k + 1.0, -3.0); }
  double pmf(int k) const { return k < 1 ? 0.0 : survival(k - 1) - survival(k); }
  double hazard(int k) const { return k < 1 ? 0.0 : pmf(k) / survival(k - 1); }
  double mean_interval() const { return zeta3; }
  double rate() const { return 1.0 / zeta3; }
  int max_interval() const { return 0; }
  // Inverse survival: P(floor(u^{-1/3}) > k) = P(u ≤ (k + 1)^-3).
  template <class G>
  int sample_interval(G& g) const {
    return static_cast<int>(std::floor(std::pow(lans::random::uniform01_open_left(g), -1.0 / 3.0)));
  }
};

// Geometric(q) written by hand, with rate() scaled by `rate_factor` (1: correct).
struct hand_geometric {
  double q = 0.5;
  double rate_factor = 1.0;
  double survival(int k) const { return k < 1 ? 1.0 : std::pow(1.0 - q, k); }
  double pmf(int k) const { return k < 1 ? 0.0 : q * std::pow(1.0 - q, k - 1); }
  double hazard(int k) const { return k < 1 ? 0.0 : q; }
  double mean_interval() const { return 1.0 / q; }
  double rate() const { return rate_factor * q; }
  int max_interval() const { return 0; }
  template <class G>
  int sample_interval(G& g) const {
    return 1 + static_cast<int>(std::floor(std::log(lans::random::uniform01_open_left(g)) / std::log1p(-q)));
  }
};

}  // namespace lans_test
