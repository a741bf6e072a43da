/// @file environment_concepts.hpp
/// @brief The `Environment` concept: a fully observed MDP over a signaled state space.
#pragma once

#include <concepts>
#include <type_traits>

#include <Eigen/Core>

#include "lans/core/random.hpp"
#include "lans/env/step_result.hpp"
#include "lans/space/space_concepts.hpp"

namespace lans {

// clang-format 14 misparses requires-expressions (a `>` read as a template bracket, a compound
// requirement split over lines); these concepts are formatted by hand.
// clang-format off
/// @brief A fully observed MDP with a signaled state space and a box action space.
///
/// Requirements: `scalar_type` (float or double), `space_type` (a SignaledSpace),
/// `static constexpr int action_dim`, `state_type`/`action_type` the fixed-size Eigen column
/// vectors of those dimensions, `reset(lans::rng&) -> state_type`,
/// `step(const action_type&) -> step_result<scalar_type, space_type::dim>`, and
/// `action_low()`/`action_high()` bounds. The environment reports its own time limit through
/// `truncated`. Satisfied by `lans::point_mass`, the MuJoCo tasks in `examples/mujoco`, and any
/// user type with these members.
template <class E>
concept Environment = requires {
  typename E::scalar_type;
  typename E::space_type;
  typename E::state_type;
  typename E::action_type;
  { E::action_dim } -> std::convertible_to<int>;
  requires std::floating_point<typename E::scalar_type>;
  requires SignaledSpace<typename E::space_type>;
  requires E::action_dim > 0;
  requires std::same_as<typename E::state_type,
                        Eigen::Matrix<typename E::scalar_type, E::space_type::dim, 1>>;
  requires std::same_as<typename E::action_type, Eigen::Matrix<typename E::scalar_type, E::action_dim, 1>>;
} && requires(E& e, const E& ce, rng& g, const typename E::action_type& a) {
  { e.reset(g) } -> std::same_as<typename E::state_type>;
  { e.step(a) } -> std::same_as<step_result<typename E::scalar_type, E::space_type::dim>>;
  { ce.action_low() } -> std::convertible_to<typename E::action_type>;
  { ce.action_high() } -> std::convertible_to<typename E::action_type>;
};
// clang-format on

/// @brief Scalar type of an environment.
template <Environment E>
using env_scalar_t = typename E::scalar_type;
/// @brief Dimension of the flat state vector.
template <Environment E>
inline constexpr int env_state_dim_v = E::space_type::dim;
/// @brief Number of channels.
template <Environment E>
inline constexpr int env_channels_v = E::space_type::n_channels;

}  // namespace lans
