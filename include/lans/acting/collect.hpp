/// @file collect.hpp
/// @brief Collecting one rollout of an AMDP with a stochastic policy or uniform random actions
/// (Algorithm 1's rollout of the target A[ω̃]).
#pragma once

#include <Eigen/Core>

#include "lans/acting/action_map.hpp"
#include "lans/acting/encoded_policy.hpp"
#include "lans/acting/policy_concepts.hpp"
#include "lans/amdp/amdp_concepts.hpp"
#include "lans/core/error.hpp"
#include "lans/core/random.hpp"
#include "lans/data/rollout.hpp"

namespace lans {

/// @brief The record `collect_rollout` produces for AMDP `A`.
template <AsyncMdp A>
using rollout_of = rollout<A::space_type::dim, A::space_type::n_channels, A::action_dim, A::history>;

/// @brief How to act while collecting.
enum class collect_mode {
  policy,  ///< sample the policy's actions
  random,  ///< uniform actions in [−1, 1]^|A| (the random rollouts before learning, docs/paper-readings.md
           ///< §12)
};

/// @brief Runs one episode of at most `max_frames` steps from `amdp.reset(g)` and records it.
///
/// Every random draw (reset, policy noise, random actions) comes from `g`, in that order per step, so
/// the same seed records the same rollout. The policy acts on its own encoding of each observation; the
/// rollout records the observations as the AMDP gave them (the action history raw, as
/// `rollout::store_history` keeps it), so recorded data do not depend on the policy's encoding.
/// The stored actions are the policy's [−1, 1] actions; the environment receives `to_env_action` of
/// them. Ends early on termination or truncation, and records whether the last transition is absorbing.
template <AsyncMdp A, PolicyFor<A> P>
requires StochasticPolicy<typename P::actor_type>
[[nodiscard]] rollout_of<A> collect_rollout(A& amdp, const P& policy, rng& g, int max_frames,
                                            collect_mode mode = collect_mode::policy) {
  if (max_frames < 1) throw_invalid("lans::collect_rollout", "max_frames", max_frames, "must be at least 1");
  using scalar = typename P::actor_type::scalar;
  constexpr int sd = A::space_type::dim, nc = A::space_type::n_channels, na = A::action_dim;
  const auto& enc = policy.encoding();
  const auto& actor = policy.actor();
  const int T = max_frames;
  rollout_of<A> r;
  r.start = amdp.start_mode();
  r.imputed.resize(sd, T + 1);
  r.received.resize(nc, T + 1);
  r.delta.resize(nc, T + 1);
  r.history.resize(A::history * na, T + 1);
  r.actions.resize(na, T);
  r.rewards.resize(1, T);
  auto record = [&](int f, const typename A::observation_type& o) {
    r.imputed.col(f) = o.imputed.template cast<float>();
    r.received.col(f) = o.received;
    r.store_delta(f, o.delta);
    r.store_history(f, o.actions);
  };
  record(0, amdp.reset(g));
  auto st = actor.make_step_state();
  Eigen::Matrix<scalar, Eigen::Dynamic, Eigen::Dynamic> x(P::encoding_type::dim, 1);
  int t = 0;
  for (; t < T; ++t) {
    Eigen::Matrix<float, na, 1> a;
    if (mode == collect_mode::random) {
      for (int j = 0; j < na; ++j) a[j] = random::uniform<float>(g, -1.f, 1.f);
    } else {
      enc.encode(amdp.observation(), x.col(0));
      a = actor.act(x, st, g).col(0).template cast<float>();
    }
    const auto res = amdp.step(to_env_action(a, amdp));
    r.actions.col(t) = a;
    r.rewards(t) = static_cast<float>(res.reward);
    record(t + 1, res.observation);
    if (res.terminated || res.truncated) {
      r.terminated = res.terminated;
      ++t;
      break;
    }
  }
  if (t < T) {
    // Copies rather than conservativeResize, whose over-aligned realloc path GCC 12 flags with a false
    // -Wuse-after-free.
    r.imputed = r.imputed.leftCols(t + 1).eval();
    r.received = r.received.leftCols(t + 1).eval();
    r.delta = r.delta.leftCols(t + 1).eval();
    r.history = r.history.leftCols(t + 1).eval();
    r.actions = r.actions.leftCols(t).eval();
    r.rewards = r.rewards.leftCols(t).eval();
  }
  return r;
}

}  // namespace lans
