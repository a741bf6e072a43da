/// @file trainer.hpp
/// @brief Algorithm 1: rollouts of the target A[ω̃], K noised gradient steps per rollout, evaluation.
#pragma once

#include <chrono>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <istream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "lans/acting/collect.hpp"
#include "lans/acting/encoded_policy.hpp"
#include "lans/acting/evaluate.hpp"
#include "lans/amdp/amdp_concepts.hpp"
#include "lans/core/archive.hpp"
#include "lans/core/random.hpp"
#include "lans/core/record_io.hpp"
#include "lans/noise/noise_concepts.hpp"
#include "lans/sac/agent.hpp"
#include "lans/sac/replay.hpp"
#include "lans/sac/sac_spec.hpp"

namespace lans::sac {

namespace detail {

// False, but only once C is known: the trainer's misuse overload fails when it is chosen, not declared.
template <class C>
inline constexpr bool spec_mismatch = false;

// The TRNR record: the trainer's counters, loss sums and RNG states (everything of its state but the
// agent and the replay). Counters are refused negative on read.
struct trainer_progress {
  std::int64_t rollouts = 0, grad_steps = 0, env_frames = 0, learning_frames = 0, evaluations = 0,
               loss_count = 0, pending_steps = 0;
  double critic_sum = 0, actor_sum = 0, wall = 0;
  rng::state_type collect_rng{}, train_rng{}, eval_rng{};

  template <Archive Ar>
  void serialize(Ar& ar) {
    counter(ar, "rollouts", rollouts);
    counter(ar, "grad_steps", grad_steps);
    counter(ar, "env_frames", env_frames);
    counter(ar, "learning_frames", learning_frames);
    counter(ar, "evaluations", evaluations);
    counter(ar, "loss_count", loss_count);
    counter(ar, "pending_steps", pending_steps);
    ar(field("critic_sum", critic_sum), field("actor_sum", actor_sum), field("wall_time", wall),
       field("collect_rng", collect_rng), field("train_rng", train_rng), field("eval_rng", eval_rng));
  }

 private:
  template <Archive Ar>
  static void counter(Ar& ar, const char* name, std::int64_t& c) {
    ar(field(name, c));
    if constexpr (Ar::is_reading)
      if (c < 0) ar.fail(std::string(name) + " = " + std::to_string(c) + " is negative (corrupt)");
  }
};

}  // namespace detail

/// @brief Version of the TRNR record of a checkpoint's state file (3: archived fields), which
/// `run::run_directory::checkpoint_progress` reads without a trainer.
inline constexpr std::uint32_t trainer_state_version = 3;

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

/// @brief A gradient step produced a non-finite loss or parameter: the run diverged. what() names the
/// gradient step and the quantity; the trainer must not be saved after it.
class divergence_error : public std::runtime_error {
 public:
  /// @brief The error of gradient step `step` (1-based), whose `quantity` is not finite.
  divergence_error(std::int64_t step, std::string_view quantity, double value)
      : std::runtime_error("training diverged at gradient step " + std::to_string(step) + ": " +
                           std::string(quantity) + (std::isnan(value) ? " is NaN" : " is not finite") +
                           " (lower lr, or clip gradients with max_grad_norm)"),
        step_(step) {}
  /// @brief The gradient step that diverged.
  [[nodiscard]] std::int64_t step() const noexcept { return step_; }

