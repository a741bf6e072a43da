// lans-train: trains LANS or a baseline (Algorithm 1) on an asynchronous environment, writing a run
// directory with the resolved config, a metrics CSV and checkpoints; a killed run resumes exactly. Its
// subcommands evaluate a saved policy across the noise spectrum and diagnose it (curvature, Prop. 2).
//
//   lans-train --env point-mass --method lans --seed 1 --out runs/pm-lans
//   lans-train --env async-halfcheetah --method gru_sac --set lans_c=0.1 --config my.cfg --out runs/hc
//   lans-train evaluate --run runs/pm-lans --omega 0.3,0.2,0.1 --sync
//   lans-train diagnose --run runs/pm-lans
#include <CLI/CLI.hpp>

#include <lans/lans.hpp>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "run_dir.hpp"

#ifdef LANS_TRAIN_WITH_MUJOCO
#include <lans_mujoco/tasks.hpp>
#endif

namespace {

namespace fs = std::filesystem;

// The point mass learns with the paper's networks (App. B) too, but small_spec learns it in seconds.
using quick_spec = lans::sac::small_spec;

struct options {
  std::string env = "point-mass";
  std::string method;  // empty: the noise configuration's (lans)
  std::uint64_t seed = 1;
  std::string out;
  std::optional<int> rollouts, grad_steps;
  std::vector<std::string> sets;
  std::string config_file;
  int checkpoint_every = 1;
  std::string renewal = "gamma";
  bool quiet = false;
};

// `lans-train diagnose`: the paper's diagnostics of a saved policy.
struct diagnose_options {
  std::string what = "both";  // curvature | prop2 | both
  int observations = 1000;    // Sec. 5.3 uses 1,000
  double h = 0;               // 0: the default step of the actor's scalar
  std::string coords = "values";
  int samples = 200;  // Monte-Carlo draws per observation for Prop. 2
  std::uint64_t seed = 7;
};

// `lans-train evaluate`: returns of a saved policy on A[ω] for several ω, and on the synchronous task.
struct evaluate_options {
  std::vector<double> omegas;  // empty: the target's ω and those of 0.3, 0.2, 0.1, 0.05 below it
  bool sync = false;
  int episodes = 16;
  std::uint64_t seed = 11;
};

struct usage_error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A run's whole configuration: the program's own keys, the noise policy's and the learner's.
struct run_config {
  options o;
  lans::noise_config noise;
  lans::sac::train_config train;

