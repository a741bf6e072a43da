/// @file law.hpp
/// @brief A renewal law defined by its pmf or its hazard alone; every other member derived.
#pragma once

#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "lans/core/error.hpp"
#include "lans/core/random.hpp"
#include "lans/renewal/renewal_concepts.hpp"

namespace lans::renewal {

/// @brief Support and tail truncation of a `law` (see `law` for what is exact and what is truncated).
struct law_options {
  int support = 0;      ///< largest possible interval when bounded; 0: take D::max_interval() or unbounded
  double tail = 1e-12;  ///< unbounded support: the table ends at the first K with P(Δ > K) ≤ tail
  int max_table = 1 << 20;  ///< unbounded support: throws if P(Δ > K) is still above `tail` at K = max_table
};

namespace detail {

template <class D>
concept defines_pmf = requires(const D& d, int k) {
  { d.pmf(k) } -> std::convertible_to<double>;
};
template <class D>
concept defines_hazard = requires(const D& d, int k) {
  { d.hazard(k) } -> std::convertible_to<double>;
};
template <class D>
concept defines_survival = requires(const D& d, int k) {
  { d.survival(k) } -> std::convertible_to<double>;
};
template <class D>
concept defines_max_interval = requires(const D& d) {
  { d.max_interval() } -> std::convertible_to<int>;
};

// Running sum with Neumaier's compensation: the unbounded stop reads P(Δ > K) = 1 − Σ pmf, a
// cancellation whose naive error (K rounding errors) would be as large as the tail it looks for.
class compensated_sum {
 public:
  void add(double x) noexcept {
    const double t = sum_ + x;
    comp_ += std::abs(sum_) >= std::abs(x) ? (sum_ - t) + x : (x - t) + sum_;
    sum_ = t;
  }
  [[nodiscard]] double value() const noexcept { return sum_ + comp_; }

 private:
  double sum_ = 0.0, comp_ = 0.0;
};

// The tables every member reads; immutable and shared, so copying a law (one per channel) is cheap.
struct law_tables {
  std::vector<double> pmf, survival, hazard, cdf;  // index k − 1 holds the value at k = 1 … size
  double mean = 0.0;
  double tail_mass = 0.0;
  bool capped = false;
};

template <class F>
struct pmf_function {
  F f;
  double pmf(int k) const { return static_cast<double>(std::invoke(f, k)); }
};
template <class F>
struct hazard_function {
  F f;
  double hazard(int k) const { return static_cast<double>(std::invoke(f, k)); }
};

}  // namespace detail

/// @brief The renewal law of a user description `D` that defines only `pmf(int)` or only `hazard(int)`;
/// survival, the other of pmf/hazard, mean, rate, max_interval and an allocation-free sampler are derived.
///
/// `D` must define `double pmf(int k) const` (P(Δ = k), k ≥ 1) or `double hazard(int k) const` (p(k) of
/// Eq. 2); if it defines both, pmf rules. Optional members: `int max_interval() const` (a bound of the
/// support, like `law_options::support`) and, for a pmf-defined law, `double survival(int k) const`,
/// used only to locate an unbounded tail accurately. All tables are built once, by the constructor.
///
/// **Bounded support** (a bound B from `D::max_interval()` or `law_options::support`): exact. pmf (or
/// hazard) is D's own value on {1, …, B}; the other is derived through the product form of Eq. 11
/// (docs/paper-readings.md §1), P(Δ = k) = p(k) ∏_{j<k} (1 − p(j)); survival is the tail sum (pmf-defined) or
/// the running product (hazard-defined); μ = Σ k P(Δ = k) and λ = 1/μ. D must put all its mass on {1, …, B}
/// within 1e-9, otherwise the constructor throws; a hazard-defined law's P(Δ = B) is then P(Δ ≥ B), i.e.
/// hazard(B) = 1.
///
/// **Unbounded support**: the law is capped, Δ' = min(Δ, K + 1), with K the first k where
/// P(Δ > k) ≤ `tail` (=: ε). Then (i) for k ≤ K the defining member is D's value and the others equal
/// D's up to rounding;
/// (ii) P(Δ' = K + 1) = P(Δ > K) ≤ ε, hazard(K + 1) = 1 and max_interval() = K + 1, so the total
/// variation distance between Δ' and Δ is P(Δ > K) ≤ ε (returned by `tail_mass()`); (iii)
/// mean_interval() = Σ_{k=0}^{K} P(Δ > k) is the exact mean of Δ', below the untruncated mean by
/// Σ_{k>K} P(Δ > k) (for P(Δ > k) ~ k^{−α}, α > 1, about K·ε/(α − 1)); rate() = 1/mean_interval(), so
/// every member agrees with every other exactly (what `sample_stationary_phase` needs). P(Δ > k) is
/// D's survival if it has one, the running hazard product if hazard-defined, else 1 − Σ_{j≤k} pmf(j)
/// summed with compensation (absolute error near 1e-16 per term, so ε much below 1e-13 needs a
/// survival member).
template <class D>
class law {
  static_assert(detail::defines_pmf<D> || detail::defines_hazard<D>,
                "lans::renewal::law<D>: D must define `double pmf(int k) const` (P(interval = k)) or "
                "`double hazard(int k) const` (p(k) of Eq. 2)");
  static_assert(std::copy_constructible<D>, "lans::renewal::law<D>: D must be copy-constructible");

