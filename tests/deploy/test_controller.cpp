// Every allocation is counted (operator new and Eigen's malloc), so that the acting path can be shown
// to make none: the counter comes first, before Eigen is included.
#include "../support/allocation_counter.hpp"

#include "lans/deploy/controller.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <type_traits>
#include <vector>

#include "../acting/small_actor.hpp"
#include "lans/acting/evaluate.hpp"
#include "lans/amdp/async_env.hpp"
#include "lans/amdp/per_channel.hpp"
#include "lans/deploy/stream_observer.hpp"
#include "lans/env/point_mass.hpp"
#include "lans/noise/noise.hpp"
#include "lans/renewal/bernoulli.hpp"
#include "lans/renewal/discrete_gamma.hpp"
#include "lans/sac/checkpoint.hpp"
#include "lans/sac/presets.hpp"
#include "lans/sac/trainer.hpp"

namespace {
using env_t = lans::point_mass<double>;
using amdp_t =
    lans::async_env<env_t, lans::per_channel<lans::renewal::discrete_gamma, lans::renewal::bernoulli>, 2>;
using enc_t = lans::encoding_for<amdp_t>;
using ctrl_t = lans::deploy::controller<amdp_t, lans_test::small_actor>;
using observer_t = lans::deploy::stream_observer<env_t::space_type, 1, 2, double>;
static_assert(std::is_same_v<lans::deploy::stream_observer_for<amdp_t>, observer_t>,
              "stream_observer_for<A> is the observer of A's space, action width, history and scalar");
constexpr std::int64_t period = 20'000'000;

// Positive and negative checks of the template's constraints.
static_assert(std::is_same_v<ctrl_t::action_type, amdp_t::action_type>);
static_assert(std::is_same_v<ctrl_t::encoding_type, enc_t>);
static_assert(std::is_same_v<lans::deploy::controller<amdp_t>::actor_type, lans::sac::agent<>::actor_type>);
template <class A, class P>
concept controllable = requires {
  typename lans::deploy::controller<A, P>;
};
static_assert(controllable<amdp_t, lans_test::small_actor>);
static_assert(!controllable<int, lans_test::small_actor>);  // not an AsyncMdp
static_assert(!controllable<amdp_t, int>);                  // not a DeterministicPolicy

amdp_t target() {
  return amdp_t(env_t(50),
                lans::per_channel(lans::renewal::discrete_gamma::paper(), lans::renewal::bernoulli(0.5)));
}

// Pushes o's readings for the step ending at `end`, stamped on the boundary or inside, channels in
// either order; returns the number refused (no assertion here: the allocation test calls it).
int push_readings(observer_t& obs, const amdp_t::observation_type& o, std::int64_t end, lans::rng& jit) {
  int refused = 0;
  const int first = lans::random::uniform01(jit) < 0.5 ? 0 : 1;
  for (int c : {first, 1 - first}) {
    if (!o.received[c]) continue;
    const double u = lans::random::uniform01(jit);
    const std::int64_t ts = u < 0.3 ? end : end - period + 1 + static_cast<std::int64_t>(u * (period - 2));
    const int off = env_t::space_type::offset(c), dim = env_t::space_type::channel_dim(c);
    if (obs.push(c, ts, o.values.segment(off, dim)) != lans::deploy::push_status::accepted) ++refused;
  }
  return refused;
}
}  // namespace

