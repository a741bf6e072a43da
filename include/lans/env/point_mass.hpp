/// @file point_mass.hpp
/// @brief A small pure-C++ MDP for tests and examples: drive a point mass on a line to a target.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Core>

#include "lans/core/error.hpp"
#include "lans/core/random.hpp"
#include "lans/env/step_result.hpp"
#include "lans/space/signaled_space.hpp"

namespace lans {

/// @brief Point mass on a line, pushed by a bounded force towards a target drawn at reset.
///
/// Channels: 0 = [position x, velocity v] (dimension 2), 1 = [target g] (dimension 1). Action: force
/// u ∈ [−1, 1]. Semi-implicit Euler with dt = 0.1 and light damping; x is kept in [−2, 2] (a wall).
/// Reward −|x − g| − 0.01 u²; no termination, truncation after `max_steps` (default 100). A random
/// policy scores about −100 per episode, a good one about −12; it learns in seconds.
template <class Scalar = double>
class point_mass {
 public:
  using scalar_type = Scalar;                                    ///< float or double
  using space_type = signaled_space<2, 1>;                       ///< [x, v], [g]
  using state_type = Eigen::Matrix<Scalar, space_type::dim, 1>;  ///< flat state
  using action_type = Eigen::Matrix<Scalar, 1, 1>;               ///< force
  static constexpr int action_dim = 1;                           ///< one actuator

  /// @brief An episode lasts `max_steps` ≥ 1 steps.
  explicit point_mass(int max_steps = 100) : max_steps_(max_steps) {
    if (max_steps < 1) throw_invalid("lans::point_mass", "max_steps", max_steps, "must be at least 1");
  }

  /// @brief x, g ~ U[−1, 1], v = 0.
  state_type reset(rng& g) {
    x_ = random::uniform<double>(g, -1.0, 1.0);
    v_ = 0.0;
    goal_ = random::uniform<double>(g, -1.0, 1.0);
    t_ = 0;
    return state();
  }

  /// @brief Applies the force (clipped to [−1, 1]) for one step of dt = 0.1.
  step_result<Scalar, space_type::dim> step(const action_type& a) {
    const double u_raw = static_cast<double>(a[0]);
    if (!std::isfinite(u_raw)) throw_invalid("lans::point_mass::step", "action[0]", u_raw, "must be finite");
    const double u = std::clamp(u_raw, -1.0, 1.0);
    constexpr double dt = 0.1, damping = 0.1;
    v_ += dt * (u - damping * v_);
    x_ += dt * v_;
    if (x_ > 2.0 || x_ < -2.0) {
      x_ = std::clamp(x_, -2.0, 2.0);
      v_ = 0.0;
    }
    ++t_;
    const double reward = -std::abs(x_ - goal_) - 0.01 * u * u;
    return {state(), static_cast<Scalar>(reward), false, t_ >= max_steps_};
  }

  /// @brief −1.
  [[nodiscard]] action_type action_low() const { return action_type::Constant(Scalar(-1)); }
  /// @brief +1.
  [[nodiscard]] action_type action_high() const { return action_type::Constant(Scalar(1)); }
  /// @brief Steps per episode.
  [[nodiscard]] int max_steps() const noexcept { return max_steps_; }

 private:
  [[nodiscard]] state_type state() const {
    state_type s;
    s << static_cast<Scalar>(x_), static_cast<Scalar>(v_), static_cast<Scalar>(goal_);
    return s;
  }
  int max_steps_;
  int t_ = 0;
  double x_ = 0.0, v_ = 0.0, goal_ = 0.0;
};

}  // namespace lans
