/// @file thinned.hpp
/// @brief Thinning: keep each reading of a renewal process with probability c (NOTES item 6, Eq. 5).
#pragma once

#include <algorithm>
#include <cstddef>
#include <type_traits>
#include <utility>
#include <vector>

#include "lans/core/error.hpp"
#include "lans/core/random.hpp"
#include "lans/renewal/bernoulli.hpp"
#include "lans/renewal/detail/pmf_table.hpp"
#include "lans/renewal/renewal_concepts.hpp"

namespace lans::renewal {

/// @brief The renewal process obtained from `R` by keeping each reading independently with
/// probability c ∈ (0, 1]: again a renewal process, with rate exactly c·λ (NOTES item 6).
///
/// A kept interval is the sum of a Geometric(c) number of intervals of `R`, so μ_c = μ / c (Wald).
/// `pmf` solves f(k) = c·g(k) + (1 − c) Σ_{j<k} g(j) f(k − j) numerically up to a tail below 1e-15;
/// `rate()` and `mean_interval()` are exact. Sampling draws intervals of `R` until one is kept.
template <RenewalProcess R>
class thinned {
 public:
  /// @brief Thins `inner` with keep-probability c; throws `std::invalid_argument` unless c ∈ (0, 1].
  thinned(R inner, double keep) : inner_(std::move(inner)), keep_(keep) {
    require_in_open_closed("lans::renewal::thinned", "keep probability c", keep, 0.0, 1.0);
    if constexpr (!std::is_same_v<R, bernoulli>) table_ = build_table();
  }

  /// @brief p(k) = f(k) / P(Δ ≥ k).
  [[nodiscard]] double hazard(int k) const {
    if constexpr (std::is_same_v<R, bernoulli>) {
      return k >= 1 ? keep_ * inner_.rate() : 0.0;
    } else {
      if (keep_ == 1.0) return inner_.hazard(k);
      // Past the table the tail is below 1e-15; its last hazard stands in for the rest.
      return table_.hazard(std::min(k, table_.size()));
    }
  }
  /// @brief P(Δ = k) of the thinned process.
  [[nodiscard]] double pmf(int k) const {
    if constexpr (std::is_same_v<R, bernoulli>) {
      return bernoulli(keep_ * inner_.rate()).pmf(k);
    } else {
      return keep_ == 1.0 ? inner_.pmf(k) : table_.pmf(k);
    }
  }
  /// @brief P(Δ > k) of the thinned process.
  [[nodiscard]] double survival(int k) const {
    if constexpr (std::is_same_v<R, bernoulli>) {
      return bernoulli(keep_ * inner_.rate()).survival(k);
    } else {
      return keep_ == 1.0 ? inner_.survival(k) : table_.survival(k);
    }
  }
  /// @brief μ / c, exact.
  [[nodiscard]] double mean_interval() const { return inner_.mean_interval() / keep_; }
  /// @brief c·λ, exact.
  [[nodiscard]] double rate() const { return keep_ * inner_.rate(); }
  /// @brief Unbounded (0) unless c = 1.
  [[nodiscard]] int max_interval() const { return keep_ == 1.0 ? inner_.max_interval() : 0; }
  /// @brief Sums intervals of the inner process until a reading is kept.
  template <class G>
  [[nodiscard]] int sample_interval(G& g) const {
    int total = 0;
    do {
      total += inner_.sample_interval(g);
    } while (keep_ < 1.0 && !lans::random::bernoulli(g, keep_));
    return total;
  }

  /// @brief The process before thinning.
  [[nodiscard]] const R& inner() const noexcept { return inner_; }
  /// @brief The keep probability c.
  [[nodiscard]] double keep_probability() const noexcept { return keep_; }

 private:
  detail::pmf_table build_table() const {
    if (keep_ == 1.0) return {};
    constexpr double tail = 1e-15;
    constexpr std::size_t max_len = std::size_t{1} << 20;
    // The inner law is needed only where it carries mass.
    std::vector<double> g;
    for (int k = 1; g.size() < max_len; ++k) {
      g.push_back(inner_.pmf(k));
      const int bound = inner_.max_interval();
      if ((bound > 0 && k >= bound) || (bound == 0 && inner_.survival(k) < tail)) break;
    }
    std::vector<double> f;
    double remaining = 1.0;
    for (std::size_t k = 1; k <= max_len; ++k) {
      double v = k <= g.size() ? keep_ * g[k - 1] : 0.0;
      const std::size_t jmax = std::min(k - 1, g.size());
      double conv = 0.0;
      for (std::size_t j = 1; j <= jmax; ++j) conv += g[j - 1] * f[k - j - 1];
      v += (1.0 - keep_) * conv;
      f.push_back(v);
      remaining -= v;
      if (remaining < tail) break;
    }
    return detail::pmf_table(std::move(f));
  }

  R inner_;
  double keep_;
  detail::pmf_table table_;
};

}  // namespace lans::renewal
