/// @file observation.hpp
/// @brief An AMDP observation (Def. 2): readings with ⊥, received mask, δ, action history, imputation.
#pragma once

#include <Eigen/Core>

namespace lans {

/// @brief What a channel shows at t = 0 (docs/paper-readings.md §3).
enum class episode_start {
  all_read,    ///< every channel is read at reset (default: sensors initialise)
  stationary,  ///< each channel starts in its renewal equilibrium: P(reading at t) = λ for every t
};

/// @brief What the agent sees at one step of an AMDP (Def. 2).
///
/// ⊥ is represented by `received[i] == false`; `values` holds 0 there (⊥ = 0, App. A.2).
/// `imputed` holds the hold-last imputation s_{t−δ} of every channel, 0 before any reading
/// (docs/paper-readings.md §4). `actions` holds the last K actions, oldest in column 0, zeros before the
/// episode.
template <class Scalar, int StateDim, int Channels, int ActionDim, int HistoryK>
struct async_observation {
  Eigen::Matrix<Scalar, StateDim, 1> values;           ///< readings s*_t (0 where ⊥)
  Eigen::Array<bool, Channels, 1> received;            ///< channel i read at this step
  Eigen::Array<int, Channels, 1> delta;                ///< δ_t^i, steps since channel i's last reading
  Eigen::Matrix<Scalar, StateDim, 1> imputed;          ///< hold-last values
  Eigen::Matrix<Scalar, ActionDim, HistoryK> actions;  ///< (a_{t−K}, …, a_{t−1})
};

}  // namespace lans
