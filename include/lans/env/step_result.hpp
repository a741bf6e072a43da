/// @file step_result.hpp
/// @brief The result of one environment step: next state, reward, terminated, truncated.
#pragma once

#include <Eigen/Core>

namespace lans {

/// @brief One MDP transition as seen from the environment's side.
template <class Scalar, int StateDim>
struct step_result {
  Eigen::Matrix<Scalar, StateDim, 1> state;  ///< s_{t+1}, flat, channels in order
  Scalar reward{};                           ///< r_t
  bool terminated = false;                   ///< absorbing state reached: no bootstrapping
  bool truncated = false;                    ///< time limit reached: bootstrapping still valid
};

}  // namespace lans
