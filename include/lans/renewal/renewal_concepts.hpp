/// @file renewal_concepts.hpp
/// @brief The `RenewalProcess` concept: a channel's discrete-time signal renewal process (Def. 2, App. A.1).
#pragma once

#include <concepts>

#include "lans/core/random.hpp"

namespace lans {

/// @brief A discrete-time renewal process of sensor readings: hazard, interval law, exact rate, sampling.
///
/// With Δ ≥ 1 the number of steps between two readings: `hazard(k)` is p(k) of Eq. 2, the probability
/// of a reading after k steps without one; `pmf(k)` = P(Δ = k) = p(k) ∏_{j<k}(1 − p(j)) (product form
/// of Eq. 11, docs/paper-readings.md §1); `survival(k)` = P(Δ > k); `mean_interval()` = μ and `rate()` = λ =
/// 1/μ, both exact; `max_interval()` the largest possible Δ, or 0 when unbounded; `sample_interval(g)` draws
/// Δ from the caller's generator. Satisfied by every type in `lans::renewal` (bernoulli, periodic,
/// discrete_gamma, empirical, thinned, always, any_process) and by user types with these members.
template <class R>
concept RenewalProcess = std::copy_constructible<R> && requires(const R& r, int k, rng& g) {
  { r.hazard(k) } -> std::convertible_to<double>;
  { r.pmf(k) } -> std::convertible_to<double>;
  { r.survival(k) } -> std::convertible_to<double>;
  { r.mean_interval() } -> std::convertible_to<double>;
  { r.rate() } -> std::convertible_to<double>;
  { r.max_interval() } -> std::convertible_to<int>;
  { r.sample_interval(g) } -> std::convertible_to<int>;
};

}  // namespace lans
