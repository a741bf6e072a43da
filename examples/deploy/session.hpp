// The deploy session: its options, part (c), the policy run live on the rig through
// lans::deploy::stream_observer and controller beside its return in simulation, and the whole session
// on one plant, (a) and (b) of measure.hpp then (c): on the point mass with a policy trained here or
// loaded, or on a lans-train run's MuJoCo task with the run's policy.
#pragma once

#include <lans/acting/encoded_policy.hpp>
#include <lans/acting/evaluate.hpp>
#include <lans/amdp/async_env.hpp>
#include <lans/core/random.hpp>
#include <lans/core/summary.hpp>
#include <lans/noise/any_noise.hpp>
#include <lans/noise/noise_config.hpp>
#include <lans/policy/policy.hpp>
#include <lans/sac/sac_spec.hpp>
#include <lans/sac/trainer.hpp>

#ifdef LANS_DEPLOY_WITH_MUJOCO
#include <lans_mujoco/tasks.hpp>
#endif

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "measure.hpp"
#include "plant.hpp"
#include "rig.hpp"
#include "trained_run.hpp"

namespace deploy_example {

struct options {
  double measure_s = 20;
  int episodes = 10;
  int sim_episodes = 100;
  int rollouts = 60;  // small_spec's schedule: the point mass learns in about a minute
  int grad_steps = 50;
  int episode_steps = 0;  // a MuJoCo run's live episodes; 0: the run's max_rollout_frames
  std::string run, save, out = "deploy-out";
  std::uint64_t seed = 1;
  bool quick = false;
};

// p-quantile (nearest rank) of `v`, which it sorts.
inline double quantile(std::vector<std::int64_t>& v, double p) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const auto k = static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size())));
  return static_cast<double>(v[std::min(v.size(), std::max<std::size_t>(k, 1)) - 1]);
}