 private:
  std::int64_t step_;
};

/// @brief The stop condition of a run that never stops early.
struct never_stop {
  /// @brief Always false.
  constexpr bool operator()() const noexcept { return false; }
};

/// @brief Trains recurrent SAC with noise policy `Noise` on the AMDP `A` (Algorithm 1, Sec. 3.2).
///
/// Each rollout is collected with `collect_rollout`, each evaluation is `evaluate` on the evaluation
/// copy; between them the trainer owns the replay, the noise step and the SAC update. Determinism:
/// three streams (collection, training, evaluation) derive from one seed; with the same seed the
/// numbers are the same, and a checkpoint (sac/checkpoint.hpp: save_state(), load_state() and the
/// replay) between gradient steps resumes a run exactly. The last rollout
/// of the budget always ends with an evaluation.
template <AsyncMdp A, NoisePolicy Noise, class Spec = default_spec>
class trainer {
 public:
  using amdp_type = A;                                                   ///< the target A[ω̃]
  using space_type = typename A::space_type;                             ///< its channels
  using agent_type = agent<Spec>;                                        ///< networks and optimisers
  using encoding_type = encoding_for<A>;                                 ///< the policy's input
  static constexpr int action_dim = A::action_dim;                       ///< |A|
  static constexpr int history = A::history;                             ///< k
  static constexpr int input_dim = encoding_type::dim;                   ///< network input size
  using replay_type = sequence_replay<space_type, action_dim, history>;  ///< replay
  /// @brief The trained policy: the actor with its encoding.
  using policy_type = encoded_policy<typename agent_type::actor_type, encoding_type>;
  static constexpr std::uint32_t state_version = trainer_state_version;  ///< version of the TRNR record

  /// @brief A trainer with spec Spec's hyperparameters, collecting on `train_env` and evaluating on
  /// `eval_env` (two copies of the target).
  trainer(A train_env, A eval_env, Noise noise, std::uint64_t seed)
      : trainer(std::move(train_env), std::move(eval_env), std::move(noise), train_config::from_spec<Spec>(),
                seed) {}

  /// @brief As above with run-time hyperparameters `cfg`: spec Spec's values
  /// (`train_config::from_spec<Spec>()`), possibly modified; the spec is given once, as Spec.
  /// @brief Refused at compile time: a configuration of another spec, or one that carries no spec.
  template <class C>
  requires(!std::same_as<C, train_config_for<Spec>> && std::derived_from<C, train_config>)
      trainer(A, A, Noise, const C&, std::uint64_t) {
    static_assert(detail::spec_mismatch<C>,
                  "lans::sac::trainer: the train_config does not carry this trainer's Spec; make it with "
                  "train_config::from_spec<Spec>() (the spec is given once, as the trainer's Spec)");
  }

  trainer(A train_env, A eval_env, Noise noise, const train_config_for<Spec>& cfg, std::uint64_t seed)
      : cfg_(validated(cfg)),
        env_(std::move(train_env)),
        eval_env_(std::move(eval_env)),
        noise_(std::move(noise)),
        encoding_(cfg_.delta_scale),
        agent_(encoding_.layout(), seed, cfg_),
        replay_(cfg_.replay_capacity),
        collect_rng_(seed, 1),
        train_rng_(seed, 2),
        eval_rng_(seed, 3) {}

  /// @brief True once every rollout of the budget is collected and trained on.
  [[nodiscard]] bool done() const noexcept { return rollouts_ >= cfg_.rollouts && pending_steps_ == 0; }

  /// @brief Collects one rollout, runs K gradient steps (evaluating every eval_every), returns the
  /// evaluations it produced. The first call also evaluates the untrained policy, the last one the
  /// final policy (docs/paper-readings.md §18).
  ///
  /// `stop()` is asked before every gradient step; when it returns true the call returns at once with
  /// the rest of the rollout's steps pending (`pending_steps()`): the state can then be saved, and the
  /// next call, here or after a load, takes those steps before collecting again, so a stopped and
  /// resumed run equals an uninterrupted one. Throws `divergence_error` on a non-finite loss or
  /// parameter.
  template <class Stop = never_stop>
  std::vector<eval_record> run_rollout(Stop&& stop = {}) {
    rollout_start_ = std::chrono::steady_clock::now();
    std::vector<eval_record> out;
    if (pending_steps_ == 0) {
      if (rollouts_ == 0 && evals_done_ == 0) out.push_back(evaluate_record());
      const auto mode = rollouts_ < cfg_.random_rollouts ? collect_mode::random : collect_mode::policy;
      auto r = collect_rollout(env_, policy(), collect_rng_, cfg_.max_rollout_frames, mode);
      env_frames_ += r.transitions();
      replay_.add(std::move(r));
      ++rollouts_;
      pending_steps_ = cfg_.grad_steps_per_rollout;
    }
    for (; pending_steps_ > 0; --pending_steps_) {
      if (stop()) {
        wall_ += seconds_since(rollout_start_);
        return out;
      }
      train_step();
      if (grad_steps_ % cfg_.eval_every == 0) out.push_back(evaluate_record());
    }
    if (done() && (cfg_.grad_steps_per_rollout == 0 || grad_steps_ % cfg_.eval_every != 0))
      out.push_back(evaluate_record());
    wall_ += seconds_since(rollout_start_);
    return out;
  }

