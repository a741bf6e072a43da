/// @file async_input.hpp
/// @brief Recording what the Prop. 2 and curvature measurements need from an AMDP: for each observation
/// the network input with the GRU state held when the policy consumed it, and the input with the current
/// readings masked (õ of Eq. 38).
///
/// Masking the reading channel i got at step t (LANS, docs/paper-readings.md §5) changes only that
/// step's input in the channel's coordinates: its values fall back to the previous hold-last values and
/// its δ becomes δ_{t−1} + 1; channels not read at t, and the action history, are unchanged (Δ = 0
/// there). With the GRU state held at h_{t−1} this is the one-step form of LANS's noise; pass the
/// encoding's groups() so that a channel's values and δ switch together. The input layout is the
/// policy's own encoding (`encoded_policy::encoding()`).
#pragma once

#include <limits>
#include <vector>

#include "lans/acting/evaluate.hpp"
#include "lans/amdp/amdp_concepts.hpp"
#include "lans/analysis/policy_eval.hpp"
#include "lans/core/error.hpp"

namespace lans::analysis {

/// @brief Recorded inputs of a deterministic policy: o_t with h_{t−1}, and õ_t, one pair per observation.
template <class T>
struct recorded_inputs {
  std::vector<policy_sample<T>> samples;  ///< o_t (network input) with the GRU state before consuming it
  std::vector<nn::vector<T>> masked;      ///< õ_t: o_t with the readings of step t lost
};

/// @brief Runs the deterministic policy `pi` (an actor with its encoding) on `amdp` (episodes from `g`,
/// at most `max_frames` steps) and records `observations` pairs: every observation o_t with
/// 1 ≤ t < max_frames (o_0 has no predecessor to fall back to), in order, across as many episodes as
/// needed.
template <AsyncMdp A, PolicyFor<A> P>
[[nodiscard]] recorded_inputs<typename P::actor_type::scalar> record_inputs(const P& pi, A& amdp,
                                                                            int observations, int max_frames,
                                                                            rng& g) {
  using Actor = typename P::actor_type;
  using T = typename Actor::scalar;
  if (observations < 1)
    throw_invalid("lans::analysis::record_inputs", "observations", observations, "must be at least 1");
  recorded_inputs<T> rec;
  rec.samples.reserve(static_cast<std::size_t>(observations));
  rec.masked.reserve(static_cast<std::size_t>(observations));
  typename A::observation_type prev{};
  const auto& enc = pi.encoding();
  auto hook = [&](const eval_step<A, Actor>& s) {
    if (s.t >= 1 && s.t < max_frames) {
      rec.samples.push_back(capture(s.input, s.state));
      nn::vector<T> x(P::encoding_type::dim);
      enc.encode_masked(prev, s.observation, x);
      rec.masked.push_back(std::move(x));
    }
    prev = s.observation;
    return static_cast<int>(rec.samples.size()) < observations;
  };
  (void)evaluate(pi, amdp, std::numeric_limits<int>::max(), max_frames, g, hook);
  return rec;
}

}  // namespace lans::analysis
