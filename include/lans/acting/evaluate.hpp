/// @file evaluate.hpp
/// @brief Deterministic evaluation of a policy on any AMDP — the target, a noisier A[ω] from
/// `lans::at_omega`, or a synchronous copy — with an optional per-step hook for diagnostics.
#pragma once

#include <algorithm>
#include <cmath>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "lans/acting/action_map.hpp"
#include "lans/acting/encoded_policy.hpp"
#include "lans/acting/policy_concepts.hpp"
#include "lans/amdp/amdp_concepts.hpp"
#include "lans/core/error.hpp"
#include "lans/core/random.hpp"

namespace lans {

/// @brief Returns of an evaluation (no reward scaling).
struct eval_result {
  double mean = 0;         ///< mean return
  double stddev = 0;       ///< population standard deviation of the returns
  double stderr_mean = 0;  ///< standard error of the mean (sample standard deviation / √n; 0 for n = 1)
  int episodes = 0;        ///< episodes evaluated
  std::vector<double> returns;  ///< one return per episode, in order
};

/// @brief What an evaluation hook sees at each observation, before the policy consumes it.
template <AsyncMdp A, DeterministicPolicy P>
struct eval_step {
  int episode;                                      ///< episode index, from 0
  int t;                                            ///< step of the episode; o_0 is the reset observation
  const typename A::observation_type& observation;  ///< o_t
  /// The network input of o_t (the encoding's dim × 1).
  const Eigen::Matrix<typename P::scalar, Eigen::Dynamic, Eigen::Dynamic>& input;
  const typename P::step_state& state;  ///< the policy's state before consuming o_t (h_{t−1})
  bool last;                            ///< o_t ends the episode (terminal, truncated or the step limit)
};

/// @brief The hook that records nothing.
struct no_eval_hook {
  /// @brief Always continues.
  template <class Step>
  constexpr bool operator()(const Step&) const noexcept {
    return true;
  }
};

/// @brief Runs `episodes` episodes of at most `max_frames` steps with the deterministic policy and
/// returns their returns.
///
/// The action is tanh(μ) (docs/paper-readings.md §18). Observations are encoded with the policy's
/// encoding. Resets draw from `g` (the policy draws nothing).
/// `hook(eval_step)` is called at every observation of every episode, the final one included, before
/// the policy acts on it; returning false ends the evaluation there (the result then covers the
/// completed episodes). Allocates once, not per step.
template <AsyncMdp A, PolicyFor<A> P, class Hook = no_eval_hook>
eval_result evaluate(const P& policy, A& amdp, int episodes, int max_frames, rng& g, Hook&& hook = {}) {
  using actor_type = typename P::actor_type;
  if (episodes < 1) throw_invalid("lans::evaluate", "episodes", episodes, "must be at least 1");
  if (max_frames < 1) throw_invalid("lans::evaluate", "max_frames", max_frames, "must be at least 1");
  constexpr bool hooked = !std::is_same_v<std::remove_cvref_t<Hook>, no_eval_hook>;
  const auto& enc = policy.encoding();
  const actor_type& actor = policy.actor();
  auto st = actor.make_step_state();
  Eigen::Matrix<typename actor_type::scalar, Eigen::Dynamic, Eigen::Dynamic> x(P::encoding_type::dim, 1);
  eval_result res;
  double sum = 0, sum2 = 0;
  bool stop = false;
  for (int e = 0; e < episodes && !stop; ++e) {
    amdp.reset(g);
    st.reset();
    double ret = 0;
    bool ended = false;
    for (int t = 0;; ++t) {
      const bool last = ended || t == max_frames;
      if (!last || hooked) enc.encode(amdp.observation(), x.col(0));
      if constexpr (hooked) {
        if (!hook(eval_step<A, actor_type>{e, t, amdp.observation(), x, st, last})) {
          stop = true;
          break;
        }
      }
      if (last) break;
      const auto& a = actor.act_deterministic(x, st);
      const auto r = amdp.step(to_env_action(a.col(0), amdp));
      ret += static_cast<double>(r.reward);
      ended = r.terminated || r.truncated;
    }
    if (stop) break;
    res.returns.push_back(ret);
    sum += ret;
    sum2 += ret * ret;
  }
  res.episodes = static_cast<int>(res.returns.size());
  if (res.episodes == 0) return res;
  const double n = res.episodes;
  res.mean = sum / n;
  res.stddev = std::sqrt(std::max(0.0, sum2 / n - res.mean * res.mean));
  res.stderr_mean = res.episodes > 1 ? res.stddev * std::sqrt(n / (n - 1.0)) / std::sqrt(n) : 0.0;
  return res;
}

}  // namespace lans
