/// @file always.hpp
/// @brief The synchronous case: every channel read at every step (λ = 1).
#pragma once

namespace lans::renewal {

/// @brief Renewal process of a fully observed channel: Δ = 1, λ = 1 (ω = 1 when every channel uses it).
class always {
 public:
  /// @brief p(k) = 1.
  [[nodiscard]] double hazard(int k) const noexcept { return k >= 1 ? 1.0 : 0.0; }
  /// @brief P(Δ = k) = [k = 1].
  [[nodiscard]] double pmf(int k) const noexcept { return k == 1 ? 1.0 : 0.0; }
  /// @brief P(Δ > k) = [k < 1].
  [[nodiscard]] double survival(int k) const noexcept { return k < 1 ? 1.0 : 0.0; }
  /// @brief μ = 1.
  [[nodiscard]] double mean_interval() const noexcept { return 1.0; }
  /// @brief λ = 1.
  [[nodiscard]] double rate() const noexcept { return 1.0; }
  /// @brief 1.
  [[nodiscard]] int max_interval() const noexcept { return 1; }
  /// @brief Always 1; draws nothing.
  template <class G>
  [[nodiscard]] int sample_interval(G& /*g*/) const noexcept {
    return 1;
  }
};

}  // namespace lans::renewal
