/// @file verify.hpp
/// @brief Checks that a hand-written renewal law's seven members agree with one another.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "lans/core/error.hpp"
#include "lans/core/random.hpp"
#include "lans/renewal/law.hpp"
#include "lans/renewal/renewal_concepts.hpp"

namespace lans::renewal {

/// @brief Tolerances and scan length of `check_law` / `verify_law`.
struct law_check_options {
  double tolerance = 1e-9;       ///< absolute tolerance on probabilities (sums, survival, Eq. 11)
  double mean_tolerance = 1e-7;  ///< relative tolerance of mean_interval() and of rate()·mean_interval() = 1
  double tail = 1e-12;           ///< unbounded support: scan at least until P(Δ > k) ≤ tail
  int max_k = 1 << 22;           ///< longest scan of an unbounded law
  int samples = 0;               ///< > 0: also test that many sample_interval draws against pmf
  std::uint64_t seed = 1;        ///< seed of the sampling test's generator (fixed: the test is reproducible)
};

/// @brief One disagreement: `member` (with its argument) returned `value`, which fails `requirement`.
struct law_mismatch {
  std::string member;       ///< e.g. "rate()" or "survival(7)"
  double value = 0.0;       ///< what the member returned
  double expected = 0.0;    ///< what the other members imply
  std::string requirement;  ///< why `value` is wrong, naming `expected`

  /// @brief "<member> = <value> <requirement>", the format of `lans::throw_invalid`.
  [[nodiscard]] std::string message() const {
    return member + " = " + lans::detail::format_value(value) + " " + requirement;
  }
};

/// @brief What `check_law` found: the first disagreement of each kind, and how far it looked.
struct law_report {
  std::vector<law_mismatch> mismatches;  ///< empty when every member agrees
  int scanned_to = 0;                    ///< the largest k at which pmf/survival/hazard were compared

  /// @brief True when nothing disagreed.
  [[nodiscard]] bool ok() const noexcept { return mismatches.empty(); }
  /// @brief Every mismatch message, separated by "; ".
  [[nodiscard]] std::string summary() const {
    std::string s;
    for (const auto& m : mismatches) s.append(s.empty() ? "" : "; ").append(m.message());
    return s;
  }
};

namespace detail {

// Wilson–Hilferty χ² quantile at p ≈ 1e-6: a correct sampler fails once in a million seeds.
inline double chi2_threshold_1e6(int dof) {
  const double z = 4.753;
  const double a = 2.0 / (9.0 * dof);
  return dof * std::pow(1.0 - a + z * std::sqrt(a), 3.0);
}

class mismatch_log {
 public:
  explicit mismatch_log(law_report& r) : r_(r) {}
  // Keeps the first mismatch of each kind: one wrong member usually disagrees at every k.
  void add(const std::string& kind, std::string member, double value, double expected, std::string why) {
    if (std::find(kinds_.begin(), kinds_.end(), kind) != kinds_.end()) return;
    kinds_.push_back(kind);
    r_.mismatches.push_back({std::move(member), value, expected, std::move(why)});
  }

