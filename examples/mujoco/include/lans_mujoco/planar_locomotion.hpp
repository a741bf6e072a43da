/// @file planar_locomotion.hpp
/// @brief CRTP base of the planar walkers (Hopper, Walker2d): the reset, reward and observe hooks they share.
#pragma once

#include <array>
#include <cstddef>
#include <filesystem>

#include "lans_mujoco/mujoco_env.hpp"

namespace lans_mujoco {

/// @brief Base of a Gymnasium v5 planar locomotion task (CRTP: `Task` derives from it).
///
/// The hooks `mujoco_env` calls are implemented here: uniform reset noise on qpos and qvel,
/// reward healthy_reward·healthy + w_fwd·Δx/dt − w_ctrl·‖a‖² with x = qpos of the first channel
/// (`rootx`), termination when unhealthy, and an observation of rootx's velocity followed by
/// [pos, vel] of every other channel, velocities clipped to ±velocity_clip. `Task` supplies
/// `name`, `channel_names` (one joint per channel of `Space`, rootx first), `gymnasium_index` and a
/// public `bool is_healthy() const`; `Spec` supplies the constants.
template <class Task, class Spec, class Space, int ActionDim>
class planar_locomotion : public mujoco_env<Task, Space, ActionDim> {
  using base = mujoco_env<Task, Space, ActionDim>;
  friend base;

 public:
  using typename base::action_type;
  using typename base::state_type;
  using spec_type = Spec;

 protected:
  /// @brief Loads `xml` with the spec's frame skip and time limit and looks up the channels' joints.
  explicit planar_locomotion(const std::filesystem::path& xml)
      : base(xml, Spec::frame_skip, Spec::max_episode_steps) {
    static_assert(Task::channel_names.size() == static_cast<std::size_t>(Space::n_channels),
                  "lans_mujoco::planar_locomotion: one channel name per channel of the space");
    for (std::size_t i = 0; i < joints_.size(); ++i) joints_[i] = this->sim_.joint(Task::channel_names[i]);
  }

 private:
  void reset_model(lans::rng& g) {
    add_uniform_noise(this->sim_.qpos(), g, Spec::reset_noise_scale);
    add_uniform_noise(this->sim_.qvel(), g, Spec::reset_noise_scale);
  }
  void before_step() { x_before_ = this->sim_.qpos(joints_[0])[0]; }
  step_outcome after_step(const action_type& a) const {
    const double vx = (this->sim_.qpos(joints_[0])[0] - x_before_) / this->dt();
    const bool healthy = static_cast<const Task&>(*this).is_healthy();
    // v5 pays the healthy reward only on healthy steps (v4 also paid it on the terminal step).
    const double r = (healthy ? Spec::healthy_reward : 0.0) + Spec::forward_reward_weight * vx -
                     Spec::ctrl_cost_weight * a.squaredNorm();
    return {r, Spec::terminate_when_unhealthy && !healthy};
  }
  void observe(state_type& s) const {
    int k = this->write_joint(s, 0, joints_[0], 1, Spec::velocity_clip);  // rootx: velocity only
    for (std::size_t i = 1; i < joints_.size(); ++i)
      k = this->write_joint(s, k, joints_[i], 0, Spec::velocity_clip);
  }

  std::array<joint_ref, static_cast<std::size_t>(Space::n_channels)> joints_{};
  double x_before_ = 0.0;
};

}  // namespace lans_mujoco
