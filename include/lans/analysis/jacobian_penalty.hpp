/// @file jacobian_penalty.hpp
/// @brief Prop. 2 / Prop. 5 as a measurement: the variance of the policy under a noise process G versus the
/// Jacobian penalty tr(J Σ_G Jᵀ), both estimated on recorded observations (docs/paper-readings.md §9).
///
/// For an observation o and a perturbation o* ~ G(o), Δ = o* − o:
///
///  (a) L_LANS(o) = E ‖π(o*) − E π(o*)‖² (Eq. 29), by Monte Carlo over N draws (divisor N − 1);
///  (b) tr(J_π(o) Σ_G(o) J_π(o)ᵀ) (Eq. 30) with J the central-difference Jacobian at o, and Σ_G either
///      the sample covariance of the same N draws of Δ ("sampled") or the covariance the noise model
///      states ("model"; Eq. 39 with the squared Δ_i of docs/paper-readings.md §8 for
///      hold_last_perturbation).
///
/// Prop. 5 says (a) = (b) + o(‖Δ‖²) for C¹ policies; for C² policies the relative gap is O(‖Δ‖), from the
/// covariance of JΔ with the quadratic term ½ ΔᵀHΔ. For a linear policy (a) equals the sampled (b) exactly
/// (same draws) and the model (b) up to Monte-Carlo error. With the sampled Σ the two estimates share their
/// draws, so their ratio is far less noisy than either number.
///
/// For a recurrent actor the hidden state is held at the recorded h_{t−1} (see actor_function): G perturbs
/// the current input only, the one-step version of LANS's sequence-level noising.
///
/// Prop. 2 is a small-Δ statement. On async_env inputs a masked reading moves the δ entry by
/// (δ_{t−1} + 1)·delta_scale ≥ 0.25 and the values by a whole inter-reading change, which for a ReLU actor
/// often crosses activation switches: the tests measure (a)/(b) ≈ 2.6 on a point-mass rollout with a small
/// random actor, 1.2 with Δ scaled by 0.1 and 1.01 with Δ scaled by 0.02. Report both numbers, not only
/// the ratio, and read the per-observation estimates.
#pragma once

#include <cmath>
#include <concepts>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "lans/analysis/finite_difference.hpp"
#include "lans/analysis/policy_eval.hpp"
#include "lans/core/error.hpp"
#include "lans/core/random.hpp"

namespace lans::analysis {

/// @brief A noise process G: `g(o, o_star, gen)` writes one draw o* ~ G(o) into o_star (sized like o, set to
/// o).
template <class G, class T>
concept Perturbation = requires(G& g, const nn::vector<T>& o, nn::vector<T>& out, lans::rng& r) {
  g(o, out, r);
};

/// @brief A noise process that also states its covariance Σ_G(o) = Cov(o* − o | o), d x d.
template <class G, class T>
concept PerturbationWithCovariance = Perturbation<G, T> && requires(const G& g, const nn::vector<T>& o) {
  { g.covariance(o) } -> std::convertible_to<Eigen::MatrixXd>;
};

namespace detail {

// Validates a group assignment (coordinate -> group id in [0, d)) and returns it, identity if empty.
inline std::vector<index> checked_groups(const char* where, std::vector<index> group, index d) {
  if (group.empty()) {
    for (index i = 0; i < d; ++i) group.push_back(i);
    return group;
  }
  if (static_cast<index>(group.size()) != d) {
    throw_invalid(where, "group.size()", group.size(), "must equal previous.size() = " + std::to_string(d));
  }
  for (std::size_t i = 0; i < group.size(); ++i) {
    if (group[i] < 0 || group[i] >= d) {
      throw_invalid(where, "group[" + std::to_string(i) + "]", group[i],
                    "must lie in [0, " + std::to_string(d) + ")");
    }
  }
  return group;
}

template <class T>
void check_previous(const char* where, const nn::vector<T>& previous) {
  if (previous.size() == 0) throw_invalid(where, "previous.size()", 0, "must be positive");
  for (index i = 0; i < previous.size(); ++i) {
    require_finite(where, "previous[" + std::to_string(i) + "]", previous(i));
  }
}

template <class T>
void check_same_size(const char* where, const Eigen::Ref<const nn::vector<T>>& o, index d) {
  if (o.size() != d) {
    throw_invalid(where, "o.size()", o.size(), "must equal previous.size() = " + std::to_string(d));
  }
}

}  // namespace detail

/// @brief Eq. 38: coordinate i becomes its previous reading õ_i with probability p_i, else stays o_i.
///
/// Coordinates sharing a group id switch together (one draw per group, in group-id order), as the values
/// and the δ entry of one channel do when its current reading is masked; without groups every coordinate
/// is its own group and Σ_G is the diagonal p_i (1 − p_i) Δ_i² of Eq. 39. For the async_env input layout,
/// set õ to the input the step would show if each channel's current reading were lost (values: the
/// previous reading, δ entry: the δ it would then show; unchanged for channels not read at this step and
/// for the action history, which makes Δ_i = 0 there).
template <class T>
class hold_last_perturbation {
 public:
  /// @brief Every coordinate independently replaced with probability p ∈ [0, 1].
  /// @param previous õ, the values the coordinates fall back to
  /// @param p the replacement probability
  hold_last_perturbation(nn::vector<T> previous, double p)
      : hold_last_perturbation(std::move(previous), Eigen::VectorXd::Constant(1, p), {}) {}

