/// @file actor.hpp
/// @brief SAC actor: the recurrent backbone with a tanh-squashed Gaussian head (Sec. 3.2, App. B).
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>

#include "lans/core/error.hpp"
#include "lans/core/random.hpp"
#include "lans/nn/backbone.hpp"
#include "lans/nn/detail/backbone_owner.hpp"
#include "lans/nn/parallel.hpp"

namespace lans::nn {

/// @brief Backbone sizes plus the clamp of the log standard deviation (SAC's customary [-20, 2]).
struct actor_spec : backbone_spec {
  static constexpr double log_std_min = -20.0;  ///< lower clamp of log sigma
  static constexpr double log_std_max = 2.0;    ///< upper clamp of log sigma
};

namespace detail {
// A backbone-only spec (without log-std bounds) gets actor_spec's bounds.
template <class S>
constexpr double spec_log_std_min() {
  if constexpr (requires { S::log_std_min; }) {
    return S::log_std_min;
  } else {
    return actor_spec::log_std_min;
  }
}
template <class S>
constexpr double spec_log_std_max() {
  if constexpr (requires { S::log_std_max; }) {
    return S::log_std_max;
  } else {
    return actor_spec::log_std_max;
  }
}
}  // namespace detail

/// @brief pi(a | o_{<=t}): backbone(obs) -> (mu, log sigma) -> a = tanh(mu + sigma * eps), eps ~ N(0, I).
///
/// The backbone's output rows are [mu (act_dim); raw log sigma (act_dim)]; log sigma is clamped to
/// [log_std_min, log_std_max]. The log-probability includes the tanh correction in the stable form
/// log(1 - tanh(u)^2) = 2 (log 2 - u - softplus(-2u)). Noise is drawn column by column (column t*B + b,
/// then action rows) with lans::random::normal, so the same generator state gives the same actions.
template <NnScalar T, BackboneSpec Spec = actor_spec>
class actor : public detail::backbone_owner<T, Spec> {
  using owner = detail::backbone_owner<T, Spec>;
  using owner::net_;
  static_assert(detail::spec_log_std_min<Spec>() < detail::spec_log_std_max<Spec>(),
                "lans::nn::actor: Spec::log_std_min must be below Spec::log_std_max");

 public:
  using scalar = T;
  using spec = Spec;
  using typename owner::backbone_type;

  /// @brief Acting state: the backbone's hidden state and buffers, plus the noise and the action.
  struct step_state {
    typename backbone_type::step_state net;
    matrix<T> eps;     ///< act_dim x B
    matrix<T> action;  ///< act_dim x B, the last action returned
    /// @brief Zeroes the hidden state (start of an episode).
    void reset() { net.reset(); }
    /// @brief The GRU state carried between calls (hidden x B).
    [[nodiscard]] const matrix<T>& hidden() const noexcept { return net.h; }
  };

  /// @brief An actor for obs_dim observations and act_dim actions, parameters from `seed`, Spec's log-std
  /// bounds.
  actor(index obs_dim, index act_dim, std::uint64_t seed = 0)
      : actor(obs_dim, act_dim, seed, static_cast<T>(detail::spec_log_std_min<Spec>()),
              static_cast<T>(detail::spec_log_std_max<Spec>())) {}

  /// @brief As above with explicit log-std bounds; log_std_min < log_std_max.
  actor(index obs_dim, index act_dim, std::uint64_t seed, T log_std_min, T log_std_max)
      : owner(obs_dim, 2 * checked_act(act_dim), seed), act_(act_dim), lo_(log_std_min), hi_(log_std_max) {
    if (!(log_std_min < log_std_max)) {
      throw_invalid("lans::nn::actor", "log_std_min", log_std_min, "must be below log_std_max");
    }
  }

  /// @brief Observation features.
  [[nodiscard]] index obs_dim() const noexcept { return net_.in_dim(); }
  /// @brief Action dimensions.
  [[nodiscard]] index act_dim() const noexcept { return act_; }
  /// @brief Lower log-std clamp.
  [[nodiscard]] T log_std_min() const noexcept { return lo_; }
  /// @brief Upper log-std clamp.
  [[nodiscard]] T log_std_max() const noexcept { return hi_; }

