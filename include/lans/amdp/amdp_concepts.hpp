/// @file amdp_concepts.hpp
/// @brief The `AsyncMdp` concept: what training, evaluation and the diagnostics use of an AMDP.
#pragma once

#include <concepts>

#include "lans/core/random.hpp"
#include "lans/data/input_encoding.hpp"
#include "lans/data/observation.hpp"
#include "lans/space/space_concepts.hpp"

namespace lans {

// clang-format 14 breaks the `} && requires(...)` of a conjunction of requirements.
// clang-format off
/// @brief An asynchronous MDP (Def. 2) as the learner sees it: observations with ⊥, δ and the last k
/// actions, exact ω, and a box action space.
///
/// Requires the types `scalar_type`, `space_type` (a SignaledSpace), `action_type`, `observation_type`
/// (the `async_observation` of the space, the action size and k) and `step_type` (with `observation`,
/// `reward`, `terminated`, `truncated`); the constants `action_dim` and `history` (k); `reset(lans::rng&)`
/// and `step(action)`, `observation()`, `omega()`, `start_mode()` (what channels show at t = 0),
/// `sample_interval(i, g)` (an interval of channel i's renewal process), `action_low()` and
/// `action_high()`: what producing observations needs. How observations become network inputs is the
/// policy's (`encoding_for<A>`, data/input_encoding.hpp, kept by the agent). Nothing else: a user type with these members can be
/// trained and evaluated. Satisfied by every `lans::async_env`, including the thinned A[ω] that
/// `lans::at_omega` returns.
template <class A>
concept AsyncMdp = requires {
  typename A::scalar_type;
  typename A::space_type;
  typename A::action_type;
  typename A::observation_type;
  typename A::step_type;
  { A::action_dim } -> std::convertible_to<int>;
  { A::history } -> std::convertible_to<int>;
  requires SignaledSpace<typename A::space_type>;
  requires std::same_as<typename A::observation_type,
                        async_observation<typename A::scalar_type, A::space_type::dim, A::space_type::n_channels,
                                          A::action_dim, A::history>>;
} && requires(A& a, const A& ca, rng& g, const typename A::action_type& u, const typename A::step_type& r) {
  { a.reset(g) } -> std::convertible_to<const typename A::observation_type&>;
  { a.step(u) } -> std::same_as<typename A::step_type>;
  { r.observation } -> std::convertible_to<const typename A::observation_type&>;
  { r.reward } -> std::convertible_to<double>;
  { r.terminated } -> std::convertible_to<bool>;
  { r.truncated } -> std::convertible_to<bool>;
  { ca.observation() } -> std::convertible_to<const typename A::observation_type&>;
  { ca.omega() } -> std::convertible_to<double>;
  { ca.start_mode() } -> std::convertible_to<episode_start>;
  { ca.sample_interval(0, g) } -> std::convertible_to<int>;
  { ca.action_low() } -> std::convertible_to<typename A::action_type>;
  { ca.action_high() } -> std::convertible_to<typename A::action_type>;
};
// clang-format on

}  // namespace lans