 private:
  law_report& r_;
  std::vector<std::string> kinds_;
};

inline std::string at(const char* member, int k) {
  return std::string(member) + "(" + std::to_string(k) + ")";
}
inline std::string within(double expected, double tol) {
  return lans::detail::format_value(expected) + " (tolerance " + lans::detail::format_value(tol) + ")";
}

}  // namespace detail

/// @brief Compares every member of `r` with what the others imply and returns the disagreements.
///
/// Checked for k = 1 … K (K = max_interval() when bounded; otherwise the first k with P(Δ > k) ≤
/// `tail` and (k + 1)·P(Δ > k) ≤ mean_tolerance·μ, at most `max_k`): pmf(k) ≥ 0; hazard(k) ∈ [0, 1];
/// survival(k) = survival(k − 1) − pmf(k) and = 1 − Σ_{j≤k} pmf(j); the product form of Eq. 11,
/// pmf(k) = hazard(k) ∏_{j<k} (1 − hazard(j)) (docs/paper-readings.md §1); Σ pmf + P(Δ > K) = 1. Then
/// mean_interval() against Σ_{k=0}^{K} P(Δ > k) (an unbounded law may exceed that by the unscanned
/// tail, taken to be at most (K + 1)·P(Δ > K), true for tails decaying at least like k⁻²),
/// rate()·mean_interval() = 1, max_interval() bounds the support (pmf and survival vanish past it);
/// with `samples` > 0 a Pearson χ² test of that many draws (seed `seed`) against pmf, bins of
/// expected count ≥ 20, the rest pooled, rejected at p ≈ 1e-6.
template <RenewalProcess R>
[[nodiscard]] law_report check_law(const R& r, const law_check_options& o = {}) {
  constexpr const char* where = "lans::renewal::check_law";
  require_positive(where, "options.tolerance", o.tolerance);
  require_positive(where, "options.mean_tolerance", o.mean_tolerance);
  require_in_open_closed(where, "options.tail", o.tail, 0.0, 1.0);
  if (o.max_k < 1) throw_invalid(where, "options.max_k", o.max_k, "must be at least 1");
  if (o.samples < 0) throw_invalid(where, "options.samples", o.samples, "must be non-negative");

  law_report report;
  detail::mismatch_log log(report);
  const double tol = o.tolerance;
  const int bound = r.max_interval();
  const double mean = r.mean_interval();
  const double rate = r.rate();
  if (bound < 0) log.add("max", "max_interval()", bound, 0, "must be non-negative (0: unbounded)");
  if (!(mean >= 1.0) || !std::isfinite(mean))
    log.add("mean>=1", "mean_interval()", mean, 1, "must be finite and ≥ 1");
  if (!(std::abs(rate * mean - 1.0) <= o.mean_tolerance)) {
    log.add(
        "rate", "rate()", rate, 1.0 / mean,
        "disagrees with 1/mean_interval() = " + detail::within(1.0 / mean, o.mean_tolerance) + " relative");
  }
  const double s0 = r.survival(0);
  if (!(std::abs(s0 - 1.0) <= tol)) log.add("survival(0)", "survival(0)", s0, 1, "must be 1");

  detail::compensated_sum cdf, mean_sum, first_moment;
  mean_sum.add(1.0);  // P(Δ > 0)
  double previous = 1.0, alive = 1.0, s = 1.0;
  int k = 1;
  for (;; ++k) {
    const double p = r.pmf(k), h = r.hazard(k);
    s = r.survival(k);
    cdf.add(p);
    first_moment.add(k * p);
    if (!(p >= 0.0) || !std::isfinite(p))
      log.add("pmf>=0", detail::at("pmf", k), p, 0, "must be finite and ≥ 0");
    if (!(h >= 0.0 && h <= 1.0)) log.add("hazard01", detail::at("hazard", k), h, 0, "must lie in [0, 1]");
    if (!(std::abs(s - (previous - p)) <= tol)) {
      log.add("survival-step", detail::at("survival", k), s, previous - p,
              "disagrees with survival(k − 1) − pmf(k) = " + detail::within(previous - p, tol));
    }
    if (!(std::abs(s - (1.0 - cdf.value())) <= tol)) {
      log.add("survival-sum", detail::at("survival", k), s, 1.0 - cdf.value(),
              "disagrees with 1 − Σ_{j≤k} pmf(j) = " + detail::within(1.0 - cdf.value(), tol));
    }
    // Eq. 11 in the product form of docs/paper-readings.md §1.
    if (!(std::abs(p - h * alive) <= tol)) {
      log.add("eq11", detail::at("pmf", k), p, h * alive,
              "disagrees with hazard(k)·∏_{j<k}(1 − hazard(j)) = " + detail::within(h * alive, tol) +
                  " (Eq. 11)");
    }
    alive *= 1.0 - h;
    previous = s;
    if (bound > 0) {
      if (k >= bound) break;
    } else {
      mean_sum.add(s);
      if (s <= o.tail && (k + 1.0) * s <= o.mean_tolerance * mean_sum.value()) break;
    }
    if (k >= o.max_k) {
      log.add("scan", detail::at("survival", k), s, o.tail,
              "is still above options.tail = " + lans::detail::format_value(o.tail) + " at options.max_k");
      break;
    }
  }
  report.scanned_to = k;
  const double total = cdf.value() + std::max(s, 0.0);
  if (!(std::abs(total - 1.0) <= tol)) {
    log.add("sum", "Σ pmf(k) + survival(K)", total, 1, "must equal 1 " + detail::within(1.0, tol));
  }
  if (bound > 0) {
    const double m = first_moment.value();
    if (!(std::abs(mean - m) <= o.mean_tolerance * m)) {
      log.add("mean", "mean_interval()", mean, m,
              "disagrees with Σ k·pmf(k) = " + detail::within(m, o.mean_tolerance) + " relative");
    }
    // max_interval() must bound the support; it need not be attained (a mass can underflow to 0).
    for (int j = bound; j <= bound + 2; ++j) {
      if (!(std::abs(r.survival(j)) <= tol)) {
        log.add("bound-s", detail::at("survival", j), r.survival(j), 0,
                "must vanish at and past max_interval() = " + std::to_string(bound));
      }
      if (j > bound && r.pmf(j) != 0.0) {
        log.add("bound-p", detail::at("pmf", j), r.pmf(j), 0,
                "must be 0 past max_interval() = " + std::to_string(bound));
      }
    }
  } else {
    const double lower = mean_sum.value();
    const double upper = lower + (k + 1.0) * std::max(s, 0.0);
    if (!(mean >= lower * (1.0 - o.mean_tolerance) && mean <= upper * (1.0 + o.mean_tolerance))) {
      log.add("mean", "mean_interval()", mean, lower,
              "disagrees with Σ_{k≥0} survival(k) ∈ [" + lans::detail::format_value(lower) + ", " +
                  lans::detail::format_value(upper) + "] (relative tolerance " +
                  lans::detail::format_value(o.mean_tolerance) + ")");
    }
  }

  if (o.samples > 0) {
    lans::rng g(o.seed);
    const int kmax = k;
    std::vector<double> counts(static_cast<std::size_t>(kmax) + 2, 0.0);
    for (int i = 0; i < o.samples; ++i) {
      const int d = r.sample_interval(g);
      if (d < 1 || (bound > 0 && d > bound)) {
        log.add("draw", "sample_interval()", d, bound, "lies outside the support [1, max_interval()]");
        continue;
      }
      counts[static_cast<std::size_t>(std::min(d, kmax + 1))] += 1.0;
    }
    double chi2 = 0.0, pooled_obs = 0.0, pooled_exp = 0.0;
    int bins = 0;
    for (int j = 1; j <= kmax + 1; ++j) {
      const double e = o.samples * (j <= kmax ? r.pmf(j) : std::max(r.survival(kmax), 0.0));
      const double obs = counts[static_cast<std::size_t>(j)];
      if (e >= 20.0) {
        chi2 += (obs - e) * (obs - e) / e;
        ++bins;
      } else {
        pooled_obs += obs;
        pooled_exp += e;
      }
    }
    if (pooled_obs > 0.0 || pooled_exp > 0.0) {
      chi2 += (pooled_obs - pooled_exp) * (pooled_obs - pooled_exp) / std::max(pooled_exp, 1.0);
      ++bins;
    }
    const double threshold = detail::chi2_threshold_1e6(std::max(1, bins - 1));
    if (!(chi2 < threshold)) {
      log.add("histogram", "sample_interval() histogram χ²", chi2, threshold,
              "exceeds the p ≈ 1e-6 threshold " + lans::detail::format_value(threshold) + " for " +
                  std::to_string(o.samples) + " draws against pmf (seed " + std::to_string(o.seed) + ")");
    }
  }
  return report;
}

/// @brief Throws `std::invalid_argument("lans::renewal::verify_law: <member> = <value> <requirement>")`
/// for the first disagreement `check_law` finds (the others appended), else returns.
template <RenewalProcess R>
void verify_law(const R& r, const law_check_options& o = {}) {
  const law_report report = check_law(r, o);
  if (!report.ok()) throw std::invalid_argument("lans::renewal::verify_law: " + report.summary());
}

}  // namespace lans::renewal
