/// @file discrete_gamma.hpp
/// @brief The benchmark's renewal law (Sec. 5.1): Gamma-distributed null runs, discretised and truncated.
#pragma once

#include <cmath>
#include <vector>

#include "lans/core/error.hpp"
#include "lans/renewal/detail/incomplete_gamma.hpp"
#include "lans/renewal/detail/pmf_table.hpp"

namespace lans::renewal {

/// @brief How the Gamma variable is truncated to `cap` null steps (docs/paper-readings.md §2).
enum class truncation {
  cap,        ///< N = min(cap, ceil(X)): the paper's default, λ = 0.39170 for Gamma(1,1), cap 4
  condition,  ///< N = ceil(X) conditioned on X < cap: λ = 0.39883 for Gamma(1,1), cap 4
};

/// @brief Renewal process whose null run after each reading is N = ceil(X), X ~ Gamma(shape, scale),
/// truncated to at most `cap` steps; the interval is Δ = 1 + N ∈ {2, …, cap + 1} (docs/paper-readings.md §2).
///
/// This is the reading of "Gamma(1,1), truncated to δ ≤ 4, ω ≈ 0.39" that matches the paper's ω:
/// δ never exceeds `cap`, and λ = 1/E[Δ] is computed exactly from the incomplete gamma function.
class discrete_gamma {
 public:
  /// @brief Throws `std::invalid_argument` for shape ≤ 0, scale ≤ 0 (or non-finite) or cap < 1.
  discrete_gamma(double shape, double scale, int cap, truncation mode = truncation::cap)
      : shape_(shape), scale_(scale), cap_(cap), mode_(mode), table_(build(shape, scale, cap, mode)) {}

  /// @brief The paper's setting: Gamma(1, 1), cap 4, capped (λ = 0.39170).
  [[nodiscard]] static discrete_gamma paper() { return {1.0, 1.0, 4, truncation::cap}; }

  /// @brief p(k) = P(Δ = k) / P(Δ ≥ k).
  [[nodiscard]] double hazard(int k) const noexcept { return table_.hazard(k); }
  /// @brief P(Δ = k), k ∈ {2, …, cap + 1}.
  [[nodiscard]] double pmf(int k) const noexcept { return table_.pmf(k); }
  /// @brief P(Δ > k).
  [[nodiscard]] double survival(int k) const noexcept { return table_.survival(k); }
  /// @brief μ = E[Δ], an exact finite sum.
  [[nodiscard]] double mean_interval() const noexcept { return table_.mean(); }
  /// @brief λ = 1/μ.
  [[nodiscard]] double rate() const noexcept { return 1.0 / table_.mean(); }
  /// @brief cap + 1.
  [[nodiscard]] int max_interval() const noexcept { return cap_ + 1; }
  /// @brief Inverse-CDF draw from the exact interval law.
  template <class G>
  [[nodiscard]] int sample_interval(G& g) const {
    return table_.sample(g);
  }

  /// @brief Gamma shape k.
  [[nodiscard]] double shape() const noexcept { return shape_; }
  /// @brief Gamma scale θ.
  [[nodiscard]] double scale() const noexcept { return scale_; }
  /// @brief Largest null run (= largest δ).
  [[nodiscard]] int cap() const noexcept { return cap_; }
  /// @brief Truncation mode.
  [[nodiscard]] truncation mode() const noexcept { return mode_; }

 private:
  static detail::pmf_table build(double shape, double scale, int cap, truncation mode) {
    constexpr const char* where = "lans::renewal::discrete_gamma";
    require_positive(where, "shape", shape);
    require_positive(where, "scale", scale);
    if (cap < 1) throw_invalid(where, "cap", cap, "must be at least 1");
    auto cdf = [&](double x) { return detail::regularized_gamma_p(shape, x / scale); };
    // Index k-1 holds P(Δ = k); Δ = 1 is impossible since ceil(X) ≥ 1 for X > 0.
    std::vector<double> pmf(static_cast<std::size_t>(cap) + 1, 0.0);
    for (int m = 1; m <= cap; ++m) pmf[static_cast<std::size_t>(m)] = cdf(m) - cdf(m - 1);
    if (mode == truncation::cap) {
      pmf[static_cast<std::size_t>(cap)] = 1.0 - cdf(cap - 1);
    } else {
      const double mass = cdf(cap);
      if (!(mass > 0.0)) throw_invalid(where, "P(X < cap)", mass, "must be positive to condition on it");
      for (auto& p : pmf) p /= mass;
    }
    return detail::pmf_table(std::move(pmf));
  }

  double shape_, scale_;
  int cap_;
  truncation mode_;
  detail::pmf_table table_;
};

}  // namespace lans::renewal