TEST_CASE("controller: on the observer's observations it takes exactly the actions evaluate takes") {
  const lans_test::small_actor actor(enc_t::dim, 1, 17);
  const lans::encoded_policy pi(actor, enc_t(0.5));
  auto amdp = target();
  // What evaluate saw: every observation and network input, per episode.
  std::vector<std::vector<amdp_t::observation_type>> seen(3);
  std::vector<std::vector<Eigen::MatrixXf>> inputs(3);
  lans::rng g(5);
  const auto res =
      lans::evaluate(pi, amdp, 3, 45, g, [&](const lans::eval_step<amdp_t, lans_test::small_actor>& s) {
        seen[static_cast<std::size_t>(s.episode)].push_back(s.observation);
        inputs[static_cast<std::size_t>(s.episode)].push_back(s.input);
        return true;
      });
  REQUIRE(res.episodes == 3);
  ctrl_t ctrl(pi, amdp);
  observer_t obs;
  lans::rng jit(9);
  std::int64_t t = 1'000'000'000;
  int compared = 0;
  for (std::size_t e = 0; e < 3; ++e) {
    CAPTURE(e);
    obs.reset();
    ctrl.reset();
    const auto& os = seen[e];
    for (std::size_t k = 0; k < os.size(); ++k) {
      CAPTURE(k);
      REQUIRE(push_readings(obs, os[k], t, jit) == 0);
      const auto& o = obs.tick(t);
      t += period;
      CHECK((o.received == os[k].received).all());
      CHECK(o.values == os[k].values);
      CHECK(o.imputed == os[k].imputed);
      CHECK((o.delta == os[k].delta).all());
      CHECK(o.actions == os[k].actions);
      if (k + 1 == os.size()) break;  // evaluate does not act on the last observation
      const auto u = ctrl.act(o);
      CHECK(ctrl.input() == inputs[e][k]);
      // async_env keeps the action it was stepped with: the next observation's newest history column.
      CHECK(u == os[k + 1].actions.col(1));
      obs.record_action(u);
      ++compared;
    }
    t += 5 * period;
  }
  CHECK(compared > 60);
}

TEST_CASE("controller: step is tick, act and record_action in one call") {
  const lans_test::small_actor actor(enc_t::dim, 1, 17);
  const lans::encoded_policy pi(actor, enc_t(0.5));
  auto amdp = target();
  ctrl_t split(pi, amdp), joined(pi, amdp);
  observer_t a, b;
  lans::rng g(6), jit_a(9), jit_b(9);
  amdp.reset(g);
  std::int64_t t = 1'000'000'000;
  for (int k = 0; k < 40; ++k) {
    REQUIRE(push_readings(a, amdp.observation(), t, jit_a) == 0);
    REQUIRE(push_readings(b, amdp.observation(), t, jit_b) == 0);
    const auto u = split.act(a.tick(t));
    a.record_action(u);
    const auto v = joined.step(b, t);
    CHECK(v == u);
    CHECK(b.observation().actions == a.observation().actions);
    t += period;
    if (amdp.step(u).truncated) break;
  }
  // The next observation of the joined observer carries the last action in its history, as the split one.
  REQUIRE(push_readings(a, amdp.observation(), t, jit_a) == 0);
  REQUIRE(push_readings(b, amdp.observation(), t, jit_b) == 0);
  CHECK(a.tick(t).actions == b.tick(t).actions);
}

