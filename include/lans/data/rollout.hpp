/// @file rollout.hpp
/// @brief One recorded rollout of an AMDP: what collection produces and the sequence replay stores.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>

#include <Eigen/Core>

#include "lans/core/error.hpp"
#include "lans/data/observation.hpp"

namespace lans {

/// @brief One recorded rollout: observations o_0 … o_T, actions a_0 … a_{T−1}, rewards, end flags.
///
/// Every member is stored at the width its values need, so that a paper-scale replay fits in memory:
/// values, action histories, actions and rewards as float (the precision the networks train in,
/// whatever the environment's scalar), received flags as one byte each, δ as 16-bit unsigned integers
/// (exact up to `max_delta`; `store_delta` refuses a larger δ naming it). Actions are in the network's
/// [−1, 1] space.
template <int StateDim, int Channels, int ActionDim, int HistoryK>
struct rollout {
  using delta_type = std::uint16_t;  ///< storage type of δ
  /// @brief The largest δ a rollout stores: 65,535 steps without a reading of a channel.
  static constexpr int max_delta = std::numeric_limits<delta_type>::max();

  Eigen::Matrix<float, StateDim, Eigen::Dynamic> imputed;    ///< hold-last values per observation
  Eigen::Array<bool, Channels, Eigen::Dynamic> received;     ///< readings per observation (1 byte)
  Eigen::Array<delta_type, Channels, Eigen::Dynamic> delta;  ///< δ per observation
  /// Per observation, its last K actions as the AMDP recorded them (`async_observation::actions`, oldest
  /// first: action j of slot c at row c·|A| + j), not a policy's encoding of them: a policy's encoding
  /// reads them when a batch is built (`input_encoding::encode` of a batch).
  Eigen::Matrix<float, HistoryK * ActionDim, Eigen::Dynamic> history;
  Eigen::Matrix<float, ActionDim, Eigen::Dynamic> actions;  ///< a_t, network space
  Eigen::Matrix<float, 1, Eigen::Dynamic> rewards;          ///< r_t, unscaled
  bool terminated = false;                                  ///< the last transition is absorbing
  episode_start start = episode_start::all_read;            ///< what channels showed at t = 0

  /// @brief Number of transitions T.
  [[nodiscard]] int transitions() const noexcept { return static_cast<int>(actions.cols()); }

  /// @brief Stores the δ of observation `frame` (one per channel); throws `std::invalid_argument`
  /// naming the channel, the frame and the value when one lies outside [0, max_delta].
  template <class Derived>
  void store_delta(int frame, const Eigen::DenseBase<Derived>& d) {
    for (int i = 0; i < Channels; ++i) {
      const auto v = d(i);
      if (v < 0 || v > max_delta) {
        throw_invalid("lans::rollout::store_delta", "delta", v,
                      "(channel " + std::to_string(i) + ", frame " + std::to_string(frame) +
                          ") must lie in [0, " + std::to_string(max_delta) +
                          "]: the replay stores delta in 16 bits; a channel unread for so long needs a "
                          "wider rollout::delta_type");
      }
      delta(i, frame) = static_cast<delta_type>(v);
    }
  }

  /// @brief Stores the action history of observation `frame` (an `async_observation`'s `actions`, |A| × K,
  /// oldest column first) as floats, slot after slot.
  template <class Derived>
  void store_history(int frame, const Eigen::DenseBase<Derived>& actions_k) {
    static_assert(Derived::RowsAtCompileTime == ActionDim && Derived::ColsAtCompileTime == HistoryK,
                  "lans::rollout::store_history: the history is |A| x K, as an observation holds it");
    for (int c = 0; c < HistoryK; ++c)
      for (int a = 0; a < ActionDim; ++a)
        history(c * ActionDim + a, frame) = static_cast<float>(actions_k(a, c));
  }

  /// @brief Bytes one observation with its transition occupies in memory (and in a replay segment).
  static constexpr std::size_t bytes_per_frame =
      sizeof(float) * StateDim + sizeof(bool) * Channels + sizeof(delta_type) * Channels +
      sizeof(float) * HistoryK * ActionDim + sizeof(float) * ActionDim + sizeof(float);
};

}  // namespace lans
