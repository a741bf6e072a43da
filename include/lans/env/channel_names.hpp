/// @file channel_names.hpp
/// @brief What a task calls its channels, and the channel a name (or an index) picks.
#pragma once

#include <array>
#include <charconv>
#include <concepts>
#include <cstddef>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>

#include "lans/env/environment_concepts.hpp"

namespace lans {

// clang-format 14 misparses requires-expressions; formatted by hand.
// clang-format off
/// @brief An environment that names its channels: `E::channel_names`, one name a channel, usable in
/// constant expressions (e.g. `std::array<std::string_view, N>`).
///
/// Satisfied by the MuJoCo tasks in `examples/mujoco` (`rootz`, `rooty`, …) and by any environment with
/// such a member; `lans::point_mass` does not name its channels, so they are called by index.
template <class E>
concept NamedChannels = Environment<E> && requires {
  { E::channel_names.size() } -> std::convertible_to<std::size_t>;
  { E::channel_names[0] } -> std::convertible_to<std::string_view>;
  requires E::channel_names.size() == static_cast<std::size_t>(E::space_type::n_channels);
};
// clang-format on

/// @brief The names of E's channels: `E::channel_names` for a task that has them, else "0", "1", ….
template <Environment E>
[[nodiscard]] std::array<std::string, static_cast<std::size_t>(E::space_type::n_channels)>
channel_names_of() {
  std::array<std::string, static_cast<std::size_t>(E::space_type::n_channels)> out;
  for (std::size_t i = 0; i < out.size(); ++i) {
    if constexpr (NamedChannels<E>) {
      out[i] = std::string(E::channel_names[i]);
    } else {
      out[i] = std::to_string(i);
    }
  }
  return out;
}

/// @brief The channel called `name` among `names`: the first equal name, else a decimal index below
/// `names.size()` (so a named task's channels can also be given by number); −1 when it is neither.
[[nodiscard]] inline int channel_index(std::string_view name, std::span<const std::string> names) noexcept {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  std::size_t i = 0;
  const auto [ptr, ec] = std::from_chars(name.data(), name.data() + name.size(), i);
  if (!name.empty() && ec == std::errc{} && ptr == name.data() + name.size() && i < names.size())
    return static_cast<int>(i);
  return -1;
}

/// @brief `names` joined by ", ", as error messages list the channels.
[[nodiscard]] inline std::string joined_names(std::span<const std::string> names) {
  std::string s;
  for (const auto& n : names) s.append(s.empty() ? "" : ", ").append(n);
  return s;
}

namespace detail {

// The environment whose channel names `T` carries: `T::env_type` for an AMDP that wraps one, else `T`.
template <class T>
struct named_env {
  using type = T;
};
template <class T>
requires requires { typename T::env_type; }
struct named_env<T> {
  using type = typename T::env_type;
};

// Not constexpr: a constant evaluation of channel_of that gets here does not compile.
template <Environment E>
[[noreturn]] void unknown_channel(std::string_view name) {
  const auto names = channel_names_of<E>();
  throw std::invalid_argument("lans::channel_of: no channel \"" + std::string(name) +
                              "\"; the channels are " + joined_names(names) + " (or an index below " +
                              std::to_string(names.size()) + ")");
}

}  // namespace detail

/// @brief The index of the channel called `name` of environment `T` (or of the AMDP `T`'s
/// `T::env_type`): one of its `channel_names`, else a decimal index below its channel count, as
/// `channel_index` finds it. Usable in constant expressions, where an unknown name does not compile;
/// at run time it throws `std::invalid_argument` naming `name` and listing the channels. E.g.
/// `obs.push(lans::channel_of<amdp>("bthigh"), t_ns, values)`.
template <class T, class E = typename detail::named_env<T>::type>
requires Environment<E>
[[nodiscard]] constexpr int channel_of(std::string_view name) {
  constexpr int n = E::space_type::n_channels;
  if constexpr (NamedChannels<E>) {
    for (int i = 0; i < n; ++i)
      if (std::string_view(E::channel_names[static_cast<std::size_t>(i)]) == name) return i;
  }
  // std::from_chars is not constexpr in C++20: the digits by hand, at most 9 so that nothing overflows.
  bool index = !name.empty() && name.size() <= 9;
  int v = 0;
  for (std::size_t j = 0; index && j < name.size(); ++j) {
    const char c = name[j];
    if (c < '0' || c > '9') {
      index = false;
    } else {
      v = v * 10 + (c - '0');
    }
  }
  if (index && v < n) return v;
  detail::unknown_channel<E>(name);
}

}  // namespace lans