// (c) The live run: the policy through the observer and the controller, episodes of the setup's
// length in acting ticks, each preceded by a reset tick.
template <class Setup>
int run_live(const Setup& setup, const options& o, typename Setup::controller_type& ctrl,
             const typename Setup::amdp_type& amdp) {
  const std::int64_t period_ns = setup.period_ns;
  const int episode_steps = setup.episode_steps, nw = setup.name_width();
  typename Setup::observer_type obs;
  const int ticks = 1 + (episode_steps + 1) * o.episodes;
  rig<Setup> r(setup, ticks, o.episodes, o.seed + 2, &obs);
  std::vector<std::int64_t> latency, wake;
  latency.reserve(static_cast<std::size_t>(ticks));
  wake.reserve(static_cast<std::size_t>(ticks));
  std::printf("    live: %d episodes (%d ticks, %.1f s) through stream_observer and controller\n", o.episodes,
              ticks, ticks * 1e-9 * static_cast<double>(period_ns));
  std::fflush(stdout);
  int tick_errors = 0;
  r.run([&](int j, std::int64_t t) {
    const auto woke = clock_type::now();
    const int pos = j % (episode_steps + 1), episode = j / (episode_steps + 1);
    try {
      if (pos == 0) {
        // o_T of the episode before closes here (not acted on, as in evaluate); the next one starts.
        obs.tick(t);
        r.post({j, episode, {}});  // after the last episode too: the plant then stops stepping
        obs.reset();
        ctrl.reset();
      } else {
        const auto u = ctrl.step(obs, t);
        const auto done = clock_type::now();
        typename rig<Setup>::slot_type::command c{j, episode, {}};
        for (int k = 0; k < Setup::action_dim; ++k)
          c.action[static_cast<std::size_t>(k)] = static_cast<double>(u[k]);
        r.post(c);
        latency.push_back(std::chrono::duration_cast<std::chrono::nanoseconds>(done - woke).count());
      }
    } catch (const std::invalid_argument&) {
      ++tick_errors;  // a tick not after the previous one: cannot happen on this clock, but is counted
    }
    wake.push_back(std::chrono::duration_cast<std::chrono::nanoseconds>(woke - r.start()).count() - t);
  });

  lans::rng g(o.seed + 3);
  typename Setup::amdp_type sim = amdp;
  const lans::encoded_policy policy(ctrl.actor(), ctrl.encoding());
  const auto res = lans::evaluate(policy, sim, o.sim_episodes, episode_steps, g);
  const auto& live = r.returns();
  const auto [min_steps, max_steps] = std::minmax_element(r.plant_steps().begin(), r.plant_steps().end());
  const lans::sample_summary live_stats = lans::summarize(live);
  std::printf(
      "    return: live %.2f (stderr %.2f, %d episodes); simulated on the fitted AMDP %.2f (stderr %.2f, %d "
      "episodes)\n",
      live_stats.mean, live_stats.stderr_mean, o.episodes, res.mean, res.stderr_mean, res.episodes);
  std::printf("    live returns by episode:");
  for (std::size_t e = 0; e < live.size() && e < 20; ++e) std::printf(" %.1f", live[e]);
  std::printf("%s\n", live.size() > 20 ? " ..." : "");
  std::printf(
      "    plant: %d-%d steps per episode, %ld actions held (no new command by the plant's step), %ld "
      "commands late\n",
      *min_steps, *max_steps, r.held_actions(), r.late_commands());
  if (r.terminations() > 0)
    std::printf("    plant: %ld episodes terminated early (the plant then stood still until the reset)\n",
                r.terminations());
  std::printf("    %-*s %8s %6s %9s %5s %13s %11s %7s\n", nw, "chan", "accepted", "reads", "collapsed",
              "late", "stale (shown)", "overwritten", "refused");
  long refused = 0;
  for (int i = 0; i < Setup::n_channels; ++i) {
    const auto c = obs.counters(i);
    const auto& log = r.log()[static_cast<std::size_t>(i)];
    // A step shows its channel's latest reading; a stale one before it in the step is collapsed.
    std::size_t stale = 0, shown = 0;
    for (std::size_t k = 0; k < log.size(); ++k) {
      stale += log[k].stale ? 1 : 0;
      const bool last_of_step = k + 1 == log.size() || (log[k + 1].t + period_ns - 1) / period_ns !=
                                                           (log[k].t + period_ns - 1) / period_ns;
      shown += log[k].stale && last_of_step ? 1 : 0;
    }
    char st[32];
    std::snprintf(st, sizeof st, "%zu (%zu)", stale, shown);
    refused += static_cast<long>(r.refused(i));
    std::printf("    %-*s %8llu %6llu %9llu %5llu %13s %11llu %7llu\n", nw,
                setup.sensors[static_cast<std::size_t>(i)].name.c_str(),
                static_cast<unsigned long long>(c.accepted), static_cast<unsigned long long>(c.reads),
                static_cast<unsigned long long>(c.collapsed), static_cast<unsigned long long>(c.late), st,
                static_cast<unsigned long long>(c.overwritten),
                static_cast<unsigned long long>(r.refused(i)));
  }
  std::printf(
      "    (stale: taken after a tick but before the plant's step, so showing the step before; shown: the\n"
      "    latest of its step, so the observation's)\n");
  const std::size_t acted = latency.size();
  std::printf(
      "    tick + act: p50 %.1f us, p99 %.1f us, max %.1f us over %zu ticks; control wake-up delay: p50 %.0f "
      "us, p99 %.0f us\n",
      quantile(latency, 0.5) * 1e-3, quantile(latency, 0.99) * 1e-3, quantile(latency, 1.0) * 1e-3, acted,
      quantile(wake, 0.5) * 1e-3, quantile(wake, 0.99) * 1e-3);
  return refused == 0 && tick_errors == 0 ? 0 : 1;
}

// The whole session on one plant: (a), (b), then `make_controller(amdp)` prints its line of (c) and
// gives the policy, which runs live.
template <class Setup, class MakeController>
int session(const Setup& setup, const options& o, MakeController&& make_controller) {
  std::printf("%s\n\n", setup.title.c_str());
  const fs::path csv = measure(setup, o.measure_s, o.seed, o.out);
  typename Setup::amdp_type amdp = fit_laws(setup, csv, o.measure_s);
  std::printf("\n(c) ");
  typename Setup::controller_type ctrl = make_controller(amdp);
  return run_live(setup, o, ctrl, amdp);
}