  /// @brief Per-coordinate probabilities p (size 1 or d), optionally grouped.
  /// @param previous õ, the values the coordinates fall back to (size d)
  /// @param p replacement probabilities, one for all coordinates or one per coordinate, each in [0, 1]
  /// @param group coordinate -> group id in [0, d); coordinates of a group switch together and must share p
  hold_last_perturbation(nn::vector<T> previous, const Eigen::VectorXd& p, std::vector<index> group = {})
      : prev_(std::move(previous)) {
    constexpr const char* where = "lans::analysis::hold_last_perturbation";
    detail::check_previous(where, prev_);
    const index d = prev_.size();
    if (p.size() != 1 && p.size() != d) {
      throw_invalid(where, "p.size()", p.size(), "must be 1 or previous.size() = " + std::to_string(d));
    }
    for (index i = 0; i < p.size(); ++i)
      require_in_closed(where, "p[" + std::to_string(i) + "]", p(i), 0.0, 1.0);
    p_ = p.size() == 1 ? Eigen::VectorXd::Constant(d, p(0)) : p;
    group_ = detail::checked_groups(where, std::move(group), d);
    p_group_.assign(static_cast<std::size_t>(d), 0.0);
    std::vector<bool> seen(static_cast<std::size_t>(d), false);
    for (index i = 0; i < d; ++i) {
      const auto gi = static_cast<std::size_t>(group_[static_cast<std::size_t>(i)]);
      if (seen[gi] && p_group_[gi] != p_(i)) {
        throw_invalid(where, "p[" + std::to_string(i) + "]", p_(i),
                      "must equal the p of the other coordinates of group " + std::to_string(gi));
      }
      seen[gi] = true;
      p_group_[gi] = p_(i);
    }
  }

  /// @brief One draw o* ~ G(o) into o_star.
  /// @param o the observation (size d)
  /// @param o_star the output (size d)
  /// @param g the generator
  void operator()(const Eigen::Ref<const nn::vector<T>>& o, Eigen::Ref<nn::vector<T>> o_star,
                  lans::rng& g) const {
    detail::check_same_size<T>("lans::analysis::hold_last_perturbation", o, prev_.size());
    flips_.resize(p_group_.size());
    for (std::size_t k = 0; k < p_group_.size(); ++k) flips_[k] = random::bernoulli(g, p_group_[k]);
    for (index i = 0; i < o.size(); ++i) {
      o_star(i) = flips_[static_cast<std::size_t>(group_[static_cast<std::size_t>(i)])] ? prev_(i) : o(i);
    }
  }

