// lans-train: trains LANS or a baseline (Algorithm 1) on an asynchronous environment, writing a run
// directory with the resolved config, a metrics CSV and checkpoints; a killed run resumes exactly.
//
//   lans-train --env point-mass --method lans --seed 1 --out runs/pm-lans
//   lans-train --env async-halfcheetah --method gru_sac --set lans_c=0.1 --config my.cfg --out runs/hc
#include <CLI/CLI.hpp>

#include <lans/analysis/analysis.hpp>
#include <lans/lans.hpp>
#include <lans/sac/sac.hpp>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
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
  std::string method = "lans";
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

struct usage_error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::string trim(std::string s) {
  const auto b = s.find_first_not_of(" \t\r");
  const auto e = s.find_last_not_of(" \t\r");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

// Precedence: spec defaults < config file < --set < explicit flags.
template <class Spec>
lans::sac::train_config resolve_config(options& o) {
  auto cfg = lans::sac::train_config::from_spec<Spec>();
  auto apply = [&](const std::string& key, const std::string& value, const std::string& where) {
    try {
      if (key == "env")
        o.env = value;
      else if (key == "method")
        o.method = value;
      else if (key == "renewal")
        o.renewal = value;
      else if (key == "seed")
        o.seed = std::stoull(value);
      else
        cfg.set(key, value);
    } catch (const std::exception& e) {
      throw usage_error(where + ": " + e.what());
    }
  };
  if (!o.config_file.empty()) {
    std::ifstream is(o.config_file);
    if (!is) throw usage_error("config file \"" + o.config_file + "\" cannot be read");
    std::string line;
    for (int n = 1; std::getline(is, line); ++n) {
      line = trim(line.substr(0, line.find('#')));
      if (line.empty()) continue;
      const auto eq = line.find('=');
      if (eq == std::string::npos)
        throw usage_error("config file " + o.config_file + ":" + std::to_string(n) +
                          ": expected key = value, got \"" + line + "\"");
      apply(trim(line.substr(0, eq)), trim(line.substr(eq + 1)), o.config_file + ":" + std::to_string(n));
    }
  }
  for (const auto& s : o.sets) {
    const auto eq = s.find('=');
    if (eq == std::string::npos) throw usage_error("--set " + s + ": expected key=value");
    apply(trim(s.substr(0, eq)), trim(s.substr(eq + 1)), "--set " + s);
  }
  if (o.rollouts) apply("rollouts", std::to_string(*o.rollouts), "--rollouts");
  if (o.grad_steps) apply("grad_steps_per_rollout", std::to_string(*o.grad_steps), "--grad-steps");
  if (o.checkpoint_every < 1)
    throw usage_error("--checkpoint-every = " + std::to_string(o.checkpoint_every) + " must be at least 1");
  return cfg;
}

std::string resolved_text(const options& o, const lans::sac::train_config& cfg) {
  std::ostringstream os;
  os << "env = " << o.env << "\nmethod = " << o.method << "\nseed = " << o.seed << "\nrenewal = " << o.renewal
     << "\n"
     << cfg.to_string();
  return os.str();
}

const char* csv_header =
    "env_frames,learning_frames,grad_steps,rollouts,eval_return_mean,eval_return_std,critic_loss,actor_loss,"
    "alpha,"
    "wall_time_s\n";

std::string csv_row(const lans::sac::eval_record& e) {
  char buf[512];
  std::snprintf(buf, sizeof buf, "%lld,%lld,%lld,%lld,%.9g,%.9g,%.9g,%.9g,%.9g,%.3f\n",
                static_cast<long long>(e.env_frames), static_cast<long long>(e.learning_frames),
                static_cast<long long>(e.grad_steps), static_cast<long long>(e.rollouts), e.return_mean,
                e.return_std, e.critic_loss, e.actor_loss, e.alpha, e.wall_time);
  return buf;
}

class progress {
 public:
  progress(bool quiet, std::int64_t total) : tty_(!quiet && isatty(2)), quiet_(quiet), total_(total) {}
  void update(std::int64_t done, double last_return) {
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double rate = (done - first_) / std::max(el, 1e-9);
    const double eta = rate > 0 ? (total_ - done) / rate : 0.0;
    if (tty_) {
      const int width = 30;
      const int fill = total_ > 0 ? static_cast<int>(width * done / total_) : width;
      std::fprintf(stderr, "\r[%s%s] %lld/%lld rollouts  %.2f/s  ETA %4.0fs  last eval %.2f ",
                   std::string(static_cast<std::size_t>(fill), '#').c_str(),
                   std::string(static_cast<std::size_t>(width - fill), '.').c_str(),
                   static_cast<long long>(done), static_cast<long long>(total_), rate, eta, last_return);
      if (done >= total_) std::fprintf(stderr, "\n");
    }
  }
  void log(const lans::sac::eval_record& e) {
    if (tty_ || quiet_) return;
    std::fprintf(stderr, "rollout %lld/%lld  grad steps %lld  eval return %.2f ± %.2f  alpha %.3f  %.1fs\n",
                 static_cast<long long>(e.rollouts), static_cast<long long>(total_),
                 static_cast<long long>(e.grad_steps), e.return_mean, e.return_std, e.alpha, e.wall_time);
  }
  void start_from(std::int64_t done) { first_ = done; }