 public:
  /// @brief Builds the tables from `definition`; throws `std::invalid_argument` naming the member and
  /// value for a negative or non-finite pmf, a hazard outside [0, 1], mass that does not sum to 1, or
  /// options out of range.
  explicit law(D definition, law_options options = {})
      : t_(std::make_shared<const detail::law_tables>(build(definition, options))),
        def_(std::move(definition)) {}
  /// @brief Default-constructs the description.
  law() requires std::default_initializable<D> : law(D{}) {}

  /// @brief p(k) = P(Δ = k) / P(Δ ≥ k); D's value when hazard-defined.
  [[nodiscard]] double hazard(int k) const noexcept {
    if (k < 1) return 0.0;
    return k <= size() ? t_->hazard[idx(k)] : 1.0;
  }
  /// @brief P(Δ = k); D's value when pmf-defined.
  [[nodiscard]] double pmf(int k) const noexcept { return (k >= 1 && k <= size()) ? t_->pmf[idx(k)] : 0.0; }
  /// @brief P(Δ > k).
  [[nodiscard]] double survival(int k) const noexcept {
    if (k < 1) return 1.0;
    return k <= size() ? t_->survival[idx(k)] : 0.0;
  }
  /// @brief μ = Σ k P(Δ = k) over the table (exact for bounded support; the capped law's mean otherwise).
  [[nodiscard]] double mean_interval() const noexcept { return t_->mean; }
  /// @brief λ = 1/μ.
  [[nodiscard]] double rate() const noexcept { return 1.0 / t_->mean; }
  /// @brief The support bound B, or K + 1 for a capped unbounded law.
  [[nodiscard]] int max_interval() const noexcept { return size(); }
  /// @brief Inverse-CDF draw: one uniform, a binary search, no allocation.
  template <class G>
  [[nodiscard]] int sample_interval(G& g) const {
    const double u = lans::random::uniform01(g);
    const auto it = std::upper_bound(t_->cdf.begin(), t_->cdf.end(), u);
    return static_cast<int>(it - t_->cdf.begin()) + 1;
  }

  /// @brief P(Δ > K): the mass moved onto K + 1 by the cap (0 for bounded support).
  [[nodiscard]] double tail_mass() const noexcept { return t_->tail_mass; }
  /// @brief Whether the support was unbounded and capped at K + 1.
  [[nodiscard]] bool capped() const noexcept { return t_->capped; }
  /// @brief The user's description.
  [[nodiscard]] const D& definition() const noexcept { return def_; }

 private:
  static constexpr const char* where = "lans::renewal::law";
  [[nodiscard]] int size() const noexcept { return static_cast<int>(t_->pmf.size()); }
  static std::size_t idx(int k) noexcept { return static_cast<std::size_t>(k - 1); }

  static int support_bound(const D& d, const law_options& o) {
    if (o.support < 0) throw_invalid(where, "options.support", o.support, "must be non-negative");
    int bound = o.support;
    if constexpr (detail::defines_max_interval<D>) {
      const int own = d.max_interval();
      if (own < 0) throw_invalid(where, "max_interval()", own, "must be non-negative (0: unbounded)");
      if (bound > 0 && own > 0 && own != bound) {
        throw_invalid(where, "options.support", bound,
                      "disagrees with the description's max_interval() = " + std::to_string(own));
      }
      if (bound == 0) bound = own;
    }
    return bound;
  }

  static double checked_pmf(const D& d, int k) {
    const double p = d.pmf(k);
    if (!std::isfinite(p) || p < 0.0) {
      throw_invalid(where, "pmf(" + std::to_string(k) + ")", p, "must be finite and non-negative");
    }
    return p;
  }
  static double checked_hazard(const D& d, int k) {
    const double h = d.hazard(k);
    if (!(h >= 0.0 && h <= 1.0))
      throw_invalid(where, "hazard(" + std::to_string(k) + ")", h, "must lie in [0, 1]");
    return h;
  }

