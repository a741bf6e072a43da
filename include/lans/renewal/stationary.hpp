/// @file stationary.hpp
/// @brief Product-form interval law (Eq. 11, docs/paper-readings.md §1) and the equilibrium start
/// (docs/paper-readings.md §3).
#pragma once

#include <string>
#include <utility>

#include "lans/core/error.hpp"
#include "lans/core/random.hpp"
#include "lans/renewal/renewal_concepts.hpp"

namespace lans::renewal {

/// @brief P(Δ = k) = p(k) ∏_{j<k} (1 − p(j)) computed from the hazard alone (corrected Eq. 11).
template <RenewalProcess R>
[[nodiscard]] double pmf_from_hazard(const R& r, int k) {
  if (k < 1) return 0.0;
  double alive = 1.0;
  for (int j = 1; j < k; ++j) alive *= 1.0 - r.hazard(j);
  return r.hazard(k) * alive;
}

/// @brief Age and residual life of a renewal process observed in equilibrium at time 0.
struct stationary_phase {
  int age;       ///< steps since the last reading at t = 0 (0: a reading at t = 0)
  int residual;  ///< steps from t = 0 to the next reading (≥ 1)
};

/// @brief Draws (age, residual) from the stationary joint law P(age = a, residual = j) = λ·P(Δ = a + j).
///
/// With this start P(reading at t) = λ for every t ≥ 0, not only as t → ∞ (Prop. 1). Both scans are
/// inverse CDFs, so they need rate() = 1/Σ_{a≥0} P(Δ > a) and Σ_{j≥1} P(Δ = a + j) = P(Δ > a). When a
/// scan runs out of support (survival or pmf reaches 0, max_interval() is passed, or 2²⁴ steps) with
/// its uniform still above the accumulated mass, a shortfall up to 1e-6 is rounding or a tabulated
/// tail (the draw takes the last step with positive mass) and a larger one throws
/// `std::invalid_argument` naming rate() or pmf() and the sums: a law whose rate() is too small would
/// otherwise return δ₀ = 2²⁴. A rate() too large is not detected here (it only distorts the age law);
/// `verify_law` catches both. Draws of a consistent law are exactly those of the plain scans.
template <RenewalProcess R, class G>
[[nodiscard]] stationary_phase sample_stationary_phase(const R& r, G& g) {
  constexpr const char* where = "lans::renewal::sample_stationary_phase";
  constexpr int guard = 1 << 24;
  constexpr double slack = 1e-6;
  const double lambda = r.rate();
  const int bound = r.max_interval();
  // Age marginal: P(age = a) = λ P(Δ > a); ages past the support have no mass.
  const double u = lans::random::uniform01(g);
  double acc = 0.0;
  int age = 0, last_alive = 0;
  for (;; ++age) {
    const double s = r.survival(age);
    acc += lambda * s;
    if (u < acc) break;
    if (s > 0.0) last_alive = age;
    if (!(s > 0.0) || (bound > 0 && age >= bound - 1) || age >= guard) {
      if (acc < 1.0 - slack) {
        throw_invalid(
            where, "rate()", lambda,
            "is inconsistent: rate()·Σ_{a≤" + std::to_string(age) + "} survival(a) = " +
                lans::detail::format_value(acc) + " < 1 with no support left (rate() must be " +
                "1/Σ_a survival(a) = 1/mean_interval(); check the law with lans::renewal::verify_law)");
      }
      age = last_alive;
      break;
    }
  }
  // Residual given age: P(Δ = a + j) / P(Δ > a), j ≥ 1.
  const double alive = r.survival(age);
  const double v = lans::random::uniform01(g) * alive;
  double acc2 = 0.0;
  int residual = 1, last_mass = 1;
  for (;; ++residual) {
    const double p = r.pmf(age + residual);
    acc2 += p;
    if (v < acc2) break;
    if (p > 0.0) last_mass = residual;
    if ((bound > 0 && age + residual >= bound) || residual >= guard) {
      if (acc2 < alive * (1.0 - slack)) {
        throw_invalid(where, "pmf()", acc2,
                      "summed over the intervals longer than age " + std::to_string(age) +
                          " disagrees with survival(age) = " + lans::detail::format_value(alive) +
                          " (check the law with lans::renewal::verify_law)");
      }
      residual = last_mass;
      break;
    }
  }
  return {age, residual};
}

}  // namespace lans::renewal
