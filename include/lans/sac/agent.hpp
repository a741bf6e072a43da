/// @file agent.hpp
/// @brief Recurrent SAC (Haarnoja et al. 2018; Sec. 3.2): GRU actor, twin GRU critics and their targets.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <istream>
#include <ostream>
#include <string>
#include <string_view>
#include <utility>

#include <Eigen/Core>

#include "lans/core/archive.hpp"
#include "lans/core/random.hpp"
#include "lans/core/record_io.hpp"
#include "lans/data/input_layout.hpp"
#include "lans/nn/nn.hpp"
#include "lans/policy/checkpoint_head.hpp"
#include "lans/sac/critic_memory.hpp"
#include "lans/sac/sac_spec.hpp"

namespace lans::sac {

/// @brief Losses and temperature of one gradient step.
struct update_stats {
  double critic_loss = 0;  ///< mean over valid steps of (Q1 − y)² + (Q2 − y)², halved
  double actor_loss = 0;   ///< mean over valid steps of α log π − min Q
  double alpha = 0;        ///< α used in this step
  double entropy = 0;      ///< − mean log π over valid steps
};

/// @brief The networks and optimisers of recurrent SAC, and its gradient step on a prepared batch.
///
/// Inputs are network-input sequences (in_dim × L_w·B, time-major) whose column t+B·… holds o_{t}; the
/// loss covers the columns whose `mask` is 1, each a transition t → t+1 to the next column of the same
/// window. Actions live in [−1, 1] (tanh space). Twin critics and their Polyak targets, automatic
/// entropy tuning towards −|A| from α = 1 (docs/paper-readings.md §11, §18), Adam everywhere; bootstrapping
/// through truncation but not termination
/// (`terminated` = 1 stops it).
///
/// The agent owns the description of its input (`layout()`: channels, their sizes, k, the δ scale),
/// made from the AMDP's space when training starts and saved with the networks, so that a loaded policy
/// says what it reads and is refused for an AMDP of another shape (`encoding_for<A>::from_layout`).
template <class Spec = default_spec>
class agent {
 public:
  using actor_type = nn::actor<float, typename Spec::actor_spec>;     ///< π_θ
  using critic_type = nn::critic<float, typename Spec::critic_spec>;  ///< Q_φ

  /// @brief Networks reading inputs laid out as `layout` (`layout.dim()` features, `layout.action_dim`
  /// actions), initialised from `seed`.
  agent(input_layout layout, std::uint64_t seed, const train_config& cfg)
      : cfg_(cfg),
        layout_(std::move(layout)),
        actor_(layout_.dim(), layout_.action_dim, seed),
        q1_(layout_.dim(), layout_.action_dim, seed + 1),
        q2_(layout_.dim(), layout_.action_dim, seed + 2),
        q1_target_(q1_),
        q2_target_(q2_),
        actor_opt_(actor_, adam_cfg(cfg)),
        q1_opt_(q1_, adam_cfg(cfg)),
        q2_opt_(q2_, adam_cfg(cfg)),
        alpha_opt_(1, nn::adam_config{cfg.lr, 0.9, 0.999, 1e-8, 0.0}),
        log_alpha_(nn::vector<float>::Constant(1, static_cast<float>(std::log(cfg.initial_alpha)))),
        d_log_alpha_(nn::vector<float>::Zero(1)),
        target_entropy_(-static_cast<double>(layout_.action_dim)) {}