  /// @brief Σ_G(o): p (1 − p) Δ_i Δ_j within a group, 0 across groups (Eq. 39 without groups), Δ = õ − o.
  /// @param o the observation (size d)
  [[nodiscard]] Eigen::MatrixXd covariance(const Eigen::Ref<const nn::vector<T>>& o) const {
    detail::check_same_size<T>("lans::analysis::hold_last_perturbation::covariance", o, prev_.size());
    const Eigen::VectorXd delta = (prev_ - o).template cast<double>();
    const index d = delta.size();
    Eigen::MatrixXd s = Eigen::MatrixXd::Zero(d, d);
    for (index i = 0; i < d; ++i) {
      for (index j = 0; j < d; ++j) {
        if (group_[static_cast<std::size_t>(i)] == group_[static_cast<std::size_t>(j)]) {
          s(i, j) = p_(i) * (1.0 - p_(i)) * delta(i) * delta(j);
        }
      }
    }
    return s;
  }

  /// @brief õ.
  [[nodiscard]] const nn::vector<T>& previous() const noexcept { return prev_; }
  /// @brief Replacement probability per coordinate.
  [[nodiscard]] const Eigen::VectorXd& p() const noexcept { return p_; }
  /// @brief Group id per coordinate.
  [[nodiscard]] const std::vector<index>& group() const noexcept { return group_; }

 private:
  nn::vector<T> prev_;
  Eigen::VectorXd p_;
  std::vector<index> group_;
  std::vector<double> p_group_;
  mutable std::vector<char> flips_;
};

/// @brief One LANS step (Eq. 6, docs/paper-readings.md §5): draw c_b ~ U[c, 1] once, then each group falls
/// back to õ with probability 1 − c_b.
///
/// The shared c_b correlates the groups: with q = 1 − c_b ~ U[0, 1 − c], Σ_G(o)_ij = Δ_i Δ_j q̄ (1 − q̄) within
/// a group and Δ_i Δ_j Var(q) across groups, q̄ = (1 − c)/2, Var(q) = (1 − c)²/12.
template <class T>
class lans_step_perturbation {
 public:
  /// @brief LANS noise with minimum noise factor c ∈ (0, 1] (paper: 0.5).
  /// @param previous õ, the input with every group's current reading masked (size d)
  /// @param c lower end of the keep probability c_b ~ U[c, 1]
  /// @param group coordinate -> group id in [0, d) (empty: one group per coordinate)
  lans_step_perturbation(nn::vector<T> previous, double c, std::vector<index> group = {})
      : prev_(std::move(previous)), c_(c) {
    constexpr const char* where = "lans::analysis::lans_step_perturbation";
    detail::check_previous(where, prev_);
    require_in_open_closed(where, "c", c, 0.0, 1.0);
    group_ = detail::checked_groups(where, std::move(group), prev_.size());
  }

  /// @brief One draw o* ~ G(o) into o_star (draw order as lans_masking: c_b, then one Bernoulli per group
  /// id).
  /// @param o the observation (size d)
  /// @param o_star the output (size d)
  /// @param g the generator
  void operator()(const Eigen::Ref<const nn::vector<T>>& o, Eigen::Ref<nn::vector<T>> o_star,
                  lans::rng& g) const {
    detail::check_same_size<T>("lans::analysis::lans_step_perturbation", o, prev_.size());
    const double keep = c_ == 1.0 ? 1.0 : random::uniform<double>(g, c_, 1.0);
    flips_.resize(static_cast<std::size_t>(prev_.size()));
    for (auto& f : flips_) f = !random::bernoulli(g, keep);
    for (index i = 0; i < o.size(); ++i) {
      o_star(i) = flips_[static_cast<std::size_t>(group_[static_cast<std::size_t>(i)])] ? prev_(i) : o(i);
    }
  }

  /// @brief Σ_G(o) of the mixture (see the class description), Δ = õ − o.
  /// @param o the observation (size d)
  [[nodiscard]] Eigen::MatrixXd covariance(const Eigen::Ref<const nn::vector<T>>& o) const {
    detail::check_same_size<T>("lans::analysis::lans_step_perturbation::covariance", o, prev_.size());
    const Eigen::VectorXd delta = (prev_ - o).template cast<double>();
    const double qbar = (1.0 - c_) / 2.0, var_q = (1.0 - c_) * (1.0 - c_) / 12.0;
    Eigen::MatrixXd s = delta * delta.transpose();
    for (index i = 0; i < s.rows(); ++i) {
      for (index j = 0; j < s.cols(); ++j) {
        s(i, j) *= group_[static_cast<std::size_t>(i)] == group_[static_cast<std::size_t>(j)]
                       ? qbar * (1.0 - qbar)
                       : var_q;
      }
    }
    return s;
  }

