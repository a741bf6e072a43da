/// @file per_channel.hpp
/// @brief One renewal process type per channel, chosen at compile time.
#pragma once

#include <tuple>
#include <utility>

#include "lans/renewal/renewal_concepts.hpp"

namespace lans {

/// @brief A list of renewal processes, the i-th for channel i, each of its own type.
template <RenewalProcess... R>
struct per_channel {
  static_assert(sizeof...(R) > 0, "lans::per_channel: give one renewal process per channel");
  /// @brief Number of processes.
  static constexpr int size = static_cast<int>(sizeof...(R));
  /// @brief The processes, in channel order.
  std::tuple<R...> processes;
  /// @brief Takes the processes in channel order.
  explicit per_channel(R... r) : processes(std::move(r)...) {}
};

/// @brief True for `lans::per_channel<...>`.
template <class T>
inline constexpr bool is_per_channel_v = false;
/// @brief True for `lans::per_channel<...>`.
template <class... R>
inline constexpr bool is_per_channel_v<per_channel<R...>> = true;

}  // namespace lans
