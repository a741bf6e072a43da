/// @file presets.hpp
/// @brief Spec presets derived from `default_spec` for tasks smaller than the paper's.
#pragma once

#include "lans/sac/sac_spec.hpp"

namespace lans::sac {

/// @brief Small networks and a short schedule for low-dimensional tasks such as `lans::point_mass`:
/// GRU 32, MLP 64, 16 × 32 windows, 60 rollouts of ≤ 100 frames, 50 gradient steps each; every other
/// value is the paper's (App. B). Learns the point mass in about a minute on two cores.
struct small_spec : default_spec {
  /// Actor sizes.
  struct actor_spec : nn::actor_spec {
    static constexpr int embed = 16, gru_hidden = 32, mlp_hidden = 64;  ///< widths
  };
  /// Critic sizes.
  struct critic_spec : nn::critic_spec {
    static constexpr int embed = 16, gru_hidden = 32, mlp_hidden = 64;  ///< widths
  };
  static constexpr int batch = 16, seq_len = 32, rollouts = 60, max_rollout_frames = 100, random_rollouts = 4,
                       grad_steps_per_rollout = 50, eval_every = 250, eval_episodes = 10;  ///< schedule
};

}  // namespace lans::sac