  /// @brief c.
  [[nodiscard]] double c() const noexcept { return c_; }

 private:
  nn::vector<T> prev_;
  double c_;
  std::vector<index> group_;
  mutable std::vector<char> flips_;
};

/// @brief Options of the Prop. 2 measurement.
struct penalty_options {
  index samples = 1000;                          ///< Monte-Carlo draws o* ~ G(o) per observation (≥ 2)
  std::optional<double> jacobian_step;           ///< relative step of J; empty: default_jacobian_step<T>()
  index max_batch = 4096;                        ///< most columns per function call
  policy_output output = policy_output::action;  ///< the actor output (actor overloads only)
};

/// @brief Both sides of Prop. 5 at one observation (or their means over observations, Eq. 37).
struct penalty_estimate {
  double variance = 0.0;         ///< (a) E‖π(o*) − E π(o*)‖² (Eq. 29), Monte Carlo, divisor N − 1
  double variance_stderr = 0.0;  ///< Monte-Carlo standard error of variance (first order)
  double trace_sampled = 0.0;  ///< (b) tr(J Σ̂ Jᵀ), Σ̂ the sample covariance of the same draws of o* − o
  double trace_model = std::numeric_limits<double>::quiet_NaN();  ///< (b) with the model's Σ_G; NaN if none
  /// @brief (a) / (b) with the sampled covariance (NaN if both are zero).
  [[nodiscard]] double ratio_sampled() const { return variance / trace_sampled; }
  /// @brief (a) / (b) with the model covariance (NaN without one).
  [[nodiscard]] double ratio_model() const { return variance / trace_model; }
};

/// @brief Means of the per-observation estimates (Eq. 37) and the estimates themselves.
struct penalty_summary : penalty_estimate {
  index count = 0;                                ///< number of observations
  std::vector<penalty_estimate> per_observation;  ///< one estimate per observation, in input order
};

/// @brief Averages per-observation estimates; variance_stderr combines their Monte-Carlo errors.
/// @param estimates the per-observation estimates (non-empty)
[[nodiscard]] inline penalty_summary summarize_penalty(std::vector<penalty_estimate> estimates) {
  if (estimates.empty())
    throw_invalid("lans::analysis::summarize_penalty", "estimates.size()", 0, "must be positive");
  penalty_summary s;
  s.count = static_cast<index>(estimates.size());
  s.trace_model = 0.0;
  double se2 = 0.0;
  for (const auto& e : estimates) {
    s.variance += e.variance;
    s.trace_sampled += e.trace_sampled;
    s.trace_model += e.trace_model;
    se2 += e.variance_stderr * e.variance_stderr;
  }
  const auto n = static_cast<double>(s.count);
  s.variance /= n;
  s.trace_sampled /= n;
  s.trace_model /= n;
  s.variance_stderr = std::sqrt(se2) / n;
  s.per_observation = std::move(estimates);
  return s;
}

/// @brief Estimates (a) and (b) of Prop. 5 for a batched function f at one observation o under noise G.
/// @param f batched function, in x n -> out x n, in o's scalar
/// @param o the observation, one column
/// @param noise the noise process (see Perturbation); its covariance() is used when it has one
/// @param g generator for the draws
/// @param opt draws, Jacobian step and chunk size
template <class F, class Derived, class Noise>
[[nodiscard]] penalty_estimate jacobian_penalty_at(F&& f, const Eigen::MatrixBase<Derived>& o, Noise&& noise,
                                                   lans::rng& g, const penalty_options& opt = {}) {
  using T = typename Derived::Scalar;
  using G = std::remove_cvref_t<Noise>;
  static_assert(Perturbation<G, T>,
                "lans::analysis::jacobian_penalty_at: noise must be callable as "
                "noise(const nn::vector<T>& o, nn::vector<T>& o_star, lans::rng& g)");
  constexpr const char* where = "lans::analysis::jacobian_penalty_at";
  if (opt.samples < 2) throw_invalid(where, "samples", opt.samples, "must be at least 2");
  detail::check_max_batch(where, opt.max_batch);
  const double hj = opt.jacobian_step.value_or(default_jacobian_step<T>());
  require_positive(where, "jacobian_step", hj);
  require_column(where, "o", o);
  const nn::vector<T> o0 = o;
  const index d = o0.size(), n = opt.samples;

  nn::matrix<T> pts(d, n);
  nn::vector<T> buf(d);
  for (index s = 0; s < n; ++s) {
    buf = o0;
    noise(o0, buf, g);
    if (buf.size() != d) throw_invalid(where, "o_star.size()", buf.size(), "must equal o.size()");
    pts.col(s) = buf;
  }
  const Eigen::MatrixXd y = detail::evaluate_columns(f, pts, opt.max_batch, where).template cast<double>();

  penalty_estimate e;
  // (a): unbiased variance; its standard error from the spread of the squared deviations.
  const Eigen::VectorXd ybar = y.rowwise().mean();
  const Eigen::ArrayXd z = (y.colwise() - ybar).colwise().squaredNorm().transpose().array();
  const auto nd = static_cast<double>(n);
  e.variance = z.sum() / (nd - 1.0);
  const double z_sd = std::sqrt((z - z.mean()).square().sum() / (nd - 1.0));
  e.variance_stderr = nd / (nd - 1.0) * z_sd / std::sqrt(nd);

  // (b): J from central differences at o; Σ̂ from the same draws, so tr(J Σ̂ Jᵀ) = Var̂(J Δ).
  const Eigen::MatrixXd jac = fd_jacobian(f, o0, hj, fd_options{{}, opt.max_batch});
  if (jac.rows() != y.rows())
    throw_invalid(where, "f(x).rows()", jac.rows(), "must be the same for every call");
  const Eigen::MatrixXd w = jac * (pts.template cast<double>().colwise() - o0.template cast<double>());
  const Eigen::VectorXd wbar = w.rowwise().mean();
  e.trace_sampled = (w.colwise() - wbar).squaredNorm() / (nd - 1.0);
  if constexpr (PerturbationWithCovariance<G, T>) {
    const Eigen::MatrixXd sigma = noise.covariance(o0);
    require_shape(where, "covariance(o)", sigma, d, d, "o.size() x o.size()");
    e.trace_model = (jac * sigma).cwiseProduct(jac).sum();
  }
  return e;
}

/// @brief Prop. 2 on recorded actor steps: (a) and (b) per sample (hidden state fixed), and their means.
/// @param pi the actor (evaluated in its own scalar)
/// @param samples recorded (input, hidden state) pairs, non-empty (see capture)
/// @param noise_for `noise_for(k)` returns the noise process G for samples[k] (see Perturbation)
/// @param g generator for the draws
/// @param opt draws, Jacobian step, chunk size and the differentiated output
template <RecurrentActor Actor, class NoiseFor>
[[nodiscard]] penalty_summary jacobian_penalty(
    const Actor& pi, const std::vector<policy_sample<typename Actor::scalar>>& samples, NoiseFor&& noise_for,
    lans::rng& g, const penalty_options& opt = {}) {
  constexpr const char* where = "lans::analysis::jacobian_penalty";
  if (samples.empty()) throw_invalid(where, "samples.size()", 0, "must be positive");
  actor_function<Actor> f(pi, opt.output);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    detail::check_sample(where, samples[k], k, f.in_dim(), f.hidden_dim());
  }
  std::vector<penalty_estimate> est;
  est.reserve(samples.size());
  for (std::size_t k = 0; k < samples.size(); ++k) {
    f.set_hidden(samples[k].hidden);
    auto&& noise = noise_for(k);
    est.push_back(jacobian_penalty_at(f, samples[k].input, noise, g, opt));
  }
  return summarize_penalty(std::move(est));
}

