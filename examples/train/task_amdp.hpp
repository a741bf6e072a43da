// lans-train's tasks: each by name with the spec its networks follow, and the AMDP a --renewal string
// makes of it. What lans-train and its subcommands build from a run's config.txt.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

#include <lans/amdp/async_env.hpp>
#include <lans/env/point_mass.hpp>
#include <lans/renewal/any_process.hpp>
#include <lans/renewal/from_string.hpp>
#include <lans/sac/presets.hpp>

#ifdef LANS_TRAIN_WITH_MUJOCO
#include <lans_mujoco/tasks.hpp>
#endif

namespace lans_train {

// Each channel's process from `spec` (lans::renewal::per_channel_from_string): one process for every
// channel, or per-channel entries such as "gamma; rootz=always" (a MuJoCo task's channels by name, the
// point mass's by index: "gamma; 1=always").
template <class Task>
lans::async_env<Task, lans::renewal::any_process> make_amdp(Task task, const std::string& spec) {
  constexpr auto n = static_cast<std::size_t>(Task::space_type::n_channels);
#ifdef LANS_TRAIN_WITH_MUJOCO
  if constexpr (requires { Task::channel_names; }) {
    return {std::move(task), lans_mujoco::channel_renewals<Task>(spec)};
  } else
#endif
  {
    return {std::move(task),
            lans::renewal::per_channel_from_string<n>(spec, lans::renewal::index_names<n>())};
  }
}

// Calls f(std::type_identity<Spec>, task) for the task called `env`: the point mass with small_spec
// (it learns in seconds) and 100-step episodes, a MuJoCo task with the paper's networks (App. B).
// Throws std::invalid_argument naming an unknown task and the known ones.
template <class F>
int with_task(const std::string& env, F&& f) {
  if (env == "point-mass")
    return f(std::type_identity<lans::sac::small_spec>{}, lans::point_mass<double>(100));
#ifdef LANS_TRAIN_WITH_MUJOCO
  // Name check first, so that errors raised while training are never mistaken for a bad name.
  try {
    lans_mujoco::with_task(env, [](auto) { return 0; });
  } catch (const std::invalid_argument&) {
    throw std::invalid_argument("env = \"" + env + "\" is unknown; known: point-mass, " +
                                lans_mujoco::task_list());
  }
  return lans_mujoco::with_task(env, [&](auto t) {
    using task = typename decltype(t)::type;
    return f(std::type_identity<lans::sac::default_spec>{}, task{});
  });
#else
  throw std::invalid_argument("env = \"" + env + "\" is unknown; known: point-mass (built without MuJoCo)");
#endif
}

}  // namespace lans_train
