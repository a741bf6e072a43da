/// @file async_input.hpp
/// @brief The inputs the Prop. 2 measurement needs from an async_env: the network input of any recorded
/// observation, the input with the current readings masked (õ of Eq. 38) and the channel groups.
///
/// Masking the reading channel i got at step t (LANS, NOTES item 5) changes only that step's input in
/// the channel's coordinates: its values fall back to the previous hold-last values and its δ becomes
/// δ_{t−1} + 1; channels not read at t, and the action history, are unchanged (Δ = 0 there). With the
/// GRU state held at h_{t−1} this is the one-step form of LANS's noise; pass channel_groups() so that a
/// channel's values and δ switch together.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "lans/analysis/policy_eval.hpp"
#include "lans/core/error.hpp"

namespace lans::analysis {

/// @brief The flat network input [imputed values, δ·delta_scale, action history] of observation `o`.
///
/// The layout of async_env::write_network_input, for any recorded observation of that environment.
/// @param env the environment (its layout and delta_scale)
/// @param o an observation of env
template <class AsyncEnv>
[[nodiscard]] nn::vector<typename AsyncEnv::scalar_type> network_input(
    const AsyncEnv& env, const typename AsyncEnv::observation_type& o) {
  using S = typename AsyncEnv::scalar_type;
  constexpr int sd = AsyncEnv::state_dim, nc = AsyncEnv::n_channels, k = AsyncEnv::history;
  nn::vector<S> x(AsyncEnv::input_dim);
  // Element loops: GCC 12 warns about Eigen's (never taken) packet path on these small fixed vectors.
  for (int j = 0; j < sd; ++j) x(j) = o.imputed[j];
  for (int i = 0; i < nc; ++i)
    x(sd + i) = static_cast<S>(o.delta[i]) * static_cast<S>(env.options().delta_scale);
  for (int c = 0; c < k; ++c) {
    for (int a = 0; a < AsyncEnv::action_dim; ++a)
      x(sd + nc + c * AsyncEnv::action_dim + a) = o.actions(a, c);
  }
  return x;
}

/// @brief õ: the network input of `current` if every channel read at this step had lost its reading.
/// @param env the environment (its layout and delta_scale)
/// @param previous the observation of the step before (t − 1 ≥ 0 of the same episode)
/// @param current the observation at t
template <class AsyncEnv>
[[nodiscard]] nn::vector<typename AsyncEnv::scalar_type> masked_input(
    const AsyncEnv& env, const typename AsyncEnv::observation_type& previous,
    const typename AsyncEnv::observation_type& current) {
  using S = typename AsyncEnv::scalar_type;
  using space = typename AsyncEnv::space_type;
  constexpr int sd = AsyncEnv::state_dim;
  nn::vector<S> x = network_input(env, current);
  for (int i = 0; i < AsyncEnv::n_channels; ++i) {
    if (!current.received[i]) continue;
    const int off = space::offset(i), dim = space::channel_dim(i);
    for (int j = off; j < off + dim; ++j) x(j) = previous.imputed[j];
    x(sd + i) = static_cast<S>(previous.delta[i] + 1) * static_cast<S>(env.options().delta_scale);
  }
  return x;
}

/// @brief Group id per input coordinate: channel i for its values and its δ entry, one group per
/// action-history entry after them (for hold_last_perturbation and lans_step_perturbation).
/// @param env the environment (its layout)
template <class AsyncEnv>
[[nodiscard]] std::vector<index> channel_groups(const AsyncEnv& env) {
  (void)env;
  using space = typename AsyncEnv::space_type;
  constexpr int sd = AsyncEnv::state_dim, nc = AsyncEnv::n_channels;
  std::vector<index> g(static_cast<std::size_t>(AsyncEnv::input_dim));
  for (int i = 0; i < nc; ++i) {
    for (int j = space::offset(i); j < space::offset(i) + space::channel_dim(i); ++j)
      g[static_cast<std::size_t>(j)] = i;
    g[static_cast<std::size_t>(sd + i)] = i;
  }
  for (int j = sd + nc; j < AsyncEnv::input_dim; ++j) g[static_cast<std::size_t>(j)] = nc + (j - sd - nc);
  return g;
}

}  // namespace lans::analysis
