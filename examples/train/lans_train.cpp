// lans-train: trains LANS or a baseline (Algorithm 1) on an asynchronous environment, writing a run
// directory with the resolved config, a metrics CSV and incremental checkpoints; a killed or stopped run
// resumes exactly. Its subcommands evaluate a saved policy across the noise spectrum and diagnose it
// (curvature, Prop. 2) and export it as a file of its own; --estimate projects the paper's budget on this
// machine; `status` says where a run directory stands. The lifecycle is the library's (lans/run/); this
// file parses the command line and calls it.
//
//   lans-train --env point-mass --method lans --seed 1 --out runs/pm-lans
//   lans-train --env async-halfcheetah --method gru_sac --set lans_c=0.1 --config my.cfg --out runs/hc
//   lans-train evaluate --run runs/pm-lans --omega 0.3,0.2,0.1 --sync
//   lans-train diagnose --run runs/pm-lans
//   lans-train export-policy --run runs/pm-lans --out pm.policy
//   lans-train status --run runs/pm-lans --json
#include <CLI/CLI.hpp>

#include <lans/lans.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "fit_renewal_command.hpp"
#include "progress.hpp"
#include "replay_log_command.hpp"
#include "run_settings.hpp"
#include "saved_run_commands.hpp"
#include "status_command.hpp"
#include "task_amdp.hpp"

namespace {

namespace run = lans::run;

// When the program started: --time-limit counts from here (loading a checkpoint is part of the slice).
const auto process_start = std::chrono::steady_clock::now();

template <class Spec, class Task>
int train(const lans_train::options& o, Task task) {
  const auto rc = lans_train::resolve<Spec>(o);
  const double limit = o.time_limit.empty() ? 0.0 : run::parse_duration(o.time_limit, "--time-limit");
  auto amdp = lans_train::make_amdp(std::move(task), rc.run.renewal);
  const run::run_directory dir(o.out);
  const std::string resolved = rc.text();
  const auto plan = dir.plan(resolved, rc.train.rollouts);
  lans::sac::trainer<decltype(amdp), lans::any_noise, Spec> tr(amdp, amdp, lans::make_noise(rc.noise),
                                                               rc.train, rc.run.seed);
  char banner[256];
  std::snprintf(banner, sizeof banner,
                "lans-train: env %s, method %s, seed %llu, omega %.5f, %d rollouts x %d gradient steps",
                rc.run.env.c_str(), std::string(tr.noise().method()).c_str(),
                static_cast<unsigned long long>(rc.run.seed), amdp.omega(), rc.train.rollouts,
                rc.train.grad_steps_per_rollout);
  lans_train::progress bar(o.quiet, rc.train.rollouts, dir.path().string(), banner);
  run::install_stop_handlers();
  const auto out =
      run::train_in_directory(dir, plan, resolved, tr, {o.checkpoint_every, limit, process_start}, bar);
  if (out.status != run::run_status::finished) {
    std::fprintf(stderr, "\nlans-train: %s\n", out.message.c_str());
  } else {
    // Written on every finished call, so a run finished by an older lans-train (or killed between its
    // last checkpoint and this file) gets it from the same command.
    run::write_run_policy<typename lans::sac::agent<Spec>::actor_type>(dir, amdp.action_low(),
                                                                       amdp.action_high());
    lans_train::print_summary(dir.metrics_path());
    std::printf("run directory: %s (config.txt, metrics.csv, checkpoint/, %s)\n", dir.path().string().c_str(),
                lans::run_policy_file_name);
  }
  return run::exit_code(run::exit_status_of(out.status));
}

}  // namespace

