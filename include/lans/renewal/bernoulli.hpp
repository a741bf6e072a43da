/// @file bernoulli.hpp
/// @brief Memoryless renewal: a reading each step with probability λ (geometric intervals).
#pragma once

#include <cmath>

#include "lans/core/error.hpp"
#include "lans/core/random.hpp"

namespace lans::renewal {

/// @brief Memoryless renewal process: constant hazard λ, Δ ~ Geometric(λ) on {1, 2, …}, rate λ.
class bernoulli {
 public:
  /// @brief A process with rate λ ∈ (0, 1]; throws `std::invalid_argument` otherwise.
  explicit bernoulli(double rate) : rate_(rate) {
    require_in_open_closed("lans::renewal::bernoulli", "rate", rate, 0.0, 1.0);
  }
  /// @brief p(k) = λ for every k.
  [[nodiscard]] double hazard(int k) const noexcept { return k >= 1 ? rate_ : 0.0; }
  /// @brief P(Δ = k) = λ(1 − λ)^{k−1}.
  [[nodiscard]] double pmf(int k) const noexcept {
    return k >= 1 ? rate_ * std::pow(1.0 - rate_, k - 1) : 0.0;
  }
  /// @brief P(Δ > k) = (1 − λ)^k.
  [[nodiscard]] double survival(int k) const noexcept { return k >= 1 ? std::pow(1.0 - rate_, k) : 1.0; }
  /// @brief μ = 1/λ.
  [[nodiscard]] double mean_interval() const noexcept { return 1.0 / rate_; }
  /// @brief λ.
  [[nodiscard]] double rate() const noexcept { return rate_; }
  /// @brief Unbounded (0) unless λ = 1.
  [[nodiscard]] int max_interval() const noexcept { return rate_ == 1.0 ? 1 : 0; }
  /// @brief Inverse-CDF geometric draw: one uniform per interval.
  template <class G>
  [[nodiscard]] int sample_interval(G& g) const {
    if (rate_ == 1.0) return 1;
    const double u = lans::random::uniform01_open_left(g);
    return 1 + static_cast<int>(std::floor(std::log(u) / std::log1p(-rate_)));
  }

 private:
  double rate_;
};

}  // namespace lans::renewal