namespace detail {
template <class T>
void check_previous_list(const char* where, const std::vector<policy_sample<T>>& samples,
                         const std::vector<nn::vector<T>>& previous) {
  if (previous.size() != samples.size()) {
    throw_invalid(where, "previous.size()", previous.size(),
                  "must equal samples.size() = " + std::to_string(samples.size()));
  }
  for (std::size_t k = 0; k < samples.size(); ++k) {
    if (previous[k].size() != samples[k].input.size()) {
      throw_invalid(where, "previous[" + std::to_string(k) + "].size()", previous[k].size(),
                    "must equal samples[" + std::to_string(k) +
                        "].input.size() = " + std::to_string(samples[k].input.size()));
    }
  }
}
}  // namespace detail

/// @brief jacobian_penalty with the Eq. 38 noise: coordinates of samples[k].input fall back to
/// previous[k] with probability p, the coordinates of one group together (no groups: Σ_G of Eq. 39).
/// @param pi the actor
/// @param samples recorded (input, hidden state) pairs, non-empty
/// @param previous õ per sample (same count and size as the inputs; `record_inputs` gives them as `masked`)
/// @param p replacement probability in [0, 1]
/// @param group coordinate -> group id (empty: every coordinate alone; see `input_encoding::groups()`)
/// @param g generator for the draws
/// @param opt draws, Jacobian step, chunk size and the differentiated output
template <RecurrentActor Actor>
[[nodiscard]] penalty_summary hold_last_penalty(
    const Actor& pi, const std::vector<policy_sample<typename Actor::scalar>>& samples,
    const std::vector<nn::vector<typename Actor::scalar>>& previous, double p,
    const std::vector<index>& group, lans::rng& g, const penalty_options& opt = {}) {
  using T = typename Actor::scalar;
  constexpr const char* where = "lans::analysis::hold_last_penalty";
  require_in_closed(where, "p", p, 0.0, 1.0);
  detail::check_previous_list(where, samples, previous);
  const Eigen::VectorXd pv = Eigen::VectorXd::Constant(1, p);
  return jacobian_penalty(
      pi, samples, [&](std::size_t k) { return hold_last_perturbation<T>(previous[k], pv, group); }, g, opt);
}

