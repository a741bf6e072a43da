/// @file analysis.hpp
/// @brief Umbrella header of lans::analysis: the diagnostics the paper uses (curvature, Sec. 5.3; the
/// Prop. 2 variance-versus-Jacobian-penalty measurement, Sec. 3.3 and App. A.3).
///
/// Usage from an evaluation loop (o_t the network input column, s the actor's acting state):
///
///     std::vector<lans::analysis::policy_sample<float>> rec;
///     std::vector<lans::nn::vector<float>> prev;             // input if the current readings were lost
///     rec.push_back(lans::analysis::capture(o_t, s));        // before the step that consumes o_t
///     prev.push_back(o_if_masked);
///     pi.act_deterministic(o_t, s);
///     ...
///     auto c = lans::analysis::policy_curvature(pi, rec);    // c.mean, c.stddev, c.stderr_mean, c.values
///     lans::rng g(seed);
///     auto j = lans::analysis::hold_last_penalty(pi, rec, prev, 0.25, g);
///     // j.variance (a), j.trace_sampled and j.trace_model (b), j.ratio_sampled(), j.ratio_model()
#pragma once

#include "lans/analysis/curvature.hpp"
#include "lans/analysis/finite_difference.hpp"
#include "lans/analysis/jacobian_penalty.hpp"
#include "lans/analysis/policy_eval.hpp"
