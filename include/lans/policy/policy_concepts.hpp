/// @file policy_concepts.hpp
/// @brief The `SavableActor` concept: what a policy file can hold.
#pragma once

#include <concepts>

#include "lans/acting/policy_concepts.hpp"
#include "lans/nn/network_concepts.hpp"
#include "lans/nn/types.hpp"

namespace lans {

// clang-format off
/// @brief An actor a policy file holds: a `DeterministicPolicy` that is an `nn::Network` (its shape and
/// parameters are what is saved), built from its input and action sizes (`Actor(obs_dim, act_dim)`,
/// parameters then overwritten by a load), and saying those sizes (`obs_dim()`, `act_dim()`).
///
/// Satisfied by `lans::nn::actor` of any spec and scalar.
template <class A>
concept SavableActor = DeterministicPolicy<A> && nn::Network<A> &&
                       std::constructible_from<A, nn::index, nn::index> && requires(const A& a) {
  { a.obs_dim() } -> std::convertible_to<nn::index>;
  { a.act_dim() } -> std::convertible_to<nn::index>;
};
// clang-format on

}  // namespace lans
