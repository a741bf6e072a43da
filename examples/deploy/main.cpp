// A trained policy on a plant whose sensors deliver timestamped readings at their own rates, with real
// threads and real clocks (docs/deploy.md). One thread steps the plant in real time, sensor
// threads sample its state and publish a channel each, and the control loop ticks with sleep_until.
// By default the plant is lans::point_mass: the position at 100 Hz, the velocity at 30 Hz and the goal
// at 5 Hz, from a camera that is blind for 2 s of every 10; control at 50 Hz. With --run DIR of a
// lans-train run on a MuJoCo task (config.txt: env = async-halfcheetah, ...) the plant is that task,
// ticked at its own step (timestep x frame skip), with one sensor thread per channel of the task whose
// intervals are drawn from the run's law for that channel (docs/deploy.md). The program
//   (a) logs the readings to CSV while random actions drive the plant,
//   (b) fits every channel's renewal law from that log (lans::renewal::fit) and prints its rate and ω
//       with their intervals beside the rates the threads were asked for,
//   (c) trains LANS on the fitted AMDP (or loads --run DIR) and runs the policy live through
//       lans::deploy::stream_observer and controller, printing the live return beside the same policy's
//       return in simulation on the fitted AMDP, the late, collapsed and stale readings, and the
//       latency of tick + act.
//
//   deploy                 # ~2 minutes: 20 s of log, about a minute of training, 10 live episodes (20 s)
//   deploy --quick         # a smoke run of about 15 s (the ctest)
//   deploy --run FILE      # a policy saved by an earlier `deploy --save FILE`, or exported from a
//                          # lans-train run (`lans-train export-policy`; a MuJoCo task's needs MuJoCo)
//   deploy --run DIR       # a lans-train run directory on a MuJoCo task (built with MuJoCo only)
//
// Exit status: 0; 1 when the live run refused a reading; 2 for bad options or a run directory this
// program cannot run (unknown env, no checkpoint, a MuJoCo run in a build without MuJoCo); 3 for any
// other error.
//
// The program's parts: rig.hpp (the sensor rig: plant, sensor and control threads), plant.hpp (the
// point mass's and the MuJoCo tasks' setups of it), measure.hpp ((a) and (b)), trained_run.hpp (what
// --run names), session.hpp ((c) and the whole session); here the options and what runs.
#include <CLI/CLI.hpp>

#include <lans/nn/parallel.hpp>
#include <lans/nn/product_blocking.hpp>

#include <cstdio>
#include <exception>
#include <filesystem>
#include <optional>

#include "session.hpp"
#include "trained_run.hpp"

namespace fs = std::filesystem;
using deploy_example::options;
using deploy_example::run_info;

int main(int argc, char** argv) {
  lans::nn::use_network_level_threading_unless_omp_num_threads(2);
  lans::nn::pin_product_blocking();  // the numbers lans-train's evaluation gives, on any machine
  CLI::App app{"lans deploy example: sensor threads, a log, fitted laws, a policy run live"};
  options o;
  app.add_option("--measure", o.measure_s, "seconds of sensor log to fit the laws from");
  app.add_option("--episodes", o.episodes, "live episodes (2 s each for the point mass)");
  app.add_option("--sim-episodes", o.sim_episodes, "episodes of the simulated evaluation");
  app.add_option("--rollouts", o.rollouts, "training rollouts on the fitted AMDP");
  app.add_option("--grad-steps", o.grad_steps, "gradient steps per rollout");
  app.add_option("--run", o.run,
                 "use a policy instead of training: a file saved by an earlier --save FILE or exported by "
                 "lans-train export-policy, or a lans-train run directory on a MuJoCo task (its config.txt "
                 "names the env)");
  app.add_option("--save", o.save, "save the trained policy as a policy file, for --run");
  app.add_option(
      "--episode-steps", o.episode_steps,
      "a MuJoCo run's live and simulated episodes, in steps (default: the run's max_rollout_frames "
      "within the task's time limit; 100 at most with --quick)");
  app.add_option("--out", o.out, "directory of the sensor log (sensors.csv, replaced)");
  app.add_option("--seed", o.seed, "seed of the actions, the plant's resets and training");
  app.add_flag("--quick", o.quick,
               "a smoke run: 8 s of log, 3 rollouts x 5 gradient steps, 2 live episodes (unless given)");
  CLI11_PARSE(app, argc, argv);
  if (o.quick) {
    // The smoke run's budget, for what the command line leaves unset.
    if (app.count("--measure") == 0) o.measure_s = 8;
    if (app.count("--episodes") == 0) o.episodes = 2;
    if (app.count("--sim-episodes") == 0) o.sim_episodes = 20;
    if (app.count("--rollouts") == 0) o.rollouts = 3;
    if (app.count("--grad-steps") == 0) o.grad_steps = 5;
  }
  if (o.measure_s < 1 || o.episodes < 1 || o.sim_episodes < 1 || o.rollouts < 1 || o.grad_steps < 0) {
    std::fprintf(
        stderr,
        "deploy: --measure must be at least 1 s, --episodes, --sim-episodes, --rollouts at least 1\n");
    return 2;
  }
  if (!o.save.empty() && fs::exists(o.save)) {
    std::fprintf(stderr, "deploy: --save %s exists; refusing to overwrite it\n", o.save.c_str());
    return 2;
  }
  // A lans-train run on a MuJoCo task is checked before anything runs; the point mass's (a policy of
  // `deploy --save`, or a run whose config.txt names point-mass) goes on as ever.
  std::optional<run_info> run;
  if (!o.run.empty()) {
    try {
      run = deploy_example::read_run(o.run);
      if (run && run->settings.env == "point-mass") run.reset();
      if (run) deploy_example::refuse_unrunnable(*run);
    } catch (const std::exception& e) {  // a config.txt that cannot be read or parsed, or a run not for here
      std::fprintf(stderr, "deploy: %s\n", e.what());
      return 2;
    }
  }
  if (!run && app.count("--episode-steps") > 0) {
    std::fprintf(stderr,
                 "deploy: --episode-steps is for a lans-train run on a MuJoCo task (--run DIR); the "
                 "point mass's episodes are 100 steps\n");
    return 2;
  }
  if (o.episode_steps < 0 || (app.count("--episode-steps") > 0 && o.episode_steps < 1)) {
    std::fprintf(stderr, "deploy: --episode-steps must be at least 1\n");
    return 2;
  }
  try {
    return run ? deploy_example::run_lans_train_run(o, *run) : deploy_example::run_point_mass(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "deploy: %s\n", e.what());
    return 3;
  }
}
