/// @file hopper.hpp
/// @brief Hopper-v5 (Gymnasium) as a signaled MDP: one channel per joint.
#pragma once

#include <array>
#include <cmath>
#include <filesystem>
#include <limits>
#include <string_view>

#include "lans/space/signaled_space.hpp"
#include "lans_mujoco/planar_locomotion.hpp"

namespace lans_mujoco {

/// @brief Hopper-v5 defaults; derive and shadow a member to change one.
struct hopper_spec {
  static constexpr double forward_reward_weight = 1.0;
  static constexpr double ctrl_cost_weight = 1e-3;
  static constexpr double healthy_reward = 1.0;
  static constexpr bool terminate_when_unhealthy = true;
  static constexpr double healthy_state_low = -100.0;  ///< open bounds on qpos[2:] and qvel (unclipped)
  static constexpr double healthy_state_high = 100.0;
  static constexpr double healthy_z_low = 0.7;  ///< open bounds on the torso height qpos[1]
  static constexpr double healthy_z_high = std::numeric_limits<double>::infinity();
  static constexpr double healthy_angle_low = -0.2;  ///< open bounds on the torso pitch qpos[2]
  static constexpr double healthy_angle_high = 0.2;
  static constexpr double velocity_clip = 10.0;  ///< observed velocities are clipped to ±this
  static constexpr double reset_noise_scale = 5e-3;
  static constexpr int frame_skip = 4;
  static constexpr int max_episode_steps = 1000;
  static constexpr std::string_view model_file = "hopper.xml";
};

/// @brief Channels: rootx [vel], then [pos, vel] of rootz, rooty, thigh_joint, leg_joint, foot_joint.
using hopper_space = lans::signaled_space<1, 2, 2, 2, 2, 2>;

/// @brief A one-legged planar hopper rewarded for hopping forward (11-dim state, 3 actions).
///
/// Gymnasium's observation is qpos[1:6] ++ clip(qvel, ±10), regrouped per joint. Reward:
/// healthy_reward·healthy + Δx/dt − 1e-3‖a‖²; terminates when unhealthy (strict bounds, checked
/// on the post-step state with unclipped velocities, as Gymnasium's code does).
template <class Spec = hopper_spec>
class basic_hopper : public planar_locomotion<basic_hopper<Spec>, Spec, hopper_space, 3> {
  using base = planar_locomotion<basic_hopper<Spec>, Spec, hopper_space, 3>;

 public:
  static constexpr std::string_view name = "hopper";
  static constexpr std::array<std::string_view, 6> channel_names{"rootx",       "rootz",     "rooty",
                                                                 "thigh_joint", "leg_joint", "foot_joint"};
  /// @brief Flat coordinate k holds Gymnasium observation entry gymnasium_index[k].
  static constexpr std::array<int, 11> gymnasium_index{5, 0, 6, 1, 7, 2, 8, 3, 9, 4, 10};
  static_assert(is_permutation_of_iota(gymnasium_index));

  /// @brief Loads the model (default: the shipped `hopper.xml`).
  explicit basic_hopper(const std::filesystem::path& xml = model_path(Spec::model_file)) : base(xml) {}

  /// @brief Gymnasium's `is_healthy` on the current state.
  [[nodiscard]] bool is_healthy() const {
    const auto q = this->sim_.qpos();
    const auto v = this->sim_.qvel();
    const double z = q[1];
    const double angle = q[2];
    auto in_state_range = [](double x) {
      return x > Spec::healthy_state_low && x < Spec::healthy_state_high;
    };
    bool ok = z > Spec::healthy_z_low && z < Spec::healthy_z_high && angle > Spec::healthy_angle_low &&
              angle < Spec::healthy_angle_high;
    for (Eigen::Index i = 2; i < q.size(); ++i) ok = ok && in_state_range(q[i]);
    for (Eigen::Index i = 0; i < v.size(); ++i) ok = ok && in_state_range(v[i]);
    return ok;
  }
};

/// @brief Hopper-v5 with Gymnasium's defaults.
using hopper = basic_hopper<>;

}  // namespace lans_mujoco
