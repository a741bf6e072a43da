/// @file analysis.hpp
/// @brief Umbrella header of lans::analysis: the diagnostics the paper uses (curvature, Sec. 5.3; the
/// Prop. 2 variance-versus-Jacobian-penalty measurement, Sec. 3.3 and App. A.3).
///
/// Usage with a trained policy `pi` (an actor with its encoding: `trainer.policy()`, or
/// `lans::policy_for<A>(agent.actor(), agent.layout())` after `load_agent`) and an AMDP `env` (any
/// `lans::AsyncMdp`, e.g. `lans::at_omega(target, 0.2)`):
///
///     namespace an = lans::analysis;
///     lans::rng g(seed);
///     auto rec = an::record_inputs(pi, env, 1000, 1024, g);        // o_t with h_{t−1}, and õ_t (Eq. 38)
///     auto c = an::policy_curvature(pi.actor(), rec.samples);     // c.mean, c.stddev, c.stderr_mean,
///     c.values auto groups = pi.encoding().groups(); auto j = an::lans_step_penalty(pi.actor(), rec.samples,
///     rec.masked, 0.5, groups, g);
///     // j.variance (a), j.trace_sampled and j.trace_model (b), j.ratio_sampled(), j.ratio_model(),
///     // j.per_observation; hold_last_penalty(pi.actor(), rec.samples, rec.masked, p, groups, g) for a fixed
///     p
#pragma once

#include "lans/analysis/async_input.hpp"
#include "lans/analysis/curvature.hpp"
#include "lans/analysis/finite_difference.hpp"
#include "lans/analysis/jacobian_penalty.hpp"
#include "lans/analysis/policy_eval.hpp"