/// @brief hold_last_penalty with every coordinate switching alone (Eq. 38-40 exactly).
/// @param pi the actor
/// @param samples recorded (input, hidden state) pairs, non-empty
/// @param previous õ per sample (same count and size as the inputs)
/// @param p replacement probability in [0, 1]
/// @param g generator for the draws
/// @param opt draws, Jacobian step, chunk size and the differentiated output
template <RecurrentActor Actor>
[[nodiscard]] penalty_summary hold_last_penalty(
    const Actor& pi, const std::vector<policy_sample<typename Actor::scalar>>& samples,
    const std::vector<nn::vector<typename Actor::scalar>>& previous, double p, lans::rng& g,
    const penalty_options& opt = {}) {
  return hold_last_penalty(pi, samples, previous, p, std::vector<index>{}, g, opt);
}

/// @brief jacobian_penalty with the one-step LANS noise (lans_step_perturbation, Eq. 6): per draw
/// c_b ~ U[c, 1], and each group of samples[k].input falls back to previous[k] with probability 1 − c_b.
/// @param pi the actor
/// @param samples recorded (input, hidden state) pairs, non-empty
/// @param previous õ per sample (same count and size as the inputs; `record_inputs` gives them as `masked`)
/// @param c minimum noise factor in (0, 1] (paper: 0.5)
/// @param group coordinate -> group id (empty: every coordinate alone; see `input_encoding::groups()`)
/// @param g generator for the draws
/// @param opt draws, Jacobian step, chunk size and the differentiated output
template <RecurrentActor Actor>
[[nodiscard]] penalty_summary lans_step_penalty(
    const Actor& pi, const std::vector<policy_sample<typename Actor::scalar>>& samples,
    const std::vector<nn::vector<typename Actor::scalar>>& previous, double c,
    const std::vector<index>& group, lans::rng& g, const penalty_options& opt = {}) {
  using T = typename Actor::scalar;
  constexpr const char* where = "lans::analysis::lans_step_penalty";
  require_in_open_closed(where, "c", c, 0.0, 1.0);
  detail::check_previous_list(where, samples, previous);
  return jacobian_penalty(
      pi, samples, [&](std::size_t k) { return lans_step_perturbation<T>(previous[k], c, group); }, g, opt);
}

}  // namespace lans::analysis
