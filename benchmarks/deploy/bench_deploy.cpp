// Latency of the deploy path on the HalfCheetah networks: stream_observer::tick then
// controller::act with the paper's App. B actor on async-halfcheetah's observation (17 values in 9
// channels, 6 actions, the last action in the input), one control step per iteration. Each iteration is
// timed by itself (manual time), so the counters give the p50 and p99 of single steps, and operator new
// and Eigen's malloc are counted inside the timed region (targets on a quiet machine: p50 ≤ 5 µs,
// p99 ≤ 10 µs, 0 allocations). MuJoCo is not needed: the readings come from a plant with HalfCheetah's
// channel layout read by the paper's renewal law, pushed before each tick from the same thread (the
// sensors' side, not timed).
//
// Allocations are counted by tests/support/allocation_counter.hpp (operator new and Eigen's malloc),
// included first, before Eigen.
#include "../../tests/support/allocation_counter.hpp"  // first: before Eigen

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <vector>

#include "lans/amdp/async_env.hpp"
#include "lans/deploy/deploy.hpp"
#include "lans/env/step_result.hpp"
#include "lans/renewal/discrete_gamma.hpp"
#include "lans/sac/agent.hpp"
#include "lans/space/signaled_space.hpp"
#include "ratio_main.hpp"

namespace {

// A plant with async-halfcheetah's layout: rootx's velocity, then position and velocity of rootz,
// rooty and the six actuated joints (bthigh … ffoot), driven by 6 actuators as a damped linear system:
// what the benchmark needs of it is readings with plausible values, not the cheetah's dynamics.
struct cheetah_layout {
  using scalar_type = double;
  using space_type = lans::signaled_space<1, 2, 2, 2, 2, 2, 2, 2, 2>;
  using state_type = Eigen::Matrix<double, space_type::dim, 1>;
  using action_type = Eigen::Matrix<double, 6, 1>;
  static constexpr int action_dim = 6;

  state_type reset(lans::rng& g) {
    for (int j = 0; j < space_type::dim; ++j) s[j] = lans::random::uniform(g, -0.1, 0.1);
    t = 0;
    return s;
  }
  lans::step_result<double, space_type::dim> step(const action_type& a) {
    constexpr double dt = 0.05;
    for (int c = 1; c < space_type::n_channels; ++c) {
      const int pos = space_type::offset(c), vel = pos + 1;
      const double drive = c >= 3 ? a[c - 3] : 0.0;  // channels 3 … 8 are the actuated joints
      s[vel] += dt * (drive - 0.5 * s[vel] - 2.0 * s[pos]);
      s[pos] += dt * s[vel];
    }
    s[0] = 0.9 * s[0] + 0.1 * s[space_type::offset(3) + 1];  // rootx velocity follows the back thigh
    ++t;
    return {s, -0.1 * a.squaredNorm(), false, t >= 1000};
  }
  [[nodiscard]] action_type action_low() const { return action_type::Constant(-1.0); }
  [[nodiscard]] action_type action_high() const { return action_type::Constant(1.0); }

  state_type s = state_type::Zero();
  int t = 0;
};

using amdp_t = lans::async_env<cheetah_layout, lans::renewal::discrete_gamma>;  // lans-train's k = 1
using controller_t = lans::deploy::controller<amdp_t>;  // the App. B actor (sac::default_spec)
using observer_t = lans::deploy::stream_observer<amdp_t::space_type, amdp_t::action_dim, amdp_t::history>;
constexpr std::int64_t period_ns = 50'000'000;  // HalfCheetah's dt (frame skip 5 × 0.01 s)

enum class timed { tick_act, tick, act };

double quantile_us(std::vector<std::int64_t>& v, double p) {
  std::sort(v.begin(), v.end());
  const auto k = static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size())));
  return 1e-3 * static_cast<double>(v[std::min(v.size(), std::max<std::size_t>(k, 1)) - 1]);
}

