// Learning and resume evidence for Algorithm 1 on the pure C++ AMDP (point mass, paper renewal law).
#include "lans/sac/presets.hpp"
#include "lans/sac/trainer.hpp"

#include <doctest/doctest.h>

#include <deque>
#include <sstream>
#include <stdexcept>

#include "lans/amdp/async_env.hpp"
#include "lans/env/point_mass.hpp"
#include "lans/noise/noise.hpp"
#include "lans/renewal/discrete_gamma.hpp"

namespace {
using quick = lans::sac::small_spec;
using env_t = lans::point_mass<double>;
using amdp_t = lans::async_env<env_t>;

amdp_t target() { return amdp_t(env_t(100), lans::renewal::discrete_gamma::paper()); }

template <class Noise>
double final_return(Noise noise, std::uint64_t seed) {
  const auto cfg = lans::sac::train_config::from_spec<quick>();
  lans::sac::trainer<amdp_t, Noise, quick> tr(target(), target(), noise, cfg, seed);
  while (!tr.done()) tr.run_rollout();
  // A fresh 50-episode evaluation of the final policy, to lower the noise of the verdict.
  return tr.evaluate(50).mean;
}

double random_policy_return(int episodes) {
  auto a = target();
  lans::rng g(77);
  double total = 0;
  for (int e = 0; e < episodes; ++e) {
    a.reset(g);
    for (bool done = false; !done;) {
      const auto r = a.step(Eigen::Matrix<double, 1, 1>(lans::random::uniform(g, -1.0, 1.0)));
      total += r.reward;
      done = r.truncated || r.terminated;
    }
  }
  return total / episodes;
}
}  // namespace

TEST_CASE("Algorithm 1: LANS and GRU+SAC both learn the asynchronous point mass") {
  const double random_ret = random_policy_return(200);
  // Threshold: far above the random policy (about −100) and the untrained policy, well below what a
  // learnt controller scores (about −12); a random policy cannot reach it.
  const double threshold = -30.0;
  const double lans_ret = final_return(lans::lans_masking(0.5), 11);
  const double gru_ret = final_return(lans::no_noise{}, 11);
  MESSAGE("random policy " << random_ret << ", LANS " << lans_ret << ", GRU+SAC " << gru_ret << ", threshold "
                           << threshold);
  CHECK(random_ret < threshold - 20.0);
  CHECK(lans_ret > threshold);
  CHECK(gru_ret > threshold);
}

TEST_CASE("Algorithm 1: save at a rollout boundary, load, continue = the uninterrupted run") {
  auto cfg = lans::sac::train_config::from_spec<quick>();
  cfg.rollouts = 8;
  cfg.random_rollouts = 2;
  cfg.grad_steps_per_rollout = 10;
  cfg.eval_every = 20;
  cfg.eval_episodes = 2;
  using tr_t = lans::sac::trainer<amdp_t, lans::any_noise, quick>;
  tr_t full(target(), target(), lans::lans_masking(0.5), cfg, 5);
  std::vector<lans::sac::eval_record> a, b;
  while (!full.done())
    for (const auto& e : full.run_rollout()) a.push_back(e);

  tr_t first(target(), target(), lans::lans_masking(0.5), cfg, 5);
  for (int k = 0; k < 3; ++k)
    for (const auto& e : first.run_rollout()) b.push_back(e);
  // The trainer's records and the replay's (what a checkpoint holds, sac/checkpoint.hpp).
  std::stringstream ss;
  lans::record_stream out(ss);
  first.save_state(out);
  const auto& rep = first.replay();
  for (std::size_t i = 0; i < rep.size(); ++i)
    tr_t::replay_type::write_rollout(ss, rep.at(i), rep.first_id() + static_cast<std::int64_t>(i));
  tr_t second(target(), target(), lans::lans_masking(0.5), cfg,
              123);  // other seed: all state comes from the records
  std::deque<tr_t::replay_type::rollout_type> rollouts;
  const std::string state = ss.str();
  std::istringstream in(state);
  {
    // Past the state records to the rollouts, then back.
    std::istringstream skip(state);
    for (int k = 0; k < 2; ++k) (void)lans::skip_record(skip, lans::read_record_header(skip, "t"), "t");
    for (std::size_t i = 0; i < rep.size(); ++i)
      rollouts.push_back(
          tr_t::replay_type::read_rollout(skip, rep.first_id() + static_cast<std::int64_t>(i), "t"));
  }
  tr_t::replay_type restored(cfg.replay_capacity);
  restored.restore(rep.first_id(), std::move(rollouts));
  second.load_state(in, std::move(restored));
  while (!second.done())
    for (const auto& e : second.run_rollout()) b.push_back(e);
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    CHECK(a[i].grad_steps == b[i].grad_steps);
    CHECK(a[i].env_frames == b[i].env_frames);
    CHECK(a[i].return_mean == b[i].return_mean);
    CHECK(a[i].critic_loss == b[i].critic_loss);
    CHECK(a[i].alpha == b[i].alpha);
  }
}

