/// @file reacher.hpp
/// @brief Reacher-v5 (Gymnasium) as a signaled MDP: one channel per arm joint, the target, and the fingertip
/// offset.
#pragma once

#include <array>
#include <cmath>
#include <filesystem>
#include <string_view>

#include "lans/space/signaled_space.hpp"
#include "lans_mujoco/mujoco_env.hpp"

namespace lans_mujoco {

/// @brief Reacher-v5 defaults (code defaults: both weights 1, whatever the docstring says); derive to change
/// one.
struct reacher_spec {
  static constexpr double reward_dist_weight = 1.0;
  static constexpr double reward_control_weight = 1.0;
  static constexpr double qpos_noise = 0.1;     ///< U(±) on the arm angles at reset
  static constexpr double qvel_noise = 0.005;   ///< U(±) on the arm velocities at reset
  static constexpr double target_radius = 0.2;  ///< target uniform on the open disc of this radius
  static constexpr int frame_skip = 2;
  static constexpr int max_episode_steps = 50;
  static constexpr std::string_view model_file = "reacher.xml";
};

/// @brief Channels: joint0 [cos, sin, vel], joint1 [cos, sin, vel], target [x, y], fingertip − target [dx,
/// dy].
using reacher_space = lans::signaled_space<3, 3, 2, 2>;

/// @brief A two-link planar arm rewarded for keeping its fingertip on a random target (10-dim state, 2
/// actions).
///
/// Gymnasium's observation [cos q0, cos q1, sin q0, sin q1, target x, y, q̇0, q̇1, dx, dy] is
/// regrouped per joint; the target position and the fingertip-to-target vector (a relative,
/// camera-like measurement) are channels of their own. Reward after the step:
/// −‖fingertip − target‖ − ‖a‖², positions from xpos as MuJoCo leaves it, so a return is never positive
/// (docs/paper-readings.md §16). Never terminates.
template <class Spec = reacher_spec>
class basic_reacher : public mujoco_env<basic_reacher<Spec>, reacher_space, 2> {
  using base = mujoco_env<basic_reacher<Spec>, reacher_space, 2>;
  friend base;

 public:
  using typename base::action_type;
  using typename base::state_type;
  using spec_type = Spec;

  static constexpr std::string_view name = "reacher";
  static constexpr std::array<std::string_view, 4> channel_names{"joint0", "joint1", "target",
                                                                 "fingertip_to_target"};
  /// @brief Flat coordinate k holds Gymnasium observation entry gymnasium_index[k].
  static constexpr std::array<int, 10> gymnasium_index{0, 2, 6, 1, 3, 7, 4, 5, 8, 9};
  static_assert(is_permutation_of_iota(gymnasium_index));

  /// @brief Loads the model (default: the shipped `reacher.xml`).
  explicit basic_reacher(const std::filesystem::path& xml = model_path(Spec::model_file))
      : base(xml, Spec::frame_skip, Spec::max_episode_steps),
        joint0_(this->sim_.joint("joint0")),
        joint1_(this->sim_.joint("joint1")),
        target_x_(this->sim_.joint("target_x")),
        target_y_(this->sim_.joint("target_y")),
        fingertip_(this->sim_.body("fingertip")),
        target_(this->sim_.body("target")) {}

 private:
  void reset_model(lans::rng& g) {
    auto q = this->sim_.qpos();
    add_uniform_noise(q, g, Spec::qpos_noise);
    double gx = 0.0;
    double gy = 0.0;
    do {  // rejection sampling: uniform on the open disc, as Gymnasium does
      gx = lans::random::uniform(g, -Spec::target_radius, Spec::target_radius);
      gy = lans::random::uniform(g, -Spec::target_radius, Spec::target_radius);
    } while (std::hypot(gx, gy) >= Spec::target_radius);
    q[target_x_.qpos_adr] = gx;
    q[target_y_.qpos_adr] = gy;
    auto v = this->sim_.qvel();
    add_uniform_noise(v, g, Spec::qvel_noise);
    v[target_x_.qvel_adr] = 0.0;
    v[target_y_.qvel_adr] = 0.0;
  }
  void before_step() {}
  step_outcome after_step(const action_type& a) const {
    const double dist = (this->sim_.xpos(fingertip_) - this->sim_.xpos(target_)).norm();
    return {-Spec::reward_dist_weight * dist - Spec::reward_control_weight * a.squaredNorm(), false};
  }
  void observe(state_type& s) const {
    const mjData* d = this->sim_.data();
    const double q0 = d->qpos[joint0_.qpos_adr];
    const double q1 = d->qpos[joint1_.qpos_adr];
    s << std::cos(q0), std::sin(q0), d->qvel[joint0_.qvel_adr],    //
        std::cos(q1), std::sin(q1), d->qvel[joint1_.qvel_adr],     //
        d->qpos[target_x_.qpos_adr], d->qpos[target_y_.qpos_adr],  //
        (this->sim_.xpos(fingertip_) - this->sim_.xpos(target_)).template head<2>();
  }

  joint_ref joint0_, joint1_, target_x_, target_y_;
  int fingertip_;
  int target_;
};

/// @brief Reacher-v5 with Gymnasium's defaults.
using reacher = basic_reacher<>;

}  // namespace lans_mujoco
