#include "lans/run/estimate.hpp"

#include <doctest/doctest.h>

#include <filesystem>

#include "run_fixture.hpp"

using namespace run_fixture;

TEST_CASE("estimate_budget measures positive costs and projects them onto the budget") {
  const auto scratch_dir = std::filesystem::temp_directory_path() / "lans_estimate_scratch";
  auto budget = lans::sac::train_config::from_spec<quick>();
  budget.rollouts = 100;
  budget.grad_steps_per_rollout = 10;
  budget.max_rollout_frames = 50;
  budget.eval_every = 250;
  budget.eval_episodes = 2;
  const auto b = lans::run::estimate_budget<quick>(target(), scratch_dir, budget);
  CHECK(b.grad_step_s > 0);
  CHECK(b.env_step_s > 0);
  CHECK(b.checkpoint_s > 0);
  CHECK(b.grad_h == doctest::Approx(100 * 10 * b.grad_step_s / 3600));
  CHECK(b.env_h == doctest::Approx(100 * 50 * b.env_step_s / 3600));
  CHECK(b.eval_h == doctest::Approx(5 * 2 * 50 * b.env_step_s / 3600));  // floor(1000 / 250) + 1 evaluations
  CHECK(b.checkpoint_h == doctest::Approx(100 * b.checkpoint_s / 3600));
  CHECK(b.total_h() == doctest::Approx(b.grad_h + b.env_h + b.eval_h + b.checkpoint_h));
  CHECK(b.bytes_per_frame > 0);
  // 100 rollouts of 51 frames fit in the spec's replay.
  CHECK(b.replay_gib ==
        doctest::Approx(100.0 * 51 * static_cast<double>(b.bytes_per_frame) / (1024.0 * 1024 * 1024)));
  CHECK_FALSE(std::filesystem::exists(scratch_dir));
}
