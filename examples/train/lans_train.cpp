// lans-train: trains LANS or a baseline (Algorithm 1) on an asynchronous environment, writing a run
// directory with the resolved config, a metrics CSV and incremental checkpoints; a killed or stopped run
// resumes exactly. Its subcommands evaluate a saved policy across the noise spectrum and diagnose it
// (curvature, Prop. 2); --estimate projects the paper's budget on this machine.
//
//   lans-train --env point-mass --method lans --seed 1 --out runs/pm-lans
//   lans-train --env async-halfcheetah --method gru_sac --set lans_c=0.1 --config my.cfg --out runs/hc
//   lans-train evaluate --run runs/pm-lans --omega 0.3,0.2,0.1 --sync
//   lans-train diagnose --run runs/pm-lans
#include <CLI/CLI.hpp>

#include <lans/lans.hpp>

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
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
  std::string time_limit;  // empty: none
};

// Exit statuses (README "The training program"; --help).
constexpr int exit_ok = 0, exit_usage = 2, exit_bad_checkpoint = 3, exit_diverged = 4, exit_stopped = 75;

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
    throw usage_error("--checkpoint-every = " + std::to_string(opts.checkpoint_every) +
                      " must be at least 1");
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

// When the program started: --time-limit counts from here (loading a checkpoint is part of the slice).
const std::chrono::steady_clock::time_point process_start = std::chrono::steady_clock::now();

// Set by SIGTERM/SIGINT; the run stops after the gradient step it is in (sigaction, async-signal-safe).
volatile std::sig_atomic_t stop_signal = 0;

extern "C" void on_stop_signal(int sig) { stop_signal = sig; }

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  // A second signal of the same kind takes the default action: Ctrl-C twice still kills at once.
  sa.sa_flags = SA_RESETHAND;
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
}

// "3600", "90s", "45m", "2h", "1h30m", "1d": seconds.
double parse_duration(const std::string& text) {
  const auto bad = [&] {
    return usage_error("--time-limit = \"" + text +
                       "\" is not a positive duration (e.g. 3600, 90s, 45m, 2h30m, 1d)");
  };
  if (text.empty()) throw bad();
  double total = 0;
  std::size_t i = 0;
  while (i < text.size()) {
    std::size_t j = i;
    while (j < text.size() && (std::isdigit(static_cast<unsigned char>(text[j])) || text[j] == '.')) ++j;
    if (j == i) throw bad();
    double v = 0;
    try {
      v = std::stod(text.substr(i, j - i));
    } catch (const std::exception&) {
      throw bad();
    }
    double unit = 1;
    if (j < text.size()) {
      switch (text[j]) {
        case 's':
          unit = 1;
          break;
        case 'm':
          unit = 60;
          break;
        case 'h':
          unit = 3600;
          break;
        case 'd':
          unit = 86400;
          break;
        default:
          throw bad();
      }
      ++j;
    } else if (i != 0) {
      throw bad();  // "1h30" is ambiguous
    }
    total += v * unit;
    i = j;
  }
  if (!(total > 0) || !std::isfinite(total)) throw bad();
  return total;
}

// When to stop early: on a signal, or when the time left before --time-limit no longer covers the
// longest unit of work seen (a gradient step, a collection, an evaluation) plus a checkpoint.
class stop_rule {
 public:
  explicit stop_rule(double limit_s) : limit_(limit_s) {}
  bool operator()() {
    const auto now = clock::now();
    if (called_) longest_ = std::max(longest_, seconds(now - last_));
    called_ = true;
    last_ = now;
    if (stop_signal != 0) {
      reason_ = stop_signal == SIGINT ? "SIGINT" : "SIGTERM";
      return true;
    }
    if (limit_ > 0 && seconds(now - start_) + 2 * longest_ + 2 * checkpoint_s_ + 1.0 >= limit_) {
      reason_ = "the --time-limit";
      return true;
    }
    return false;
  }
  void checkpoint_took(double s) { checkpoint_s_ = std::max(checkpoint_s_, s); }
  [[nodiscard]] const std::string& reason() const { return reason_; }

 private:
  using clock = std::chrono::steady_clock;
  static double seconds(clock::duration d) { return std::chrono::duration<double>(d).count(); }
  double limit_, longest_ = 0, checkpoint_s_ = 0;
  bool called_ = false;
  // The deadline counts from the start of the process, as a scheduler's time limit does.
  clock::time_point start_ = process_start, last_ = clock::now();
  std::string reason_;
};