  [[nodiscard]] std::string text() const {
    std::ostringstream os;
    os << "env = " << o.env << "\nseed = " << o.seed << "\nrenewal = " << o.renewal << "\n"
       << noise.to_string() << train.to_string();
    return os.str();
  }
};

// Precedence: spec defaults < config file < --set < explicit flags.
template <class Spec>
run_config resolve_config(const options& opts) {
  run_config rc{opts, {}, lans::sac::train_config::from_spec<Spec>()};
  auto apply = [&](const std::string& key, const std::string& value, const std::string& where) {
    try {
      if (key == "env") {
        rc.o.env = value;
      } else if (key == "renewal") {
        rc.o.renewal = value;
      } else if (key == "seed") {
        std::uint64_t s = 0;
        lans::detail::parse_config_value("lans-train", "seed", value, s);
        rc.o.seed = s;
      } else if (lans::config_table<lans::noise_config>::has(key)) {
        rc.noise.set(key, value);
      } else if (lans::config_table<lans::sac::train_config>::has(key)) {
        rc.train.set(key, value);
      } else {
        throw usage_error("unknown hyperparameter \"" + key + "\"; known: env, seed, renewal, " +
                          lans::config_table<lans::noise_config>::names() + ", " +
                          lans::config_table<lans::sac::train_config>::names());
      }
    } catch (const std::exception& e) {
      throw usage_error(where + ": " + e.what());
    }
  };
  if (!opts.config_file.empty()) {
    std::string text;
    try {
      text = lans::read_file(opts.config_file);
    } catch (const std::exception&) {
      throw usage_error("config file \"" + opts.config_file + "\" cannot be read");
    }
    std::vector<lans::config_entry> entries;
    try {
      entries = lans::parse_key_values(text, opts.config_file);
    } catch (const std::invalid_argument& e) {
      throw usage_error(e.what());
    }
    for (const auto& e : entries) apply(e.key, e.value, opts.config_file + ":" + std::to_string(e.line));
  }
  for (const auto& s : opts.sets) {
    const auto eq = s.find('=');
    if (eq == std::string::npos) throw usage_error("--set " + s + ": expected key=value");
    apply(std::string(lans::detail::trim(s.substr(0, eq))), s.substr(eq + 1), "--set " + s);
  }
  if (!opts.method.empty()) apply("method", opts.method, "--method");
  if (opts.rollouts) apply("rollouts", std::to_string(*opts.rollouts), "--rollouts");
  if (opts.grad_steps) apply("grad_steps_per_rollout", std::to_string(*opts.grad_steps), "--grad-steps");
  if (opts.checkpoint_every < 1)
    throw usage_error("--checkpoint-every = " + std::to_string(opts.checkpoint_every) + " must be at least 1");
  return rc;
}

// Channel processes from --renewal: one spec for every channel, or (MuJoCo tasks) per-channel entries
// such as "gamma; rootz=always".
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

template <class Spec, class Task>
int train(const options& opts, Task task) {
  const run_config rc = resolve_config<Spec>(opts);
  const auto noise = lans::make_noise(rc.noise);
  using amdp_t = lans::async_env<Task, lans::renewal::any_process>;
  amdp_t amdp = make_amdp(std::move(task), rc.o.renewal);
  const fs::path dir = rc.o.out;
  const std::string resolved = rc.text();
  const fs::path ckpt = dir / "checkpoint.bin", csv = dir / "metrics.csv", conf = dir / "config.txt";
  const bool resume = fs::exists(ckpt);
  if (resume) {
    const std::string stored = fs::exists(conf) ? lans::read_file(conf) : std::string();
    if (stored != resolved)
      throw usage_error("run directory " + dir.string() +
                        " holds a run with another configuration; use a new --out (stored:\n" + stored + ")");
  } else if (fs::exists(dir) && !fs::is_empty(dir)) {
    throw usage_error("run directory " + dir.string() + " is not empty and holds no checkpoint; refusing to overwrite it");
  }

  lans::sac::trainer<amdp_t, lans::any_noise, Spec> tr(amdp, amdp, noise, rc.train, rc.o.seed);
  if (resume) {
    lans::sac::load_checkpoint(ckpt, tr);
    lans_train::truncate_csv(csv, tr.evaluations());
    std::fprintf(stderr, "resuming %s at rollout %lld (%lld gradient steps)\n", dir.string().c_str(),
                 static_cast<long long>(tr.rollouts()), static_cast<long long>(tr.grad_steps()));
  } else {
    fs::create_directories(dir);
    lans::write_file_atomically(conf, resolved);
    lans::write_file_atomically(csv, lans_train::csv_header);
  }
  std::printf("lans-train: env %s, method %s, seed %llu, omega %.5f, %d rollouts x %d gradient steps\n",
              rc.o.env.c_str(), std::string(tr.noise().method()).c_str(), static_cast<unsigned long long>(rc.o.seed),
              amdp.omega(), rc.train.rollouts, rc.train.grad_steps_per_rollout);
  std::fflush(stdout);

  lans_train::progress bar(rc.o.quiet, rc.train.rollouts);
  bar.start_from(tr.rollouts());
  double last = std::nan("");
  while (!tr.done()) {
    const auto evals = tr.run_rollout();
    if (!evals.empty()) {
      std::ofstream os(csv, std::ios::app);
      for (const auto& e : evals) {
        os << lans_train::csv_row(e);
        bar.log(e);
        last = e.return_mean;
      }
    }
    if (tr.rollouts() % rc.o.checkpoint_every == 0 || tr.done()) lans::sac::save_checkpoint(ckpt, tr);
    bar.update(tr.rollouts(), last);
  }
  lans_train::print_summary(csv);
  std::printf("run directory: %s (config.txt, metrics.csv, checkpoint.bin)\n", dir.string().c_str());
  return 0;
}

// The agent of a saved run (networks only: the replay stays on disk).
template <class Spec, class Amdp>
lans::sac::agent<Spec> saved_agent(const run_config& rc, const fs::path& dir) {
  const fs::path ckpt = dir / "checkpoint.bin";
  if (!fs::exists(ckpt)) throw usage_error("run directory " + dir.string() + " has no checkpoint.bin");
  lans::sac::agent<Spec> a(Amdp::input_dim, Amdp::action_dim, rc.o.seed, rc.train);
  lans::sac::load_agent(ckpt, a);
  return a;
}

// Records `observations` steps of the deterministic policy on the target, then reports the curvature
// (Sec. 5.3) and/or both sides of Prop. 2 (one-step LANS noise, c = lans_c).
template <class Spec, class Task>
int diagnose(const options& opts, const diagnose_options& d, Task task) {
  const run_config rc = resolve_config<Spec>(opts);
  using amdp_t = lans::async_env<Task, lans::renewal::any_process>;
  amdp_t amdp = make_amdp(std::move(task), rc.o.renewal);
  if (d.observations < 1)
    throw usage_error("--observations = " + std::to_string(d.observations) + " must be at least 1");
  if (d.what != "curvature" && d.what != "prop2" && d.what != "both")
    throw usage_error("--what = \"" + d.what + "\" is unknown; known: curvature, prop2, both");
  if (d.coords != "values" && d.coords != "all")
    throw usage_error("--coords = \"" + d.coords + "\" is unknown; known: values, all");
  const fs::path dir = rc.o.out;
  const auto agent = saved_agent<Spec, amdp_t>(rc, dir);
  const auto& pi = agent.actor();
  using T = float;
  lans::rng g(d.seed);
  const auto rec = lans::analysis::record_inputs(pi, amdp, d.observations, rc.train.max_rollout_frames, g);
  std::ostringstream report;
  report << "diagnostics of " << dir.string() << ", " << rec.samples.size()
         << " observations of the deterministic policy\n";
  if (d.what != "prop2") {
    lans::analysis::curvature_options co;
    if (d.coords == "values")
      for (int i = 0; i < amdp_t::state_dim; ++i) co.coords.push_back(i);
    const double h = d.h > 0 ? d.h : lans::analysis::default_hessian_step<T>();
    const auto c = lans::analysis::policy_curvature(pi, rec.samples, h, co);
    report << "curvature (Sec. 5.3): mean ||Hessian of tanh(mu) w.r.t. the " << d.coords << "||_F = " << c.mean
           << " (std " << c.stddev << ", stderr " << c.stderr_mean << ", h = " << h << ")\n";
  }
  if (d.what != "curvature") {
    lans::analysis::penalty_options po;
    po.samples = d.samples;
    const auto p = lans::analysis::lans_step_penalty(pi, rec.samples, rec.masked, rc.noise.lans_c,
                                                     amdp.encoding().groups(), g, po);
    report << "Prop. 2 (one-step LANS noise, c = " << rc.noise.lans_c << "): Var[pi(o*)] = " << p.variance << " ± "
           << p.variance_stderr << ", tr(J Sigma_G J^T) = " << p.trace_model << " (model), " << p.trace_sampled
           << " (sampled covariance); ratio " << p.ratio_model() << "\n";
  }
  std::printf("%s", report.str().c_str());
  lans::write_file_atomically(dir / "diagnostics.txt", report.str());
  return 0;
}

// Deterministic returns of the saved policy on A[ω] for every ω (and on the synchronous task), each
// from the same evaluation seed so that the ω rows differ only in the sensors' readings.
template <class Spec, class Task>
int evaluate(const options& opts, const evaluate_options& ev, Task task) {
  const run_config rc = resolve_config<Spec>(opts);
  using amdp_t = lans::async_env<Task, lans::renewal::any_process>;
  amdp_t target = make_amdp(task, rc.o.renewal);
  if (ev.episodes < 1) throw usage_error("--episodes = " + std::to_string(ev.episodes) + " must be at least 1");
  const double w0 = target.omega();
  std::vector<double> omegas = ev.omegas;
  if (omegas.empty()) {
    omegas.push_back(w0);
    for (double w : {0.3, 0.2, 0.1, 0.05})
      if (w < w0) omegas.push_back(w);
  }
  const fs::path dir = rc.o.out;
  const auto agent = saved_agent<Spec, amdp_t>(rc, dir);
  std::string csv = "kind,omega,mean,std,stderr,episodes\n";
  auto row = [&](const char* kind, double w, const lans::eval_result& r) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "%s,%.9g,%.9g,%.9g,%.9g,%d\n", kind, w, r.mean, r.stddev, r.stderr_mean,
                  r.episodes);
    csv += buf;
    std::printf("  %-6s omega %.5f  return %10.3f ± %.3f (stderr %.3f, %d episodes)\n", kind, w, r.mean, r.stddev,
                r.stderr_mean, r.episodes);
  };
  std::printf("evaluate %s (target omega %.5f), %d deterministic episodes each:\n", dir.string().c_str(), w0,
              ev.episodes);
  for (double w : omegas) {
    auto noisier = lans::at_omega(target, w);  // refuses ω above the target's, naming it
    lans::rng g(ev.seed);
    row("omega", noisier.omega(), lans::evaluate(agent.actor(), noisier, ev.episodes, rc.train.max_rollout_frames, g));
  }
  if (ev.sync) {
    amdp_t sync = make_amdp(std::move(task), "always");
    lans::rng g(ev.seed);
    row("sync", sync.omega(), lans::evaluate(agent.actor(), sync, ev.episodes, rc.train.max_rollout_frames, g));
  }
  lans::write_file_atomically(dir / "robustness.csv", csv);
  std::printf("wrote %s\n", (dir / "robustness.csv").string().c_str());
  return 0;
}

