/// @file sac_spec.hpp
/// @brief Every hyperparameter of App. B in one spec struct, and its run-time form `train_config`,
/// both read from one table of fields.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>

#include "lans/core/config.hpp"
#include "lans/core/error.hpp"
#include "lans/nn/actor.hpp"
#include "lans/nn/critic.hpp"
#include "lans/sac/critic_memory.hpp"

namespace lans::sac {

/// @brief The paper's values (App. B, docs/paper-readings.md §10–14, §18) as compile-time defaults; override
/// by inheritance.
///
///     struct small : lans::sac::default_spec {
///       struct actor_spec : lans::nn::actor_spec { static constexpr int gru_hidden = 32; };
///       static constexpr int batch = 16;
///     };
///
/// The network sizes (`actor_spec`, `critic_spec`) are compile-time only; every other constant is the
/// default of the `train_config` field of the same name.
struct default_spec {
  using actor_spec = nn::actor_spec;            ///< actor backbone sizes (App. B)
  using critic_spec = nn::critic_spec;          ///< critic backbone sizes (App. B)
  static constexpr double gamma = 0.99;         ///< discount
  static constexpr double tau = 5e-3;           ///< Polyak factor of the target critics
  static constexpr double reward_scale = 5.0;   ///< training only, never in evaluation
  static constexpr double lr = 3e-4;            ///< Adam, every network and α
  static constexpr double initial_alpha = 1.0;  ///< entropy temperature at start (docs/paper-readings.md §18)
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
  /// The critics' hidden states follow the replayed actions (the paper's φ_i(o_t, a_t, h_t),
  /// docs/paper-readings.md §17); see critic_memory.hpp.
  static constexpr critic_memory_mode critic_memory = critic_memory_mode::replayed;
  /// δ factor of the policy's input (docs/paper-readings.md §14): 0.25 maps the paper's δ ≤ 4 to [0, 1].
  static constexpr double delta_scale = 0.25;
};

template <class S>
struct train_config_for;

/// @brief Run-time hyperparameters: a spec's values, overridable by name (command line, config file).
///
/// Default-constructed, it holds `default_spec`'s values; `from_spec<S>()` gives spec S's as a
/// `train_config_for<S>`, the form a `trainer<A, Noise, S>` takes, so that the spec is given once (by
/// type) and a configuration of another spec does not compile. Every operation (set, validate,
/// to_string, from_spec) iterates the one table in `fields()`.
struct train_config {
  // Zero until the constructor sets default_spec's constants through the table: each default is written
  // once, as the spec's constant.
  double gamma{};                      ///< see default_spec
  double tau{};                        ///< see default_spec
  double reward_scale{};               ///< see default_spec
  double lr{};                         ///< see default_spec
  double initial_alpha{};              ///< see default_spec
  double max_grad_norm{};              ///< see default_spec
  int batch{};                         ///< see default_spec
  int seq_len{};                       ///< see default_spec
  int burn_in{};                       ///< see default_spec
  int rollouts{};                      ///< see default_spec
  int max_rollout_frames{};            ///< see default_spec
  int random_rollouts{};               ///< see default_spec
  int grad_steps_per_rollout{};        ///< see default_spec
  int eval_every{};                    ///< see default_spec
  int eval_episodes{};                 ///< see default_spec
  std::int64_t replay_capacity{};      ///< see default_spec
  critic_memory_mode critic_memory{};  ///< see default_spec
  double delta_scale{};                ///< see default_spec

  /// @brief `default_spec`'s values.
  train_config() { config_table<train_config>::assign_spec<default_spec>(*this); }

  /// @brief Prefix of error messages.
  static constexpr std::string_view where = "lans::sac::train_config";
  /// @brief What a key is called in error messages.
  static constexpr std::string_view key_kind = "hyperparameter";