 private:
  bool tty_, quiet_;
  std::int64_t total_, first_ = 0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

void print_summary(const fs::path& csv) {
  std::istringstream in(lans_train::read_file(csv));
  std::string line;
  std::getline(in, line);
  std::vector<std::pair<long long, double>> curve;
  std::vector<double> sds;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string x; std::getline(ls, x, ',');) f.push_back(x);
    if (f.size() < 6) continue;
    curve.emplace_back(std::stoll(f[2]), std::stod(f[4]));
    sds.push_back(std::stod(f[5]));
  }
  if (curve.empty()) return;
  std::printf("\nlearning curve (evaluation return, deterministic policy, no reward scaling):\n");
  std::printf("  %10s  %12s\n", "grad steps", "return");
  const std::size_t stride = std::max<std::size_t>(1, curve.size() / 12);
  for (std::size_t i = 0; i < curve.size(); i += stride)
    std::printf("  %10lld  %8.2f ± %.2f\n", curve[i].first, curve[i].second, sds[i]);
  if ((curve.size() - 1) % stride != 0)
    std::printf("  %10lld  %8.2f ± %.2f\n", curve.back().first, curve.back().second, sds.back());
  const auto best =
      std::max_element(curve.begin(), curve.end(), [](auto& a, auto& b) { return a.second < b.second; });
  std::printf("untrained %.2f -> final %.2f (best %.2f at %lld gradient steps)\n", curve.front().second,
              curve.back().second, best->second, best->first);
}

