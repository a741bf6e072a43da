#include "lans/sac/agent.hpp"

#include <doctest/doctest.h>

#include <sstream>

namespace {
struct tiny : lans::sac::default_spec {
  struct actor_spec : lans::nn::actor_spec {
    static constexpr int embed = 8, gru_hidden = 8, mlp_hidden = 16;
  };
  struct critic_spec : lans::nn::critic_spec {
    static constexpr int embed = 8, gru_hidden = 8, mlp_hidden = 16;
  };
};

struct fixture {
  int in = 5, act = 2, B = 4, Lw = 9;
  Eigen::Index n = 36;
  lans::nn::matrix<float> obs, actions;
  Eigen::Array<float, 1, Eigen::Dynamic> rewards, terminated, mask;
  fixture() {
    lans::rng g(5);
    obs.resize(in, n);
    actions.resize(act, n);
    rewards.resize(1, n);
    terminated.setZero(1, n);
    mask.setOnes(1, n);
    for (Eigen::Index c = 0; c < n; ++c) {
      for (int r = 0; r < in; ++r) obs(r, c) = lans::random::uniform<float>(g, -1.f, 1.f);
      for (int r = 0; r < act; ++r) actions(r, c) = lans::random::uniform<float>(g, -1.f, 1.f);
      rewards(c) = obs(0, c) - 0.5f * actions(0, c);
    }
    mask.tail(B) = 0.f;  // the last step of each window has no successor
  }
};
}  // namespace

TEST_CASE("agent: same seed, same updates; a fixed regression target is learnt") {
  fixture f;
  auto cfg = lans::sac::train_config::from_spec<tiny>();
  cfg.gamma = 0.0;  // targets are the scaled rewards: a plain regression the critics must fit
  cfg.lr = 3e-3;
  lans::sac::agent<tiny> a(f.in, f.act, 3, cfg), b(f.in, f.act, 3, cfg);
  lans::rng ga(1), gb(1);
  double first = 0, last = 0;
  for (int k = 0; k < 500; ++k) {
    const auto sa = a.update(f.obs, f.actions, f.rewards, f.terminated, f.mask, f.B, ga);
    const auto sb = b.update(f.obs, f.actions, f.rewards, f.terminated, f.mask, f.B, gb);
    CHECK(sa.critic_loss == sb.critic_loss);
    CHECK(sa.actor_loss == sb.actor_loss);
    if (k == 0) first = sa.critic_loss;
    last = sa.critic_loss;
  }
  INFO("critic loss " << first << " -> " << last);
  CHECK(last < 0.1 * first);
  CHECK(a.actor().params() == b.actor().params());
}

TEST_CASE("agent: masked columns do not influence the update") {
  fixture f;
  const auto cfg = lans::sac::train_config::from_spec<tiny>();
  lans::sac::agent<tiny> a(f.in, f.act, 3, cfg), b(f.in, f.act, 3, cfg);
  auto rewards2 = f.rewards;
  rewards2.tail(f.B) = 1000.f;  // only masked columns change
  lans::rng ga(2), gb(2);
  const auto sa = a.update(f.obs, f.actions, f.rewards, f.terminated, f.mask, f.B, ga);
  const auto sb = b.update(f.obs, f.actions, rewards2, f.terminated, f.mask, f.B, gb);
  CHECK(sa.critic_loss == sb.critic_loss);
  CHECK(a.critic1().params() == b.critic1().params());
}

TEST_CASE("agent: termination stops bootstrapping, truncation does not") {
  fixture f;
  auto cfg = lans::sac::train_config::from_spec<tiny>();
  lans::sac::agent<tiny> a(f.in, f.act, 3, cfg), b(f.in, f.act, 3, cfg);
  auto term = f.terminated;
  term.setOnes();
  lans::rng ga(4), gb(4);
  const auto sa = a.update(f.obs, f.actions, f.rewards, f.terminated, f.mask, f.B, ga);
  const auto sb = b.update(f.obs, f.actions, f.rewards, term, f.mask, f.B, gb);
  CHECK(sa.critic_loss != sb.critic_loss);
}

TEST_CASE("agent: save/load continues bit for bit") {
  fixture f;
  const auto cfg = lans::sac::train_config::from_spec<tiny>();
  lans::sac::agent<tiny> a(f.in, f.act, 3, cfg);
  lans::rng g(6);
  for (int k = 0; k < 5; ++k) a.update(f.obs, f.actions, f.rewards, f.terminated, f.mask, f.B, g);
  std::stringstream ss;
  a.save(ss);
  lans::sac::agent<tiny> b(f.in, f.act, 99, cfg);
  b.load(ss);
  lans::rng g2 = g;
  const auto sa = a.update(f.obs, f.actions, f.rewards, f.terminated, f.mask, f.B, g);
  const auto sb = b.update(f.obs, f.actions, f.rewards, f.terminated, f.mask, f.B, g2);
  CHECK(sa.critic_loss == sb.critic_loss);
  CHECK(sa.alpha == sb.alpha);
  CHECK(a.actor().params() == b.actor().params());
  std::stringstream bad(ss.str().substr(0, 10));
  CHECK_THROWS(b.load(bad));
}
