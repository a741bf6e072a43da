/// @file policy_concepts.hpp
/// @brief The `DeterministicPolicy` and `StochasticPolicy` concepts: a recurrent policy that acts one
/// step at a time from its own carried state.
#pragma once

#include <concepts>

#include <Eigen/Core>

#include "lans/core/random.hpp"

namespace lans {

// clang-format 14 splits a compound requirement over lines; these concepts are formatted by hand.
// clang-format off
/// @brief A recurrent policy acting deterministically: `make_step_state()` (hidden state zero),
/// `state.reset()` at an episode start and `act_deterministic(x, state)` mapping an input column to an
/// action column in [−1, 1]^|A|.
///
/// Satisfied by `lans::nn::actor` and by user types with the same members (`scalar` and `step_state`
/// types).
template <class P>
concept DeterministicPolicy =
    requires(const P& p, typename P::step_state& s,
             const Eigen::Matrix<typename P::scalar, Eigen::Dynamic, Eigen::Dynamic>& x) {
  typename P::scalar;
  { p.make_step_state() } -> std::same_as<typename P::step_state>;
  s.reset();
  { p.act_deterministic(x, s) } -> std::convertible_to<Eigen::Matrix<typename P::scalar, Eigen::Dynamic, Eigen::Dynamic>>;
};

/// @brief A `DeterministicPolicy` that also samples: `act(x, state, g)` draws its action from `g`.
///
/// Satisfied by `lans::nn::actor`.
template <class P>
concept StochasticPolicy =
    DeterministicPolicy<P> && requires(const P& p, typename P::step_state& s, rng& g,
                                       const Eigen::Matrix<typename P::scalar, Eigen::Dynamic, Eigen::Dynamic>& x) {
  { p.act(x, s, g) } -> std::convertible_to<Eigen::Matrix<typename P::scalar, Eigen::Dynamic, Eigen::Dynamic>>;
};
// clang-format on

}  // namespace lans
