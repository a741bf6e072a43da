/// @file stationary.hpp
/// @brief Product-form interval law (Eq. 11, NOTES item 1) and the equilibrium start (NOTES item 3).
#pragma once

#include <utility>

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
/// With this start P(reading at t) = λ for every t ≥ 0, not only as t → ∞ (Prop. 1).
template <RenewalProcess R, class G>
[[nodiscard]] stationary_phase sample_stationary_phase(const R& r, G& g) {
  const double lambda = r.rate();
  // Age marginal: P(age = a) = λ P(Δ > a); a guard bounds the scan for numerically tiny tails.
  const double u = lans::random::uniform01(g);
  double acc = 0.0;
  int age = 0;
  constexpr int guard = 1 << 24;
  for (;; ++age) {
    acc += lambda * r.survival(age);
    if (u < acc || age >= guard) break;
  }
  // Residual given age: P(Δ = a + j) / P(Δ > a), j ≥ 1.
  const double alive = r.survival(age);
  const double v = lans::random::uniform01(g) * alive;
  double acc2 = 0.0;
  int residual = 1;
  for (;; ++residual) {
    acc2 += r.pmf(age + residual);
    if (v < acc2 || residual >= guard) break;
  }
  return {age, residual};
}

}  // namespace lans::renewal
