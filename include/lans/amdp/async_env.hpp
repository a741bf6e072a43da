/// @file async_env.hpp
/// @brief The AMDP wrapper (Def. 2, Eq. 2): an environment whose channels are read by renewal processes.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>

#include <Eigen/Core>

#include "lans/amdp/amdp_concepts.hpp"
#include "lans/amdp/per_channel.hpp"
#include "lans/core/error.hpp"
#include "lans/core/random.hpp"
#include "lans/data/observation.hpp"
#include "lans/env/environment_concepts.hpp"
#include "lans/renewal/discrete_gamma.hpp"
#include "lans/renewal/renewal_concepts.hpp"
#include "lans/renewal/stationary.hpp"
#include "lans/renewal/thinned.hpp"

namespace lans {

/// @brief Run-time options of `async_env`.
struct async_options {
  episode_start start = episode_start::all_read;  ///< see `episode_start`
};

/// @brief Valid second arguments of `async_env`: one process type for all channels, or `per_channel`.
template <class R>
concept ChannelRenewals = RenewalProcess<R> || is_per_channel_v<R>;

/// @brief An AMDP (Def. 2): wraps an `Environment` by value; each channel i is read by its own renewal
/// process (Eq. 2), else shows ⊥; the observation carries δ per channel and the last `HistoryK` actions.
///
/// `Renewals` is either one `RenewalProcess` type (every channel gets a copy, or its own parameters via
/// the `std::array` constructor) or `lans::per_channel<R1, …, Rn>`. Deterministic for a given seed.
template <Environment Env, ChannelRenewals Renewals = renewal::discrete_gamma, int HistoryK = 1>
class async_env {
 public:
  static_assert(HistoryK >= 0, "lans::async_env: the action history length HistoryK must be non-negative");

  using env_type = Env;                                      ///< wrapped MDP
  using scalar_type = typename Env::scalar_type;             ///< re-exported
  using space_type = typename Env::space_type;               ///< re-exported
  using state_type = typename Env::state_type;               ///< re-exported
  using action_type = typename Env::action_type;             ///< re-exported
  using renewals_type = Renewals;                            ///< channel processes
  static constexpr int action_dim = Env::action_dim;         ///< re-exported
  static constexpr int state_dim = space_type::dim;          ///< Σ dim S_i
  static constexpr int n_channels = space_type::n_channels;  ///< n
  static constexpr int history = HistoryK;                   ///< k of Def. 2
  /// @brief What the agent sees at one step.
  using observation_type = async_observation<scalar_type, state_dim, n_channels, action_dim, HistoryK>;

  /// @brief One AMDP transition.
  struct step_type {
    observation_type observation;  ///< o_{t+1}
    scalar_type reward;            ///< r_t of the wrapped MDP
    bool terminated;               ///< from the wrapped MDP
    bool truncated;                ///< from the wrapped MDP
  };

  /// @brief Wraps `env`; a single process is copied to every channel, a `per_channel` list is used as is.
  async_env(Env env, Renewals renewals, async_options options = {})
      : env_(std::move(env)), renewals_(expand(std::move(renewals))), options_(options) {
    clear_observation();
  }

  // clang-format 14 folds a constructor's requires-clause into its initialisers.
  // clang-format off
  /// @brief Wraps `env` with one process of the same type but its own parameters per channel.
  async_env(Env env, std::array<Renewals, static_cast<std::size_t>(n_channels)> renewals,
            async_options options = {}) requires RenewalProcess<Renewals>
      : env_(std::move(env)), renewals_(std::move(renewals)), options_(options) {
    clear_observation();
  }
  // clang-format on