int main(int argc, char** argv) {
  // Two-core work is split per network (lans::nn), not inside Eigen's GEMMs; see nn.hpp. OMP_NUM_THREADS,
  // when set, wins over the default of 2, so that a sweep can run cells side by side on one core each
  // (the results do not depend on the thread count).
  lans::nn::use_network_level_threading_unless_omp_num_threads(2);
  lans::nn::keep_freed_memory();
  // Same seed, same numbers on any machine: Eigen's product blocking otherwise follows the CPU's L1.
  lans::nn::pin_product_blocking();
  CLI::App app{"lans-train: LANS and its baselines (Algorithm 1) on asynchronous environments"};
  lans_train::options o;
  app.add_option("--env", o.env, "environment: " + std::string(lans_train::run_settings::envs));
  app.add_option("--method", o.method, "lans | gru_sac | dae | gauss (the noise key `method`)");
  app.add_option("--seed", o.seed, "seed of every random stream");
  app.add_option("--out", o.out, "run directory (created; an existing one with a checkpoint is resumed)");
  app.add_option("--rollouts", o.rollouts, "number of rollouts R");
  app.add_option("--grad-steps", o.grad_steps, "gradient steps per rollout K");
  app.add_option("--set", o.sets, "override a hyperparameter, key=value (repeatable), e.g. --set lans_c=0.1");
  app.add_option("--config", o.config_file, "file of key = value lines (# comments)");
  app.add_option("--checkpoint-every", o.checkpoint_every, "rollouts between checkpoints");
  app.add_option(
      "--renewal", o.renewal,
      "channel renewal process, e.g. gamma, bernoulli(0.5), thinned(0.5,gamma), or per channel by name or "
      "index: \"gamma; rootz=always\", \"gamma; 1=always\"");
  app.add_flag("--quiet", o.quiet, "no progress output");
  app.add_option(
      "--time-limit", o.time_limit,
      "stop cleanly (checkpoint, exit 75) before this much wall time has passed, e.g. 3600, 90m, 2h30m");
  bool estimate_only = false, config_schema = false;
  app.add_flag("--config-schema", config_schema,
               "print every key of a run (run settings, noise_config, train_config) as JSON: key, type, "
               "default (of --env's spec), range, choices, help; and exit");
  app.add_flag("--estimate", estimate_only,
               "print each task's projected wall time of the paper's full budget on this machine, and exit");
  app.footer(
      "Exit status (lans::run::exit_status): 0 done; 2 bad input (a usage error, named); 3 a checkpoint that "
      "cannot be read (corrupt, missing, extra or old files, named) or another error; 4 training diverged "
      "(non-finite loss or parameter; the last finite checkpoint is kept); 74 a storage failure (a full "
      "disk, an "
      "I/O error, a read-only file system or quota: the operation, file and reason are named; the last "
      "checkpoint is intact, rerun the same command once it is fixed); 75 stopped cleanly on SIGTERM, SIGINT "
      "or "
      "--time-limit after writing a checkpoint: rerun the same command to resume. Threads: 2, or "
      "OMP_NUM_THREADS when it is set (same results).");
  lans_train::saved_run_options sopt;
  const auto saved = lans_train::add_saved_run_commands(app, sopt);
  lans_train::fit_renewal_options fopt;
  auto* fit_renewal = lans_train::add_fit_renewal_command(app, fopt);
  lans_train::replay_log_options ropt;
  auto* replay_log = lans_train::add_replay_log_command(app, ropt);
  lans_train::status_options stopt;
  auto* status = lans_train::add_status_command(app, stopt);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 prints the message; --help exits 0 and every usage error 2, as other bad input does (its
    // own codes, 105-115, would tell a script nothing more).
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    if (fit_renewal->parsed()) return lans_train::run_fit_renewal(fopt);
    if (replay_log->parsed()) return lans_train::run_replay_log(ropt);
    if (status->parsed()) return lans_train::run_status(stopt);
    if (saved.parsed()) return lans_train::run_saved_run_command(saved, sopt);
    if (estimate_only) return lans_train::estimate(o, app.count("--env") > 0);
    if (config_schema) {
      return lans_train::with_task(o.env, [&](auto spec, auto) {
        std::printf("%s", lans_train::run_config<typename decltype(spec)::type>::schema().c_str());
        return 0;
      });
    }
    if (o.out.empty()) throw std::invalid_argument("--out is required (the run directory)");
    return lans_train::with_task(o.env, [&](auto spec, auto task) {
      return train<typename decltype(spec)::type>(o, std::move(task));
    });
  } catch (const std::exception& e) {
    const auto f = run::failure_of(e);
    std::string text = f.message;
    for (auto nl = text.find('\n'); nl != std::string::npos; nl = text.find('\n', nl + 1))
      text.insert(nl + 1, "lans-train: ");
    std::fprintf(stderr, "lans-train: %s\n", text.c_str());
    return run::exit_code(f.status);
  }
}