  /// @brief One SAC gradient step (critics, then actor through the updated critics, then α, then targets).
  update_stats update(const nn::matrix<float>& obs, const nn::matrix<float>& actions,
                      const Eigen::Array<float, 1, Eigen::Dynamic>& rewards,
                      const Eigen::Array<float, 1, Eigen::Dynamic>& terminated,
                      const Eigen::Array<float, 1, Eigen::Dynamic>& mask, int batch, rng& g) {
    const Eigen::Index n = obs.cols();
    const double valid = std::max(1.0, static_cast<double>(mask.sum()));
    const float alpha = std::exp(log_alpha_[0]);
    const auto gamma = static_cast<float>(cfg_.gamma), rs = static_cast<float>(cfg_.reward_scale);

    // 1. Sample ã_t, log π(ã_t) at every step of the window (the tape is kept for the actor update).
    actor_.forward(obs, batch, g);
    // References into the actor's tape: it is not run forward again before its backward.
    const nn::matrix<float>& a_pi = actor_.action();
    const nn::row_vector<float>& logp = actor_.log_prob();

    // 2. Targets y_t = rs r_t + γ (1 − d_t)(min Q'(o_{t+1}, ã_{t+1}, h_{t+1}) − α log π(ã_{t+1})), next =
    // column + B. `replayed`: h_{t+1} from the replayed a_0 … a_t (Sec. 3.2, docs/paper-readings.md §17),
    // ã_{t+1} only in its own step.
    nn::row_vector<float> qt1, qt2;
    const bool replayed = cfg_.critic_memory == critic_memory_mode::replayed;
    auto q_sampled = [&](critic_type& q, nn::row_vector<float>& out) {
      if (replayed) {
        q.forward_memory(obs, actions, batch);
        out = q.forward_branch(obs, a_pi);
      } else {
        out = q.forward(obs, a_pi, batch);
      }
    };
    nn::parallel_invoke([&] { q_sampled(q1_target_, qt1); }, [&] { q_sampled(q2_target_, qt2); });
    y_.setZero(n);
    for (Eigen::Index c = 0; c + batch < n; ++c) {
      if (mask(c) == 0.f) continue;
      const Eigen::Index nx = c + batch;
      const float soft = std::min(qt1(nx), qt2(nx)) - alpha * logp(nx);
      y_(c) = rs * rewards(c) + gamma * (1.f - terminated(c)) * soft;
    }

    // 3. Critic regression on the replayed actions, averaged over valid steps only.
    double l1 = 0, l2 = 0;
    auto critic_step = [&](critic_type& q, nn::adam<float>& opt, double& loss) {
      const nn::row_vector<float>& qv = q.forward(obs, actions, batch);
      nn::row_vector<float> dq = (qv.array() - y_.array()) * mask;
      loss = static_cast<double>(dq.squaredNorm()) / valid;
      dq *= static_cast<float>(2.0 / valid);
      q.zero_grad();
      q.backward(dq, nn::grad_mode::params);
      opt.step(q);
    };
    nn::parallel_invoke([&] { critic_step(q1_, q1_opt_, l1); }, [&] { critic_step(q2_, q2_opt_, l2); });

    // 4. Actor: mean(α log π − min(Q1, Q2)) through the frozen, updated critics (input gradients only).
    // `replayed`: ∂Q/∂ã_t reaches the actor only through Q_t, whose state is the replayed h_t.
    nn::row_vector<float> qa1, qa2;
    nn::parallel_invoke([&] { q_sampled(q1_, qa1); }, [&] { q_sampled(q2_, qa2); });
    nn::row_vector<float> d1 = nn::row_vector<float>::Zero(n), d2 = nn::row_vector<float>::Zero(n);
    double actor_loss = 0, logp_sum = 0;
    for (Eigen::Index c = 0; c < n; ++c) {
      if (mask(c) == 0.f) continue;
      const bool first = qa1(c) <= qa2(c);
      actor_loss += alpha * logp(c) - (first ? qa1(c) : qa2(c));
      logp_sum += logp(c);
      (first ? d1 : d2)(c) = static_cast<float>(-1.0 / valid);
    }
    nn::matrix<float> d_action;
    if (replayed) {
      nn::parallel_invoke([&] { q1_.backward_branch(d1, nn::grad_mode::input); },
                          [&] { q2_.backward_branch(d2, nn::grad_mode::input); });
      d_action = q1_.branch_action_grad() + q2_.branch_action_grad();
    } else {
      nn::parallel_invoke([&] { q1_.backward(d1, nn::grad_mode::input); },
                          [&] { q2_.backward(d2, nn::grad_mode::input); });
      d_action = q1_.action_grad() + q2_.action_grad();
    }
    const nn::row_vector<float> d_logp = (mask * static_cast<float>(alpha / valid)).matrix();
    actor_.zero_grad();
    actor_.backward(d_action, d_logp);
    actor_opt_.step(actor_);

    // 5. Temperature: L(log α) = −log α · mean(log π + target entropy), target entropy −|A|
    // (docs/paper-readings.md §18).
    d_log_alpha_[0] = static_cast<float>(-(logp_sum / valid + target_entropy_));
    alpha_opt_.step(log_alpha_, d_log_alpha_);

    // 6. Targets.
    nn::parallel_invoke([&] { nn::polyak_update(q1_target_, q1_, static_cast<float>(cfg_.tau)); },
                        [&] { nn::polyak_update(q2_target_, q2_, static_cast<float>(cfg_.tau)); });

    return {0.5 * (l1 + l2), actor_loss / valid, alpha, -logp_sum / valid};
  }

