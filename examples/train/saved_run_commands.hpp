// lans-train's commands on a saved run (`evaluate`: returns across A[omega]; `diagnose`: curvature and
// Prop. 2; `export-policy`: the policy as a file of its own) and `--estimate` (the paper's budget
// projected on this machine), each a call into lans::run and lans::policy. Included by lans_train.cpp only.
#pragma once

#include <CLI/CLI.hpp>

#include <lans/acting/encoded_policy.hpp>
#include <lans/core/file_system.hpp>
#include <lans/policy/policy_file.hpp>
#include <lans/policy/saved_policy.hpp>
#include <lans/run/estimate.hpp>
#include <lans/run/saved_run.hpp>

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "run_settings.hpp"
#include "task_amdp.hpp"

#ifdef LANS_TRAIN_WITH_MUJOCO
#include <lans_mujoco/tasks.hpp>
#endif

namespace lans_train {

namespace saved {
namespace fs = std::filesystem;
namespace run = lans::run;

// The policy a command on a saved run acts with: the file `policy_file` (lans-train export-policy) when
// given, else the run's checkpoint; the networks lans-train trains for the task (Spec's actor).
template <class Spec>
lans::saved_policy<typename lans::sac::agent<Spec>::actor_type> policy_of(const run::run_directory& dir,
                                                                          const std::string& policy_file) {
  using actor_t = typename lans::sac::agent<Spec>::actor_type;
  return policy_file.empty() ? run::load_run_policy<actor_t>(dir) : lans::load_policy<actor_t>(policy_file);
}

// Curvature (Sec. 5.3) and/or both sides of Prop. 2 of the saved policy (one-step LANS noise, c = lans_c).
template <class Spec, class Task>
int diagnose(const options& o, const run::diagnose_options& d, const std::string& policy_file, Task task) {
  const auto rc = resolve<Spec>(o);
  auto amdp = make_amdp(std::move(task), rc.run.renewal);
  d.validate();
  const run::run_directory dir(o.out);
  const auto saved = policy_of<Spec>(dir, policy_file);
  const auto policy = lans::policy_for(saved, amdp);
  const auto r = run::diagnose_policy(policy, amdp, d, rc.noise.lans_c, rc.train.max_rollout_frames,
                                      dir.path().string());
  std::printf("%s", r.text.c_str());
  run::write_diagnostics(dir, r);
  return 0;
}

// `lans-train evaluate`: returns of a saved policy on A[ω] for several ω, and on the synchronous task.
struct evaluate_options {
  std::vector<double> omegas;  // empty: run::default_omegas of the target's
  bool sync = false;
  int episodes = 16;
  std::uint64_t seed = 11;
};

template <class Spec, class Task>
int evaluate(const options& o, const evaluate_options& ev, const std::string& policy_file, Task task) {
  const auto rc = resolve<Spec>(o);
  auto target = make_amdp(task, rc.run.renewal);
  const run::run_directory dir(o.out);
  const auto saved = policy_of<Spec>(dir, policy_file);
  const auto policy = lans::policy_for(saved, target);
  const int T = rc.train.max_rollout_frames;
  std::printf("evaluate %s%s%s (target omega %.5f), %d deterministic episodes each:\n",
              policy_file.empty() ? "" : (policy_file + " on ").c_str(), dir.path().string().c_str(),
              policy_file.empty() ? "" : "'s task", target.omega(), ev.episodes);
  auto rows = run::evaluate_across_omega(policy, target,
                                         ev.omegas.empty() ? run::default_omegas(target.omega()) : ev.omegas,
                                         ev.episodes, ev.seed, T);
  if (ev.sync) {
    auto sync = make_amdp(std::move(task), "always");
    rows.push_back(run::evaluate_row("sync", policy, sync, ev.episodes, ev.seed, T));
  }
  for (const auto& r : rows)
    std::printf("  %-6s omega %.5f  return %10.3f ± %.3f (stderr %.3f, %d episodes)\n", r.kind.c_str(),
                r.omega, r.result.mean, r.result.stddev, r.result.stderr_mean, r.result.episodes);
  lans::write_file_atomically(dir.path() / "robustness.csv", run::robustness_csv(rows));
  std::printf("wrote %s\n", (dir.path() / "robustness.csv").string().c_str());
  return 0;
}

// `lans-train export-policy`: the run's policy (actor, input layout) with its task's action box and the
// run's configuration, written as a policy file that controller, evaluate, replay-log and deploy load.
struct export_options {
  std::string out;  // the policy file
  bool force = false;
};

template <class Spec, class Task>
int export_policy(const options& o, const export_options& ex, Task task) {
  if (ex.out.empty()) throw std::invalid_argument("--out is required (the policy file to write)");
  if (!ex.force && fs::exists(ex.out))
    throw std::invalid_argument("--out = " + ex.out + " exists; pass --force to overwrite it");
  const auto rc = resolve<Spec>(o);
  const auto amdp = make_amdp(std::move(task), rc.run.renewal);
  const run::run_directory dir(o.out);
  const auto p = run::export_run_policy<typename lans::sac::agent<Spec>::actor_type>(dir, amdp.action_low(),
                                                                                     amdp.action_high());
  (void)lans::policy_for(p, amdp);  // refused here, not on the robot, if it does not read the run's task
  if (fs::path(ex.out).has_parent_path()) fs::create_directories(fs::path(ex.out).parent_path());
  const std::uint64_t bytes = lans::save_policy(ex.out, p);
  const auto& l = p.layout();
  std::printf(
      "export-policy: wrote %s (%llu bytes): the actor of %s (env %s, %lld parameters), reading %d "
      "channels, %d action(s) of history, delta scale %g; actions in",
      ex.out.c_str(), static_cast<unsigned long long>(bytes), dir.path().string().c_str(), rc.run.env.c_str(),
      static_cast<long long>(p.actor().param_count()), l.n_channels(), l.history, l.delta_scale);
  for (std::size_t j = 0; j < p.action_low().size(); ++j)
    std::printf(" [%g, %g]", p.action_low()[j], p.action_high()[j]);
  std::printf("\n");
  return 0;
}

int estimate(const options& o, bool one_env) {
  const fs::path scratch = fs::temp_directory_path() / ("lans-train-estimate-" + std::to_string(::getpid()));
  std::printf(
      "projected wall time of each task's full budget on this machine (measured per-unit costs; every\n"
      "rollout at its maximum length; evaluation steps cost what collection steps do)\n"
      "%-22s %9s %9s %8s %9s %10s %7s %6s %8s\n",
      "task", "grad ms", "env us", "eval h", "ckpt ms", "total", "ckpt", "B/frm", "replay GiB");
  std::vector<std::string> envs{one_env ? o.env : "point-mass"};
#ifdef LANS_TRAIN_WITH_MUJOCO
  if (!one_env) envs.insert(envs.end(), lans_mujoco::task_names.begin(), lans_mujoco::task_names.end());
#endif
  for (const auto& e : envs) {
    with_task(e, [&](auto spec, auto task) {
      const auto b =
          run::estimate_budget<typename decltype(spec)::type>(make_amdp(std::move(task), "gamma"), scratch);
      std::printf("%-22s %9.1f %9.1f %8.2f %9.1f %8.2f h %6.2f%% %6zu %8.2f\n", e.c_str(),
                  b.grad_step_s * 1e3, b.env_step_s * 1e6, b.eval_h, b.checkpoint_s * 1e3, b.total_h(),
                  100 * b.checkpoint_h / b.total_h(), b.bytes_per_frame, b.replay_gib);
      std::fflush(stdout);
      return 0;
    });
  }
  std::printf(
      "budget per task: its spec's rollouts x max_rollout_frames, grad_steps_per_rollout per rollout, an\n"
      "evaluation of eval_episodes every eval_every steps, one checkpoint per rollout (App. B for MuJoCo:\n"
      "1,536 x 1,024 frames, 196,608 gradient steps). Numbers move with the machine's load.\n");
  return 0;
}

// The options of a saved run: its own resolved configuration selects the environment, spec and networks.
options saved_run(const std::string& dir) {
  const auto r = run::open_saved_run<run_settings>(dir);
  options o;
  o.out = dir;
  o.env = r.settings.env;
  o.config_file = r.dir.config_path().string();
  return o;
}
}  // namespace saved

using saved::evaluate_options;
using saved::export_options;

/// @brief What the commands on a saved run read from the command line.
struct saved_run_options {
  std::string run_dir;      ///< --run
  std::string policy_file;  ///< --policy: instead of the run's checkpoint
  evaluate_options evaluate;
  lans::run::diagnose_options diagnose;
  export_options exported;
};

/// @brief The `evaluate`, `diagnose` and `export-policy` subcommands, registered on `app`.
struct saved_run_commands {
  CLI::App* evaluate;
  CLI::App* diagnose;
  CLI::App* export_policy;
  [[nodiscard]] bool parsed() const {
    return evaluate->parsed() || diagnose->parsed() || export_policy->parsed();
  }
};

inline saved_run_commands add_saved_run_commands(CLI::App& app, saved_run_options& s) {
  std::string& run_dir = s.run_dir;
  evaluate_options& e = s.evaluate;
  lans::run::diagnose_options& d = s.diagnose;
  const std::string policy_help =
      "a policy file (lans-train export-policy) to use instead of the run's checkpoint; the run gives the "
      "task";
  auto* diag = app.add_subcommand("diagnose", "curvature (Sec. 5.3) and Prop. 2 of a saved policy");
  diag->add_option("--run", run_dir, "run directory with config.txt and checkpoint/")->required();
  diag->add_option("--policy", s.policy_file, policy_help);
  diag->add_option("--what", d.what, "curvature | prop2 | both");
  diag->add_option("--observations", d.observations, "recorded observations (Sec. 5.3: 1000)");
  diag->add_option("--h", d.h, "finite-difference step (default: the actor scalar's)");
  diag->add_option("--coords", d.coords, "values (the imputed readings) | all (the whole input)");
  diag->add_option("--samples", d.samples, "Monte-Carlo draws per observation for Prop. 2");
  diag->add_option("--seed", d.seed, "seed of the evaluation episodes and noise draws");
  auto* eval = app.add_subcommand("evaluate", "returns of a saved policy on A[omega] for several omega");
  eval->add_option("--run", run_dir, "run directory with config.txt and checkpoint/")->required();
  eval->add_option("--policy", s.policy_file, policy_help);
  eval->add_option("--omega", e.omegas,
                   "omegas, comma-separated (default: the target's, 0.3, 0.2, 0.1, 0.05)")
      ->delimiter(',');
  eval->add_flag("--sync", e.sync, "also evaluate on the synchronous task (every channel read every step)");
  eval->add_option("--episodes", e.episodes, "deterministic episodes per omega");
  eval->add_option("--seed", e.seed, "seed of the evaluation episodes (the same for every omega)");
  auto* exp =
      app.add_subcommand("export-policy",
                         "write a run's policy (actor, input layout, action box, the run's config) as a "
                         "file of its own, for controller, evaluate --policy, replay-log and deploy");
  exp->add_option("--run", run_dir, "run directory with config.txt and checkpoint/")->required();
  exp->add_option("--out", s.exported.out, "the policy file to write")->required();
  exp->add_flag("--force", s.exported.force, "overwrite an existing --out");
  return {eval, diag, exp};
}

/// @brief Runs whichever of the three was parsed on the saved run in `s.run_dir`, with its own task and
/// spec.
inline int run_saved_run_command(const saved_run_commands& c, const saved_run_options& s) {
  const options so = saved::saved_run(s.run_dir);
  return with_task(so.env, [&](auto spec, auto task) {
    using S = typename decltype(spec)::type;
    if (c.export_policy->parsed()) return saved::export_policy<S>(so, s.exported, std::move(task));
    return c.diagnose->parsed() ? saved::diagnose<S>(so, s.diagnose, s.policy_file, std::move(task))
                                : saved::evaluate<S>(so, s.evaluate, s.policy_file, std::move(task));
  });
}

using saved::estimate;

}  // namespace lans_train