TEST_CASE(
    "controller: loaded from a checkpoint, a run directory or a policy file it acts as the trained policy; "
    "another AMDP is refused") {
  using quick = lans::sac::small_spec;
  using pm_amdp = lans::async_env<env_t>;
  using tr_t = lans::sac::trainer<pm_amdp, lans::no_noise, quick>;
  auto pm = [] { return pm_amdp(env_t(30), lans::renewal::discrete_gamma::paper()); };
  auto cfg = lans::sac::train_config::from_spec<quick>();
  cfg.rollouts = 2;
  cfg.random_rollouts = 1;
  cfg.grad_steps_per_rollout = 2;
  cfg.batch = 4;
  cfg.seq_len = 8;
  cfg.eval_every = 2;
  cfg.eval_episodes = 1;
  cfg.delta_scale = 0.5;
  tr_t tr(pm(), pm(), lans::no_noise{}, cfg, 3);
  tr.run_rollout();
  tr.run_rollout();
  const auto dir = std::filesystem::temp_directory_path() / "lans_test_deploy_controller" / "run";
  std::filesystem::remove_all(dir);
  lans::sac::save_checkpoint(dir, tr);
  using pm_ctrl = lans::deploy::controller<pm_amdp, lans::sac::agent<quick>::actor_type>;
  auto amdp = pm();
  auto ctrl = pm_ctrl::load(dir, amdp);
  CHECK(ctrl.actor().params() == tr.learner().actor().params());
  CHECK(ctrl.encoding().delta_scale() == 0.5);
  // Same actions as the trainer's policy through evaluate's per-step definition.
  const auto policy = tr.policy();
  auto st = policy.actor().make_step_state();
  Eigen::MatrixXf x(lans::encoding_for<pm_amdp>::dim, 1);
  lans::rng g(4);
  amdp.reset(g);
  for (int k = 0; k < 25; ++k) {
    policy.encoding().encode(amdp.observation(), x.col(0));
    const auto want = lans::to_env_action(policy.actor().act_deterministic(x, st).col(0), amdp);
    const auto got = ctrl.act(amdp.observation());
    CHECK(got == want);
    if (amdp.step(got).truncated) break;
  }
  using k2_amdp = lans::async_env<env_t, lans::renewal::discrete_gamma, 2>;
  const k2_amdp k2(env_t(30), lans::renewal::discrete_gamma::paper());
  CHECK_THROWS_WITH_AS(
      (lans::deploy::controller<k2_amdp, lans::sac::agent<quick>::actor_type>::load(dir, k2)),
      doctest::Contains("the policy reads the last 1 actions (k), the AMDP's observation 2"),
      std::invalid_argument);
  CHECK_THROWS_WITH_AS((pm_ctrl::load(dir / "missing", amdp)), doctest::Contains("missing\" does not exist"),
                       std::invalid_argument);
  // Networks of other sizes than the controller's actor are refused naming the file and the shapes.
  CHECK_THROWS_WITH_AS((lans::deploy::controller<pm_amdp>::load(dir, amdp)),
                       doctest::Contains("state.bin: record AGNT: field actor.network: shape mismatch"),
                       lans::record_error);
  // A lans-train run directory, whose checkpoint is in checkpoint/, loads the same actor.
  const auto run = std::filesystem::temp_directory_path() / "lans_test_deploy_controller" / "run-dir";
  std::filesystem::remove_all(run);
  lans::sac::save_checkpoint(run / "checkpoint", tr);
  CHECK(pm_ctrl::load(run, amdp).actor().params() == tr.learner().actor().params());
  // A policy file with the AMDP's box acts as the checkpoint does; one of another box is refused.
  auto saved = lans::load_policy<lans::sac::agent<quick>::actor_type>(run);
  saved.set_action_box(amdp.action_low(), amdp.action_high());
  lans::save_policy(run / "policy.lans", saved);
  auto from_file = pm_ctrl::load(run / "policy.lans", amdp);
  auto from_ckpt = pm_ctrl::load(run / "checkpoint", amdp);
  amdp.reset(g);
  for (int k = 0; k < 25; ++k) {
    const auto u = from_file.act(amdp.observation());
    CHECK(u == from_ckpt.act(amdp.observation()));
    if (amdp.step(u).truncated) break;
  }
  pm_amdp::action_type wider = amdp.action_high();
  wider[0] *= 2;
  saved.set_action_box(amdp.action_low(), wider);
  lans::save_policy(run / "wider.lans", saved);
  CHECK_THROWS_WITH_AS((pm_ctrl::load(run / "wider.lans", amdp)),
                       doctest::Contains("action 0 is in [-1, 2] for the policy, in [-1, 1] for the AMDP"),
                       std::invalid_argument);
  // Without an AMDP object: a policy file acts in its own box, a checkpoint in the box given; the run
  // directory holding policy.lans (as a finished lans-train run does) reads that file.
  CHECK(pm_ctrl::load(run).actor().params() == tr.learner().actor().params());
  auto no_amdp = pm_ctrl::load(run / "policy.lans");
  auto boxed = pm_ctrl::load(run / "checkpoint", amdp.action_low(), amdp.action_high());
  auto wide = pm_ctrl::load(run / "wider.lans");
  amdp.reset(g);
  from_ckpt.reset();
  for (int k = 0; k < 25; ++k) {
    const auto u = from_ckpt.act(amdp.observation());
    CHECK(u == no_amdp.act(amdp.observation()));
    CHECK(u == boxed.act(amdp.observation()));
    // The same policy mapped to [-1, 2]: the affine map of its own box.
    const auto w = wide.act(amdp.observation());
    CHECK(w[0] == doctest::Approx(-1.0 + (u[0] + 1.0) * 1.5));
    if (amdp.step(u).truncated) break;
  }
  CHECK_THROWS_WITH_AS(
      (void)pm_ctrl::load(run / "checkpoint"),
      doctest::Contains("checkpoint/state.bin is a training checkpoint, which holds no action "
                        "box; pass the box (load(path, low, high))"),
      std::invalid_argument);
  CHECK_THROWS_WITH_AS(
      (void)pm_ctrl::load(run / "wider.lans", amdp.action_low(), amdp.action_high()),
      doctest::Contains("action 0 is in [-1, 2] for the policy, in [-1, 1] for the given box"),
      std::invalid_argument);
  pm_amdp::action_type flipped = amdp.action_low();
  CHECK_THROWS_WITH_AS((void)pm_ctrl::load(run / "checkpoint", amdp.action_high(), flipped),
                       doctest::Contains("set_action_box"), std::invalid_argument);
}