  /// @brief The actor.
  [[nodiscard]] const actor_type& actor() const noexcept { return actor_; }
  /// @brief What the networks read: the input layout the agent was trained with (or loaded).
  [[nodiscard]] const input_layout& layout() const noexcept { return layout_; }
  /// @brief The first critic.
  [[nodiscard]] const critic_type& critic1() const noexcept { return q1_; }
  /// @brief The second critic.
  [[nodiscard]] const critic_type& critic2() const noexcept { return q2_; }
  /// @brief The Polyak target of the first critic.
  [[nodiscard]] const critic_type& target_critic1() const noexcept { return q1_target_; }
  /// @brief The Polyak target of the second critic.
  [[nodiscard]] const critic_type& target_critic2() const noexcept { return q2_target_; }
  /// @brief Current α.
  [[nodiscard]] double alpha() const { return std::exp(static_cast<double>(log_alpha_[0])); }

  /// @brief The first non-finite parameter's owner, as "log alpha" or "a parameter of the actor"
  /// (critic 1, critic 2, target critic 1, target critic 2), or "" when every parameter is finite: the
  /// divergence check after each gradient step.
  [[nodiscard]] std::string_view first_non_finite() const {
    if (!log_alpha_.allFinite()) return "log alpha";
    if (!actor_.params().allFinite()) return "a parameter of the actor";
    if (!q1_.params().allFinite()) return "a parameter of critic 1";
    if (!q2_.params().allFinite()) return "a parameter of critic 2";
    if (!q1_target_.params().allFinite()) return "a parameter of target critic 1";
    if (!q2_target_.params().allFinite()) return "a parameter of target critic 2";
    return {};
  }

  /// @brief Version of the AGNT record (`lans::agent_record_version`, policy/checkpoint_head.hpp).
  static constexpr std::uint32_t record_version = agent_record_version;

  /// @brief The fields of the AGNT record (core/archive.hpp): its head (policy/checkpoint_head.hpp: the
  /// input layout, the actor with its optimiser), then the critics with theirs, the targets, log α and
  /// its optimiser. A read refuses a layout whose shape (channels, their sizes, |A|, k) differs from this
  /// agent's, naming the difference; the δ scale, the policy's own, is taken from the record. Reading
  /// fills this agent as far as it gets: load() reads into a copy.
  template <lans::Archive Ar>
  void serialize(Ar& ar) {
    const input_layout expected = layout_;
    lans::detail::agent_record_head(ar, layout_, actor_, actor_opt_, [&] {
      if constexpr (Ar::is_reading) {
        if (const std::string diff = layout_.mismatch(expected); !diff.empty())
          ar.fail("the saved policy does not fit this agent's input: " + diff);
        if (!(layout_.delta_scale > 0.0) || !std::isfinite(layout_.delta_scale))
          ar.fail("delta_scale = " + std::to_string(layout_.delta_scale) + " (corrupt)");
      }
    });
    ar(field("critic 1", nn::with_adam(q1_, q1_opt_)), field("critic 2", nn::with_adam(q2_, q2_opt_)),
       field("target critic 1", q1_target_), field("target critic 2", q2_target_),
       field("log alpha", same_shape(log_alpha_)), field("alpha optimiser", alpha_opt_));
  }

  /// @brief Writes the agent as one AGNT record (for checkpoints).
  void save(std::ostream& os) const { write_archive_record(os, agent_record_tag, record_version, *this); }
  /// @brief Restores what save() wrote; throws `record_error` naming the field on a mismatch, a corrupt
  /// or a short record, and then leaves the agent unchanged.
  void load(std::istream& is) {
    agent next = *this;
    read_archive_record(is, agent_record_tag, record_version, "lans::sac::agent::load", next);
    *this = std::move(next);
  }

 private:
  static nn::adam_config adam_cfg(const train_config& c) { return {c.lr, 0.9, 0.999, 1e-8, c.max_grad_norm}; }

  train_config cfg_;
  input_layout layout_;
  actor_type actor_;
  critic_type q1_, q2_, q1_target_, q2_target_;
  nn::adam<float> actor_opt_, q1_opt_, q2_opt_, alpha_opt_;
  nn::vector<float> log_alpha_, d_log_alpha_;
  double target_entropy_;
  nn::row_vector<float> y_;
};

}  // namespace lans::sac
