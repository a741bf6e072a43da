/// @file window_history.hpp
/// @brief What a noise policy may read beyond a batch's windows: the recordings they were cut from and
/// the channels' interval laws, passed explicitly by whoever cut the windows.
#pragma once

#include <concepts>

#include "lans/core/random.hpp"
#include "lans/data/observation.hpp"

namespace lans {

/// @brief The history argument of a noise step that has none: the windows' prefixes are used as
/// recorded.
struct no_window_history {
  static constexpr bool available = false;  ///< no recordings behind the windows
};

// clang-format off
/// @brief The recordings behind a batch's windows, so that `lans_masking` can thin the readings before
/// each window together with those in it (Eq. 6 over the whole history, docs/paper-readings.md §5–6).
///
/// Requires `available` (true), `delta(b, i, f)` (δ of channel i at frame f ≥ 0 of window b's recording),
/// `value(b, j, f)` (the hold-last value of flat coordinate j there), `start(b)` (what its first frame
/// showed), `window_start(b)` (the frame of window b's first step) and `pre_episode_interval(i, g)` (an
/// interval of channel i's renewal process: what lies before a stationary episode start). Satisfied by
/// `sac::replay_window_history` and the tests' recorded episodes.
template <class H, class Scalar>
concept WindowHistory = requires(const H& h, int b, int i, int f, rng& g) {
  requires H::available;
  { h.delta(b, i, f) } -> std::convertible_to<int>;
  { h.value(b, i, f) } -> std::convertible_to<Scalar>;
  { h.start(b) } -> std::convertible_to<episode_start>;
  { h.window_start(b) } -> std::convertible_to<int>;
  { h.pre_episode_interval(i, g) } -> std::convertible_to<int>;
};
// clang-format on

}  // namespace lans
