// Wrapper overhead: one step of the point mass alone vs wrapped as an AMDP with the paper's renewal
// law (and with 3 actions of history, and with the stationary start).
#include <benchmark/benchmark.h>

#include "lans/amdp/async_env.hpp"
#include "lans/env/point_mass.hpp"
#include "lans/renewal/discrete_gamma.hpp"
#include "ratio_main.hpp"

namespace {
using env_t = lans::point_mass<double>;

void raw(benchmark::State& state) {
  env_t env(1000000);
  lans::rng g(1);
  env.reset(g);
  Eigen::Matrix<double, 1, 1> a(0.3);
  for (auto _ : state) {
    auto r = env.step(a);
    benchmark::DoNotOptimize(r);
    a[0] = -a[0];
  }
}
BENCHMARK(raw);

template <int K>
void wrapped(benchmark::State& state) {
  lans::async_env<env_t, lans::renewal::discrete_gamma, K> amdp(env_t(1000000),
                                                                lans::renewal::discrete_gamma::paper());
  lans::rng g(1);
  amdp.reset(g);
  Eigen::Matrix<double, 1, 1> a(0.3);
  const lans::encoding_for<decltype(amdp)> enc;
  Eigen::Matrix<float, enc.dim, 1> x;
  for (auto _ : state) {
    auto r = amdp.step(a);
    enc.encode(r.observation, x);
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(x);
    a[0] = -a[0];
  }
}
BENCHMARK(wrapped<1>)->Name("wrapped_k1");
BENCHMARK(wrapped<3>)->Name("wrapped_k3");
}  // namespace

LANS_BENCHMARK_RATIO_MAIN({{"wrapped_k1", "raw"}, {"wrapped_k3", "raw"}})