  static detail::law_tables build(const D& d, const law_options& o) {
    const int bound = support_bound(d, o);
    if (bound == 0) {
      if (!(o.tail > 0.0 && o.tail < 1.0)) throw_invalid(where, "options.tail", o.tail, "must lie in (0, 1)");
      if (o.max_table < 1) throw_invalid(where, "options.max_table", o.max_table, "must be at least 1");
    }
    const int limit = bound > 0 ? bound : o.max_table;
    detail::law_tables t;
    std::vector<double>& p = t.pmf;
    // Own hazards when hazard-defined; the running product is then P(Δ > k) with no cancellation.
    std::vector<double> own_hazard, own_survival;
    double tail = 1.0;  // P(Δ > k) after the loop's k
    detail::compensated_sum cdf;
    int k = 1;
    for (;; ++k) {
      if constexpr (detail::defines_pmf<D>) {
        p.push_back(checked_pmf(d, k));
        cdf.add(p.back());
        if constexpr (detail::defines_survival<D>) {
          tail = d.survival(k);
          if (!(tail >= 0.0 && tail <= 1.0)) {
            throw_invalid(where, "survival(" + std::to_string(k) + ")", tail, "must lie in [0, 1]");
          }
        } else {
          tail = 1.0 - cdf.value();
        }
      } else {
        const double h = checked_hazard(d, k);
        own_hazard.push_back(h);
        p.push_back(h * tail);
        tail *= 1.0 - h;
        own_survival.push_back(tail);
        cdf.add(p.back());
      }
      if (bound > 0 ? k >= bound : tail <= o.tail) break;
      if (k >= limit) {
        throw_invalid(where, "survival(" + std::to_string(k) + ")", tail,
                      "is still above options.tail = " + lans::detail::format_value(o.tail) +
                          " at options.max_table; raise max_table or tail, or give the support bound");
      }
    }
    const int n = k;
    if (bound > 0) {
      // Exact support: what D leaves beyond the bound must be rounding, not a mass the table would drop.
      const double mass = cdf.value();
      if (std::abs(mass - 1.0) > 1e-9) {
        throw_invalid(where, "sum of pmf(1 … " + std::to_string(bound) + ")", mass,
                      "must equal 1 within 1e-9 for a support bounded by " + std::to_string(bound));
      }
      // A hazard-defined bound B takes all of P(Δ ≥ B), so that hazard(B) = 1 and survival(B) = 0 agree.
      if constexpr (!detail::defines_pmf<D>)
        p.back() = n >= 2 ? own_survival[static_cast<std::size_t>(n - 2)] : 1.0;
    } else {
      if (tail < -1e-9) throw_invalid(where, "sum of pmf", 1.0 - tail, "must not exceed 1 (beyond 1e-9)");
      // Cap: Δ' = min(Δ, K + 1) keeps D's values up to K and moves P(Δ > K) onto K + 1.
      tail = std::max(tail, 0.0);
      t.tail_mass = tail;
      t.capped = true;
      p.push_back(tail);
    }
    const std::size_t size = p.size();
    t.survival.assign(size, 0.0);
    t.hazard.assign(size, 1.0);
    t.cdf.assign(size, 0.0);
    // Survival from the tail up (from P(Δ > K) when capped) avoids the 1 − cdf cancellation.
    double above = 0.0;
    for (std::size_t i = size; i-- > 0;) {
      t.survival[i] = above;
      above += p[i];
    }
    if constexpr (!detail::defines_pmf<D>) {
      // Hazard-defined: the running product is D's own survival, more accurate than the tail sums.
      for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) t.survival[i] = own_survival[i];
      if (bound > 0) t.survival[size - 1] = 0.0;
    }
    double alive = 1.0, acc = 0.0;
    detail::compensated_sum mean;
    for (std::size_t i = 0; i < size; ++i) {
      if constexpr (detail::defines_pmf<D>) {
        t.hazard[i] = alive > 0.0 ? std::min(1.0, p[i] / alive) : 1.0;
      } else {
        t.hazard[i] = i < own_hazard.size() ? own_hazard[i] : 1.0;
      }
      alive = t.survival[i];
      acc += p[i];
      t.cdf[i] = acc;
      mean.add(static_cast<double>(i + 1) * p[i]);
    }
    // Normalisation errors of order 1e-16 must not leave a sliver of probability unsampled.
    t.cdf[size - 1] = 1.0;
    if (bound > 0) {
      // The bound takes exactly what is left, so that survival(B) = 0 and hazard(B) = 1 agree with pmf.
      t.hazard[size - 1] = 1.0;
    }
    t.mean = mean.value();
    return t;
  }

  // Tables first: they are built from the constructor's argument before it moves into def_.
  std::shared_ptr<const detail::law_tables> t_;
  D def_;
};

/// @brief A law from a pmf callable `f(k)` = P(Δ = k), k ≥ 1; see `law` for bounded vs capped support.
template <class F>
[[nodiscard]] law<detail::pmf_function<F>> from_pmf(F f, law_options options = {}) {
  static_assert(std::is_invocable_r_v<double, const F&, int>,
                "lans::renewal::from_pmf: f must be callable as f(int k) and return P(interval = k)");
  return law<detail::pmf_function<F>>(detail::pmf_function<F>{std::move(f)}, options);
}

/// @brief A law from a hazard callable `h(k)` = p(k) of Eq. 2; pmf by the product form of Eq. 11.
template <class F>
[[nodiscard]] law<detail::hazard_function<F>> from_hazard(F h, law_options options = {}) {
  static_assert(std::is_invocable_r_v<double, const F&, int>,
                "lans::renewal::from_hazard: h must be callable as h(int k) and return p(k) in [0, 1]");
  return law<detail::hazard_function<F>>(detail::hazard_function<F>{std::move(h)}, options);
}

}  // namespace lans::renewal
