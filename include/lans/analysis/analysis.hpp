/// @file analysis.hpp
/// @brief Umbrella header of lans::analysis: the diagnostics the paper uses (curvature, Sec. 5.3; the
/// Prop. 2 variance-versus-Jacobian-penalty measurement, Sec. 3.3 and App. A.3).
///
/// Usage from an evaluation loop on an async_env `env` (s the actor's acting state; the input is
/// env.network_input() cast to the actor's scalar):
///
///     namespace an = lans::analysis;
///     std::vector<an::policy_sample<float>> rec;
///     std::vector<lans::nn::vector<float>> masked;
///     // at step t ≥ 1, with prev and cur the observations of t − 1 and t, before acting on cur:
///     rec.push_back(an::capture(an::network_input(env, cur).cast<float>(), s));
///     masked.push_back(an::masked_input(env, prev, cur).cast<float>());   // õ of Eq. 38
///     pi.act_deterministic(rec.back().input, s);
///     ...
///     auto c = an::policy_curvature(pi, rec);             // c.mean, c.stddev, c.stderr_mean, c.values
///     lans::rng g(seed);
///     auto j = an::lans_step_penalty(pi, rec, masked, 0.5, an::channel_groups(env), g);
///     // j.variance (a), j.trace_sampled and j.trace_model (b), j.ratio_sampled(), j.ratio_model(),
///     // j.per_observation; hold_last_penalty(pi, rec, masked, p, groups, g) for a fixed p
#pragma once

#include "lans/analysis/async_input.hpp"
#include "lans/analysis/curvature.hpp"
#include "lans/analysis/finite_difference.hpp"
#include "lans/analysis/jacobian_penalty.hpp"
#include "lans/analysis/policy_eval.hpp"
