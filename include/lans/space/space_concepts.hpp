/// @file space_concepts.hpp
/// @brief Concepts for signaled state spaces (Def. 1).
#pragma once

#include <concepts>

namespace lans {

// clang-format 14 misparses requires-expressions (a `>` read as a template bracket, a compound
// requirement split over lines); these concepts are formatted by hand.
// clang-format off
/// @brief A state space split into n contiguous channels with compile-time dimensions and offsets.
///
/// Requires everything the library reads of a space: `n_channels`, `dim`, `channel_dim(i)`,
/// `offset(i)` (all usable in constant expressions) and `channel_of_coordinate[j]`, the channel owning
/// flat coordinate j. Satisfied by `lans::signaled_space<Dims...>` and by any user type exposing the
/// same members.
template <class S>
concept SignaledSpace = requires {
  { S::n_channels } -> std::convertible_to<int>;
  { S::dim } -> std::convertible_to<int>;
  { S::channel_dim(0) } -> std::convertible_to<int>;
  { S::offset(0) } -> std::convertible_to<int>;
  { S::channel_of_coordinate[0] } -> std::convertible_to<int>;
  requires S::n_channels > 0;
  requires S::dim > 0;
  requires S::offset(0) == 0;
};
// clang-format on

}  // namespace lans
