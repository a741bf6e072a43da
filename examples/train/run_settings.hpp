// lans-train's run-level settings: the library's (lans::run::run_settings: env, seed, renewal) with the
// tasks this program knows (`tasks`) as the choices of `env`, for `--config-schema` and error messages; the
// command line's training options and their resolution into a run's configuration.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <lans/run/run_config.hpp>

#include "task_amdp.hpp"

namespace lans_train {

struct run_settings : lans::run::run_settings {
  static constexpr std::string_view where = "lans-train";
  static constexpr std::string_view envs = tasks::list();

  static constexpr std::string_view choices(std::string_view key) {
    return key == "env" ? envs : std::string_view{};
  }
};

// A run's whole configuration as lans-train resolves it, for the task's spec.
template <class Spec>
using run_config = lans::run::basic_run_config<run_settings, Spec>;

// The command line of a training run (and of a saved run, read back from its config.txt).
// Unset run-level flags take lans::run::run_settings' defaults (written once, there).
struct options {
  std::string env = lans::run::run_settings{}.env;
  std::string method;  // empty: the noise configuration's (lans)
  std::uint64_t seed = lans::run::run_settings{}.seed;
  std::string out;
  std::optional<int> rollouts, grad_steps;
  std::vector<std::string> sets;
  std::string config_file;
  int checkpoint_every = 1;
  std::string renewal = lans::run::run_settings{}.renewal;
  bool quiet = false;
  std::string time_limit;  // empty: none
};

// Precedence: spec defaults and the run flags < config file < --set < explicit flags.
template <class Spec>
run_config<Spec> resolve(const options& o) {
  lans::run::config_sources src{o.config_file, o.sets, {}};
  if (!o.method.empty()) src.flags.push_back({"method", o.method, "--method"});
  if (o.rollouts) src.flags.push_back({"rollouts", std::to_string(*o.rollouts), "--rollouts"});
  if (o.grad_steps)
    src.flags.push_back({"grad_steps_per_rollout", std::to_string(*o.grad_steps), "--grad-steps"});
  run_settings base;
  base.env = o.env;
  base.seed = o.seed;
  base.renewal = o.renewal;
  return lans::run::resolve_config<Spec>(src, base);
}

}  // namespace lans_train
