/// @file at_omega.hpp
/// @brief The noise family A[ω] (Eq. 4, 5): ω of an AMDP, and A[ω] for ω ≤ ω̃ by thinning.
#pragma once

#include <array>
#include <cstddef>
#include <tuple>
#include <utility>

#include "lans/amdp/amdp_concepts.hpp"
#include "lans/amdp/async_env.hpp"
#include "lans/core/error.hpp"
#include "lans/renewal/thinned.hpp"

namespace lans {

/// @brief ω = (1/n) Σ λ_i (Eq. 4), exact.
template <AsyncMdp A>
[[nodiscard]] double omega(const A& amdp) {
  return amdp.omega();
}

/// @brief The keep-probability c = ω/ω̃ that realises A[ω] from an AMDP with ω̃ (Eq. 5); throws
/// `std::invalid_argument` unless 0 < ω ≤ ω̃ ≤ 1 (ω > ω̃ cannot be simulated from recorded data).
[[nodiscard]] inline double thinning_for_omega(double omega_target, double omega) {
  constexpr const char* where = "lans::at_omega";
  require_in_closed(where, "omega", omega, 0.0, 1.0);
  if (omega > omega_target * (1.0 + 1e-12)) {
    throw_invalid(where, "omega", omega,
                  "exceeds the target's omega = " + detail::format_value(omega_target) +
                      ": noisier-than-target only (docs/paper-readings.md §6)");
  }
  if (!(omega > 0.0)) throw_invalid(where, "omega", omega, "must be positive (omega = 0 is never observed)");
  return std::min(1.0, omega / omega_target);
}

/// @brief A[ω] (Eq. 5): the same AMDP with every channel thinned by c = ω/ω̃, so each λ_i becomes c·λ_i
/// and the result has exactly ω.
template <class Env, class R, int K>
[[nodiscard]] auto at_omega(const async_env<Env, R, K>& amdp, double omega) {
  const double c = thinning_for_omega(amdp.omega(), omega);
  const auto& procs = amdp.renewals();
  constexpr std::size_t n = static_cast<std::size_t>(async_env<Env, R, K>::n_channels);
  if constexpr (is_per_channel_v<R>) {
    return [&]<std::size_t... I>(std::index_sequence<I...>) {
      using thinned_set =
          per_channel<renewal::thinned<std::tuple_element_t<I, std::decay_t<decltype(procs)>>>...>;
      return async_env<Env, thinned_set, K>(
          amdp.env(), thinned_set(renewal::thinned(std::get<I>(procs), c)...), amdp.options());
    }
    (std::make_index_sequence<n>{});
  } else {
    return [&]<std::size_t... I>(std::index_sequence<I...>) {
      std::array<renewal::thinned<R>, n> thin{renewal::thinned<R>(procs[I], c)...};
      return async_env<Env, renewal::thinned<R>, K>(amdp.env(), std::move(thin), amdp.options());
    }
    (std::make_index_sequence<n>{});
  }
}

}  // namespace lans
