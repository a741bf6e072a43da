/// @file sac_spec.hpp
/// @brief Every hyperparameter of App. B in one spec struct, and its run-time form `train_config`.
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "lans/core/error.hpp"
#include "lans/nn/actor.hpp"
#include "lans/nn/critic.hpp"
#include "lans/sac/critic_memory.hpp"

namespace lans::sac {

/// @brief The paper's values (App. B, NOTES items 10–14) as compile-time defaults; override by inheritance.
///
///     struct small : lans::sac::default_spec {
///       struct actor_spec : lans::nn::actor_spec { static constexpr int gru_hidden = 32; };
///       static constexpr int batch = 16;
///     };
struct default_spec {
  using actor_spec = nn::actor_spec;                  ///< actor backbone sizes (App. B)
  using critic_spec = nn::critic_spec;                ///< critic backbone sizes (App. B)
  static constexpr double gamma = 0.99;               ///< discount
  static constexpr double tau = 5e-3;                 ///< Polyak factor of the target critics
  static constexpr double reward_scale = 5.0;         ///< training only, never in evaluation
  static constexpr double lr = 3e-4;                  ///< Adam, every network and α
  static constexpr double initial_alpha = 1.0;        ///< entropy temperature at start
  static constexpr double max_grad_norm = 0.0;        ///< gradient clipping, 0 = off
  static constexpr int batch = 32;                    ///< B sub-trajectories
  static constexpr int seq_len = 64;                  ///< L steps each (2,048 frames per batch)
  static constexpr int burn_in = 0;                   ///< steps before each window that only warm the GRU
  static constexpr int rollouts = 1536;               ///< R
  static constexpr int max_rollout_frames = 1024;     ///< T
  static constexpr int random_rollouts = 16;          ///< uniform-action rollouts first
  static constexpr int grad_steps_per_rollout = 128;  ///< K
  static constexpr int eval_every = 1024;             ///< gradient steps between evaluations
  static constexpr int eval_episodes = 16;            ///< episodes per evaluation
  static constexpr std::int64_t replay_capacity = std::int64_t{1} << 21;  ///< frames kept
  static constexpr double lans_c = 0.5;       ///< LANS minimum noise factor c (Sec. 5.2)
  static constexpr double dae_nu = 0.5;       ///< DAE masked fraction ν
  static constexpr double gauss_sigma = 0.1;  ///< GAUSSNOISE σ (not given by the paper)
};

/// @brief A spec's values after compile-time checks; fails with a message naming the bad value.
template <class S>
constexpr bool check_spec() {
  static_assert(S::gamma >= 0.0 && S::gamma <= 1.0, "lans::sac spec: gamma must lie in [0, 1]");
  static_assert(S::tau > 0.0 && S::tau <= 1.0, "lans::sac spec: tau must lie in (0, 1]");
  static_assert(S::reward_scale > 0.0, "lans::sac spec: reward_scale must be positive");
  static_assert(S::lr > 0.0, "lans::sac spec: lr must be positive");
  static_assert(S::initial_alpha > 0.0, "lans::sac spec: initial_alpha must be positive");
  static_assert(S::batch >= 1 && S::seq_len >= 1, "lans::sac spec: batch and seq_len must be at least 1");
  static_assert(S::burn_in >= 0, "lans::sac spec: burn_in must be non-negative");
  static_assert(S::grad_steps_per_rollout >= 0 && S::random_rollouts >= 0 && S::rollouts >= 0,
                "lans::sac spec: budgets must be non-negative");
  static_assert(S::max_rollout_frames >= 1, "lans::sac spec: max_rollout_frames must be at least 1");
  static_assert(S::eval_every >= 1 && S::eval_episodes >= 1,
                "lans::sac spec: eval_every and eval_episodes >= 1");
  static_assert(S::lans_c > 0.0 && S::lans_c <= 1.0, "lans::sac spec: lans_c must lie in (0, 1]");
  static_assert(S::dae_nu >= 0.0 && S::dae_nu <= 1.0, "lans::sac spec: dae_nu must lie in [0, 1]");
  static_assert(S::gauss_sigma >= 0.0, "lans::sac spec: gauss_sigma must be non-negative");
  static_assert(S::replay_capacity >= S::max_rollout_frames,
                "lans::sac spec: replay_capacity must hold at least one rollout");
  return true;
}

/// @brief Run-time hyperparameters: a spec's values, overridable by name (command line, config file).
struct train_config {
  double gamma = default_spec::gamma;                                 ///< see default_spec
  double tau = default_spec::tau;                                     ///< see default_spec
  double reward_scale = default_spec::reward_scale;                   ///< see default_spec
  double lr = default_spec::lr;                                       ///< see default_spec
  double initial_alpha = default_spec::initial_alpha;                 ///< see default_spec
  double max_grad_norm = default_spec::max_grad_norm;                 ///< see default_spec
  int batch = default_spec::batch;                                    ///< see default_spec
  int seq_len = default_spec::seq_len;                                ///< see default_spec
  int burn_in = default_spec::burn_in;                                ///< see default_spec
  int rollouts = default_spec::rollouts;                              ///< see default_spec
  int max_rollout_frames = default_spec::max_rollout_frames;          ///< see default_spec
  int random_rollouts = default_spec::random_rollouts;                ///< see default_spec
  int grad_steps_per_rollout = default_spec::grad_steps_per_rollout;  ///< see default_spec
  int eval_every = default_spec::eval_every;                          ///< see default_spec
  int eval_episodes = default_spec::eval_episodes;                    ///< see default_spec
  std::int64_t replay_capacity = default_spec::replay_capacity;       ///< see default_spec
  double lans_c = default_spec::lans_c;                               ///< see default_spec
  double dae_nu = default_spec::dae_nu;                               ///< see default_spec
  double gauss_sigma = default_spec::gauss_sigma;                     ///< see default_spec
  critic_memory_mode critic_memory = critic_memory_mode::replayed;    ///< see critic_memory.hpp

