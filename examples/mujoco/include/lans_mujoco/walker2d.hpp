/// @file walker2d.hpp
/// @brief Walker2d-v5 (Gymnasium) as a signaled MDP: one channel per joint.
#pragma once

#include <array>
#include <filesystem>
#include <string_view>

#include "lans/space/signaled_space.hpp"
#include "lans_mujoco/planar_locomotion.hpp"

namespace lans_mujoco {

/// @brief Walker2d-v5 defaults; derive and shadow a member to change one.
struct walker2d_spec {
  static constexpr double forward_reward_weight = 1.0;
  static constexpr double ctrl_cost_weight = 1e-3;
  static constexpr double healthy_reward = 1.0;
  static constexpr bool terminate_when_unhealthy = true;
  static constexpr double healthy_z_low = 0.8;  ///< open bounds on the torso height qpos[1]
  static constexpr double healthy_z_high = 2.0;
  static constexpr double healthy_angle_low = -1.0;  ///< open bounds on the torso pitch qpos[2]
  static constexpr double healthy_angle_high = 1.0;
  static constexpr double velocity_clip = 10.0;  ///< observed velocities are clipped to ±this
  static constexpr double reset_noise_scale = 5e-3;
  static constexpr int frame_skip = 4;
  static constexpr int max_episode_steps = 1000;
  static constexpr std::string_view model_file = "walker2d.xml";
};

/// @brief Channels: rootx [vel], then [pos, vel] of rootz, rooty and the six leg hinges (right, then left).
using walker2d_space = lans::signaled_space<1, 2, 2, 2, 2, 2, 2, 2, 2>;

/// @brief A planar biped rewarded for walking forward (17-dim state, 6 actions).
///
/// Gymnasium's observation is qpos[1:9] ++ clip(qvel, ±10), regrouped per joint. Reward:
/// healthy_reward·healthy + Δx/dt − 1e-3‖a‖²; terminates when 0.8 < z < 2 or −1 < pitch < 1 fails
/// (no finiteness check: Gymnasium's code has none for Walker2d, whatever its docs say).
template <class Spec = walker2d_spec>
class basic_walker2d : public planar_locomotion<basic_walker2d<Spec>, Spec, walker2d_space, 6> {
  using base = planar_locomotion<basic_walker2d<Spec>, Spec, walker2d_space, 6>;

 public:
  static constexpr std::string_view name = "walker2d";
  static constexpr std::array<std::string_view, 9> channel_names{"rootx",
                                                                 "rootz",
                                                                 "rooty",
                                                                 "thigh_joint",
                                                                 "leg_joint",
                                                                 "foot_joint",
                                                                 "thigh_left_joint",
                                                                 "leg_left_joint",
                                                                 "foot_left_joint"};
  /// @brief Flat coordinate k holds Gymnasium observation entry gymnasium_index[k].
  static constexpr std::array<int, 17> gymnasium_index{8, 0,  9, 1,  10, 2,  11, 3, 12,
                                                       4, 13, 5, 14, 6,  15, 7,  16};
  static_assert(is_permutation_of_iota(gymnasium_index));

  /// @brief Loads the model (default: the shipped `walker2d.xml`, v5 foot friction).
  explicit basic_walker2d(const std::filesystem::path& xml = model_path(Spec::model_file)) : base(xml) {}

  /// @brief Gymnasium's `is_healthy` on the current state.
  [[nodiscard]] bool is_healthy() const {
    const auto q = this->sim_.qpos();
    return q[1] > Spec::healthy_z_low && q[1] < Spec::healthy_z_high && q[2] > Spec::healthy_angle_low &&
           q[2] < Spec::healthy_angle_high;
  }
};

/// @brief Walker2d-v5 with Gymnasium's defaults.
using walker2d = basic_walker2d<>;

}  // namespace lans_mujoco