  /// @brief Resets the MDP from `g` and starts every channel (see `episode_start`); returns o_0.
  const observation_type& reset(rng& g) {
    // Renewal draws get their own stream so that the MDP's draws do not depend on the channel setup.
    renewal_rng_.seed(g(), 0x5EED5EEDULL);
    const state_type s = env_.reset(g);
    check_state(s, "reset");
    obs_.actions.setZero();
    obs_.imputed.setZero();
    obs_.values.setZero();
    for_each_renewal([&](int i, const auto& r) {
      if (options_.start == episode_start::all_read) {
        read(i, s);
        countdown_[idx(i)] = r.sample_interval(renewal_rng_);
      } else {
        const auto phase = renewal::sample_stationary_phase(r, renewal_rng_);
        if (phase.age == 0) {
          read(i, s);
        } else {
          obs_.received[i] = false;
          obs_.delta[i] = phase.age;
        }
        countdown_[idx(i)] = phase.residual;
      }
    });
    return obs_;
  }

  /// @brief Steps the MDP with `action` and applies Eq. 2 to every channel.
  step_type step(const action_type& action) {
    for (int j = 0; j < action_dim; ++j) {
      if (!std::isfinite(static_cast<double>(action[j]))) {
        throw_invalid("lans::async_env::step", "action[" + std::to_string(j) + "]", action[j],
                      "must be finite");
      }
    }
    auto r = env_.step(action);
    check_state(r.state, "step");
    if constexpr (HistoryK > 0) {
      if constexpr (HistoryK > 1) {
        for (int k = 0; k + 1 < HistoryK; ++k) obs_.actions.col(k) = obs_.actions.col(k + 1);
      }
      obs_.actions.col(HistoryK - 1) = action;
    }
    for_each_renewal([&](int i, const auto& proc) {
      if (--countdown_[idx(i)] <= 0) {
        read(i, r.state);
        countdown_[idx(i)] = proc.sample_interval(renewal_rng_);
      } else {
        set_null(i);
      }
    });
    return step_type{obs_, r.reward, r.terminated, r.truncated};
  }

  /// @brief The current observation.
  [[nodiscard]] const observation_type& observation() const noexcept { return obs_; }

  /// @brief How channels start an episode (`options().start`).
  [[nodiscard]] episode_start start_mode() const noexcept { return options_.start; }

  /// @brief Draws one inter-reading interval of channel i's renewal process from `g` (what came before
  /// an episode with a stationary start, when masking must look past its first step).
  [[nodiscard]] int sample_interval(int i, rng& g) const {
    if (i < 0 || i >= n_channels)
      throw_invalid("lans::async_env::sample_interval", "channel", i,
                    "must lie in [0, " + std::to_string(n_channels) + ")");
    int d = 0;
    for_each_renewal([&](int c, const auto& r) {
      if (c == i) d = r.sample_interval(g);
    });
    return d;
  }

  /// @brief λ_i of every channel, exact.
  [[nodiscard]] std::array<double, static_cast<std::size_t>(n_channels)> rates() const {
    std::array<double, static_cast<std::size_t>(n_channels)> l{};
    for_each_renewal([&](int i, const auto& r) { l[idx(i)] = r.rate(); });
    return l;
  }
  /// @brief ω = (1/n) Σ λ_i (Eq. 4), exact.
  [[nodiscard]] double omega() const {
    double sum = 0.0;
    for (double l : rates()) sum += l;
    return sum / n_channels;
  }

  /// @brief Lower action bounds of the wrapped MDP.
  [[nodiscard]] action_type action_low() const { return env_.action_low(); }
  /// @brief Upper action bounds of the wrapped MDP.
  [[nodiscard]] action_type action_high() const { return env_.action_high(); }

  /// @brief The wrapped MDP.
  [[nodiscard]] const Env& env() const noexcept { return env_; }
  /// @brief The wrapped MDP.
  [[nodiscard]] Env& env() noexcept { return env_; }
  /// @brief The channel processes (`std::array` or `std::tuple`).
  [[nodiscard]] const auto& renewals() const noexcept { return renewals_; }

