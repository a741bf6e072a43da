// The benchmarks' pass-by-pass replica of the replayed SAC step (nn/sac_passes.hpp) computes what
// lans::sac::agent::update computes, to the bit: otherwise the table of where the step's time goes would
// describe some other step. A change to agent::update that the replica does not follow fails here.
#include <doctest/doctest.h>

#include <cmath>

#include "lans/sac/agent.hpp"
#include "nn/sac_passes.hpp"

namespace {

// The first parameter index at which a and b differ, or -1 when they are equal bit for bit.
Eigen::Index first_difference(const lans::nn::vector<float>& a, const lans::nn::vector<float>& b) {
  REQUIRE(a.size() == b.size());
  for (Eigen::Index i = 0; i < a.size(); ++i)
    if (a[i] != b[i]) return i;
  return -1;
}

}  // namespace

TEST_CASE("the pass-by-pass replica takes agent::update's replayed step, parameter for parameter") {
  // Smaller than the paper's 32 × 64 batch (the same code paths), so that the check takes a second.
  constexpr int obs_dim = 12, act_dim = 3, batch = 4, len = 16;
  lans_bench::replayed_step_passes replica(obs_dim, act_dim, batch, len);
  // The replica's networks are seeded 7, 8, 9 and its sampling generator 3: the agent's with seed 7.
  auto cfg = lans::sac::train_config::from_spec<lans::sac::default_spec>();
  cfg.critic_memory = lans::sac::critic_memory_mode::replayed;
  lans::sac::agent<> agent(lans::input_layout::flat(obs_dim, act_dim), 7, cfg);
  lans::rng g(3);
  REQUIRE(first_difference(agent.actor().params(), replica.pi.params()) == -1);
  REQUIRE(first_difference(agent.critic1().params(), replica.q1.params()) == -1);
  REQUIRE(first_difference(agent.critic2().params(), replica.q2.params()) == -1);

  // Three steps, every network compared: a difference is reported with the network it is in.
  for (int step = 1; step <= 3; ++step) {
    CAPTURE(step);
    agent.update(replica.obs, replica.actions, replica.rewards, replica.terminated, replica.mask, batch, g);
    replica.step();
    CHECK(first_difference(agent.actor().params(), replica.pi.params()) == -1);
    CHECK(first_difference(agent.critic1().params(), replica.q1.params()) == -1);
    CHECK(first_difference(agent.critic2().params(), replica.q2.params()) == -1);
    CHECK(first_difference(agent.target_critic1().params(), replica.q1t.params()) == -1);
    CHECK(first_difference(agent.target_critic2().params(), replica.q2t.params()) == -1);
    CHECK(agent.alpha() == std::exp(static_cast<double>(replica.log_alpha_v[0])));
  }
  // The steps moved the parameters (so the equality above is not that of two untouched networks).
  const lans::nn::actor<float> fresh(obs_dim, act_dim, 7);
  CHECK(first_difference(fresh.params(), replica.pi.params()) != -1);
}
