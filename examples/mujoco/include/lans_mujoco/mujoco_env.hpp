/// @file mujoco_env.hpp
/// @brief CRTP base of the MuJoCo tasks: loads a model, steps with frame skip, counts the time limit.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

#include <mujoco/mujoco.h>
#include <Eigen/Core>

#include "lans/core/error.hpp"
#include "lans/core/random.hpp"
#include "lans/env/step_result.hpp"
#include "lans_mujoco/simulation.hpp"

namespace lans_mujoco {

/// @brief Reward and termination of one step, as a task's `after_step` hook returns them.
struct step_outcome {
  double reward = 0.0;      ///< r_t
  bool terminated = false;  ///< absorbing (unhealthy) state reached
};

/// @brief Base of a MuJoCo task satisfying `lans::Environment` (CRTP: `Task` derives from it).
///
/// The base owns the `simulation`, writes the action to `ctrl`, runs `frame_skip` `mj_step`s and
/// one `mj_rnePostConstraint` (as Gymnasium does, so `cfrc_ext` is filled), and counts steps for
/// truncation. A task supplies four hooks, which the base calls through CRTP:
///  - `void reset_model(lans::rng&)`: write qpos/qvel after `mj_resetData` (the base then runs `mj_forward`);
///  - `void before_step()`: remember what the reward needs from the pre-step state (e.g. x);
///  - `step_outcome after_step(const action_type&)`: reward and termination from the post-step state;
///  - `void observe(state_type&) const`: the flat state, channels contiguous in `Space` order;
/// and the static members `name`, `channel_names` and `gymnasium_index` (flat coordinate k holds
/// Gymnasium's observation entry `gymnasium_index[k]`). The shipped tasks follow Gymnasium v5, one channel
/// per joint (docs/paper-readings.md §15).
template <class Task, class Space, int ActionDim>
class mujoco_env {
 public:
  using scalar_type = double;  // = mjtNum
  using space_type = Space;
  static constexpr int action_dim = ActionDim;
  using state_type = Eigen::Matrix<double, Space::dim, 1>;
  using action_type = Eigen::Matrix<double, ActionDim, 1>;
  using result_type = lans::step_result<double, Space::dim>;

  /// @brief Loads `xml`; throws `std::invalid_argument` if it is missing, invalid, or has the wrong actuator
  /// count.
  mujoco_env(const std::filesystem::path& xml, int frame_skip, int max_episode_steps)
      : sim_(xml), frame_skip_(frame_skip), max_episode_steps_(max_episode_steps) {
    lans::require_positive(Task::name, "frame_skip", frame_skip);
    lans::require_positive(Task::name, "max_episode_steps", max_episode_steps);
    const mjModel* m = sim_.model();
    if (m->nu != ActionDim) {
      lans::throw_invalid(Task::name, "actuator count of '" + xml.string() + "'", m->nu,
                          "must equal the task's action_dim " + std::to_string(ActionDim));
    }
    for (int i = 0; i < ActionDim; ++i) {
      // Gymnasium's action box is the ctrlrange; an unlimited actuator gets an unbounded box.
      const bool limited = m->actuator_ctrllimited[i] != 0;
      low_[i] = limited ? m->actuator_ctrlrange[2 * i] : -std::numeric_limits<double>::infinity();
      high_[i] = limited ? m->actuator_ctrlrange[2 * i + 1] : std::numeric_limits<double>::infinity();
    }
  }

  /// @brief Starts an episode: `mj_resetData`, the task's reset noise drawn from `g`, `mj_forward`.
  state_type reset(lans::rng& g) {
    mj_resetData(sim_.model(), sim_.data());
    task().reset_model(g);
    mj_forward(sim_.model(), sim_.data());
    elapsed_ = 0;
    state_type s;
    task().observe(s);
    return s;
  }

  /// @brief One environment step; throws `std::invalid_argument` on a non-finite action entry.
  ///
  /// The action is not clipped (Gymnasium does not either): MuJoCo clamps ctrl to ctrlrange
  /// internally, and the control cost sees the unclipped action.
  result_type step(const action_type& a) {
    if (elapsed_ < 0) throw std::logic_error(std::string(Task::name) + "::step: call reset() before step()");
    for (int i = 0; i < ActionDim; ++i) {
      if (!std::isfinite(a[i]))
        lans::throw_invalid(Task::name, "action[" + std::to_string(i) + "]", a[i], "must be finite");
    }
    const mjModel* m = sim_.model();
    mjData* d = sim_.data();
    Eigen::Map<action_type>(d->ctrl) = a;
    task().before_step();
    for (int k = 0; k < frame_skip_; ++k) mj_step(m, d);
    // mj_step leaves cacc/cfrc_ext stale unless a force sensor exists; Gymnasium calls this once after the
    // loop.
    mj_rnePostConstraint(m, d);
    ++elapsed_;
    result_type r;
    const step_outcome o = task().after_step(a);
    r.reward = o.reward;
    r.terminated = o.terminated;
    r.truncated = elapsed_ >= max_episode_steps_;
    task().observe(r.state);
    return r;
  }

  /// @brief The current flat state (what the last reset or step returned).
  [[nodiscard]] state_type state() const {
    state_type s;
    task().observe(s);
    return s;
  }