  /// @brief The same AMDP with every channel's process thinned by keep probability c ∈ (0, 1]
  /// (`renewal::thinned`): each λ_i becomes c·λ_i, so ω becomes c·ω (Eq. 5; what `at_omega` calls).
  [[nodiscard]] auto thinned(double c) const {
    constexpr auto n = static_cast<std::size_t>(n_channels);
    if constexpr (is_per_channel_v<Renewals>) {
      return [&]<std::size_t... I>(std::index_sequence<I...>) {
        using thinned_set =
            per_channel<renewal::thinned<std::tuple_element_t<I, std::decay_t<decltype(renewals_)>>>...>;
        return async_env<Env, thinned_set, HistoryK>(
            env_, thinned_set(renewal::thinned(std::get<I>(renewals_), c)...), options_);
      }
      (std::make_index_sequence<n>{});
    } else {
      return [&]<std::size_t... I>(std::index_sequence<I...>) {
        std::array<renewal::thinned<Renewals>, n> thin{renewal::thinned<Renewals>(renewals_[I], c)...};
        return async_env<Env, renewal::thinned<Renewals>, HistoryK>(env_, std::move(thin), options_);
      }
      (std::make_index_sequence<n>{});
    }
  }
  /// @brief Options given at construction.
  [[nodiscard]] const async_options& options() const noexcept { return options_; }

  /// @brief Calls `f(i, process_i)` for every channel, in order.
  template <class F>
  void for_each_renewal(F&& f) const {
    if constexpr (is_per_channel_v<Renewals>) {
      [&]<std::size_t... I>(std::index_sequence<I...>) {
        (f(static_cast<int>(I), std::get<I>(renewals_)), ...);
      }
      (std::make_index_sequence<static_cast<std::size_t>(n_channels)>{});
    } else {
      for (int i = 0; i < n_channels; ++i) f(i, renewals_[idx(i)]);
    }
  }

 private:
  static constexpr std::size_t idx(int i) noexcept { return static_cast<std::size_t>(i); }

  static auto expand(Renewals r) {
    if constexpr (is_per_channel_v<Renewals>) {
      static_assert(Renewals::size == n_channels,
                    "lans::async_env: per_channel must list exactly one renewal process per channel");
      return std::move(r.processes);
    } else {
      // Built by copy: renewal processes need not be default-constructible.
      return [&]<std::size_t... I>(std::index_sequence<I...>) {
        return std::array<Renewals, static_cast<std::size_t>(n_channels)>{((void)I, r)...};
      }
      (std::make_index_sequence<static_cast<std::size_t>(n_channels)>{});
    }
  }

  // Before the first reset the observation is "nothing read yet".
  void clear_observation() {
    obs_.values.setZero();
    obs_.imputed.setZero();
    obs_.actions.setZero();
    obs_.received.setConstant(false);
    obs_.delta.setZero();
  }

  // Element loops rather than run-time-sized segments: channels are a few coordinates, and GCC 12
  // otherwise warns about Eigen's (never taken) packet path on small fixed vectors.
  void read(int i, const state_type& s) {
    obs_.received[i] = true;
    obs_.delta[i] = 0;
    const int off = space_type::offset(i), dim = space_type::channel_dim(i);
    for (int j = off; j < off + dim; ++j) {
      obs_.values[j] = s[j];
      obs_.imputed[j] = s[j];
    }
  }

  void set_null(int i) {
    obs_.received[i] = false;
    obs_.delta[i] += 1;
    const int off = space_type::offset(i), dim = space_type::channel_dim(i);
    for (int j = off; j < off + dim; ++j) obs_.values[j] = scalar_type(0);
  }

  static void check_state(const state_type& s, const char* when) {
    for (int j = 0; j < state_dim; ++j) {
      if (!std::isfinite(static_cast<double>(s[j]))) {
        throw_invalid(std::string("lans::async_env::") + when,
                      "state[" + std::to_string(j) + "] (channel " +
                          std::to_string(space_type::channel_of_coordinate[idx(j)]) + ")",
                      s[j], "must be finite: the wrapped environment produced a non-finite state");
      }
    }
  }

  using storage_type = decltype(expand(std::declval<Renewals>()));

  Env env_;
  storage_type renewals_;
  async_options options_;
  rng renewal_rng_{};
  std::array<int, static_cast<std::size_t>(n_channels)> countdown_{};
  observation_type obs_{};
};

}  // namespace lans
