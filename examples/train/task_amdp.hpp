// A task read by the channel processes of a --renewal string: what lans-train and its subcommands build
// from a run's config.txt.
#pragma once

#include <string>
#include <utility>

#include <lans/amdp/async_env.hpp>
#include <lans/renewal/any_process.hpp>
#include <lans/renewal/from_string.hpp>

#ifdef LANS_TRAIN_WITH_MUJOCO
#include <lans_mujoco/tasks.hpp>
#endif

namespace lans_train {

// One spec for every channel, or (MuJoCo tasks) per-channel entries such as "gamma; rootz=always".
template <class Task>
lans::async_env<Task, lans::renewal::any_process> make_amdp(Task task, const std::string& spec) {
#ifdef LANS_TRAIN_WITH_MUJOCO
  if constexpr (requires { Task::channel_names; }) {
    return {std::move(task), lans_mujoco::channel_renewals<Task>(spec)};
  } else
#endif
  {
    return {std::move(task), lans::renewal::from_string(spec)};
  }
}

}  // namespace lans_train
