/// @file noise_concepts.hpp
/// @brief The `NoisePolicy` concept: what is done to a sampled batch before each gradient step.
#pragma once

#include <concepts>
#include <string_view>

#include "lans/core/random.hpp"
#include "lans/data/sequence_batch.hpp"
#include "lans/data/window_history.hpp"
#include "lans/space/signaled_space.hpp"

namespace lans {

namespace detail {
// A WindowHistory for the concept check only (its members are never called).
struct probe_history {
  static constexpr bool available = true;
  [[nodiscard]] int delta(int, int, int) const;
  [[nodiscard]] double value(int, int, int) const;
  [[nodiscard]] episode_start start(int) const;
  [[nodiscard]] int window_start(int) const;
  [[nodiscard]] int pre_episode_interval(int, rng&) const;
};
}  // namespace detail

/// @brief A transformation of a recorded `sequence_batch` applied before every gradient step (Algorithm 1's
/// NOISESIMULATION), leaving `imputed` and `delta` consistent with what the networks should see.
///
/// Requires `apply(sequence_batch<S, Space>&, lans::rng&) const` for any scalar and space, the same with
/// a third argument, the recordings behind the windows (any `WindowHistory`, or `no_window_history`),
/// and a `static constexpr std::string_view name`. Satisfied by `lans::lans_masking`,
/// `lans::dae_masking`, `lans::gaussian_noise`, `lans::no_noise` and `lans::any_noise`.
template <class P>
concept NoisePolicy = std::copy_constructible<P> &&
    requires(const P& p, sequence_batch<float, signaled_space<1>>& bf,
             sequence_batch<double, signaled_space<2, 1>>& bd, rng& g, const detail::probe_history& h) {
  p.apply(bf, g);
  p.apply(bd, g);
  p.apply(bf, g, h);
  p.apply(bf, g, no_window_history{});
  { P::name } -> std::convertible_to<std::string_view>;
};

}  // namespace lans