  /// @brief Training forward over a sequence batch, drawing eps from g (reparameterised sample).
  /// @param obs observations, obs_dim x L*B, time-major
  /// @param batch B
  /// @param g generator for the noise
  /// @param mask null or 1 x L*B validity mask
  /// @param h0 null or hidden x B initial state
  void forward(const Eigen::Ref<const matrix<T>>& obs, index batch, lans::rng& g,
               const row_mask<T>* mask = nullptr, const matrix<T>* h0 = nullptr) {
    const index n = obs.cols();
    eps_.resize(act_, n);
    // The generator's draws in its order on one core, then the logarithms and cosines, which take most
    // of a normal's time (22 ns on Zen 5, 0.27 ms a batch), on both: the numbers of normal<T>(g).
    uniforms_.resize(2 * act_, n);
    for (index j = 0; j < n; ++j) {
      for (index i = 0; i < act_; ++i) {
        uniforms_(2 * i, j) = lans::random::uniform01_open_left(g);
        uniforms_(2 * i + 1, j) = lans::random::uniform01(g);
      }
    }
    parallel_cols(n, [&](index c0, index nc) {
      for (index j = c0; j < c0 + nc; ++j) {
        for (index i = 0; i < act_; ++i)
          eps_(i, j) = lans::random::normal_from_uniforms<T>(uniforms_(2 * i, j), uniforms_(2 * i + 1, j));
      }
    });
    run(obs, batch, mask, h0);
  }

  /// @brief Training forward with caller-given noise eps (act_dim x L*B): deterministic, for gradient checks.
  /// @param obs observations, obs_dim x L*B
  /// @param batch B
  /// @param eps standard normal noise, act_dim x L*B
  /// @param mask null or validity mask
  /// @param h0 null or initial state
  void forward_with_noise(const Eigen::Ref<const matrix<T>>& obs, index batch,
                          const Eigen::Ref<const matrix<T>>& eps, const row_mask<T>* mask = nullptr,
                          const matrix<T>* h0 = nullptr) {
    require_shape("lans::nn::actor::forward_with_noise", "eps", eps, act_, obs.cols(),
                  "act_dim x obs.cols()");
    eps_ = eps;
    run(obs, batch, mask, h0);
  }

  /// @brief Sampled actions a = tanh(u), act_dim x L*B.
  [[nodiscard]] const matrix<T>& action() const noexcept { return a_; }
  /// @brief log pi(a | history) per column, 1 x L*B (tanh-corrected).
  [[nodiscard]] const row_vector<T>& log_prob() const noexcept { return logp_; }
  /// @brief Deterministic actions tanh(mu), act_dim x L*B (evaluation).
  [[nodiscard]] const matrix<T>& mean_action() const noexcept { return mean_a_; }
  /// @brief mu, act_dim x L*B.
  [[nodiscard]] auto mean() const { return net_.output().topRows(act_); }
  /// @brief Clamped log sigma, act_dim x L*B.
  [[nodiscard]] const matrix<T>& log_std() const noexcept { return ls_; }
  /// @brief The noise eps of the last forward.
  [[nodiscard]] const matrix<T>& noise() const noexcept { return eps_; }

  /// @brief Backward of the last forward from dL/d action (act_dim x L*B) and dL/d log_prob (1 x L*B).
  /// @param d_action gradient with respect to action()
  /// @param d_log_prob gradient with respect to log_prob()
  /// @param mode params (training), input (obs_grad only) or both
  void backward(const Eigen::Ref<const matrix<T>>& d_action,
                const Eigen::Ref<const row_vector<T>>& d_log_prob, grad_mode mode = grad_mode::params) {
    backward_impl(d_action, d_log_prob, nullptr, mode);
  }

  /// @brief As above, plus dL/d mean_action (act_dim x L*B), e.g. for a loss on the deterministic action.
  /// @param d_action gradient with respect to action()
  /// @param d_log_prob gradient with respect to log_prob()
  /// @param d_mean_action gradient with respect to mean_action()
  /// @param mode params, input or both
  void backward(const Eigen::Ref<const matrix<T>>& d_action,
                const Eigen::Ref<const row_vector<T>>& d_log_prob,
                const Eigen::Ref<const matrix<T>>& d_mean_action, grad_mode mode) {
    backward_impl(d_action, d_log_prob, &d_mean_action, mode);
  }

  /// @brief dL/d obs of the last backward with grad_mode::input or both (obs_dim x L*B).
  [[nodiscard]] const matrix<T>& obs_grad() const noexcept { return net_.input_grad(); }