// Restores a trainer from checkpoint.bin; returns the metrics rows written when it was taken.
template <class Trainer>
std::int64_t load_checkpoint(Trainer& tr, const fs::path& ckpt) {
  std::istringstream is(lans_train::unframe_checkpoint(ckpt));
  std::int64_t rows = 0;
  is.read(reinterpret_cast<char*>(&rows), sizeof rows);
  tr.load(is);
  return rows;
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
int train(options o, Task task) {
  const auto cfg = resolve_config<Spec>(o);
  const auto noise = lans::make_noise(o.method, cfg.lans_c, cfg.dae_nu, cfg.gauss_sigma);
  using amdp_t = lans::async_env<Task, lans::renewal::any_process>;
  amdp_t amdp = make_amdp(std::move(task), o.renewal);
  const fs::path dir = o.out;
  const std::string resolved = resolved_text(o, cfg);
  const fs::path ckpt = dir / "checkpoint.bin", csv = dir / "metrics.csv", conf = dir / "config.txt";
  const bool resume = fs::exists(ckpt);
  if (resume) {
    const std::string stored = fs::exists(conf) ? lans_train::read_file(conf) : std::string();
    if (stored != resolved)
      throw usage_error("run directory " + dir.string() +
                        " holds a run with another configuration; use a new --out (stored:\n" + stored + ")");
  } else if (fs::exists(dir) && !fs::is_empty(dir)) {
    throw usage_error("run directory " + dir.string() +
                      " is not empty and holds no checkpoint; refusing to overwrite it");
  }

  lans::sac::trainer<amdp_t, lans::any_noise, Spec> tr(amdp, amdp, noise, cfg, o.seed);
  std::int64_t rows = 0;
  if (resume) {
    rows = load_checkpoint(tr, ckpt);
    lans_train::truncate_csv(csv, rows);
    std::fprintf(stderr, "resuming %s at rollout %lld (%lld gradient steps)\n", dir.string().c_str(),
                 static_cast<long long>(tr.rollouts()), static_cast<long long>(tr.grad_steps()));
  } else {
    fs::create_directories(dir);
    lans_train::write_atomically(conf, resolved);
    lans_train::write_atomically(csv, csv_header);
  }
  std::printf("lans-train: env %s, method %s (%s), seed %llu, omega %.5f, %d rollouts x %d gradient steps\n",
              o.env.c_str(), o.method.c_str(), std::string(tr.noise().method()).c_str(),
              static_cast<unsigned long long>(o.seed), amdp.omega(), cfg.rollouts,
              cfg.grad_steps_per_rollout);
  std::fflush(stdout);

  auto checkpoint = [&] {
    std::ostringstream os;
    os.write(reinterpret_cast<const char*>(&rows), sizeof rows);
    tr.save(os);
    lans_train::write_atomically(ckpt, lans_train::frame_checkpoint(os.str()));
  };
  progress bar(o.quiet, cfg.rollouts);
  bar.start_from(tr.rollouts());
  double last = std::nan("");
  while (!tr.done()) {
    const auto evals = tr.run_rollout();
    if (!evals.empty()) {
      std::ofstream os(csv, std::ios::app);
      for (const auto& e : evals) {
        os << csv_row(e);
        bar.log(e);
        last = e.return_mean;
        ++rows;
      }
    }
    if (tr.rollouts() % o.checkpoint_every == 0 || tr.done()) checkpoint();
    bar.update(tr.rollouts(), last);
  }
  print_summary(csv);
  std::printf("run directory: %s (config.txt, metrics.csv, checkpoint.bin)\n", dir.string().c_str());
  return 0;
}

// Loads the run's checkpoint, records `observations` steps of the deterministic policy on the target,
// then reports the curvature (Sec. 5.3) and/or both sides of Prop. 2 (one-step LANS noise, c = lans_c).
template <class Spec, class Task>
int diagnose(options o, const diagnose_options& d, Task task) {
  const auto cfg = resolve_config<Spec>(o);
  const auto noise = lans::make_noise(o.method, cfg.lans_c, cfg.dae_nu, cfg.gauss_sigma);
  using amdp_t = lans::async_env<Task, lans::renewal::any_process>;
  amdp_t amdp = make_amdp(std::move(task), o.renewal);
  const fs::path dir = o.out, ckpt = dir / "checkpoint.bin";
  if (!fs::exists(ckpt))
    throw usage_error("run directory " + dir.string() + " has no checkpoint.bin to diagnose");
  if (d.observations < 1)
    throw usage_error("--observations = " + std::to_string(d.observations) + " must be at least 1");
  if (d.what != "curvature" && d.what != "prop2" && d.what != "both")
    throw usage_error("--what = \"" + d.what + "\" is unknown; known: curvature, prop2, both");
  if (d.coords != "values" && d.coords != "all")
    throw usage_error("--coords = \"" + d.coords + "\" is unknown; known: values, all");
  lans::sac::trainer<amdp_t, lans::any_noise, Spec> tr(amdp, amdp, noise, cfg, o.seed);
  load_checkpoint(tr, ckpt);
  const auto& pi = tr.learner().actor();
  using T = float;
  std::vector<lans::analysis::policy_sample<T>> samples;
  std::vector<lans::nn::vector<T>> masked;
  lans::rng g(d.seed);
  auto st = pi.make_step_state();
  lans::nn::matrix<T> x(amdp_t::input_dim, 1);
  while (static_cast<int>(samples.size()) < d.observations) {
    auto prev = amdp.reset(g);
    st.reset();
    x.col(0) = lans::analysis::network_input(amdp, prev).template cast<T>();
    auto a = pi.act_deterministic(x, st).col(0).eval();
    for (int t = 1; t < cfg.max_rollout_frames && static_cast<int>(samples.size()) < d.observations; ++t) {
      const auto r = amdp.step(lans::sac::to_env_action(a, amdp));
      x.col(0) = lans::analysis::network_input(amdp, r.observation).template cast<T>();
      samples.push_back(lans::analysis::capture(x, st));
      masked.push_back(lans::analysis::masked_input(amdp, prev, r.observation).template cast<T>());
      a = pi.act_deterministic(x, st).col(0).eval();
      prev = r.observation;
      if (r.terminated || r.truncated) break;
    }
  }
  std::ostringstream report;
  report << "diagnostics of " << dir.string() << " (rollout " << tr.rollouts() << ", " << tr.grad_steps()
         << " gradient steps), " << samples.size() << " observations of the deterministic policy\n";
  if (d.what != "prop2") {
    lans::analysis::curvature_options co;
    if (d.coords == "values")
      for (int i = 0; i < amdp_t::state_dim; ++i) co.coords.push_back(i);
    const double h = d.h > 0 ? d.h : lans::analysis::default_hessian_step<T>();
    const auto c = lans::analysis::policy_curvature(pi, samples, h, co);
    report << "curvature (Sec. 5.3): mean ||Hessian of tanh(mu) w.r.t. the " << d.coords
           << "||_F = " << c.mean << " (std " << c.stddev << ", stderr " << c.stderr_mean << ", h = " << h
           << ")\n";
  }
  if (d.what != "curvature") {
    lans::analysis::penalty_options po;
    po.samples = d.samples;
    const auto p = lans::analysis::lans_step_penalty(pi, samples, masked, cfg.lans_c,
                                                     lans::analysis::channel_groups(amdp), g, po);
    report << "Prop. 2 (one-step LANS noise, c = " << cfg.lans_c << "): Var[pi(o*)] = " << p.variance << " ± "
           << p.variance_stderr << ", tr(J Sigma_G J^T) = " << p.trace_model << " (model), "
           << p.trace_sampled << " (sampled covariance); ratio " << p.ratio_model() << "\n";
  }
  std::printf("%s", report.str().c_str());
  lans_train::write_atomically(dir / "diagnostics.txt", report.str());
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

}  // namespace

int main(int argc, char** argv) {
  // Two-core work is split per network (lans::nn), not inside Eigen's GEMMs; see nn.hpp.
  lans::nn::use_network_level_threading();
  lans::nn::keep_freed_memory();
  CLI::App app{"lans-train: LANS and its baselines (Algorithm 1) on asynchronous environments"};
  options o;
  app.add_option(
      "--env", o.env,
      "environment: point-mass, async-halfcheetah, async-hopper, async-walker2d, async-ant, async-reacher");
  app.add_option("--method", o.method, "lans | gru_sac | dae | gauss");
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
  diagnose_options dopt;
  std::string run;
  auto* diag = app.add_subcommand("diagnose", "curvature (Sec. 5.3) and Prop. 2 of a saved policy");
  diag->add_option("--run", run, "run directory with config.txt and checkpoint.bin")->required();
  diag->add_option("--what", dopt.what, "curvature | prop2 | both");
  diag->add_option("--observations", dopt.observations, "recorded observations (Sec. 5.3: 1000)");
  diag->add_option("--h", dopt.h, "finite-difference step (default: the actor scalar's)");
  diag->add_option("--coords", dopt.coords, "values (the imputed readings) | all (the whole input)");
  diag->add_option("--samples", dopt.samples, "Monte-Carlo draws per observation for Prop. 2");
  diag->add_option("--seed", dopt.seed, "seed of the evaluation episodes and noise draws");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (diag->parsed()) {
      // The run's own resolved configuration selects the environment, spec and networks.
      o = options{};
      o.out = run;
      o.config_file = (fs::path(run) / "config.txt").string();
      if (!fs::exists(o.config_file)) throw usage_error("run directory " + run + " has no config.txt");
      std::istringstream cfg(lans_train::read_file(o.config_file));
      for (std::string line; std::getline(cfg, line);)
        if (line.rfind("env = ", 0) == 0) o.env = trim(line.substr(6));
      return with_env(o, [&](auto spec, auto task) {
        return diagnose<typename decltype(spec)::type>(o, dopt, std::move(task));
      });
    }
    if (o.out.empty()) throw usage_error("--out is required (the run directory)");
    return with_env(
        o, [&](auto spec, auto task) { return train<typename decltype(spec)::type>(o, std::move(task)); });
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
