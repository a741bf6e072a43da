/// @file tasks.hpp
/// @brief The asynchronous MuJoCo suite by name (`async-halfcheetah`, …; the names themselves, without
/// MuJoCo: task_names.hpp) and per-channel renewal setup.
#pragma once

#include <array>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

#include "lans/amdp/async_env.hpp"
#include "lans/env/task_registry.hpp"
#include "lans/renewal/any_process.hpp"
#include "lans/renewal/discrete_gamma.hpp"
#include "lans/renewal/from_string.hpp"
#include "lans_mujoco/ant.hpp"
#include "lans_mujoco/half_cheetah.hpp"
#include "lans_mujoco/hopper.hpp"
#include "lans_mujoco/reacher.hpp"
#include "lans_mujoco/task_names.hpp"
#include "lans_mujoco/walker2d.hpp"

namespace lans_mujoco {

/// @brief `async-halfcheetah`: HalfCheetah-v4's dynamics, read asynchronously.
struct halfcheetah_task : lans::task_entry<half_cheetah> {
  static constexpr std::string_view name = halfcheetah_name;  ///< its name in `--env` and config.txt
};
/// @brief `async-hopper`.
struct hopper_task : lans::task_entry<hopper> {
  static constexpr std::string_view name = hopper_name;  ///< its name in `--env` and config.txt
};
/// @brief `async-walker2d`.
struct walker2d_task : lans::task_entry<walker2d> {
  static constexpr std::string_view name = walker2d_name;  ///< its name in `--env` and config.txt
};
/// @brief `async-ant`, with the contact forces (105 dimensions).
struct ant_task : lans::task_entry<ant> {
  static constexpr std::string_view name = ant_name;  ///< its name in `--env` and config.txt
};
/// @brief `async-reacher`.
struct reacher_task : lans::task_entry<reacher> {
  static constexpr std::string_view name = reacher_name;  ///< its name in `--env` and config.txt
};
/// @brief `async-ant-nocontact`: Ant's 27-dimensional option, without the contact forces.
struct ant_nocontact_task : lans::task_entry<ant_no_contact> {
  static constexpr std::string_view name = ant_nocontact_name;  ///< its name in `--env` and config.txt
};

/// @brief The suite by name, in the paper's order (`async-ant-nocontact` last, an option of Ant).
using registry = lans::task_registry<halfcheetah_task, hopper_task, walker2d_task, ant_task, reacher_task,
                                     ant_nocontact_task>;

static_assert(registry::names == task_names, "lans_mujoco::registry: the order of task_names.hpp");

/// @brief `task_names` joined by ", " (for error messages and `--help`).
[[nodiscard]] inline std::string task_list() { return std::string(registry::list()); }

/// @brief Calls `f(std::type_identity<Task>{})` for the raw task named `name`; throws
/// `std::invalid_argument` naming the bad name and listing the valid ones.
///
/// The training program wraps the type itself, e.g. `make_async<typename decltype(t)::type>(spec)`.
template <class F>
decltype(auto) with_task(std::string_view name, F&& f) {
  return registry::visit(
      name, [&](auto entry) { return f(std::type_identity<typename decltype(entry)::type::task_type>{}); },
      "lans_mujoco::with_task: task");
}

/// @brief The paper's default channel process (Sec. 5.1): capped discretised Gamma(1,1), cap 4, λ = 0.39170.
///
/// Capped, not conditioned, is the one reading that gives the paper's ω ≈ 0.39 (docs/paper-readings.md §2).
[[nodiscard]] inline lans::renewal::discrete_gamma default_renewal() {
  return lans::renewal::discrete_gamma::paper();
}

/// @brief A task wrapped asynchronously with the same compile-time renewal type on every channel.
template <class Task, class Renewal = lans::renewal::discrete_gamma>
using async_task = lans::async_env<Task, Renewal>;

/// @brief A task wrapped with processes chosen by name at run time (see `channel_renewals`).
template <class Task>
using dynamic_async_task = lans::async_env<Task, lans::renewal::any_process>;

/// @brief The paper's setting: every channel read by `default_renewal()`.
template <class Task>
[[nodiscard]] async_task<Task> make_paper_async(Task env = Task{}, lans::async_options options = {}) {
  return async_task<Task>(std::move(env), default_renewal(), options);
}

/// @brief Index of the channel called `name` in `Task::channel_names`; throws listing the valid names.
template <class Task>
[[nodiscard]] int channel_index(std::string_view name) {
  for (std::size_t i = 0; i < Task::channel_names.size(); ++i) {
    if (Task::channel_names[i] == name) return static_cast<int>(i);
  }
  std::string valid;
  for (std::string_view n : Task::channel_names) valid.append(valid.empty() ? "" : ", ").append(n);
  throw std::invalid_argument("lans_mujoco::channel_index: task " + std::string(Task::name) +
                              " has no channel \"" + std::string(name) + "\"; its channels are: " + valid);
}

/// @brief Per-channel processes from a run-time spec (`lans::renewal::per_channel_from_string` over the
/// task's `channel_names`): `;`-separated entries, each either a process (the default for every
/// channel, e.g. `gamma(1,1,4)`) or `channel=process` (e.g. `rootz=always`). Later entries override
/// earlier ones; an empty spec is the paper's default. Throws `std::invalid_argument` naming a bad
/// channel (with the task's channels) or process.
template <class Task>
[[nodiscard]] std::array<lans::renewal::any_process, static_cast<std::size_t>(Task::space_type::n_channels)>
channel_renewals(std::string_view spec) {
  return lans::renewal::per_channel_from_string<static_cast<std::size_t>(Task::space_type::n_channels)>(
      spec, Task::channel_names);
}

/// @brief A task wrapped with per-channel processes parsed from `spec` (see `channel_renewals`).
template <class Task>
[[nodiscard]] dynamic_async_task<Task> make_async(std::string_view spec, Task env = Task{},
                                                  lans::async_options options = {}) {
  return dynamic_async_task<Task>(std::move(env), channel_renewals<Task>(spec), options);
}

}  // namespace lans_mujoco