TEST_CASE("trainer: the spec is given once, by its type (another spec's config: tests/compile_fail)") {
  using tr_t = lans::sac::trainer<amdp_t, lans::no_noise, quick>;
  auto cfg = lans::sac::train_config::from_spec<quick>();
  cfg.batch = 3;
  tr_t modified(target(), target(), lans::no_noise{}, cfg, 1);
  CHECK(modified.config().batch == 3);
  tr_t from_spec(target(), target(), lans::no_noise{}, 1);
  CHECK(from_spec.config().batch == quick::batch);
}

TEST_CASE("trainer: the last rollout ends with an evaluation even off the eval_every grid") {
  auto cfg = lans::sac::train_config::from_spec<quick>();
  cfg.rollouts = 3;
  cfg.random_rollouts = 1;
  cfg.grad_steps_per_rollout = 3;
  cfg.eval_every = 4;
  cfg.eval_episodes = 1;
  lans::sac::trainer<amdp_t, lans::no_noise, quick> tr(target(), target(), lans::no_noise{}, cfg, 2);
  std::vector<lans::sac::eval_record> rows;
  while (!tr.done())
    for (const auto& e : tr.run_rollout()) rows.push_back(e);
  REQUIRE(rows.size() == 4);  // untrained, after 4 and 8 gradient steps, final at 9
  CHECK(rows[1].grad_steps == 4);
  CHECK(rows[2].grad_steps == 8);
  CHECK(rows.back().grad_steps == 9);
  CHECK(rows.back().rollouts == 3);
  CHECK(tr.evaluations() == 4);
}

TEST_CASE("trainer: a non-finite loss or parameter stops training with divergence_error naming the step") {
  auto cfg = lans::sac::train_config::from_spec<quick>();
  cfg.rollouts = 6;
  cfg.random_rollouts = 1;
  cfg.grad_steps_per_rollout = 10;
  cfg.batch = 4;
  cfg.seq_len = 8;
  cfg.eval_every = 1000;
  cfg.eval_episodes = 1;
  cfg.lr = 1e30;  // the networks reach NaN within a few steps
  lans::sac::trainer<amdp_t, lans::no_noise, quick> tr(target(), target(), lans::no_noise{}, cfg, 3);
  std::int64_t step = 0;
  std::string what;
  try {
    while (!tr.done()) tr.run_rollout();
  } catch (const lans::sac::divergence_error& e) {
    step = e.step();
    what = e.what();
  }
  REQUIRE(step > 0);
  CHECK(step == tr.grad_steps() + 1);  // the diverged step is not counted
  CHECK(what.find("training diverged at gradient step " + std::to_string(step) + ": ") != std::string::npos);
  CHECK((what.find("loss is") != std::string::npos || what.find("a parameter of") != std::string::npos ||
         what.find("log alpha is") != std::string::npos));
  // A sane learning rate never trips the check.
  cfg.lr = 3e-4;
  lans::sac::trainer<amdp_t, lans::no_noise, quick> ok(target(), target(), lans::no_noise{}, cfg, 3);
  while (!ok.done()) ok.run_rollout();
  CHECK(ok.grad_steps() == 60);
}
