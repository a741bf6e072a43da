/// @file trainer.hpp
/// @brief Algorithm 1: rollouts of the target A[ω̃], K noised gradient steps per rollout, evaluation.
#pragma once

#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <istream>
#include <ostream>
#include <stdexcept>
#include <vector>

#include <Eigen/Core>

#include "lans/amdp/input_builder.hpp"
#include "lans/core/random.hpp"
#include "lans/noise/noise_concepts.hpp"
#include "lans/sac/agent.hpp"
#include "lans/sac/replay.hpp"
#include "lans/sac/sac_spec.hpp"

namespace lans::sac {

/// @brief Maps a network action in [−1, 1]^|A| to the AMDP's action box [low, high] (affine, per
/// coordinate); the replay stores the network-space action.
template <class A, class Derived>
[[nodiscard]] typename A::action_type to_env_action(const Eigen::MatrixBase<Derived>& a, const A& amdp) {
  using S = typename A::scalar_type;
  const auto lo = amdp.env().action_low(), hi = amdp.env().action_high();
  typename A::action_type u;
  for (int j = 0; j < A::action_dim; ++j) u[j] = lo[j] + (S(a(j)) + S(1)) * S(0.5) * (hi[j] - lo[j]);
  return u;
}

/// @brief One evaluation: the metrics CSV row.
struct eval_record {
  std::int64_t env_frames = 0;       ///< environment steps taken while collecting
  std::int64_t learning_frames = 0;  ///< frames through the learner (B·L per gradient step, Table 1)
  std::int64_t grad_steps = 0;       ///< gradient steps so far
  std::int64_t rollouts = 0;         ///< rollouts collected so far
  double return_mean = 0;            ///< mean return over the evaluation episodes (no reward scaling)
  double return_std = 0;             ///< their standard deviation
  double critic_loss = 0;            ///< mean since the previous evaluation
  double actor_loss = 0;             ///< mean since the previous evaluation
  double alpha = 0;                  ///< α at evaluation time
  double wall_time = 0;              ///< seconds of training so far (not reproducible across runs)
};

/// @brief Trains recurrent SAC with noise policy `Noise` on the AMDP `A` (Algorithm 1, Sec. 3.2).
///
/// Determinism: three streams (collection, training, evaluation) derive from one seed; with the same
/// seed the numbers are the same, and save()/load() at rollout boundaries resume a run exactly.
template <class A, NoisePolicy Noise, class Spec = default_spec>
class trainer {
 public:
  using amdp_type = A;                                                   ///< the target A[ω̃]
  using space_type = typename A::space_type;                             ///< its channels
  static constexpr int action_dim = A::action_dim;                       ///< |A|
  static constexpr int history = A::history;                             ///< k
  static constexpr int input_dim = A::input_dim;                         ///< network input size
  using replay_type = sequence_replay<space_type, action_dim, history>;  ///< replay

  /// @brief A trainer collecting on `train_env` and evaluating on `eval_env` (two copies of the target).
  trainer(A train_env, A eval_env, Noise noise, const train_config& cfg, std::uint64_t seed)
      : cfg_(validated(cfg)),
        env_(std::move(train_env)),
        eval_env_(std::move(eval_env)),
        noise_(std::move(noise)),
        agent_(input_dim, action_dim, seed, cfg_),
        replay_(cfg_.replay_capacity),
        collect_rng_(seed, 1),
        train_rng_(seed, 2),
        eval_rng_(seed, 3),
        x_(input_dim, 1) {}

  /// @brief True once every rollout of the budget is collected and trained on.
  [[nodiscard]] bool done() const noexcept { return rollouts_ >= cfg_.rollouts; }

  /// @brief Collects one rollout, runs K gradient steps (evaluating every eval_every), returns the
  /// evaluations it produced. The first call also evaluates the untrained policy.
  std::vector<eval_record> run_rollout() {
    rollout_start_ = std::chrono::steady_clock::now();
    std::vector<eval_record> out;
    if (rollouts_ == 0 && evals_done_ == 0) out.push_back(evaluate());
    collect();
    for (int k = 0; k < cfg_.grad_steps_per_rollout; ++k) {
      gradient_step();
      if (grad_steps_ % cfg_.eval_every == 0) out.push_back(evaluate());
    }
    wall_ += seconds_since(rollout_start_);
    return out;
  }