  /// @brief The values of spec S.
  template <class S>
  [[nodiscard]] static train_config from_spec() {
    static_assert(check_spec<S>());
    train_config c;
    c.gamma = S::gamma;
    c.tau = S::tau;
    c.reward_scale = S::reward_scale;
    c.lr = S::lr;
    c.initial_alpha = S::initial_alpha;
    c.max_grad_norm = S::max_grad_norm;
    c.batch = S::batch;
    c.seq_len = S::seq_len;
    c.burn_in = S::burn_in;
    c.rollouts = S::rollouts;
    c.max_rollout_frames = S::max_rollout_frames;
    c.random_rollouts = S::random_rollouts;
    c.grad_steps_per_rollout = S::grad_steps_per_rollout;
    c.eval_every = S::eval_every;
    c.eval_episodes = S::eval_episodes;
    c.replay_capacity = S::replay_capacity;
    c.lans_c = S::lans_c;
    c.dae_nu = S::dae_nu;
    c.gauss_sigma = S::gauss_sigma;
    return c;
  }

  /// @brief Sets the field `key` from text; throws `std::invalid_argument` naming an unknown key, a
  /// value that does not parse or one out of range, and then leaves the configuration unchanged.
  void set(std::string_view key, std::string_view value) {
    train_config next = *this;
    next.set_unchecked(key, value);
    next.validate();
    *this = next;
  }

private:
  void set_unchecked(std::string_view key, std::string_view value) {
    bool found = false;
    for_each_field([&](std::string_view name, auto& field) {
      if (name != key) return;
      found = true;
      parse_into(name, value, field);
    });
    if (!found) {
      std::string known;
      for_each_field(
          [&](std::string_view name, auto&) { known.append(known.empty() ? "" : ", ").append(name); });
      throw std::invalid_argument("lans::sac::train_config: unknown hyperparameter \"" + std::string(key) +
                                  "\"; known: " + known);
    }
  }

public:
  /// @brief Checks every field.
  void validate() const {
    constexpr const char* w = "lans::sac::train_config";
    require_in_closed(w, "gamma", gamma, 0.0, 1.0);
    require_in_open_closed(w, "tau", tau, 0.0, 1.0);
    require_positive(w, "reward_scale", reward_scale);
    require_positive(w, "lr", lr);
    require_positive(w, "initial_alpha", initial_alpha);
    if (!(max_grad_norm >= 0.0)) throw_invalid(w, "max_grad_norm", max_grad_norm, "must be non-negative");
    auto at_least = [&](const char* n, std::int64_t v, std::int64_t lo) {
      if (v < lo) throw_invalid(w, n, v, "must be at least " + std::to_string(lo));
    };
    at_least("batch", batch, 1);
    at_least("seq_len", seq_len, 1);
    at_least("burn_in", burn_in, 0);
    at_least("rollouts", rollouts, 0);
    at_least("max_rollout_frames", max_rollout_frames, 1);
    at_least("random_rollouts", random_rollouts, 0);
    at_least("grad_steps_per_rollout", grad_steps_per_rollout, 0);
    at_least("eval_every", eval_every, 1);
    at_least("eval_episodes", eval_episodes, 1);
    at_least("replay_capacity", replay_capacity, max_rollout_frames);
    require_in_open_closed(w, "lans_c (c)", lans_c, 0.0, 1.0);
    require_in_closed(w, "dae_nu", dae_nu, 0.0, 1.0);
    if (!(gauss_sigma >= 0.0) || !std::isfinite(gauss_sigma))
      throw_invalid(w, "gauss_sigma", gauss_sigma, "must be non-negative and finite");
  }

