/// @file estimate.hpp
/// @brief A task's projected wall time of its spec's full budget on this machine, from per-unit costs
/// measured here: a gradient step, an environment step with inference, an incremental checkpoint.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <utility>
#include <vector>

#include "lans/acting/collect.hpp"
#include "lans/core/random.hpp"
#include "lans/noise/any_noise.hpp"
#include "lans/sac/checkpoint.hpp"
#include "lans/sac/trainer.hpp"

namespace lans::run {

/// @brief Measured costs and the projection of a full run (every rollout at its maximum length;
/// evaluation steps cost what collection steps do).
struct budget_estimate {
  double grad_step_s = 0;           ///< one gradient step (median of 3 after a warm-up)
  double env_step_s = 0;            ///< one environment step with the policy's inference
  double checkpoint_s = 0;          ///< one incremental checkpoint (state + one rollout's segment)
  double grad_h = 0;                ///< gradient steps of the whole budget, hours
  double env_h = 0;                 ///< collection, hours
  double eval_h = 0;                ///< evaluations, hours
  double checkpoint_h = 0;          ///< one checkpoint per rollout, hours
  std::size_t bytes_per_frame = 0;  ///< replay bytes per frame
  double replay_gib = 0;            ///< the replay at its fullest, GiB

  /// @brief The whole projection, hours.
  [[nodiscard]] double total_h() const noexcept { return grad_h + env_h + eval_h + checkpoint_h; }
};

/// @brief Measures the costs on `amdp` with spec `Spec`'s networks and projects the budget of
/// `budget` (the spec's values by default: App. B for the MuJoCo tasks); `scratch` holds one
/// checkpoint for the duration of the measurement and is removed after.
template <class Spec, class Amdp>
[[nodiscard]] budget_estimate estimate_budget(
    Amdp amdp, const std::filesystem::path& scratch,
    const sac::train_config& budget = sac::train_config::from_spec<Spec>()) {
  using clock = std::chrono::steady_clock;
  const auto secs = [](clock::time_point t) {
    return std::chrono::duration<double>(clock::now() - t).count();
  };
  auto cfg = sac::train_config::from_spec<Spec>();
  cfg.rollouts = 1;
  cfg.random_rollouts = 1;
  cfg.grad_steps_per_rollout = 0;
  cfg.eval_episodes = 1;
  sac::trainer<Amdp, any_noise, Spec> tr(amdp, amdp, make_noise(noise_config{}), cfg, 1);
  tr.run_rollout();
  rng g(2);
  budget_estimate b;
  auto t0 = clock::now();
  const auto r = collect_rollout(amdp, tr.policy(), g, cfg.max_rollout_frames);
  b.env_step_s = secs(t0) / static_cast<double>(r.transitions());
  tr.train_step();  // warm-up: first-touch allocations
  std::vector<double> steps;
  for (int k = 0; k < 3; ++k) {
    t0 = clock::now();
    tr.train_step();
    steps.push_back(secs(t0));
  }
  std::sort(steps.begin(), steps.end());
  b.grad_step_s = steps[1];
  std::filesystem::remove_all(scratch);
  t0 = clock::now();
  (void)sac::save_checkpoint(scratch, tr);
  b.checkpoint_s = secs(t0);
  std::filesystem::remove_all(scratch);
  const double R = budget.rollouts, T = budget.max_rollout_frames, K = budget.grad_steps_per_rollout;
  const double evals = std::floor(R * K / budget.eval_every) + 1;
  b.grad_h = R * K * b.grad_step_s / 3600;
  b.env_h = R * T * b.env_step_s / 3600;
  b.eval_h = evals * budget.eval_episodes * T * b.env_step_s / 3600;
  b.checkpoint_h = R * b.checkpoint_s / 3600;
  using rollout_t = typename decltype(tr)::replay_type::rollout_type;
  b.bytes_per_frame = rollout_t::bytes_per_frame;
  const double frames = std::min<double>(static_cast<double>(budget.replay_capacity), R * (T + 1));
  b.replay_gib = frames * static_cast<double>(b.bytes_per_frame) / (1024.0 * 1024 * 1024);
  return b;
}

}  // namespace lans::run
