// The small preset: a valid spec whose every value but the sizes and the schedule is the paper's
// (App. B), so that a result on the point mass differs from a paper-scale run only where it says.
#include "lans/sac/presets.hpp"

#include <doctest/doctest.h>

using lans::sac::default_spec;
using lans::sac::small_spec;

static_assert(lans::sac::check_spec<small_spec>());
static_assert(small_spec::actor_spec::gru_hidden == 32 && small_spec::critic_spec::gru_hidden == 32);
static_assert(small_spec::actor_spec::mlp_hidden == 64 && small_spec::critic_spec::mlp_hidden == 64);
// Actor and critic keep the paper's depth and log-std clamp.
static_assert(small_spec::actor_spec::mlp_layers == default_spec::actor_spec::mlp_layers);
static_assert(small_spec::actor_spec::log_std_min == default_spec::actor_spec::log_std_min);

TEST_CASE("small_spec: the paper's values but for sizes and schedule") {
  const auto s = lans::sac::train_config::from_spec<small_spec>();
  const auto d = lans::sac::train_config::from_spec<default_spec>();
  // What it changes.
  CHECK(s.batch == 16);
  CHECK(s.seq_len == 32);
  CHECK(s.rollouts == 60);
  CHECK(s.max_rollout_frames == 100);
  CHECK(s.random_rollouts == 4);
  CHECK(s.grad_steps_per_rollout == 50);
  CHECK(s.eval_every == 250);
  CHECK(s.eval_episodes == 10);
  // What it keeps.
  CHECK(s.gamma == d.gamma);
  CHECK(s.tau == d.tau);
  CHECK(s.reward_scale == d.reward_scale);
  CHECK(s.lr == d.lr);
  CHECK(s.initial_alpha == d.initial_alpha);
  CHECK(s.max_grad_norm == d.max_grad_norm);
  CHECK(s.burn_in == d.burn_in);
  CHECK(s.replay_capacity == d.replay_capacity);
  CHECK(s.critic_memory == d.critic_memory);
  CHECK(s.delta_scale == d.delta_scale);
}