  /// @brief An acting state for `batch` parallel environments (hidden state zero). Allocate once.
  [[nodiscard]] step_state make_step_state(index batch = 1) const {
    step_state s{net_.make_step_state(batch), matrix<T>(act_, batch), matrix<T>(act_, batch)};
    return s;
  }

  /// @brief One acting step: obs (obs_dim x B) -> sampled action (act_dim x B); carries s's hidden state.
  ///
  /// No heap allocation. Draws act_dim normals per column from g, in the same order as forward().
  const matrix<T>& act(const Eigen::Ref<const matrix<T>>& obs, step_state& s, lans::rng& g) const {
    const matrix<T>& y = net_.step(obs, s.net);
    for (index j = 0; j < s.eps.cols(); ++j) {
      for (index i = 0; i < act_; ++i) s.eps(i, j) = lans::random::normal<T>(g);
    }
    s.action.array() =
        (y.topRows(act_).array() + y.bottomRows(act_).array().max(lo_).min(hi_).exp() * s.eps.array()).tanh();
    return s.action;
  }

  /// @brief One acting step returning the deterministic action tanh(mu) (evaluation); no heap allocation.
  const matrix<T>& act_deterministic(const Eigen::Ref<const matrix<T>>& obs, step_state& s) const {
    const matrix<T>& y = net_.step(obs, s.net);
    s.action.array() = y.topRows(act_).array().tanh();
    return s.action;
  }

 private:
  static index checked_act(index act_dim) {
    if (act_dim <= 0) throw_invalid("lans::nn::actor", "act_dim", act_dim, "must be positive");
    return act_dim;
  }

  static auto softplus(const auto& x) { return x.max(T(0)) + (-x.abs()).exp().log1p(); }

  void run(const Eigen::Ref<const matrix<T>>& obs, index batch, const row_mask<T>* mask,
           const matrix<T>* h0) {
    const matrix<T>& y = net_.forward(obs, batch, mask, h0);
    const index n = y.cols();
    ls_ = y.bottomRows(act_).array().max(lo_).min(hi_).matrix();
    std_ = ls_.array().exp().matrix();
    u_ = (y.topRows(act_).array() + std_.array() * eps_.array()).matrix();
    a_ = u_.array().tanh().matrix();
    mean_a_ = y.topRows(act_).array().tanh().matrix();
    const T half_log_2pi = T(0.5) * std::log(T(2) * std::numbers::pi_v<T>);
    const T log2 = std::numbers::ln2_v<T>;
    logp_.resize(n);
    // log N(u; mu, sigma) - sum log(1 - tanh(u)^2), the tanh correction in its stable form.
    logp_ = ((T(-0.5) * eps_.array().square() - ls_.array() - half_log_2pi).colwise().sum() -
             (T(2) * (log2 - u_.array() - softplus(T(-2) * u_.array()))).colwise().sum())
                .matrix();
  }

  void backward_impl(const Eigen::Ref<const matrix<T>>& d_action,
                     const Eigen::Ref<const row_vector<T>>& d_log_prob,
                     const Eigen::Ref<const matrix<T>>* d_mean, grad_mode mode) {
    const index n = a_.cols();
    require_shape("lans::nn::actor::backward", "d_action", d_action, act_, n,
                  "act_dim x L*B of the last forward");
    require_shape("lans::nn::actor::backward", "d_log_prob", d_log_prob, 1, n, "1 x L*B of the last forward");
    dy_.resize(2 * act_, n);
    auto du = dy_.topRows(act_);
    // d a/du = 1 - a^2; d logp/du = 2 tanh(u) (the correction term); u = mu + sigma eps.
    du.array() =
        d_action.array() * (T(1) - a_.array().square()) + (T(2) * a_.array()).rowwise() * d_log_prob.array();
    const auto raw = net_.output().bottomRows(act_).array();
    dy_.bottomRows(act_).array() =
        ((du.array() * std_.array() * eps_.array()).rowwise() - d_log_prob.array()) *
        (raw >= lo_ && raw <= hi_).template cast<T>();
    if (d_mean != nullptr) du.array() += d_mean->array() * (T(1) - mean_a_.array().square());
    net_.backward(dy_, mode);
  }

  index act_;
  T lo_, hi_;
  matrix<T> eps_, ls_, std_, u_, a_, mean_a_, dy_;
  matrix<double> uniforms_;  // forward()'s draws, two a noise entry
  row_vector<T> logp_;
};

}  // namespace lans::nn