  /// @brief Mean and std of the return of `episodes` deterministic episodes on the evaluation copy.
  std::pair<double, double> evaluate_return(int episodes) {
    double sum = 0, sum2 = 0;
    auto st = agent_.actor().make_step_state();
    for (int e = 0; e < episodes; ++e) {
      eval_env_.reset(eval_rng_);
      st.reset();
      double ret = 0;
      for (int t = 0; t < cfg_.max_rollout_frames; ++t) {
        eval_env_.write_network_input(xin_);
        x_.col(0) = xin_.template cast<float>();
        const auto& a = agent_.actor().act_deterministic(x_, st);
        const auto r = eval_env_.step(to_env_action(a.col(0), eval_env_));
        ret += static_cast<double>(r.reward);
        if (r.terminated || r.truncated) break;
      }
      sum += ret;
      sum2 += ret * ret;
    }
    const double mean = sum / episodes;
    return {mean, std::sqrt(std::max(0.0, sum2 / episodes - mean * mean))};
  }

  /// @brief Counters.
  [[nodiscard]] std::int64_t rollouts() const noexcept { return rollouts_; }
  /// @brief Gradient steps taken.
  [[nodiscard]] std::int64_t grad_steps() const noexcept { return grad_steps_; }
  /// @brief Environment frames collected.
  [[nodiscard]] std::int64_t env_frames() const noexcept { return env_frames_; }
  /// @brief The agent.
  [[nodiscard]] const agent<Spec>& learner() const noexcept { return agent_; }
  /// @brief The replay buffer.
  [[nodiscard]] const replay_type& replay() const noexcept { return replay_; }
  /// @brief The noise policy.
  [[nodiscard]] const Noise& noise() const noexcept { return noise_; }
  /// @brief The configuration.
  [[nodiscard]] const train_config& config() const noexcept { return cfg_; }

  /// @brief Writes the complete training state (call between rollouts).
  void save(std::ostream& os) const {
    const std::int64_t counters[] = {rollouts_,        grad_steps_, env_frames_,
                                     learning_frames_, evals_done_, loss_count_};
    os.write(reinterpret_cast<const char*>(counters), sizeof counters);
    const double sums[] = {critic_sum_, actor_sum_, wall_};
    os.write(reinterpret_cast<const char*>(sums), sizeof sums);
    for (const rng* g : {&collect_rng_, &train_rng_, &eval_rng_})
      os.write(reinterpret_cast<const char*>(g->state().data()), sizeof(rng::state_type));
    agent_.save(os);
    replay_.save(os);
  }
  /// @brief Restores what save() wrote.
  void load(std::istream& is) {
    std::int64_t counters[6];
    double sums[3];
    is.read(reinterpret_cast<char*>(counters), sizeof counters);
    is.read(reinterpret_cast<char*>(sums), sizeof sums);
    rng::state_type st[3];
    for (auto& s : st) is.read(reinterpret_cast<char*>(s.data()), sizeof s);
    if (!is) throw std::runtime_error("lans::sac::trainer::load: truncated training state");
    agent_.load(is);
    replay_.load(is);
    rollouts_ = counters[0];
    grad_steps_ = counters[1];
    env_frames_ = counters[2];
    learning_frames_ = counters[3];
    evals_done_ = counters[4];
    loss_count_ = counters[5];
    critic_sum_ = sums[0];
    actor_sum_ = sums[1];
    wall_ = sums[2];
    collect_rng_.set_state(st[0]);
    train_rng_.set_state(st[1]);
    eval_rng_.set_state(st[2]);
  }

 private:
  static double seconds_since(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  }

  static train_config validated(train_config c) {
    c.validate();
    return c;
  }