// The stored configuration must equal the resolved one but for `rollouts`, which may only grow.
// Returns the stored rollouts.
int check_resumable(const std::string& stored, const std::string& resolved, const fs::path& dir) {
  auto without_rollouts = [](const std::string& text, int& rollouts) {
    std::string rest;
    for (const auto& e : lans::parse_key_values(text, "config.txt")) {
      if (e.key == "rollouts") {
        lans::detail::parse_config_value("config.txt", "rollouts", e.value, rollouts);
      } else {
        rest += e.key + " = " + e.value + "\n";
      }
    }
    return rest;
  };
  int old_r = -1, new_r = -1;
  if (stored.empty() || without_rollouts(stored, old_r) != without_rollouts(resolved, new_r) || old_r < 0)
    throw usage_error("run directory " + dir.string() +
                      " holds a run with another configuration; use a new --out (stored:\n" + stored + ")");
  if (new_r < old_r)
    throw usage_error("rollouts = " + std::to_string(new_r) + " is smaller than the " +
                      std::to_string(old_r) + " of the run in " + dir.string() +
                      "; a run can be extended, never shortened");
  return old_r;
}

// True when `dir` holds only what this very configuration writes before its first checkpoint is
// durable: config.txt equal to `resolved`, metrics.csv, and in checkpoint/ at most segments and
// temporaries of an interrupted first save.
bool stopped_before_first_checkpoint(const fs::path& dir, const std::string& resolved) {
  for (const auto& f : fs::directory_iterator(dir)) {
    const std::string name = f.path().filename().string();
    if (name == "config.txt") {
      if (lans::read_file(f.path()) != resolved) return false;
    } else if (name == "checkpoint" && f.is_directory()) {
      for (const auto& g : fs::directory_iterator(f.path())) {
        const std::string n = g.path().filename().string();
        const bool tmp = n.size() > 4 && n.compare(n.size() - 4, 4, ".tmp") == 0;
        if (!tmp && !lans::sac::detail::segment_number(n)) return false;
      }
    } else if (name != "metrics.csv") {
      return false;
    }
  }
  return fs::exists(dir / "config.txt");
}

