/// @file periodic.hpp
/// @brief Deterministic renewal: a reading every k steps.
#pragma once

#include "lans/core/error.hpp"

namespace lans::renewal {

/// @brief Periodic renewal process: Δ = k always, rate 1/k.
///
/// For k ≥ 2 it violates the aperiodicity of App. A.1 (Assumption 2), so P(reading at t) does not
/// converge; its time average, and the stationary-start probability at every t, still equal 1/k.
class periodic {
 public:
  /// @brief A reading every `period` ≥ 1 steps; throws `std::invalid_argument` otherwise.
  explicit periodic(int period) : period_(period) {
    if (period < 1) throw_invalid("lans::renewal::periodic", "period", period, "must be at least 1");
  }
  /// @brief p(j) = 1 at j = k, 0 before.
  [[nodiscard]] double hazard(int j) const noexcept { return j >= period_ ? 1.0 : 0.0; }
  /// @brief P(Δ = j) = [j = k].
  [[nodiscard]] double pmf(int j) const noexcept { return j == period_ ? 1.0 : 0.0; }
  /// @brief P(Δ > j) = [j < k].
  [[nodiscard]] double survival(int j) const noexcept { return j < period_ ? 1.0 : 0.0; }
  /// @brief μ = k.
  [[nodiscard]] double mean_interval() const noexcept { return period_; }
  /// @brief λ = 1/k.
  [[nodiscard]] double rate() const noexcept { return 1.0 / period_; }
  /// @brief k.
  [[nodiscard]] int max_interval() const noexcept { return period_; }
  /// @brief Always k; draws nothing.
  template <class G>
  [[nodiscard]] int sample_interval(G& /*g*/) const noexcept {
    return period_;
  }
  /// @brief The period k.
  [[nodiscard]] int period() const noexcept { return period_; }

 private:
  int period_;
};

}  // namespace lans::renewal
