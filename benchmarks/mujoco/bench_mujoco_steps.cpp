// Environment steps per second of each MuJoCo task, raw and wrapped asynchronously (paper renewal).
//
// Both variants step the same task with the same pre-drawn uniform actions and reset on episode end,
// so their ratio is the wrapper's overhead. `run_mujoco_speed.sh` sets these beside mujoco-testspeed.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <vector>

#include "lans_mujoco/tasks.hpp"

namespace lm = lans_mujoco;

namespace {

template <class Task>
std::vector<typename Task::action_type> random_actions(int n) {
  lans::rng g(1);
  std::vector<typename Task::action_type> a(static_cast<std::size_t>(n));
  for (auto& x : a)
    for (int i = 0; i < Task::action_dim; ++i) x[i] = lans::random::uniform(g, -1.0, 1.0);
  return a;
}

constexpr int n_actions = 4096;

template <class Task>
void bm_raw(benchmark::State& state) {
  Task env;
  lans::rng g(2);
  const auto actions = random_actions<Task>(n_actions);
  // async_env::reset takes one draw for its renewal stream before resetting the task; taking it here
  // too gives both variants the same episodes, so their times compare like for like.
  auto reset = [&] {
    (void)g();
    env.reset(g);
  };
  reset();
  std::size_t k = 0;
  for (auto _ : state) {
    auto r = env.step(actions[k++ % n_actions]);
    benchmark::DoNotOptimize(r);
    if (r.terminated || r.truncated) reset();
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["physics_steps/s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * env.frame_skip(), benchmark::Counter::kIsRate);
}

template <class Task>
void bm_async(benchmark::State& state) {
  auto w = lm::make_paper_async<Task>();
  lans::rng g(2);
  const auto actions = random_actions<Task>(n_actions);
  w.reset(g);
  std::size_t k = 0;
  for (auto _ : state) {
    auto r = w.step(actions[k++ % n_actions]);
    benchmark::DoNotOptimize(r);
    if (r.terminated || r.truncated) w.reset(g);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["physics_steps/s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * w.env().frame_skip(), benchmark::Counter::kIsRate);
}

// An environment with a task's spaces that does no physics: wrapping it isolates the wrapper's own
// per-step cost (renewal draws, imputation, observation copy), a contention-robust overhead estimate.
template <class Task>
struct null_env {
  using scalar_type = double;
  using space_type = typename Task::space_type;
  using state_type = typename Task::state_type;
  using action_type = typename Task::action_type;
  static constexpr int action_dim = Task::action_dim;
  state_type s = state_type::Constant(0.5);
  int t = 0;
  state_type reset(lans::rng&) {
    t = 0;
    return s;
  }
  lans::step_result<double, space_type::dim> step(const action_type& a) {
    s[0] += 1e-9 * a[0];  // depends on the action so nothing is hoisted
    return {s, 0.0, false, ++t >= 1000};
  }
  action_type action_low() const { return action_type::Constant(-1.0); }
  action_type action_high() const { return action_type::Constant(1.0); }
};

template <class Task>
void bm_wrapper_only(benchmark::State& state) {
  lans::async_env<null_env<Task>, lans::renewal::discrete_gamma> w(null_env<Task>{}, lm::default_renewal());
  lans::rng g(2);
  const auto actions = random_actions<Task>(n_actions);
  w.reset(g);
  std::size_t k = 0;
  for (auto _ : state) {
    auto r = w.step(actions[k++ % n_actions]);
    benchmark::DoNotOptimize(r);
    if (r.truncated) w.reset(g);
  }
  state.SetItemsProcessed(state.iterations());
}

double min_of(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }

}  // namespace

// CPU time (single-threaded work) and the minimum over repetitions: both damp the effect of other
// processes sharing the cores.
#define LANS_MJ_BENCH(task)               \
  BENCHMARK(bm_raw<lm::task>)             \
      ->Name("raw/" #task)                \
      ->MinTime(0.5)                      \
      ->Repetitions(5)                    \
      ->ComputeStatistics("min", min_of); \
  BENCHMARK(bm_async<lm::task>)           \
      ->Name("async/" #task)              \
      ->MinTime(0.5)                      \
      ->Repetitions(5)                    \
      ->ComputeStatistics("min", min_of); \
  BENCHMARK(bm_wrapper_only<lm::task>)    \
      ->Name("wrapper_only/" #task)       \
      ->MinTime(0.2)                      \
      ->Repetitions(5)                    \
      ->ComputeStatistics("min", min_of)

LANS_MJ_BENCH(half_cheetah);
LANS_MJ_BENCH(hopper);
LANS_MJ_BENCH(walker2d);
LANS_MJ_BENCH(ant);
LANS_MJ_BENCH(ant_no_contact);
LANS_MJ_BENCH(reacher);

BENCHMARK_MAIN();