  void collect() {
    const int T = cfg_.max_rollout_frames;
    typename replay_type::rollout_type r;
    r.imputed.resize(space_type::dim, T + 1);
    r.received.resize(space_type::n_channels, T + 1);
    r.delta.resize(space_type::n_channels, T + 1);
    r.history.resize(history * action_dim, T + 1);
    r.actions.resize(action_dim, T);
    r.rewards.resize(1, T);
    auto record = [&](int f, const auto& o) {
      r.imputed.col(f) = o.imputed.template cast<float>();
      r.received.col(f) = o.received;
      r.delta.col(f) = o.delta;
      if constexpr (history > 0)
        r.history.col(f) = Eigen::Map<const Eigen::Matrix<typename A::scalar_type, history * action_dim, 1>>(
                               o.actions.data())
                               .template cast<float>();
    };
    record(0, env_.reset(collect_rng_));
    auto st = agent_.actor().make_step_state();
    const bool random_phase = rollouts_ < cfg_.random_rollouts;
    int t = 0;
    for (; t < T; ++t) {
      Eigen::Matrix<float, action_dim, 1> a;
      if (random_phase) {
        for (int j = 0; j < action_dim; ++j) a[j] = random::uniform<float>(collect_rng_, -1.f, 1.f);
      } else {
        env_.write_network_input(xin_);
        x_.col(0) = xin_.template cast<float>();
        a = agent_.actor().act(x_, st, collect_rng_).col(0);
      }
      const auto res = env_.step(to_env_action(a, env_));
      r.actions.col(t) = a;
      r.rewards(t) = static_cast<float>(res.reward);
      record(t + 1, res.observation);
      if (res.terminated || res.truncated) {
        r.terminated = res.terminated;
        ++t;
        break;
      }
    }
    if (t < T) {
      // The episode ended early: keep the recorded columns. Copies rather than conservativeResize,
      // whose over-aligned realloc path GCC 12 flags with a false -Wuse-after-free.
      r.imputed = r.imputed.leftCols(t + 1).eval();
      r.received = r.received.leftCols(t + 1).eval();
      r.delta = r.delta.leftCols(t + 1).eval();
      r.history = r.history.leftCols(t + 1).eval();
      r.actions = r.actions.leftCols(t).eval();
      r.rewards = r.rewards.leftCols(t).eval();
    }
    env_frames_ += t;
    replay_.add(std::move(r));
    ++rollouts_;
  }

  void gradient_step() {
    replay_.sample(cfg_.batch, cfg_.seq_len, cfg_.burn_in, train_rng_, batch_);
    noise_.apply(batch_.obs, train_rng_);  // NOISESIMULATION, then imputation (Algorithm 1)
    input_.resize(input_dim, batch_.obs.imputed.cols());
    build_network_input(batch_.obs, batch_.history, env_.options().delta_scale, input_);
    const auto s = agent_.update(input_, batch_.actions, batch_.rewards, batch_.terminated, batch_.mask,
                                 cfg_.batch, train_rng_);
    critic_sum_ += s.critic_loss;
    actor_sum_ += s.actor_loss;
    ++loss_count_;
    ++grad_steps_;
    learning_frames_ += static_cast<std::int64_t>(cfg_.batch) * cfg_.seq_len;
  }

  eval_record evaluate() {
    eval_record e;
    const auto [mean, sd] = evaluate_return(cfg_.eval_episodes);
    e.env_frames = env_frames_;
    e.learning_frames = learning_frames_;
    e.grad_steps = grad_steps_;
    e.rollouts = rollouts_;
    e.return_mean = mean;
    e.return_std = sd;
    e.critic_loss = loss_count_ ? critic_sum_ / loss_count_ : 0.0;
    e.actor_loss = loss_count_ ? actor_sum_ / loss_count_ : 0.0;
    e.alpha = agent_.alpha();
    e.wall_time = wall_ + seconds_since(rollout_start_);
    critic_sum_ = actor_sum_ = 0;
    loss_count_ = 0;
    ++evals_done_;
    return e;
  }

  train_config cfg_;
  A env_, eval_env_;
  Noise noise_;
  agent<Spec> agent_;
  replay_type replay_;
  rng collect_rng_, train_rng_, eval_rng_;
  typename replay_type::batch_type batch_;
  nn::matrix<float> input_;
  nn::matrix<float> x_;
  typename A::input_type xin_;
  std::int64_t rollouts_ = 0, grad_steps_ = 0, env_frames_ = 0, learning_frames_ = 0, evals_done_ = 0,
               loss_count_ = 0;
  double critic_sum_ = 0, actor_sum_ = 0, wall_ = 0;
  std::chrono::steady_clock::time_point rollout_start_ = std::chrono::steady_clock::now();
};

}  // namespace lans::sac