  /// @brief One gradient step on the replay (one of run_rollout's K), with the divergence check:
  /// throws `divergence_error` naming the step and the first non-finite loss or parameter.
  void train_step() {
    replay_.sample(cfg_.batch, cfg_.seq_len, cfg_.burn_in, train_rng_, batch_);
    // NOISESIMULATION, then imputation (Algorithm 1, docs/paper-readings.md §5); one SAC update at each
    // of the K steps (§18). The noise may read the rollouts behind the windows;
    // what preceded a stationary episode start follows the target's renewal laws.
    noise_.apply(batch_.obs, train_rng_, replay_window_history(batch_, env_));
    input_.resize(input_dim, batch_.obs.imputed.cols());
    encoding_.encode(batch_.obs, batch_.history, input_);
    const auto s = agent_.update(input_, batch_.actions, batch_.rewards, batch_.terminated, batch_.mask,
                                 cfg_.batch, train_rng_);
    const std::int64_t step = grad_steps_ + 1;
    if (!std::isfinite(s.critic_loss)) throw divergence_error(step, "the critic loss", s.critic_loss);
    if (!std::isfinite(s.actor_loss)) throw divergence_error(step, "the actor loss", s.actor_loss);
    if (const std::string_view bad = agent_.first_non_finite(); !bad.empty())
      throw divergence_error(step, bad, std::nan(""));
    critic_sum_ += s.critic_loss;
    actor_sum_ += s.actor_loss;
    ++loss_count_;
    ++grad_steps_;
    learning_frames_ += static_cast<std::int64_t>(cfg_.batch) * cfg_.seq_len;
  }

  /// @brief Gradient steps of the current rollout not yet taken (non-zero after a stopped run_rollout).
  [[nodiscard]] int pending_steps() const noexcept { return pending_steps_; }

  /// @brief `episodes` deterministic episodes on the evaluation copy, from the evaluation stream.
  eval_result evaluate(int episodes) {
    return lans::evaluate(policy(), eval_env_, episodes, cfg_.max_rollout_frames, eval_rng_);
  }

  /// @brief The policy being trained: the actor with its encoding (valid while the trainer lives).
  [[nodiscard]] policy_type policy() const { return {agent_.actor(), encoding_}; }

  /// @brief Rollouts collected.
  [[nodiscard]] std::int64_t rollouts() const noexcept { return rollouts_; }
  /// @brief Gradient steps taken.
  [[nodiscard]] std::int64_t grad_steps() const noexcept { return grad_steps_; }
  /// @brief Environment frames collected.
  [[nodiscard]] std::int64_t env_frames() const noexcept { return env_frames_; }
  /// @brief Evaluations made (the rows of the metrics CSV).
  [[nodiscard]] std::int64_t evaluations() const noexcept { return evals_done_; }
  /// @brief The agent.
  [[nodiscard]] const agent_type& learner() const noexcept { return agent_; }
  /// @brief The replay buffer.
  [[nodiscard]] const replay_type& replay() const noexcept { return replay_; }
  /// @brief The noise policy.
  [[nodiscard]] const Noise& noise() const noexcept { return noise_; }
  /// @brief The configuration.
  [[nodiscard]] const train_config& config() const noexcept { return cfg_; }

