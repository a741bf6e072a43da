// The plants the deploy example runs, as setups of the rig (rig.hpp): plant_setup, a plant with its
// sensors, control period and episodes and the types that act on it; the point mass seen by three
// sensors; and, with MuJoCo, a lans-train run's task with one sensor per channel drawing its intervals
// from the run's law for that channel. The MuJoCo task names and spec are known in every build, so that
// a MuJoCo run is refused for what it is where MuJoCo is missing.
#pragma once

#include <lans/amdp/async_env.hpp>
#include <lans/deploy/deploy.hpp>
#include <lans/env/point_mass.hpp>
#include <lans/renewal/any_process.hpp>
#include <lans/sac/agent.hpp>
#include <lans/sac/presets.hpp>
#include <lans/space/signaled_space.hpp>

#include <lans_mujoco/task_names.hpp>
#ifdef LANS_DEPLOY_WITH_MUJOCO
#include <lans_mujoco/tasks.hpp>
#endif

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "rig.hpp"

namespace deploy_example {

// The point mass seen by three sensors: the plant and the flat state [x, v, g] of lans::point_mass, its
// channels split so that position, velocity and goal each come from their own sensor.
struct sensed_point_mass : lans::point_mass<double> {
  using space_type = lans::signaled_space<1, 1, 1>;
  using point_mass::point_mass;
};

// A plant with its sensors, control period and episodes, and the types that act on it: what the rig,
// the fit and the live run are generic over. `Spec` is the networks' (small_spec for the point mass,
// the paper's default_spec for a lans-train MuJoCo run).
template <class Plant, class Spec>
struct plant_setup {
  using plant_type = Plant;
  using amdp_type = lans::async_env<Plant, lans::renewal::any_process>;
  using spec_type = Spec;
  using actor_type = typename lans::sac::agent<Spec>::actor_type;
  using controller_type = lans::deploy::controller<amdp_type, actor_type>;
  using space_type = typename amdp_type::space_type;
  using observer_type = lans::deploy::stream_observer<space_type, amdp_type::action_dim, amdp_type::history>;
  static constexpr int n_channels = amdp_type::n_channels;
  static constexpr int action_dim = amdp_type::action_dim;
  // The widest channel: a reading's values, and the CSV's value columns.
  static constexpr int width = *std::max_element(space_type::dims.begin(), space_type::dims.end());

  std::string title;  // the program's first line
  std::int64_t period_ns;
  // The plant steps this long after each tick: the time the controller has to deliver its action.
  std::int64_t plant_lag_ns;
  int episode_steps;
  std::vector<sensor_spec> sensors;  // one per channel, in the space's order
  // The plant with episodes of at most `max_steps` (the rig's never truncates: its episodes are the
  // control loop's).
  std::function<Plant(int max_steps)> make_plant;
  // The box of the measurement's random actions.
  std::array<double, action_dim> random_low, random_high;

  // The width of the channel column of the tables (at least 5, the point mass's).
  [[nodiscard]] int name_width() const {
    int w = 5;
    for (const auto& s : sensors) w = std::max(w, static_cast<int>(s.name.size()));
    return w;
  }

  // λ the threads are asked for over `seconds`: the fraction of control steps that hold a reading.
  [[nodiscard]] double requested_rate(const sensor_spec& s, double seconds) const {
    if (s.law) return s.law->rate();
    const double per_step = std::min(1.0, s.hz * 1e-9 * static_cast<double>(period_ns));
    return per_step * (s.blind_spells ? 1.0 - blind_share(seconds) : 1.0);
  }
};

// The default plant: the point mass, control at 50 Hz, three sensors.
using point_mass_setup = plant_setup<sensed_point_mass, lans::sac::small_spec>;
static_assert(RigSetup<point_mass_setup>);

inline point_mass_setup make_point_mass_setup() {
  point_mass_setup s;
  s.title = "lans deploy example: a point mass, control at 50 Hz, three sensor threads, real clocks";
  s.period_ns = 20'000'000;
  s.plant_lag_ns = 2'000'000;
  s.episode_steps = 100;  // the point mass's episode
  s.sensors = {
      {"x", 100.0, 1'300'000, false},
      {"v", 30.0, 4'100'000, false},
      {"goal", 5.0, 7'900'000, true},
  };
  s.make_plant = [](int max_steps) { return sensed_point_mass(max_steps); };
  s.random_low = {-1.0};
  s.random_high = {1.0};
  return s;
}

// The spec lans-train trains the MuJoCo tasks with: a MuJoCo run's networks and learner settings.
using mujoco_spec = lans::sac::default_spec;

// Whether `env` is one of the MuJoCo tasks lans-train trains (its `env` choices), known here also in a
// build without MuJoCo (lans_mujoco/task_names.hpp), so that such a run is refused for what it is.
inline bool is_mujoco_env(std::string_view env) {
  return std::ranges::find(lans_mujoco::task_names, env) != lans_mujoco::task_names.end();
}

#ifdef LANS_DEPLOY_WITH_MUJOCO
// MuJoCo task `Task` as a plant: ticked at its own step (timestep x frame skip), one sensor thread per
// channel drawing its intervals from `laws` (the run's, in the task's channel order), episodes of the
// task's time limit. `env` and `origin` (the run as --run gave it) name the run in the title.
template <class Task>
plant_setup<Task, mujoco_spec> make_mujoco_setup(
    const std::array<lans::renewal::any_process, static_cast<std::size_t>(Task::space_type::n_channels)>&
        laws,
    const std::string& env, const std::string& origin) {
  using setup_t = plant_setup<Task, mujoco_spec>;
  const Task probe;
  setup_t s;
  s.period_ns = std::llround(probe.dt() * 1e9);
  s.plant_lag_ns = std::min<std::int64_t>(2'000'000, s.period_ns / 4);
  s.episode_steps = probe.max_episode_steps();
  for (int i = 0; i < setup_t::n_channels; ++i) {
    const auto& law = laws[static_cast<std::size_t>(i)];
    s.sensors.push_back({std::string(Task::channel_names[static_cast<std::size_t>(i)]),
                         law.rate() / (1e-9 * static_cast<double>(s.period_ns)), 0, false, law});
  }
  s.make_plant = [](int) { return Task{}; };
  for (int k = 0; k < setup_t::action_dim; ++k) {
    // An unbounded actuator is driven in [-1, 1].
    const double lo = probe.action_low()[k], hi = probe.action_high()[k];
    s.random_low[static_cast<std::size_t>(k)] = std::isfinite(lo) ? lo : -1.0;
    s.random_high[static_cast<std::size_t>(k)] = std::isfinite(hi) ? hi : 1.0;
  }
  char title[256];
  std::snprintf(title, sizeof title,
                "lans deploy example: %s from the lans-train run %s, control at %.4g Hz (the task's step, "
                "%g s x %d frames), %d sensor threads, real clocks",
                env.c_str(), origin.c_str(), 1e9 / static_cast<double>(s.period_ns),
                probe.sim().model()->opt.timestep, probe.frame_skip(), setup_t::n_channels);
  s.title = title;
  static_assert(RigSetup<setup_t>);
  return s;
}
#endif

}  // namespace deploy_example