// The session on the point mass, with a policy trained on the fitted AMDP (saved with --save) or the
// policy file of --run.
inline int run_point_mass(const options& o) {
  using setup_t = point_mass_setup;
  using amdp_t = setup_t::amdp_type;
  using spec_t = setup_t::spec_type;
  using controller_t = setup_t::controller_type;
  const setup_t setup = make_point_mass_setup();
  return session(setup, o, [&](const amdp_t& amdp) {
    if (!o.run.empty()) {
      std::printf("policy loaded from %s\n", lans::policy_file_of(o.run).string().c_str());
      return controller_t::load(o.run, amdp);
    }
    auto cfg = lans::sac::train_config::from_spec<spec_t>();
    cfg.rollouts = o.rollouts;
    cfg.grad_steps_per_rollout = o.grad_steps;
    std::printf("training LANS on the fitted AMDP (omega %.4f): %d rollouts x %d gradient steps ... ",
                amdp.omega(), o.rollouts, o.grad_steps);
    std::fflush(stdout);
    const auto t0 = clock_type::now();
    lans::sac::trainer<amdp_t, lans::any_noise, spec_t> tr(amdp, amdp, lans::make_noise(lans::noise_config{}),
                                                           cfg, o.seed);
    double last = std::nan("");
    while (!tr.done())
      for (const auto& e : tr.run_rollout()) last = e.return_mean;
    std::printf("%.0f s, last evaluation return %.2f\n",
                std::chrono::duration<double>(clock_type::now() - t0).count(), last);
    if (!o.save.empty()) {
      lans::saved_policy<setup_t::actor_type> p(tr.learner().actor(), tr.learner().layout());
      p.set_action_box(amdp.action_low(), amdp.action_high());
      // The laws are the fitted ones, not a renewal string of lans-train's: only the task is named.
      p.set_source(
          "# trained by the deploy example on the renewal laws fitted from its sensor log\nenv = "
          "point-mass\n");
      lans::save_policy(o.save, p);
      std::printf("    saved to %s (deploy --run %s uses it)\n", o.save.c_str(), o.save.c_str());
    }
    return controller_t(tr.policy(), amdp);
  });
}

#ifdef LANS_DEPLOY_WITH_MUJOCO
// A lans-train run on MuJoCo task `Task`: the plant is the task (make_mujoco_setup), its episodes the
// run's max_rollout_frames within the task's time limit (--episode-steps, or at most 100 with --quick),
// the policy the run's checkpoint or policy file (the paper's networks, as lans-train trains them).
template <class Task>
int run_mujoco(const options& o, const run_info& run) {
  using setup_t = plant_setup<Task, mujoco_spec>;
  using amdp_t = typename setup_t::amdp_type;
  using controller_t = typename setup_t::controller_type;
  const auto laws = lans_mujoco::channel_renewals<Task>(run.settings.renewal);
  setup_t s = make_mujoco_setup<Task>(laws, run.settings.env, run.origin);
  const int limit = s.episode_steps;
  const int frames = std::min(run.max_rollout_frames, limit);
  s.episode_steps = o.episode_steps > 0 ? std::min(o.episode_steps, limit)
                    : o.quick           ? std::min(frames, 100)
                                        : frames;
  double trained_omega = 0;
  for (const auto& law : laws) trained_omega += law.rate() / setup_t::n_channels;
  // The checkpoint is loaded before anything runs, so that one this build cannot read (corrupt, of an
  // older lans, of another shape) is refused at once; the fitted AMDP has the same shape and bounds.
  const fs::path dir = run.policy;
  const controller_t loaded =
      controller_t::load(dir, amdp_t(Task{}, laws, lans::async_options{lans::episode_start::stationary}));
  return session(s, o, [&](const amdp_t& amdp) {
    std::printf("policy loaded from %s (env %s, trained on renewal \"%s\", omega %.4f; fitted omega %.4f)\n",
                dir.string().c_str(), run.settings.env.c_str(), run.settings.renewal.c_str(), trained_omega,
                amdp.omega());
    return loaded;
  });
}
#endif

// A lans-train run on a MuJoCo task that refuse_unrunnable() accepted.
inline int run_lans_train_run(const options& o, const run_info& run) {
#ifdef LANS_DEPLOY_WITH_MUJOCO
  return lans_mujoco::with_task(run.settings.env,
                                [&](auto t) { return run_mujoco<typename decltype(t)::type>(o, run); });
#else
  (void)o;
  throw std::logic_error("deploy: " + run.settings.env + " needs MuJoCo");
#endif
}

}  // namespace deploy_example
