/// @file critic.hpp
/// @brief SAC critic Q(o, a): the recurrent backbone on concat(observation, action) -> scalar.
#pragma once

#include <cstdint>

#include "lans/core/error.hpp"
#include "lans/nn/backbone.hpp"
#include "lans/nn/detail/backbone_owner.hpp"

namespace lans::nn {

/// @brief Critic sizes; the same backbone as the actor (App. B), weights not shared.
struct critic_spec : backbone_spec {};

/// @brief Q_phi(o_t, a_t, h_t): the backbone with input rows [obs; action] and one output row.
template <NnScalar T, BackboneSpec Spec = critic_spec>
class critic : public detail::backbone_owner<T, Spec> {
  using owner = detail::backbone_owner<T, Spec>;
  using owner::net_;

 public:
  using scalar = T;
  using spec = Spec;
  using typename owner::backbone_type;

  /// @brief A critic for obs_dim observations and act_dim actions, parameters from `seed`.
  critic(index obs_dim, index act_dim, std::uint64_t seed = 0)
      : owner(checked(obs_dim, "obs_dim") + checked(act_dim, "act_dim"), 1, seed),
        obs_(obs_dim),
        act_(act_dim) {}

  /// @brief Observation features.
  [[nodiscard]] index obs_dim() const noexcept { return obs_; }
  /// @brief Action dimensions.
  [[nodiscard]] index act_dim() const noexcept { return act_; }

  /// @brief Q over a sequence batch; returns 1 x L*B values (valid until the next forward).
  /// @param obs observations, obs_dim x L*B, time-major
  /// @param act actions, act_dim x L*B
  /// @param batch B
  /// @param mask null or 1 x L*B validity mask
  /// @param h0 null or hidden x B initial state
  const row_vector<T>& forward(const Eigen::Ref<const matrix<T>>& obs, const Eigen::Ref<const matrix<T>>& act,
                               index batch, const row_mask<T>* mask = nullptr,
                               const matrix<T>* h0 = nullptr) {
    stack("lans::nn::critic::forward", obs, act, x_);
    q_ = net_.forward(x_, batch, mask, h0);
    return q_;
  }

  /// @brief Backward of the last forward from dL/dQ (1 x L*B).
  /// @param dq gradient with respect to the Q values
  /// @param mode params (critic update), input (frozen critic in the actor loss: only action_grad()) or both
  void backward(const Eigen::Ref<const row_vector<T>>& dq, grad_mode mode = grad_mode::params) {
    net_.backward(Eigen::Map<const matrix<T>>(dq.data(), 1, dq.cols()), mode);
  }

  /// @brief The memory pass over the replayed (observation, action) sequence: the states h_t the
  /// branch evaluations start from (Sec. 3.2: the critic's state summarises the history lived).
  /// @param obs observations, obs_dim x L*B, time-major
  /// @param act replayed actions, act_dim x L*B
  /// @param batch B
  /// @param mask null or 1 x L*B validity mask
  /// @param h0 null or hidden x B initial state
  void forward_memory(const Eigen::Ref<const matrix<T>>& obs, const Eigen::Ref<const matrix<T>>& act,
                      index batch, const row_mask<T>* mask = nullptr, const matrix<T>* h0 = nullptr) {
    stack("lans::nn::critic::forward_memory", obs, act, xm_);
    net_.forward_memory(xm_, batch, mask, h0);
  }

  /// @brief Q_t(o_t, a'_t, h_{t-1}) at every column, h_{t-1} from the last forward_memory(); 1 x L*B.
  ///
  /// The evaluated action a'_t enters only its own step's Q (docs/paper-readings.md §17): one GRU cell
  /// step from the replayed state plus the head, batched over all columns. With a' the replayed actions this
  /// is forward()'s Q.
  /// @param obs the observations of the memory pass, obs_dim x L*B
  /// @param act evaluated actions, act_dim x L*B
  const row_vector<T>& forward_branch(const Eigen::Ref<const matrix<T>>& obs,
                                      const Eigen::Ref<const matrix<T>>& act) {
    stack("lans::nn::critic::forward_branch", obs, act, xb_);
    qb_ = net_.forward_branch(xb_);
    return qb_;
  }

  /// @brief Backward of the last forward_branch() from dL/dQ (1 x L*B); input mode gives
  /// branch_action_grad().
  void backward_branch(const Eigen::Ref<const row_vector<T>>& dq, grad_mode mode = grad_mode::input) {
    net_.backward_branch(Eigen::Map<const matrix<T>>(dq.data(), 1, dq.cols()), mode);
  }

  /// @brief dL/d evaluated action of the last backward_branch() with input or both (act_dim x L*B).
  [[nodiscard]] auto branch_action_grad() const { return net_.branch_input_grad().bottomRows(act_); }
  /// @brief dL/d obs through the branch step alone (the memory pass's use of obs excluded), obs_dim x L*B.
  [[nodiscard]] auto branch_obs_grad() const { return net_.branch_input_grad().topRows(obs_); }
  /// @brief The Q values of the last forward_branch().
  [[nodiscard]] const row_vector<T>& branch_q() const noexcept { return qb_; }

  /// @brief dL/d action of the last backward with grad_mode::input or both (act_dim x L*B).
  [[nodiscard]] auto action_grad() const { return net_.input_grad().bottomRows(act_); }
  /// @brief dL/d obs of the last backward with grad_mode::input or both (obs_dim x L*B).
  [[nodiscard]] auto obs_grad() const { return net_.input_grad().topRows(obs_); }
  /// @brief The Q values of the last forward.
  [[nodiscard]] const row_vector<T>& q() const noexcept { return q_; }

 private:
  static index checked(index v, const char* name) {
    if (v <= 0) throw_invalid("lans::nn::critic", name, v, "must be positive");
    return v;
  }

  void stack(const char* where, const Eigen::Ref<const matrix<T>>& obs,
             const Eigen::Ref<const matrix<T>>& act, matrix<T>& x) const {
    require_shape(where, "obs", obs, obs_, obs.cols(), "obs_dim x N");
    require_shape(where, "act", act, act_, obs.cols(), "act_dim x obs.cols()");
    x.resize(obs_ + act_, obs.cols());
    x.topRows(obs_) = obs;
    x.bottomRows(act_) = act;
  }

  index obs_, act_;
  matrix<T> x_, xm_, xb_;
  row_vector<T> q_, qb_;
};

}  // namespace lans::nn