  /// @brief `key = value` lines of every field, the run directory's resolved config.
  [[nodiscard]] std::string to_string() const {
    std::ostringstream os;
    os.precision(17);
    const_cast<train_config*>(this)->for_each_field(
        [&](std::string_view name, auto& field) { os << name << " = " << field << "\n"; });
    return os.str();
  }

  /// @brief Calls f(name, field&) for every field, in a fixed order.
  template <class F>
  void for_each_field(F&& f) {
    f("gamma", gamma);
    f("tau", tau);
    f("reward_scale", reward_scale);
    f("lr", lr);
    f("initial_alpha", initial_alpha);
    f("max_grad_norm", max_grad_norm);
    f("batch", batch);
    f("seq_len", seq_len);
    f("burn_in", burn_in);
    f("rollouts", rollouts);
    f("max_rollout_frames", max_rollout_frames);
    f("random_rollouts", random_rollouts);
    f("grad_steps_per_rollout", grad_steps_per_rollout);
    f("eval_every", eval_every);
    f("eval_episodes", eval_episodes);
    f("replay_capacity", replay_capacity);
    f("lans_c", lans_c);
    f("dae_nu", dae_nu);
    f("gauss_sigma", gauss_sigma);
    f("critic_memory", critic_memory);
  }

 private:
  static void parse_into(std::string_view, std::string_view text, critic_memory_mode& out) {
    out = parse_critic_memory(text);
  }
  template <class V>
  static void parse_into(std::string_view name, std::string_view text, V& out) {
    while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
    while (!text.empty() && (text.back() == ' ' || text.back() == '\t' || text.back() == '\r'))
      text.remove_suffix(1);
    V v{};
    const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (ec != std::errc{} || ptr != text.data() + text.size()) {
      throw std::invalid_argument("lans::sac::train_config: " + std::string(name) + " = \"" +
                                  std::string(text) + "\" is not a valid " +
                                  (std::is_integral_v<V> ? "integer" : "number"));
    }
    out = v;
  }
};

}  // namespace lans::sac
