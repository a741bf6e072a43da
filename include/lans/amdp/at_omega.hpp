/// @file at_omega.hpp
/// @brief The noise family A[ω] (Eq. 4, 5): ω of an AMDP, and A[ω] for ω ≤ ω̃ by thinning.
#pragma once

#include <algorithm>
#include <concepts>

#include "lans/amdp/amdp_concepts.hpp"
#include "lans/amdp/async_env.hpp"
#include "lans/core/error.hpp"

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
                  "exceeds the target's omega = " + detail::format_significant(omega_target, 4) +
                      ": noisier-than-target only (docs/paper-readings.md §6)");
  }
  if (!(omega > 0.0)) throw_invalid(where, "omega", omega, "must be positive (omega = 0 is never observed)");
  return std::min(1.0, omega / omega_target);
}

// clang-format off
/// @brief An `AsyncMdp` whose renewal processes can be thinned: `thinned(c)` returns the same AMDP with
/// every channel's readings kept with probability c ∈ (0, 1] independently, an `AsyncMdp` with the same
/// observation type whose ω is c·ω (Eq. 5). What `at_omega` needs.
///
/// Satisfied by every `lans::async_env` (its renewal types wrapped in `renewal::thinned`) and by user
/// AMDPs with such a member.
template <class A>
concept ThinnableAsyncMdp = AsyncMdp<A> && requires(const A& a, double c) {
  { a.thinned(c) } -> AsyncMdp;
  requires std::same_as<typename decltype(a.thinned(c))::observation_type, typename A::observation_type>;
};
// clang-format on

/// @brief A[ω] (Eq. 5): the same AMDP with every channel thinned by c = ω/ω̃, so each λ_i becomes c·λ_i
/// and the result has exactly ω. Throws `std::invalid_argument` naming ω unless 0 < ω ≤ ω̃.
template <ThinnableAsyncMdp A>
[[nodiscard]] auto at_omega(const A& amdp, double omega) {
  return amdp.thinned(thinning_for_omega(amdp.omega(), omega));
}

}  // namespace lans
