// lans-train's tasks: each by name with the spec its networks follow, and the AMDP a --renewal string
// makes of it. What lans-train and its subcommands build from a run's config.txt.
#pragma once

#include <array>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

#include <lans/amdp/async_env.hpp>
#include <lans/env/channel_names.hpp>
#include <lans/env/point_mass.hpp>
#include <lans/env/task_registry.hpp>
#include <lans/renewal/any_process.hpp>
#include <lans/renewal/from_string.hpp>
#include <lans/sac/presets.hpp>

#ifdef LANS_TRAIN_WITH_MUJOCO
#include <lans_mujoco/tasks.hpp>
#endif

namespace lans_train {

/// @brief The point mass with 100-step episodes, trained with small_spec: it learns in seconds.
struct point_mass_task : lans::task_entry<lans::point_mass<double>> {
  static constexpr std::string_view name = "point-mass";
  using spec_type = lans::sac::small_spec;
  static lans::point_mass<double> make() { return lans::point_mass<double>(100); }
};

/// @brief The tasks `--env` names: the point mass, and the MuJoCo suite in a build with MuJoCo.
#ifdef LANS_TRAIN_WITH_MUJOCO
using tasks = lans::task_registry_cat_t<lans::task_registry<point_mass_task>, lans_mujoco::registry>;
#else
using tasks = lans::task_registry<point_mass_task>;
#endif

/// @brief The spec a task's networks and learner follow: its entry's, else the paper's (App. B).
template <class Entry>
struct spec_of {
  using type = lans::sac::default_spec;
};
template <class Entry>
requires requires { typename Entry::spec_type; }
struct spec_of<Entry> {
  using type = typename Entry::spec_type;
};

// Each channel's process from `spec` (lans::renewal::per_channel_from_string): one process for every
// channel, or per-channel entries such as "gamma; rootz=always" (a MuJoCo task's channels by name, the
// point mass's by index: "gamma; 1=always").
template <class Task>
std::array<lans::renewal::any_process, static_cast<std::size_t>(Task::space_type::n_channels)>
channel_processes(const std::string& spec) {
  constexpr auto n = static_cast<std::size_t>(Task::space_type::n_channels);
  return lans::renewal::per_channel_from_string<n>(spec, lans::channel_names_of<Task>());
}

// The AMDP of `task` whose channels `channel_processes(spec)` reads.
template <class Task>
lans::async_env<Task, lans::renewal::any_process> make_amdp(Task task, const std::string& spec) {
  return {std::move(task), channel_processes<Task>(spec)};
}

// Calls f(std::type_identity<Entry>) for the entry of the task called `env`, building nothing (what
// needs only the task's type, such as its channel names, loads no MuJoCo model), and returns what f
// returns. Throws std::invalid_argument naming an unknown task and the known ones before anything runs,
// so that errors raised while training are never mistaken for a bad name.
template <class F>
decltype(auto) visit_task(const std::string& env, F&& f) {
#ifndef LANS_TRAIN_WITH_MUJOCO
  if (!tasks::contains(env))
    throw std::invalid_argument("env = " + lans::quoted(env) + " is unknown; known: " +
                                std::string(tasks::list()) + " (built without MuJoCo)");
#endif
  return tasks::visit(env, f, "env");
}

// Calls f(std::type_identity<Spec>, task) for the task called `env`, as its entry makes it, and returns
// what f returns. Throws as visit_task does.
template <class F>
decltype(auto) with_task(const std::string& env, F&& f) {
  return visit_task(env, [&](auto entry) {
    using E = typename decltype(entry)::type;
    return f(std::type_identity<typename spec_of<E>::type>{}, E::make());
  });
}

}  // namespace lans_train