  /// @brief Lower action bounds (the actuators' ctrlrange).
  [[nodiscard]] action_type action_low() const { return low_; }
  /// @brief Upper action bounds (the actuators' ctrlrange).
  [[nodiscard]] action_type action_high() const { return high_; }

  /// @brief Control interval: timestep × frame_skip.
  [[nodiscard]] double dt() const { return sim_.model()->opt.timestep * frame_skip_; }
  /// @brief Physics steps per environment step.
  [[nodiscard]] int frame_skip() const { return frame_skip_; }
  /// @brief Steps after which `truncated` is reported.
  [[nodiscard]] int max_episode_steps() const { return max_episode_steps_; }
  /// @brief Steps taken since the last reset (-1 before the first reset).
  [[nodiscard]] int elapsed_steps() const { return elapsed_; }
  /// @brief The underlying simulation (model, data, joint views).
  [[nodiscard]] simulation& sim() noexcept { return sim_; }
  /// @brief The underlying simulation, read-only.
  [[nodiscard]] const simulation& sim() const noexcept { return sim_; }

 protected:
  /// @brief Writes joint `j`'s channel at `s[k...]`: qpos entries from `first_q` on, then qvel clipped to
  /// ±`vclip`.
  ///
  /// Returns the offset after the channel, so a task's `observe` is a chain of these calls.
  template <class Derived>
  int write_joint(Eigen::MatrixBase<Derived>& s, int k, const joint_ref& j, int first_q = 0,
                  double vclip = std::numeric_limits<double>::infinity()) const {
    const mjData* d = sim_.data();
    for (int i = first_q; i < j.nq; ++i) s[k++] = d->qpos[j.qpos_adr + i];
    for (int i = 0; i < j.nv; ++i) s[k++] = std::clamp(d->qvel[j.qvel_adr + i], -vclip, vclip);
    return k;
  }

  simulation sim_;

 private:
  Task& task() noexcept { return static_cast<Task&>(*this); }
  const Task& task() const noexcept { return static_cast<const Task&>(*this); }

  int frame_skip_;
  int max_episode_steps_;
  int elapsed_ = -1;
  action_type low_;
  action_type high_;
};

/// @brief Gymnasium's observation order from a task's flat (channel-grouped) state.
template <class Task, class Derived>
[[nodiscard]] Eigen::Matrix<double, Task::space_type::dim, 1> to_gymnasium(
    const Eigen::MatrixBase<Derived>& s) {
  static_assert(Derived::RowsAtCompileTime == Task::space_type::dim,
                "lans_mujoco::to_gymnasium: wrong state dimension");
  Eigen::Matrix<double, Task::space_type::dim, 1> o;
  for (int k = 0; k < Task::space_type::dim; ++k)
    o[Task::gymnasium_index[static_cast<std::size_t>(k)]] = s[k];
  return o;
}

/// @brief A task's flat (channel-grouped) state from Gymnasium's observation order.
template <class Task, class Derived>
[[nodiscard]] Eigen::Matrix<double, Task::space_type::dim, 1> from_gymnasium(
    const Eigen::MatrixBase<Derived>& o) {
  static_assert(Derived::RowsAtCompileTime == Task::space_type::dim,
                "lans_mujoco::from_gymnasium: wrong dimension");
  Eigen::Matrix<double, Task::space_type::dim, 1> s;
  for (int k = 0; k < Task::space_type::dim; ++k)
    s[k] = o[Task::gymnasium_index[static_cast<std::size_t>(k)]];
  return s;
}

/// @brief True when `gymnasium_index` is a permutation of 0..dim-1 (checked at compile time by each task).
template <std::size_t N>
[[nodiscard]] constexpr bool is_permutation_of_iota(const std::array<int, N>& idx) {
  std::array<bool, N> seen{};
  for (int v : idx) {
    if (v < 0 || static_cast<std::size_t>(v) >= N || seen[static_cast<std::size_t>(v)]) return false;
    seen[static_cast<std::size_t>(v)] = true;
  }
  return true;
}

/// @brief Adds U[-scale, scale) draws to every entry of `x` (Gymnasium's `np_random.uniform(-s, s, size)`).
template <class Derived>
void add_uniform_noise(Eigen::MatrixBase<Derived>& x, lans::rng& g, double scale) {
  for (Eigen::Index i = 0; i < x.size(); ++i) x[i] += lans::random::uniform(g, -scale, scale);
}
/// @brief Same, for a writable temporary such as an `Eigen::Map` or a block.
template <class Derived>
void add_uniform_noise(Eigen::MatrixBase<Derived>&& x, lans::rng& g, double scale) {
  add_uniform_noise(x, g, scale);
}
/// @brief Adds N(0, scale²) draws to every entry of `x` (Gymnasium's `scale *
/// np_random.standard_normal(size)`).
template <class Derived>
void add_normal_noise(Eigen::MatrixBase<Derived>& x, lans::rng& g, double scale) {
  for (Eigen::Index i = 0; i < x.size(); ++i) x[i] += scale * lans::random::normal(g);
}
/// @brief Same, for a writable temporary such as an `Eigen::Map` or a block.
template <class Derived>
void add_normal_noise(Eigen::MatrixBase<Derived>&& x, lans::rng& g, double scale) {
  add_normal_noise(x, g, scale);
}

}  // namespace lans_mujoco