template <class F>
int with_env(const options& o, F&& f) {
  if (o.env == "point-mass") return f(std::type_identity<quick_spec>{}, lans::point_mass<double>(100));
#ifdef LANS_TRAIN_WITH_MUJOCO
  // Name check first, so that errors raised while training are never mistaken for a bad name.
  try {
    lans_mujoco::with_task(o.env, [](auto) { return 0; });
  } catch (const std::invalid_argument&) {
    throw usage_error("env = \"" + o.env + "\" is unknown; known: point-mass, " + lans_mujoco::task_list());
  }
  return lans_mujoco::with_task(o.env, [&](auto t) {
    using task = typename decltype(t)::type;
    return f(std::type_identity<lans::sac::default_spec>{}, task{});
  });
#else
  throw usage_error("env = \"" + o.env + "\" is unknown; known: point-mass (built without MuJoCo)");
#endif
}

// The options of a saved run: its own resolved configuration selects the environment, spec and networks.
options saved_run(const std::string& run) {
  options o;
  o.out = run;
  o.config_file = (fs::path(run) / "config.txt").string();
  if (!fs::exists(o.config_file)) throw usage_error("run directory " + run + " has no config.txt");
  for (const auto& e : lans::parse_key_values(lans::read_file(o.config_file), o.config_file))
    if (e.key == "env") o.env = e.value;
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  // Two-core work is split per network (lans::nn), not inside Eigen's GEMMs; see nn.hpp.
  lans::nn::use_network_level_threading();
  lans::nn::keep_freed_memory();
  CLI::App app{"lans-train: LANS and its baselines (Algorithm 1) on asynchronous environments"};
  options o;
  app.add_option("--env", o.env,
                 "environment: point-mass, async-halfcheetah, async-hopper, async-walker2d, async-ant, "
                 "async-ant-nocontact, async-reacher");
  app.add_option("--method", o.method, "lans | gru_sac | dae | gauss (the noise key `method`)");
  app.add_option("--seed", o.seed, "seed of every random stream");
  app.add_option("--out", o.out, "run directory (created; an existing one with a checkpoint is resumed)");
  app.add_option("--rollouts", o.rollouts, "number of rollouts R");
  app.add_option("--grad-steps", o.grad_steps, "gradient steps per rollout K");
  app.add_option("--set", o.sets, "override a hyperparameter, key=value (repeatable), e.g. --set lans_c=0.1");
  app.add_option("--config", o.config_file, "file of key = value lines (# comments)");
  app.add_option("--checkpoint-every", o.checkpoint_every, "rollouts between checkpoints");
  app.add_option("--renewal", o.renewal, "channel renewal process, e.g. gamma, bernoulli(0.5), thinned(0.5,gamma)");
  app.add_flag("--quiet", o.quiet, "no progress output");
  std::string run;
  diagnose_options dopt;
  auto* diag = app.add_subcommand("diagnose", "curvature (Sec. 5.3) and Prop. 2 of a saved policy");
  diag->add_option("--run", run, "run directory with config.txt and checkpoint.bin")->required();
  diag->add_option("--what", dopt.what, "curvature | prop2 | both");
  diag->add_option("--observations", dopt.observations, "recorded observations (Sec. 5.3: 1000)");
  diag->add_option("--h", dopt.h, "finite-difference step (default: the actor scalar's)");
  diag->add_option("--coords", dopt.coords, "values (the imputed readings) | all (the whole input)");
  diag->add_option("--samples", dopt.samples, "Monte-Carlo draws per observation for Prop. 2");
  diag->add_option("--seed", dopt.seed, "seed of the evaluation episodes and noise draws");
  evaluate_options eopt;
  auto* eval = app.add_subcommand("evaluate", "returns of a saved policy on A[omega] for several omega");
  eval->add_option("--run", run, "run directory with config.txt and checkpoint.bin")->required();
  eval->add_option("--omega", eopt.omegas, "omegas, comma-separated (default: the target's, 0.3, 0.2, 0.1, 0.05)")
      ->delimiter(',');
  eval->add_flag("--sync", eopt.sync, "also evaluate on the synchronous task (every channel read every step)");
  eval->add_option("--episodes", eopt.episodes, "deterministic episodes per omega");
  eval->add_option("--seed", eopt.seed, "seed of the evaluation episodes (the same for every omega)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (diag->parsed()) {
      const options so = saved_run(run);
      return with_env(so, [&](auto spec, auto task) {
        return diagnose<typename decltype(spec)::type>(so, dopt, std::move(task));
      });
    }
    if (eval->parsed()) {
      const options so = saved_run(run);
      return with_env(so, [&](auto spec, auto task) {
        return evaluate<typename decltype(spec)::type>(so, eopt, std::move(task));
      });
    }
    if (o.out.empty()) throw usage_error("--out is required (the run directory)");
    return with_env(o, [&](auto spec, auto task) { return train<typename decltype(spec)::type>(o, std::move(task)); });
  } catch (const usage_error& e) {
    std::fprintf(stderr, "lans-train: %s\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "lans-train: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lans-train: error: %s\n", e.what());
    return 3;
  }
}
