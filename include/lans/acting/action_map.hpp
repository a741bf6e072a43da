/// @file action_map.hpp
/// @brief From the policy's [−1, 1] action space to an AMDP's action box.
#pragma once

#include <Eigen/Core>

#include "lans/amdp/amdp_concepts.hpp"

namespace lans {

/// @brief Maps a network action in [−1, 1]^|A| to `amdp`'s box [low, high], affinely per coordinate
/// (the replay stores the network-space action).
template <AsyncMdp A, class Derived>
[[nodiscard]] typename A::action_type to_env_action(const Eigen::MatrixBase<Derived>& a, const A& amdp) {
  using S = typename A::scalar_type;
  const auto lo = amdp.action_low(), hi = amdp.action_high();
  typename A::action_type u;
  for (int j = 0; j < A::action_dim; ++j) u[j] = lo[j] + (S(a(j)) + S(1)) * S(0.5) * (hi[j] - lo[j]);
  return u;
}

}  // namespace lans