TEST_CASE("controller: tick and act allocate nothing after construction") {
  const lans_test::small_actor actor(enc_t::dim, 1, 23);
  auto amdp = target();
  ctrl_t ctrl(lans::encoded_policy(actor, enc_t{}), amdp);
  observer_t obs(8);
  lans::rng g(1), jit(2);
  amdp.reset(g);
  std::int64_t t = 0;
  // Warm-up outside the counted loop (nothing should be lazily allocated, but the count is for steady state).
  REQUIRE(push_readings(obs, amdp.observation(), t, jit) == 0);
  (void)ctrl.act(obs.tick(t));
  std::vector<amdp_t::observation_type> feed;
  for (int k = 0; k < 200; ++k) {
    const auto r = amdp.step(amdp_t::action_type::Constant(0.3 * std::sin(k)));
    feed.push_back(r.observation);
    if (r.truncated || r.terminated) amdp.reset(g);
  }
  const long before = lans_test::news.load(), eigen_before = lans_test::eigen_mallocs.load();
  Eigen::internal::set_is_malloc_allowed(false);
  double sum = 0;
  int refused = 0;
  for (const auto& o : feed) {
    t += period;
    refused += push_readings(obs, o, t, jit);
    const auto u = ctrl.act(obs.tick(t));
    obs.record_action(u);
    sum += u[0];
  }
  ctrl.reset();
  obs.reset();
  Eigen::internal::set_is_malloc_allowed(true);
  const long allocated = lans_test::news.load() - before,
             eigen_allocated = lans_test::eigen_mallocs.load() - eigen_before;
  CHECK(std::isfinite(sum));
  CHECK(refused == 0);
  CHECK(allocated == 0);
  CHECK(eigen_allocated == 0);
  // The hooks do count: a dynamic Eigen matrix and a std::vector are seen.
  Eigen::internal::set_is_malloc_allowed(false);
  Eigen::MatrixXd m(3, 3);
  Eigen::internal::set_is_malloc_allowed(true);
  std::vector<int> v(10);
  CHECK(lans_test::eigen_mallocs.load() - eigen_before >= 1);
  CHECK(lans_test::news.load() - before >= 1);
  CHECK(m.size() + static_cast<Eigen::Index>(v.size()) == 19);
}
