/// @file ant.hpp
/// @brief Ant-v5 (Gymnasium) as a signaled MDP: one channel per joint and one per body's contact force.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <string_view>
#include <type_traits>

#include "lans/space/signaled_space.hpp"
#include "lans_mujoco/mujoco_env.hpp"

namespace lans_mujoco {

/// @brief Ant-v5 defaults; derive and shadow a member to change one.
struct ant_spec {
  static constexpr double forward_reward_weight = 1.0;
  static constexpr double ctrl_cost_weight = 0.5;
  static constexpr double contact_cost_weight = 5e-4;
  static constexpr double healthy_reward = 1.0;
  static constexpr bool terminate_when_unhealthy = true;
  static constexpr double healthy_z_low = 0.2;  ///< closed bounds on the torso height qpos[2]
  static constexpr double healthy_z_high = 1.0;
  static constexpr double contact_force_clip = 1.0;  ///< cfrc_ext is clipped to ±this (observation and cost)
  static constexpr bool include_contact_forces =
      true;  ///< 105-dim state; false gives Gymnasium's 27-dim variant
  static constexpr double reset_noise_scale = 0.1;
  static constexpr int frame_skip = 5;
  static constexpr int max_episode_steps = 1000;
  static constexpr std::string_view model_file = "ant.xml";
};

/// @brief Ant-v5 without contact forces in the state (27 dims; the contact cost stays in the reward, as in
/// v5).
struct ant_no_contact_spec : ant_spec {
  static constexpr bool include_contact_forces = false;
};

namespace detail {
template <bool Contacts>
struct ant_space;
template <>
struct ant_space<true> {
  using type = lans::signaled_space<11, 2, 2, 2, 2, 2, 2, 2, 2, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6>;
};
template <>
struct ant_space<false> {
  using type = lans::signaled_space<11, 2, 2, 2, 2, 2, 2, 2, 2>;
};

inline constexpr std::array<std::string_view, 22> ant_channel_names{
    "root", "hip_1", "ankle_1", "hip_2", "ankle_2", "hip_3", "ankle_3", "hip_4", "ankle_4",
    // Contact-force channels, one per body in model order (world excluded).
    "cfrc_torso", "cfrc_front_left_leg", "cfrc_aux_1", "cfrc_front_left_foot", "cfrc_front_right_leg",
    "cfrc_aux_2", "cfrc_front_right_foot", "cfrc_back_leg", "cfrc_aux_3", "cfrc_back_foot",
    "cfrc_right_back_leg", "cfrc_aux_4", "cfrc_right_back_foot"};

template <int Dim>
constexpr std::array<int, Dim> ant_gymnasium_index() {
  std::array<int, Dim> idx{};
  std::size_t k = 0;
  for (int i = 0; i < 5; ++i) idx[k++] = i;       // z, quaternion (qpos[2:7])
  for (int i = 0; i < 6; ++i) idx[k++] = 13 + i;  // linear (world) and angular (local) velocity
  for (int h = 0; h < 8; ++h) {                   // hinges in qpos order
    idx[k++] = 5 + h;
    idx[k++] = 19 + h;
  }
  for (int c = 27; c < Dim; ++c) idx[k++] = c;  // contact forces keep Gymnasium's order
  return idx;
}
}  // namespace detail

/// @brief A four-legged 3-D walker rewarded for moving along +x (105- or 27-dim state, 8 actions).
///
/// Actions follow Gymnasium's actuator order [hip_4, ankle_4, hip_1, ankle_1, hip_2, ankle_2,
/// hip_3, ankle_3], which differs from the joints' qpos order. Reward: healthy + v_x − 0.5‖a‖² −
/// 5e-4‖clip(cfrc_ext)‖², v_x from the torso's xpos as MuJoCo leaves it after the step (no extra
/// forward pass, as in Gymnasium). Terminates unless the state is finite and 0.2 ≤ z ≤ 1.
template <class Spec = ant_spec>
class basic_ant
    : public mujoco_env<basic_ant<Spec>, typename detail::ant_space<Spec::include_contact_forces>::type, 8> {
  using base = mujoco_env<basic_ant<Spec>, typename detail::ant_space<Spec::include_contact_forces>::type, 8>;
  friend base;

 public:
  using typename base::action_type;
  using typename base::space_type;
  using typename base::state_type;
  using spec_type = Spec;

  static constexpr std::string_view name = "ant";
  static constexpr int n_joint_channels = 9;
  static constexpr int n_contact_bodies = 13;
  static constexpr std::array<std::string_view, space_type::n_channels> channel_names = [] {
    std::array<std::string_view, space_type::n_channels> n{};
    std::copy_n(detail::ant_channel_names.begin(), n.size(), n.begin());
    return n;
  }();
  /// @brief Flat coordinate k holds Gymnasium observation entry gymnasium_index[k].
  static constexpr std::array<int, space_type::dim> gymnasium_index =
      detail::ant_gymnasium_index<space_type::dim>();
  static_assert(is_permutation_of_iota(gymnasium_index));

  /// @brief Loads the model (default: the shipped `ant.xml`).
  explicit basic_ant(const std::filesystem::path& xml = model_path(Spec::model_file))
      : base(xml, Spec::frame_skip, Spec::max_episode_steps) {
    for (std::size_t i = 0; i < joints_.size(); ++i) joints_[i] = this->sim_.joint(channel_names[i]);
    torso_ = this->sim_.body("torso");
    if (this->sim_.model()->nbody != n_contact_bodies + 1) {
      lans::throw_invalid(name, "nbody", this->sim_.model()->nbody,
                          "must be 14 (world + torso + 4 legs × 3)");
    }
  }

  /// @brief Gymnasium's `is_healthy` on the current state.
  [[nodiscard]] bool is_healthy() const {
    const auto q = this->sim_.qpos();
    const bool finite = q.allFinite() && this->sim_.qvel().allFinite();
    return finite && q[2] >= Spec::healthy_z_low && q[2] <= Spec::healthy_z_high;
  }

 private:
  void reset_model(lans::rng& g) {
    // Gymnasium adds the noise to the quaternion too and does not renormalise; MuJoCo normalises internally.
    add_uniform_noise(this->sim_.qpos(), g, Spec::reset_noise_scale);
    add_normal_noise(this->sim_.qvel(), g, Spec::reset_noise_scale);
  }
  void before_step() { x_before_ = this->sim_.xpos(torso_)[0]; }
  step_outcome after_step(const action_type& a) const {
    const double vx = (this->sim_.xpos(torso_)[0] - x_before_) / this->dt();
    double contact = 0.0;
    const mjData* d = this->sim_.data();
    // Gymnasium sums over all bodies, the world's row (always zero) included.
    for (int i = 0; i < 6 * this->sim_.model()->nbody; ++i) {
      const double f = std::clamp(d->cfrc_ext[i], -Spec::contact_force_clip, Spec::contact_force_clip);
      contact += f * f;
    }
    const bool healthy = is_healthy();
    const double r = (healthy ? Spec::healthy_reward : 0.0) + Spec::forward_reward_weight * vx -
                     Spec::ctrl_cost_weight * a.squaredNorm() - Spec::contact_cost_weight * contact;
    return {r, Spec::terminate_when_unhealthy && !healthy};
  }
  void observe(state_type& s) const {
    int k = this->write_joint(s, 0, joints_[0], 2);  // root: z, quaternion, 6 velocities (x, y excluded)
    for (std::size_t i = 1; i < joints_.size(); ++i) k = this->write_joint(s, k, joints_[i]);
    if constexpr (Spec::include_contact_forces) {
      const mjData* d = this->sim_.data();
      for (int i = 6; i < 6 * (n_contact_bodies + 1); ++i) {
        s[k++] = std::clamp(d->cfrc_ext[i], -Spec::contact_force_clip, Spec::contact_force_clip);
      }
    }
  }

  std::array<joint_ref, n_joint_channels> joints_{};
  int torso_ = 1;
  double x_before_ = 0.0;
};

/// @brief Ant-v5 with Gymnasium's defaults (105-dim state with contact forces).
using ant = basic_ant<>;
/// @brief Ant-v5 with `include_cfrc_ext_in_observation=False` (27-dim state).
using ant_no_contact = basic_ant<ant_no_contact_spec>;

}  // namespace lans_mujoco