template <timed What>
void deploy_step(benchmark::State& state) {
  using clock = std::chrono::steady_clock;
  // 4,096 steps of the plant under random actions, as the sensors would have delivered them.
  amdp_t amdp(cheetah_layout{}, lans::renewal::discrete_gamma::paper());
  lans::rng g(1);
  std::vector<amdp_t::observation_type> feed{amdp.reset(g)};
  while (feed.size() < 4096) {
    amdp_t::action_type u;
    for (int j = 0; j < 6; ++j) u[j] = lans::random::uniform(g, -1.0, 1.0);
    const auto r = amdp.step(u);
    feed.push_back(r.observation);
    if (r.truncated) feed.push_back(amdp.reset(g));
  }
  const lans::sac::agent<> ag(lans::encoding_for<amdp_t>().layout(), 7,
                              lans::sac::train_config::from_spec<lans::sac::default_spec>());
  controller_t ctrl(ag.actor(), lans::encoding_for<amdp_t>(), amdp.action_low(), amdp.action_high());
  observer_t obs;
  if (!lans_test::hooks_count()) {
    state.SkipWithError("the allocation hooks count nothing");
    return;
  }
  std::vector<std::int64_t> times;
  times.reserve(static_cast<std::size_t>(state.max_iterations));
  long allocations = 0, eigen_allocations = 0;
  double checksum = 0;
  std::size_t k = 0;
  std::int64_t t = 0;
  for (auto _ : state) {
    const auto& o = feed[k];
    t += period_ns;
    for (int i = 0; i < amdp_t::n_channels; ++i) {
      if (!o.received[i]) continue;
      const int off = amdp_t::space_type::offset(i), dim = amdp_t::space_type::channel_dim(i);
      benchmark::DoNotOptimize(obs.push(i, t - period_ns / 2 + 97 * i, o.values.segment(off, dim)));
    }
    const long n0 = lans_test::news.load(std::memory_order_relaxed),
               e0 = lans_test::eigen_mallocs.load(std::memory_order_relaxed);
    Eigen::internal::set_is_malloc_allowed(false);
    const auto t0 = clock::now();
    const auto& ob = obs.tick(t);
    const auto t1 = clock::now();
    const auto u = ctrl.act(ob);
    obs.record_action(u);
    const auto t2 = clock::now();
    Eigen::internal::set_is_malloc_allowed(true);
    allocations += lans_test::news.load(std::memory_order_relaxed) - n0;
    eigen_allocations += lans_test::eigen_mallocs.load(std::memory_order_relaxed) - e0;
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(What == timed::tick  ? t1 - t0
                                                                         : What == timed::act ? t2 - t1
                                                                                              : t2 - t0)
                        .count();
    times.push_back(ns);
    state.SetIterationTime(1e-9 * static_cast<double>(ns));
    checksum += u[0];
    if (++k == feed.size()) {
      // The end of the recording: a new episode, as a control loop starts one.
      k = 0;
      obs.reset();
      ctrl.reset();
    }
  }
  benchmark::DoNotOptimize(checksum);
  state.counters["p50_us"] = quantile_us(times, 0.50);
  state.counters["p99_us"] = quantile_us(times, 0.99);
  state.counters["allocs"] = static_cast<double>(allocations);
  state.counters["eigen_allocs"] = static_cast<double>(eigen_allocations);
  state.counters["input_dim"] = lans::encoding_for<amdp_t>::dim;
}
// Nanoseconds, the unit ratio_main's budgets assume.
BENCHMARK(deploy_step<timed::tick_act>)->Name("deploy_tick_act")->UseManualTime();
BENCHMARK(deploy_step<timed::tick>)->Name("deploy_tick")->UseManualTime();
BENCHMARK(deploy_step<timed::act>)->Name("deploy_act")->UseManualTime();

}  // namespace

// The targets above as budgets: the mean step against 5 µs (the p50 target), its parts against it.
LANS_BENCHMARK_RATIO_MAIN({{"deploy_tick_act", "@5e-6"},
                           {"deploy_tick", "deploy_tick_act"},
                           {"deploy_act", "deploy_tick_act"}})
