/// @file half_cheetah.hpp
/// @brief HalfCheetah-v5 (Gymnasium) as a signaled MDP: one channel per joint.
#pragma once

#include <array>
#include <filesystem>
#include <string_view>

#include "lans/space/signaled_space.hpp"
#include "lans_mujoco/mujoco_env.hpp"

namespace lans_mujoco {

/// @brief HalfCheetah-v5 defaults; derive and shadow a member to change one.
struct half_cheetah_spec {
  static constexpr double forward_reward_weight = 1.0;
  static constexpr double ctrl_cost_weight = 0.1;
  static constexpr double reset_noise_scale = 0.1;
  static constexpr int frame_skip = 5;
  static constexpr int max_episode_steps = 1000;
  static constexpr std::string_view model_file = "half_cheetah.xml";
};

/// @brief Channels: rootx [vel], then [pos, vel] of rootz, rooty, bthigh, bshin, bfoot, fthigh, fshin, ffoot.
using half_cheetah_space = lans::signaled_space<1, 2, 2, 2, 2, 2, 2, 2, 2>;

/// @brief A planar cheetah rewarded for running forward (17-dim state, 6 actions, never terminates).
///
/// Gymnasium's observation is qpos[1:9] ++ qvel[0:9]; here it is regrouped per joint (rootx has
/// no position entry because Gymnasium excludes x). Actions drive bthigh, bshin, bfoot, fthigh,
/// fshin, ffoot. Reward: w_fwd·Δx/dt − w_ctrl·‖a‖².
template <class Spec = half_cheetah_spec>
class basic_half_cheetah : public mujoco_env<basic_half_cheetah<Spec>, half_cheetah_space, 6> {
  using base = mujoco_env<basic_half_cheetah<Spec>, half_cheetah_space, 6>;
  friend base;

 public:
  using typename base::action_type;
  using typename base::state_type;
  using spec_type = Spec;

  static constexpr std::string_view name = "half_cheetah";
  static constexpr std::array<std::string_view, 9> channel_names{
      "rootx", "rootz", "rooty", "bthigh", "bshin", "bfoot", "fthigh", "fshin", "ffoot"};
  /// @brief Flat coordinate k holds Gymnasium observation entry gymnasium_index[k].
  static constexpr std::array<int, 17> gymnasium_index{8, 0,  9, 1,  10, 2,  11, 3, 12,
                                                       4, 13, 5, 14, 6,  15, 7,  16};
  static_assert(is_permutation_of_iota(gymnasium_index));

  /// @brief Loads the model (default: the shipped `half_cheetah.xml`).
  explicit basic_half_cheetah(const std::filesystem::path& xml = model_path(Spec::model_file))
      : base(xml, Spec::frame_skip, Spec::max_episode_steps) {
    for (std::size_t i = 0; i < joints_.size(); ++i) joints_[i] = this->sim_.joint(channel_names[i]);
  }

 private:
  void reset_model(lans::rng& g) {
    add_uniform_noise(this->sim_.qpos(), g, Spec::reset_noise_scale);
    add_normal_noise(this->sim_.qvel(), g, Spec::reset_noise_scale);
  }
  void before_step() { x_before_ = this->sim_.qpos(joints_[0])[0]; }
  step_outcome after_step(const action_type& a) const {
    const double vx = (this->sim_.qpos(joints_[0])[0] - x_before_) / this->dt();
    return {Spec::forward_reward_weight * vx - Spec::ctrl_cost_weight * a.squaredNorm(), false};
  }
  void observe(state_type& s) const {
    int k = this->write_joint(s, 0, joints_[0], 1);  // rootx: velocity only
    for (std::size_t i = 1; i < joints_.size(); ++i) k = this->write_joint(s, k, joints_[i]);
  }

  std::array<joint_ref, 9> joints_{};
  double x_before_ = 0.0;
};

/// @brief HalfCheetah-v5 with Gymnasium's defaults.
using half_cheetah = basic_half_cheetah<>;

}  // namespace lans_mujoco
