/// @file thinned.hpp
/// @brief Thinning: keep each reading of a renewal process with probability c (docs/paper-readings.md §6, Eq.
/// 5).
#pragma once

#include <algorithm>
#include <cstddef>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "lans/core/error.hpp"
#include "lans/core/random.hpp"
#include "lans/renewal/bernoulli.hpp"
#include "lans/renewal/detail/pmf_table.hpp"
#include "lans/renewal/renewal_concepts.hpp"

namespace lans::renewal {

/// @brief Accuracy and work limits of `thinned`'s interval table (see `thinned` for the error bound).
struct thinning_options {
  double tail = 1e-12;               ///< ε of the truncated recursion's error bound
  long long exact_work = 1LL << 24;  ///< multiply-adds the exact recursion may spend first
  int max_inner = 1 << 15;           ///< largest inner interval L the truncated recursion uses
};

/// @brief The renewal process obtained from `R` by keeping each reading independently with
/// probability c ∈ (0, 1]: again a renewal process, with rate exactly c·λ (docs/paper-readings.md §6).
///
/// A kept interval is the sum of a Geometric(c) number of intervals of `R`, so μ_c = μ / c (Wald);
/// `rate()` and `mean_interval()` are exact. Sampling draws intervals of `R` until one is kept and
/// never reads the table. `R = bernoulli` has the closed form Geometric(c·λ) and no table; `always`
/// thins to Geometric(c) through the recursion below, a running product costing O(K) whose bits a
/// closed form (a power) would not reproduce.
///
/// Otherwise `pmf` solves f(k) = c·g(k) + (1 − c) Σ_{j<k} g(j) f(k − j), g the inner pmf tabulated
/// up to its bound or to a tail below 1e-15. The exact recursion (the table ends when
/// 1 − Σ f < 1e-15) runs while it has spent at most `exact_work` multiply-adds, which covers every
/// built-in law in practical use (table identical to the last bit). Past that budget, e.g. a
/// long-tailed inner law with P(Δ > k) = (k + 1)⁻³, it continues with g cut at the first L where
/// P(Δ > L) ≤ c·ε (L ≤ `max_inner`) and stops at the first K ≥ L whose remaining mass, computed
/// exactly from the recursion as R_K = (1 − c) Σ_{i>K−L} f(i) Σ_{j>K−i} g(j) / (1 − (1 − c) Σ g), is
/// at most ε. Every tabulated f(k) is then a lower bound of the exact value, and the ℓ1 error is
/// Σ_k (f_exact(k) − pmf(k)) ≤ P(Δ > L)/(c + (1 − c) P(Δ > L)) + R_K ≤ P(Δ > L)/c + ε, returned by
/// `table_error()` (≤ 2ε unless `max_inner` forced L; work about L·K). The table's own mean
/// Σ_k P(Δ > k) then falls short of the exact mean_interval() by the tail's share (2.6e-9 relative for
/// (k + 1)⁻³ and c = 0.5), within what `sample_stationary_phase` absorbs. With c = 1 the process is `R`.
template <RenewalProcess R>
class thinned {
 public:
  /// @brief Thins `inner` with keep-probability c; throws `std::invalid_argument` unless c ∈ (0, 1]
  /// and the options are in range.
  thinned(R inner, double keep, thinning_options options = {}) : inner_(std::move(inner)), keep_(keep) {
    constexpr const char* where = "lans::renewal::thinned";
    require_in_open_closed(where, "keep probability c", keep, 0.0, 1.0);
    require_in_open_closed(where, "options.tail", options.tail, 0.0, 1.0);
    if (options.exact_work < 0)
      throw_invalid(where, "options.exact_work", options.exact_work, "must be non-negative");
    if (options.max_inner < 1)
      throw_invalid(where, "options.max_inner", options.max_inner, "must be at least 1");
    if constexpr (!std::is_same_v<R, bernoulli>) table_ = build_table(options);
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
  /// @brief Bound on Σ_k |exact f(k) − pmf(k)|: 1 − Σ pmf as computed for the exact recursion (below
  /// 1e-15 unless it hit 2^20 entries), the bound of the class brief for the truncated one, 0 without
  /// a table.
  [[nodiscard]] double table_error() const noexcept { return error_; }

 private:
  detail::pmf_table build_table(const thinning_options& o) {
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
    // Trailing zeros (a bound far past where the mass underflows) add +0 to every sum: dropping them
    // leaves each value to the last bit and saves their work.
    std::size_t used = g.size();
    while (used > 0 && g[used - 1] == 0.0) --used;
    std::vector<double> f;
    double remaining = 1.0;
    long long work = 0;
    // The exact recursion, each sum in ascending j, so that its tables equal the plain O(K²) recursion's
    // to the last bit (tests/renewal/legacy_reference.hpp).
    for (std::size_t k = 1; k <= max_len; ++k) {
      double v = k <= used ? keep_ * g[k - 1] : 0.0;
      const std::size_t jmax = std::min(k - 1, used);
      double conv = 0.0;
      for (std::size_t j = 1; j <= jmax; ++j) conv += g[j - 1] * f[k - j - 1];
      v += (1.0 - keep_) * conv;
      f.push_back(v);
      remaining -= v;
      work += static_cast<long long>(jmax);
      if (remaining < tail || k == max_len) {
        error_ = std::max(remaining, 0.0);
        return detail::pmf_table(std::move(f));
      }
      if (work > o.exact_work) break;
    }
    return truncated_table(std::move(g), used, std::move(f), o, max_len);
  }

  // Continues the recursion with g cut at L (see the class brief); f holds the exact prefix so far.
  detail::pmf_table truncated_table(std::vector<double> g, std::size_t used, std::vector<double> f,
                                    const thinning_options& o, std::size_t max_len) {
    const double c = keep_;
    const std::size_t cap = std::min(used, static_cast<std::size_t>(o.max_inner));
    std::size_t L = 1;
    while (L < cap && inner_.survival(static_cast<int>(L)) > c * o.tail) ++L;
    const double cut = std::max(inner_.survival(static_cast<int>(L)), 0.0);
    g.resize(L);
    // Reversed g makes each convolution a contiguous dot product, which Eigen vectorises.
    std::vector<double> reversed(g.rbegin(), g.rend());
    // above[t] = Σ_{t<j≤L} g(j): what an interval started t steps before K still has beyond K.
    std::vector<double> above(L + 1, 0.0);
    for (std::size_t t = L; t-- > 0;) above[t] = above[t + 1] + g[t];
    const double renew = 1.0 - (1.0 - c) * above[0];
    const std::size_t first_check = std::max(L, f.size());
    const std::size_t every = std::max<std::size_t>(64, L / 8);
    double rest = 0.0;
    for (std::size_t k = f.size() + 1; k <= max_len; ++k) {
      const std::size_t jmax = std::min(k - 1, L);
      const Eigen::Map<const Eigen::VectorXd> gk(reversed.data() + (L - jmax),
                                                 static_cast<Eigen::Index>(jmax));
      const Eigen::Map<const Eigen::VectorXd> fk(f.data() + (k - jmax - 1), static_cast<Eigen::Index>(jmax));
      const double conv = jmax > 0 ? gk.dot(fk) : 0.0;
      f.push_back((k <= L ? c * g[k - 1] : 0.0) + (1.0 - c) * conv);
      if (k >= first_check && ((k - first_check) % every == 0 || k == max_len)) {
        // R_K: the mass the recursion would still produce past K, exactly (class brief).
        double a = 0.0;
        for (std::size_t i = k - std::min(k, L) + 1; i <= k; ++i) a += f[i - 1] * above[k - i];
        rest = (1.0 - c) * a / renew;
        if (rest <= o.tail) break;
      }
    }
    error_ = cut / (c + (1.0 - c) * cut) + rest;
    return detail::pmf_table(std::move(f));
  }

  R inner_;
  double keep_;
  detail::pmf_table table_;
  double error_ = 0.0;
};

}  // namespace lans::renewal
