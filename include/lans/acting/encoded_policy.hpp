/// @file encoded_policy.hpp
/// @brief A policy together with the input encoding it was trained with: what acts on an AMDP's
/// observations (collecting, evaluating, the diagnostics, a deployment).
#pragma once

#include <concepts>
#include <utility>

#include "lans/acting/policy_concepts.hpp"
#include "lans/amdp/amdp_concepts.hpp"
#include "lans/data/input_layout.hpp"

namespace lans {

/// @brief A recurrent policy (`DeterministicPolicy`, e.g. `nn::actor`) and its `input_encoding`: the
/// policy owns its input, so anything that acts on an AMDP's observations encodes them with the
/// policy's encoding, never with one of the AMDP's.
///
/// Holds the actor by reference (it must outlive this view) and the encoding by value.
template <DeterministicPolicy Actor, class Encoding>
class encoded_policy {
 public:
  using actor_type = Actor;                                ///< the networks
  using encoding_type = Encoding;                          ///< observation → network input
  using scalar = typename Actor::scalar;                   ///< the actor's scalar
  using step_state = typename Actor::step_state;           ///< carried hidden state
  static constexpr int input_dim = Encoding::dim;          ///< network input size
  static constexpr int action_dim = Encoding::action_dim;  ///< |A|

  /// @brief `actor` reading inputs laid out by `encoding`.
  encoded_policy(const Actor& actor, Encoding encoding) : actor_(&actor), encoding_(std::move(encoding)) {}

  /// @brief The actor.
  [[nodiscard]] const Actor& actor() const noexcept { return *actor_; }
  /// @brief The encoding.
  [[nodiscard]] const Encoding& encoding() const noexcept { return encoding_; }
  /// @brief The run-time description of the input.
  [[nodiscard]] input_layout layout() const { return encoding_.layout(); }

 private:
  const Actor* actor_;
  Encoding encoding_;
};

/// @brief `actor` with the encoding of AMDP `A` rebuilt from `layout` (the one the policy was trained
/// with, e.g. `agent::layout()` after `load_agent`); throws `std::invalid_argument` naming the first
/// difference when the policy reads another shape of input than `A` produces.
template <AsyncMdp A, DeterministicPolicy Actor>
[[nodiscard]] encoded_policy<Actor, encoding_for<A>> policy_for(const Actor& actor,
                                                                const input_layout& layout) {
  return {actor, encoding_for<A>::from_layout(layout, "lans::policy_for")};
}

// clang-format off
/// @brief An `encoded_policy` that can act on AMDP `A`: its encoding reads `A`'s observations.
///
/// Satisfied by `encoded_policy<Actor, encoding_for<A>>`, e.g. `sac::trainer::policy()` and `policy_for<A>`.
template <class P, class A>
concept PolicyFor = AsyncMdp<A> && requires(const P& p) {
  typename P::actor_type;
  typename P::encoding_type;
  requires DeterministicPolicy<typename P::actor_type>;
  requires std::same_as<typename P::encoding_type, encoding_for<A>>;
  { p.actor() } -> std::convertible_to<const typename P::actor_type&>;
  { p.encoding() } -> std::convertible_to<const typename P::encoding_type&>;
};
// clang-format on

}  // namespace lans