  /// @brief Writes the training state but the replay to `out` as two records: TRNR (counters, loss
  /// sums, RNG states) and AGNT (networks, optimisers, α): a checkpoint's state file
  /// (sac/checkpoint.hpp). A `record_count` as `out` sizes them without writing.
  template <RecordSink Sink>
  void save_state(Sink& out) const {
    out(make_tag("TRNR"), state_version, progress());
    out(make_tag("AGNT"), agent_type::record_version, agent_);
  }

  /// @brief Restores what save_state() wrote, with `replay` as the replay. Everything is read and
  /// verified into temporaries first: on any error (`record_error`, naming the record and the field)
  /// the trainer is unchanged.
  void load_state(std::istream& is, replay_type&& replay) {
    constexpr const char* where = "lans::sac::trainer::load_state";
    detail::trainer_progress p;
    read_archive_record(is, make_tag("TRNR"), state_version, where, p);
    const std::string trnr = std::string(where) + ": record TRNR: ";
    if (p.pending_steps > cfg_.grad_steps_per_rollout)
      throw record_error(trnr + std::to_string(p.pending_steps) +
                         " pending gradient steps, more than grad_steps_per_rollout = " +
                         std::to_string(cfg_.grad_steps_per_rollout) +
                         " (a checkpoint of another configuration?)");
    if (replay.capacity() != cfg_.replay_capacity)
      throw record_error(std::string(where) + ": the checkpoint's replay capacity is " +
                         std::to_string(replay.capacity()) + " frames, the configuration's replay_capacity " +
                         std::to_string(cfg_.replay_capacity));
    if (replay.next_id() != p.rollouts)
      throw record_error(std::string(where) + ": the replay holds rollouts up to " +
                         std::to_string(replay.next_id()) + ", the counters say " +
                         std::to_string(p.rollouts) + " were collected");
    agent_type a = agent_;
    a.load(is);
    encoding_type enc = encoding_type::from_layout(a.layout(), where);
    // Everything read cleanly: commit.
    agent_ = std::move(a);
    encoding_ = enc;
    replay_ = std::move(replay);
    rollouts_ = p.rollouts;
    grad_steps_ = p.grad_steps;
    env_frames_ = p.env_frames;
    learning_frames_ = p.learning_frames;
    evals_done_ = p.evaluations;
    loss_count_ = p.loss_count;
    pending_steps_ = static_cast<int>(p.pending_steps);
    critic_sum_ = p.critic_sum;
    actor_sum_ = p.actor_sum;
    wall_ = p.wall;
    collect_rng_.set_state(p.collect_rng);
    train_rng_.set_state(p.train_rng);
    eval_rng_.set_state(p.eval_rng);
  }

 private:
  // The TRNR record's fields, as they stand.
  [[nodiscard]] detail::trainer_progress progress() const {
    return {rollouts_,        grad_steps_, env_frames_,          learning_frames_,
            evals_done_,      loss_count_, pending_steps_,       critic_sum_,
            actor_sum_,       wall_,       collect_rng_.state(), train_rng_.state(),
            eval_rng_.state()};
  }

  static double seconds_since(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  }

  static train_config validated(const train_config& c) {
    c.validate();
    return c;
  }

  eval_record evaluate_record() {
    eval_record e;
    const eval_result r = evaluate(cfg_.eval_episodes);
    e.env_frames = env_frames_;
    e.learning_frames = learning_frames_;
    e.grad_steps = grad_steps_;
    e.rollouts = rollouts_;
    e.return_mean = r.mean;
    e.return_std = r.stddev;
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
  encoding_type encoding_;
  agent_type agent_;
  replay_type replay_;
  rng collect_rng_, train_rng_, eval_rng_;
  typename replay_type::batch_type batch_;
  nn::matrix<float> input_;
  std::int64_t rollouts_ = 0, grad_steps_ = 0, env_frames_ = 0, learning_frames_ = 0, evals_done_ = 0,
               loss_count_ = 0;
  int pending_steps_ = 0;
  double critic_sum_ = 0, actor_sum_ = 0, wall_ = 0;
  std::chrono::steady_clock::time_point rollout_start_ = std::chrono::steady_clock::now();
};

}  // namespace lans::sac
