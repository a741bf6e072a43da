// The trained policy `deploy --run` names, a lans-train run directory or a policy file, read through
// lans::run (its settings, its checkpoint) and refused, before anything runs, when this build cannot
// run it.
#pragma once

#include <lans/policy/policy_file.hpp>
#include <lans/run/run_config.hpp>
#include <lans/run/run_directory.hpp>
#include <lans/run/saved_run.hpp>

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>

#include "plant.hpp"

namespace deploy_example {

// What deploy needs of a trained policy: where it is (a lans-train run directory, whose config.txt
// names the task, or a policy file, whose source does) and the run's settings.
struct run_info {
  std::string origin;                // --run, as given
  std::filesystem::path policy;      // what controller::load reads
  lans::run::run_settings settings;  // env, renewal: lans-train's defaults for keys the configuration lacks
  int max_rollout_frames;            // a MuJoCo run's, as lans-train resolves it; 0 for other envs
};

// The run's configuration read (a run directory's config.txt, a policy file's source), or nothing when
// `run` has none (a checkpoint directory). Throws for a configuration that cannot be read or parsed,
// and for a file that is not a policy.
inline std::optional<run_info> read_run(const std::string& run) {
  lans::run::config_sources src;
  run_info r{run, run, {}, 0};
  if (std::filesystem::is_regular_file(run)) {
    const lans::policy_info info = lans::read_policy_info(run);
    if (info.source.empty()) return std::nullopt;
    src.text = info.source;
    src.text_origin = run + " (its source)";
    r.settings = lans::run::run_settings_of(info.source, src.text_origin);
  } else {
    const lans::run::run_directory dir(run);
    if (!std::filesystem::is_regular_file(dir.config_path())) return std::nullopt;
    src.file = dir.config_path();
    r.settings = lans::run::stored_run_settings(dir);
    r.policy = dir.checkpoint_path();
  }
  // The learner's keys resolve against the spec of the run's task, which only a MuJoCo run's is here.
  if (is_mujoco_env(r.settings.env))
    r.max_rollout_frames = lans::run::resolve_config<mujoco_spec>(src).train.max_rollout_frames;
  return r;
}

// Throws std::invalid_argument saying why a lans-train run on `run.settings.env` (not the point mass)
// cannot run here.
inline void refuse_unrunnable(const run_info& run) {
  const std::string& env = run.settings.env;
  if (!is_mujoco_env(env)) {
    std::string known = "point-mass";
    for (const auto n : lans_mujoco::task_names) known.append(", ").append(n);
    throw std::invalid_argument("--run " + run.origin + ": its configuration names env = \"" + env +
                                "\", which deploy does not know; known: " + known);
  }
#ifndef LANS_DEPLOY_WITH_MUJOCO
  throw std::invalid_argument(
      "--run " + run.origin + " is a policy of a lans-train run on " + env +
      ", a MuJoCo task, and this build of deploy has no MuJoCo (configure with -DLANS_BUILD_MUJOCO=ON, "
      "which needs libmujoco-dev)");
#else
  if (std::filesystem::is_directory(run.origin))
    lans::run::require_saved_run(lans::run::run_directory(run.origin));
#endif
}

}  // namespace deploy_example