template <class Spec, class Task>
int train(const options& opts, Task task) {
  const run_config rc = resolve_config<Spec>(opts);
  const double time_limit = opts.time_limit.empty() ? 0.0 : parse_duration(opts.time_limit);
  const auto noise = lans::make_noise(rc.noise);
  using amdp_t = lans::async_env<Task, lans::renewal::any_process>;
  amdp_t amdp = make_amdp(std::move(task), rc.o.renewal);
  const fs::path dir = rc.o.out;
  const std::string resolved = rc.text();
  const fs::path ckpt = dir / "checkpoint", csv = dir / "metrics.csv", conf = dir / "config.txt";
  if (fs::exists(dir / "checkpoint.bin"))
    throw lans::record_error(
        (dir / "checkpoint.bin").string() +
        ": a one-file checkpoint of an earlier lans (version 2); this build writes checkpoint directories "
        "(version 3) and cannot resume it: rerun with a new --out, or finish it with the lans that wrote it");
  const bool resume = lans::sac::checkpoint_exists(ckpt);
  int stored_rollouts = rc.train.rollouts;
  if (resume) {
    stored_rollouts =
        check_resumable(fs::exists(conf) ? lans::read_file(conf) : std::string(), resolved, dir);
  } else if (fs::exists(dir) && !fs::is_empty(dir)) {
    if (!stopped_before_first_checkpoint(dir, resolved))
      throw usage_error("run directory " + dir.string() +
                        " is not empty and holds no checkpoint; refusing to overwrite it");
    // Killed before its first checkpoint: nothing to resume, and nothing but this run's own files to
    // lose. Start it again.
    fs::remove_all(ckpt);
    std::fprintf(stderr, "restarting %s: it stopped before its first checkpoint\n", dir.string().c_str());
  }

  lans::sac::trainer<amdp_t, lans::any_noise, Spec> tr(amdp, amdp, noise, rc.train, rc.o.seed);
  if (resume) {
    lans::sac::load_checkpoint(ckpt, tr);
    lans_train::truncate_csv(csv, tr.evaluations());
    if (stored_rollouts != rc.train.rollouts) {
      // Only now that the checkpoint loaded: a refused resume leaves config.txt as it was.
      lans::write_file_atomically(conf, resolved);
      std::fprintf(stderr, "extending %s from %d to %d rollouts\n", dir.string().c_str(), stored_rollouts,
                   rc.train.rollouts);
    }
    std::fprintf(stderr, "resuming %s at rollout %lld (%lld gradient steps)\n", dir.string().c_str(),
                 static_cast<long long>(tr.rollouts()), static_cast<long long>(tr.grad_steps()));
  } else {
    fs::create_directories(dir);
    lans::write_file_atomically(conf, resolved);
    lans::write_file_atomically(csv, lans_train::csv_header);
  }
  std::printf("lans-train: env %s, method %s, seed %llu, omega %.5f, %d rollouts x %d gradient steps\n",
              rc.o.env.c_str(), std::string(tr.noise().method()).c_str(),
              static_cast<unsigned long long>(rc.o.seed), amdp.omega(), rc.train.rollouts,
              rc.train.grad_steps_per_rollout);
  std::fflush(stdout);

  install_stop_handlers();
  stop_rule stop(time_limit);
  std::int64_t saved_at = resume ? tr.rollouts() : -1;
  auto checkpoint = [&] {
    const auto t0 = std::chrono::steady_clock::now();
    lans::sac::save_checkpoint(ckpt, tr);
    saved_at = tr.rollouts();
    stop.checkpoint_took(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  };
  lans_train::progress bar(rc.o.quiet, rc.train.rollouts);
  bar.start_from(tr.rollouts());
  double last = std::nan("");
  bool stopped = false;
  try {
    while (!tr.done()) {
      if (tr.pending_steps() == 0 && stop()) {
        stopped = true;
        break;
      }
      const auto evals = tr.run_rollout(stop);
      if (!evals.empty()) {
        std::ofstream os(csv, std::ios::app);
        for (const auto& e : evals) {
          os << lans_train::csv_row(e);
          bar.log(e);
          last = e.return_mean;
        }
      }
      if (tr.pending_steps() > 0) {
        stopped = true;
        break;
      }
      if (tr.rollouts() % rc.o.checkpoint_every == 0 || tr.done()) checkpoint();
      bar.update(tr.rollouts(), last);
    }
  } catch (const lans::sac::divergence_error& e) {
    // The trainer holds non-finite state: never save it; the last checkpoint is the last finite one.
    if (saved_at >= 0) {
      std::fprintf(
          stderr,
          "\nlans-train: %s; nothing was saved after it: %s still holds the state after rollout %lld, the "
          "last one before the divergence\n",
          e.what(), ckpt.string().c_str(), static_cast<long long>(saved_at));
    } else {
      std::fprintf(stderr, "\nlans-train: %s; no checkpoint had been written yet\n", e.what());
    }
    return exit_diverged;
  }
  if (stopped) {
    checkpoint();
    std::fprintf(stderr,
                 "\nlans-train: stopped cleanly on %s after rollout %lld of %d, gradient step %lld "
                 "(%d pending in this rollout); checkpoint written to %s; rerun the same command to resume\n",
                 stop.reason().c_str(), static_cast<long long>(tr.rollouts()), rc.train.rollouts,
                 static_cast<long long>(tr.grad_steps()), tr.pending_steps(), ckpt.string().c_str());
    return exit_stopped;
  }
  lans_train::print_summary(csv);
  std::printf("run directory: %s (config.txt, metrics.csv, checkpoint/)\n", dir.string().c_str());
  return exit_ok;
}

// The agent of a saved run (networks only: the replay stays on disk).
template <class Spec, class Amdp>
lans::sac::agent<Spec> saved_agent(const run_config& rc, const fs::path& dir) {
  const fs::path ckpt = dir / "checkpoint";
  if (!lans::sac::checkpoint_exists(ckpt))
    throw usage_error("run directory " + dir.string() + " has no checkpoint (checkpoint/state.bin)");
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
    report << "curvature (Sec. 5.3): mean ||Hessian of tanh(mu) w.r.t. the " << d.coords
           << "||_F = " << c.mean << " (std " << c.stddev << ", stderr " << c.stderr_mean << ", h = " << h
           << ")\n";
  }
  if (d.what != "curvature") {
    lans::analysis::penalty_options po;
    po.samples = d.samples;
    const auto p = lans::analysis::lans_step_penalty(pi, rec.samples, rec.masked, rc.noise.lans_c,
                                                     amdp.encoding().groups(), g, po);
    report << "Prop. 2 (one-step LANS noise, c = " << rc.noise.lans_c << "): Var[pi(o*)] = " << p.variance
           << " ± " << p.variance_stderr << ", tr(J Sigma_G J^T) = " << p.trace_model << " (model), "
           << p.trace_sampled << " (sampled covariance); ratio " << p.ratio_model() << "\n";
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
  if (ev.episodes < 1)
    throw usage_error("--episodes = " + std::to_string(ev.episodes) + " must be at least 1");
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
    std::printf("  %-6s omega %.5f  return %10.3f ± %.3f (stderr %.3f, %d episodes)\n", kind, w, r.mean,
                r.stddev, r.stderr_mean, r.episodes);
  };
  std::printf("evaluate %s (target omega %.5f), %d deterministic episodes each:\n", dir.string().c_str(), w0,
              ev.episodes);
  for (double w : omegas) {
    auto noisier = lans::at_omega(target, w);  // refuses ω above the target's, naming it
    lans::rng g(ev.seed);
    row("omega", noisier.omega(),
        lans::evaluate(agent.actor(), noisier, ev.episodes, rc.train.max_rollout_frames, g));
  }
  if (ev.sync) {
    amdp_t sync = make_amdp(std::move(task), "always");
    lans::rng g(ev.seed);
    row("sync", sync.omega(),
        lans::evaluate(agent.actor(), sync, ev.episodes, rc.train.max_rollout_frames, g));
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

// One task's projected wall time of the full budget of its spec (App. B for the MuJoCo tasks), from
// per-unit costs measured here: a gradient step, an environment step with inference, and an
// incremental checkpoint (state + one rollout's segment). Evaluation steps cost what collection steps
// do; every rollout is counted at its maximum length (early terminations make a run shorter).
template <class Spec, class Task>
void estimate_task(const std::string& name, Task task, const fs::path& scratch) {
  using amdp_t = lans::async_env<Task, lans::renewal::any_process>;
  using clock = std::chrono::steady_clock;
  const auto secs = [](clock::time_point t) {
    return std::chrono::duration<double>(clock::now() - t).count();
  };
  amdp_t amdp = make_amdp(std::move(task), "gamma");
  const auto paper = lans::sac::train_config::from_spec<Spec>();
  auto cfg = paper;
  cfg.rollouts = 1;
  cfg.random_rollouts = 1;
  cfg.grad_steps_per_rollout = 0;
  cfg.eval_episodes = 1;
  lans::sac::trainer<amdp_t, lans::any_noise, Spec> tr(amdp, amdp, lans::make_noise(lans::noise_config{}),
                                                       cfg, 1);
  tr.run_rollout();
  lans::rng g(2);
  auto t0 = clock::now();
  const auto r = lans::collect_rollout(amdp, tr.learner().actor(), g, cfg.max_rollout_frames);
  const double env_step = secs(t0) / r.transitions();
  tr.train_step();  // warm-up: first-touch allocations
  std::vector<double> steps;
  for (int k = 0; k < 3; ++k) {
    t0 = clock::now();
    tr.train_step();
    steps.push_back(secs(t0));
  }
  std::sort(steps.begin(), steps.end());
  const double grad_step = steps[1];
  const fs::path dir = scratch / name;
  fs::remove_all(dir);
  t0 = clock::now();
  lans::sac::save_checkpoint(dir, tr);
  const double ckpt = secs(t0);
  fs::remove_all(dir);
  const double R = paper.rollouts, T = paper.max_rollout_frames, K = paper.grad_steps_per_rollout;
  const double evals = std::floor(R * K / paper.eval_every) + 1;
  const double t_grad = R * K * grad_step, t_env = R * T * env_step,
               t_eval = evals * paper.eval_episodes * T * env_step, t_ckpt = R * ckpt;
  const double total = t_grad + t_env + t_eval + t_ckpt;
  using rollout_t = typename decltype(tr)::replay_type::rollout_type;
  const double frames = std::min<double>(static_cast<double>(paper.replay_capacity), R * (T + 1));
  std::printf("%-22s %9.1f %9.1f %8.2f %9.1f %8.2f h %6.2f%% %6zu %8.2f\n", name.c_str(), grad_step * 1e3,
              env_step * 1e6, t_eval / 3600, ckpt * 1e3, total / 3600, 100 * t_ckpt / total,
              rollout_t::bytes_per_frame,
              frames * static_cast<double>(rollout_t::bytes_per_frame) / (1024.0 * 1024 * 1024));
  std::fflush(stdout);
}

int estimate(const options& o, bool one_env) {
  const fs::path scratch = fs::temp_directory_path() / ("lans-train-estimate-" + std::to_string(::getpid()));
  std::printf(
      "projected wall time of each task's full budget on this machine (measured per-unit costs; every\n"
      "rollout at its maximum length; evaluation steps cost what collection steps do)\n");
  std::printf("%-22s %9s %9s %8s %9s %10s %7s %6s %8s\n", "task", "grad ms", "env us", "eval h", "ckpt ms",
              "total", "ckpt", "B/frm", "replay GiB");
  std::vector<std::string> envs;
  if (one_env) {
    envs.push_back(o.env);
  } else {
    envs.push_back("point-mass");
#ifdef LANS_TRAIN_WITH_MUJOCO
    for (const auto n : lans_mujoco::task_names) envs.emplace_back(n);
#endif
  }
  for (const auto& e : envs) {
    options one = o;
    one.env = e;
    with_env(one, [&](auto spec, auto task) {
      estimate_task<typename decltype(spec)::type>(e, std::move(task), scratch);
      return 0;
    });
  }
  fs::remove_all(scratch);
  std::printf(
      "budget per task: its spec's rollouts x max_rollout_frames, grad_steps_per_rollout per rollout, an\n"
      "evaluation of eval_episodes every eval_every steps, one checkpoint per rollout (App. B for MuJoCo:\n"
      "1,536 x 1,024 frames, 196,608 gradient steps). Numbers move with the machine's load.\n");
  return exit_ok;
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
  // Two-core work is split per network (lans::nn), not inside Eigen's GEMMs; see nn.hpp. OMP_NUM_THREADS,
  // when set, wins over the default of 2, so that a sweep can run cells side by side on one core each
  // (the results do not depend on the thread count).
  lans::nn::use_network_level_threading(std::getenv("OMP_NUM_THREADS") != nullptr ? 0 : 2);
  lans::nn::keep_freed_memory();
  // Eigen splits a product's depth into blocks sized from the L1 data cache it reads off the CPU, and the
  // split changes the order of the sums: without this the same binary gives different numbers on a 48 KiB
  // L1 (Zen 5) than on a 32 KiB one (Zen 2). 32 KiB, 512 KiB, 16 MiB: the machine the grid started on.
  Eigen::setCpuCacheSizes(32 * 1024, 512 * 1024, 16 * 1024 * 1024);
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
  app.add_option("--renewal", o.renewal,
                 "channel renewal process, e.g. gamma, bernoulli(0.5), thinned(0.5,gamma)");
  app.add_flag("--quiet", o.quiet, "no progress output");
  app.add_option(
      "--time-limit", o.time_limit,
      "stop cleanly (checkpoint, exit 75) before this much wall time has passed, e.g. 3600, 90m, 2h30m");
  bool estimate_only = false;
  app.add_flag("--estimate", estimate_only,
               "print each task's projected wall time of the paper's full budget on this machine, and exit");
  app.footer(
      "Exit status: 0 done; 2 bad input (a usage error, named); 3 a checkpoint that cannot be read (corrupt, "
      "missing, extra or old files, named) or another error; 4 training diverged (non-finite loss or "
      "parameter; the "
      "last finite checkpoint is kept); 75 stopped cleanly on SIGTERM, SIGINT or --time-limit after writing "
      "a "
      "checkpoint: rerun the same command to resume. Threads: 2, or OMP_NUM_THREADS when it is set (same "
      "results).");
  std::string run;
  diagnose_options dopt;
  auto* diag = app.add_subcommand("diagnose", "curvature (Sec. 5.3) and Prop. 2 of a saved policy");
  diag->add_option("--run", run, "run directory with config.txt and checkpoint/")->required();
  diag->add_option("--what", dopt.what, "curvature | prop2 | both");
  diag->add_option("--observations", dopt.observations, "recorded observations (Sec. 5.3: 1000)");
  diag->add_option("--h", dopt.h, "finite-difference step (default: the actor scalar's)");
  diag->add_option("--coords", dopt.coords, "values (the imputed readings) | all (the whole input)");
  diag->add_option("--samples", dopt.samples, "Monte-Carlo draws per observation for Prop. 2");
  diag->add_option("--seed", dopt.seed, "seed of the evaluation episodes and noise draws");
  evaluate_options eopt;
  auto* eval = app.add_subcommand("evaluate", "returns of a saved policy on A[omega] for several omega");
  eval->add_option("--run", run, "run directory with config.txt and checkpoint/")->required();
  eval->add_option("--omega", eopt.omegas,
                   "omegas, comma-separated (default: the target's, 0.3, 0.2, 0.1, 0.05)")
      ->delimiter(',');
  eval->add_flag("--sync", eopt.sync,
                 "also evaluate on the synchronous task (every channel read every step)");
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
    if (estimate_only) return estimate(o, app.count("--env") > 0);
    if (o.out.empty()) throw usage_error("--out is required (the run directory)");
    return with_env(
        o, [&](auto spec, auto task) { return train<typename decltype(spec)::type>(o, std::move(task)); });
  } catch (const usage_error& e) {
    std::fprintf(stderr, "lans-train: %s\n", e.what());
    return exit_usage;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "lans-train: %s\n", e.what());
    return exit_usage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lans-train: error: %s\n", e.what());
    return exit_bad_checkpoint;
  }
}
