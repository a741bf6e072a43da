/// @file curvature.hpp
/// @brief Policy curvature (Sec. 5.3): the Frobenius norm of the finite-difference Hessian of the policy
/// output with respect to the current observation, averaged over recorded observations.
///
/// For one recorded step (o_t, h_{t−1}) the policy is π_h(o) = output of one actor step from the fixed
/// GRU state h = h_{t−1} (see actor_function), and the curvature is
///
///     C(o_t) = ‖∇²_o π_h(o_t)‖_F = sqrt( Σ_k Σ_ij (∂² π_k / ∂o_i ∂o_j)² ),
///
/// the Frobenius norm of the out x d x d Hessian tensor (sum over output dimensions k of ‖H_k‖_F²). The
/// default output is the deterministic action tanh(μ) that the evaluation runs execute; μ or the full
/// distribution parameters [μ; log σ] can be chosen with curvature_options::output. The paper reports
/// the mean over 1K observations sampled from the evaluation environment.
///
/// Accuracy: central differences with relative step h have truncation error O(h²) in every Hessian
/// entry and rounding error ≈ 4 ε |π| / h² in the actor's scalar. The default h = ε^{1/4} balances the two
/// (1.9e-2 for float, 1.2e-4 for double).
///
/// ReLU embeddings and MLP layers make the actor piecewise smooth. Where a unit switches inside the
/// stencil the second difference measures O(slope jump / h) instead of a derivative, and such hits
/// occur for a fraction O(h) of the observations: in expectation they add about (density of switches)
/// x (slope jump), but as h shrinks they become rarer and larger, so a finite sample mostly misses
/// them. The mean is therefore the curvature at resolution h: compare policies at the same h, over many
/// observations, and read stderr_mean. A float actor at its default step sees many more switches than
/// a double twin at h = 1e-3 (on a small random actor the tests measure a 40x larger mean over 20
/// observations); for the smooth part alone, evaluate a double copy (actor<double> with
/// params().cast<double>()) at a small h.
///
/// Cost: 2k² + 1 actor steps per observation for k differentiated coordinates, batched in chunks of
/// max_batch columns; for wide inputs restrict curvature_options::coords (e.g. to the imputed values,
/// the first state_dim entries of the async_env input) or use fewer observations.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "lans/analysis/finite_difference.hpp"
#include "lans/analysis/policy_eval.hpp"
#include "lans/core/error.hpp"
#include "lans/core/summary.hpp"

namespace lans::analysis {

/// @brief Mean and spread of the per-observation curvature C(o) = ‖∇²π(o)‖_F.
struct curvature_stats {
  double mean = 0.0;           ///< mean of C over the observations
  double stddev = 0.0;         ///< sample standard deviation of C (divisor n − 1; 0 for one observation)
  double stderr_mean = 0.0;    ///< stddev / sqrt(n), the standard error of mean
  index count = 0;             ///< number of observations
  std::vector<double> values;  ///< C(o) per observation, in input order
};

/// @brief Options of policy_curvature: the differentiated output, coordinates and chunk size.
struct curvature_options : fd_options {
  policy_output output = policy_output::action;  ///< which output is differentiated
};

/// @brief Mean, standard deviation and standard error of a list of values.
/// @param values the per-observation values (non-empty)
[[nodiscard]] inline curvature_stats summarize_curvature(std::vector<double> values) {
  if (values.empty())
    throw_invalid("lans::analysis::summarize_curvature", "values.size()", 0, "must be positive");
  const sample_summary m = summarize(values);
  curvature_stats s;
  s.count = static_cast<index>(m.count);
  s.mean = m.mean;
  s.stddev = m.stddev;
  s.stderr_mean = m.stderr_mean;
  s.values = std::move(values);
  return s;
}

/// @brief Curvature statistics of a batched function f over `points` (each a column of f's input).
/// @param f batched function, in x n -> out x n, in the points' scalar
/// @param points the observations (non-empty)
/// @param h relative finite-difference step, positive
/// @param opt coordinates and chunk size
template <class F, class T>
[[nodiscard]] curvature_stats function_curvature(F&& f, const std::vector<nn::vector<T>>& points, double h,
                                                 const fd_options& opt = {}) {
  constexpr const char* where = "lans::analysis::function_curvature";
  require_positive(where, "h", h);
  if (points.empty()) throw_invalid(where, "points.size()", 0, "must be positive");
  std::vector<double> values;
  values.reserve(points.size());
  for (const auto& x : points) values.push_back(hessian_frobenius(fd_hessian(f, x, h, opt)));
  return summarize_curvature(std::move(values));
}

/// @brief Sec. 5.3 curvature of an actor over recorded steps: mean and spread of ‖∇²_o π_h(o)‖_F.
///
/// Each sample is evaluated from its own recorded hidden state, which is restored before every
/// perturbed evaluation; the samples and the actor are not modified.
/// @param pi the actor (evaluated in its own scalar)
/// @param samples recorded (input, hidden state) pairs, non-empty (see capture)
/// @param h relative finite-difference step, positive; default ε^{1/4} of the actor's scalar
/// @param opt differentiated output, coordinates (e.g. only the imputed values) and chunk size
template <RecurrentActor Actor>
[[nodiscard]] curvature_stats policy_curvature(
    const Actor& pi, const std::vector<policy_sample<typename Actor::scalar>>& samples,
    double h = default_hessian_step<typename Actor::scalar>(), const curvature_options& opt = {}) {
  constexpr const char* where = "lans::analysis::policy_curvature";
  require_positive(where, "h", h);
  if (samples.empty()) throw_invalid(where, "samples.size()", 0, "must be positive");
  detail::check_max_batch(where, opt.max_batch);
  actor_function<Actor> f(pi, opt.output);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    detail::check_sample(where, samples[k], k, f.in_dim(), f.hidden_dim());
  }
  std::vector<double> values;
  values.reserve(samples.size());
  for (const auto& s : samples) {
    f.set_hidden(s.hidden);
    values.push_back(hessian_frobenius(fd_hessian(f, s.input, h, opt)));
  }
  return summarize_curvature(std::move(values));
}

}  // namespace lans::analysis