  /// @brief The table: name, member, spec constant, description, range.
  static constexpr auto fields() {
    using c = train_config;
    using b = bound_kind;
    // clang-format off
    return std::tuple{
      field("gamma", &c::gamma, [](auto s) { return decltype(s)::type::gamma; }, "discount", 0, b::closed, 1, b::closed),
      field("tau", &c::tau, [](auto s) { return decltype(s)::type::tau; }, "Polyak factor of the target critics", 0, b::open, 1, b::closed),
      field("reward_scale", &c::reward_scale, [](auto s) { return decltype(s)::type::reward_scale; }, "reward factor in training (never in evaluation)", 0, b::open),
      field("lr", &c::lr, [](auto s) { return decltype(s)::type::lr; }, "Adam learning rate of every network and of alpha", 0, b::open),
      field("initial_alpha", &c::initial_alpha, [](auto s) { return decltype(s)::type::initial_alpha; }, "entropy temperature at start", 0, b::open),
      field("max_grad_norm", &c::max_grad_norm, [](auto s) { return decltype(s)::type::max_grad_norm; }, "gradient clipping norm, 0 = off", 0, b::closed),
      field("batch", &c::batch, [](auto s) { return decltype(s)::type::batch; }, "B, sub-trajectories per gradient step", 1, b::closed),
      field("seq_len", &c::seq_len, [](auto s) { return decltype(s)::type::seq_len; }, "L, steps per sub-trajectory in the loss", 1, b::closed),
      field("burn_in", &c::burn_in, [](auto s) { return decltype(s)::type::burn_in; }, "steps before each window that only warm the GRU", 0, b::closed),
      field("rollouts", &c::rollouts, [](auto s) { return decltype(s)::type::rollouts; }, "R, rollouts in the run", 0, b::closed),
      field("max_rollout_frames", &c::max_rollout_frames, [](auto s) { return decltype(s)::type::max_rollout_frames; }, "T, frames per rollout at most", 1, b::closed),
      field("random_rollouts", &c::random_rollouts, [](auto s) { return decltype(s)::type::random_rollouts; }, "uniform-action rollouts first", 0, b::closed),
      field("grad_steps_per_rollout", &c::grad_steps_per_rollout, [](auto s) { return decltype(s)::type::grad_steps_per_rollout; }, "K, gradient steps after each rollout", 0, b::closed),
      field("eval_every", &c::eval_every, [](auto s) { return decltype(s)::type::eval_every; }, "gradient steps between evaluations", 1, b::closed),
      field("eval_episodes", &c::eval_episodes, [](auto s) { return decltype(s)::type::eval_episodes; }, "deterministic episodes per evaluation", 1, b::closed),
      field("critic_memory", &c::critic_memory, [](auto s) { return decltype(s)::type::critic_memory; }, "replayed (the paper: the critics' memory follows the replayed actions) or sampled (the critics' memory rolls through sampled actions)"),
      field("replay_capacity", &c::replay_capacity, [](auto s) { return decltype(s)::type::replay_capacity; }, "frames the replay keeps (at least one rollout)", 1, b::closed),
      field("delta_scale", &c::delta_scale, [](auto s) { return decltype(s)::type::delta_scale; }, "factor on delta in the policy's input (0.25 maps the paper's delta <= 4 to [0, 1])", 0, b::open),
    };
    // clang-format on
  }

  /// @brief The values of spec S (its constants must lie in their ranges: checked at compile time).
  template <class S>
  [[nodiscard]] static train_config_for<S> from_spec();

  /// @brief Sets the field `key` from text; throws `std::invalid_argument` naming an unknown key, a
  /// value that does not parse or one out of range, and then leaves the configuration unchanged.
  void set(std::string_view key, std::string_view value) {
    config_table<train_config>::set(*this, key, value);
  }
  /// @brief Checks every field; throws `std::invalid_argument` naming the first bad one.
  void validate() const { config_table<train_config>::validate(*this); }
  /// @brief `key = value` lines of every field, the run directory's resolved config.
  [[nodiscard]] std::string to_string() const { return config_table<train_config>::to_string(*this); }

  /// @brief The constraint between fields: the replay holds at least one whole rollout.
  void validate_relations() const {
    if (replay_capacity < max_rollout_frames) {
      throw_invalid(where, "replay_capacity", replay_capacity,
                    "must be at least max_rollout_frames = " + std::to_string(max_rollout_frames));
    }
  }
};

namespace detail {
// A string usable as a template argument, so that a diagnostic can show a field's name.
template <std::size_t N>
struct spec_field_name {
  char text[N + 1]{};
  constexpr explicit spec_field_name(std::string_view s) {
    for (std::size_t i = 0; i < N; ++i) text[i] = s[i];
  }
};

// Instantiated with the offending constant's name, which the compiler prints beside the message.
template <spec_field_name Name>
struct spec_constant_out_of_range {
  static_assert(
      Name.text[0] == '\0',
      "lans::sac spec: the constant named in this template's argument lies outside its train_config "
      "range (train_config::fields() lists every range)");
};

template <class S>
constexpr void check_spec_ranges() {
  constexpr std::string_view bad = config_table<train_config>::first_spec_out_of_range<S>();
  (void)spec_constant_out_of_range<spec_field_name<bad.size()>(bad)>{};
}
}  // namespace detail

/// @brief A spec's values after compile-time checks; fails with a message when one is out of range.
template <class S>
constexpr bool check_spec() {
  static_assert(std::is_class_v<typename S::actor_spec> && std::is_class_v<typename S::critic_spec>,
                "lans::sac spec: actor_spec and critic_spec must name network size specs");
  detail::check_spec_ranges<S>();
  static_assert(S::replay_capacity >= S::max_rollout_frames,
                "lans::sac spec: replay_capacity must hold at least one rollout");
  return true;
}

/// @brief The hyperparameters of spec S: a `train_config` whose type carries S, default-constructed
/// with S's values; what `trainer<A, Noise, S>` takes.
template <class S>
struct train_config_for : train_config {
  static_assert(check_spec<S>());
  using spec_type = S;  ///< the spec the values came from
  train_config_for() : train_config(config_table<train_config>::from_spec<S>()) {}
};

template <class S>
train_config_for<S> train_config::from_spec() {
  return {};
}

}  // namespace lans::sac
