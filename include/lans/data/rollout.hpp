/// @file rollout.hpp
/// @brief One recorded rollout of an AMDP: what collection produces and the sequence replay stores.
#pragma once

#include <Eigen/Core>

#include "lans/data/observation.hpp"

namespace lans {

/// @brief One recorded rollout: observations o_0 … o_T, actions a_0 … a_{T−1}, rewards, end flags.
///
/// Actions are stored in the network's [−1, 1] space. Values are float whatever the environment's
/// scalar, the precision the networks train in.
template <int StateDim, int Channels, int ActionDim, int HistoryK>
struct rollout {
  Eigen::Matrix<float, StateDim, Eigen::Dynamic> imputed;              ///< hold-last values per observation
  Eigen::Array<bool, Channels, Eigen::Dynamic> received;               ///< readings per observation
  Eigen::Array<int, Channels, Eigen::Dynamic> delta;                   ///< δ per observation
  Eigen::Matrix<float, HistoryK * ActionDim, Eigen::Dynamic> history;  ///< action history per observation
  Eigen::Matrix<float, ActionDim, Eigen::Dynamic> actions;             ///< a_t, network space
  Eigen::Matrix<float, 1, Eigen::Dynamic> rewards;                     ///< r_t, unscaled
  bool terminated = false;                                             ///< the last transition is absorbing
  episode_start start = episode_start::all_read;                       ///< what channels showed at t = 0
  /// @brief Number of transitions T.
  [[nodiscard]] int transitions() const noexcept { return static_cast<int>(actions.cols()); }
};

}  // namespace lans
