// Noise policies on one 32 × 64 batch (the paper's B × L) with the channel layouts of the paper's
// tasks: HalfCheetah (17 values in 9 joint channels) and Ant (105 values: free joint, 8 joints, contact
// forces). The budget is one gradient step: 50 ms at the 20 steps/s target of the neural core.
#include <benchmark/benchmark.h>

#include "lans/data/sequence_batch.hpp"
#include "lans/noise/noise.hpp"
#include "lans/space/signaled_space.hpp"
#include "ratio_main.hpp"

namespace {
using cheetah_space = lans::signaled_space<1, 2, 2, 2, 2, 2, 2, 2, 2>;
using ant_space = lans::signaled_space<11, 2, 2, 2, 2, 2, 2, 2, 2, 78>;

template <class Space>
lans::sequence_batch<float, Space> recorded_batch() {
  lans::sequence_batch<float, Space> b;
  b.resize(32, 64);
  lans::rng g(3);
  for (Eigen::Index c = 0; c < b.values.cols(); ++c) {
    for (int r = 0; r < Space::dim; ++r) b.values(r, c) = lans::random::uniform<float>(g, -1.f, 1.f);
    for (int i = 0; i < Space::n_channels; ++i) b.received(i, c) = lans::random::bernoulli(g, 0.39);
  }
  b.imputed = b.values;
  b.prefix_imputed.setZero();
  b.prefix_delta.setZero();
  lans::recompute_imputation(b);
  return b;
}

template <class Space, class Policy>
void apply_policy(benchmark::State& state) {
  const auto recorded = recorded_batch<Space>();
  auto batch = recorded;
  const Policy policy{};
  lans::rng g(5);
  for (auto _ : state) {
    state.PauseTiming();
    batch = recorded;
    state.ResumeTiming();
    policy.apply(batch, g);
    benchmark::DoNotOptimize(batch.imputed.data());
  }
}

template <class Space>
void copy_only(benchmark::State& state) {
  const auto recorded = recorded_batch<Space>();
  auto batch = recorded;
  for (auto _ : state) {
    batch = recorded;
    benchmark::DoNotOptimize(batch.imputed.data());
  }
}

BENCHMARK(apply_policy<cheetah_space, lans::lans_masking>)->Name("lans_halfcheetah");
BENCHMARK(apply_policy<ant_space, lans::lans_masking>)->Name("lans_ant");
BENCHMARK(apply_policy<cheetah_space, lans::dae_masking>)->Name("dae_halfcheetah");
BENCHMARK(apply_policy<cheetah_space, lans::gaussian_noise>)->Name("gauss_halfcheetah");
BENCHMARK(copy_only<cheetah_space>)->Name("copy_halfcheetah");
BENCHMARK(copy_only<ant_space>)->Name("copy_ant");
}  // namespace

LANS_BENCHMARK_RATIO_MAIN({{"lans_halfcheetah", "copy_halfcheetah"},
                           {"lans_ant", "copy_ant"},
                           {"lans_halfcheetah", "@0.05"},
                           {"lans_ant", "@0.05"},
                           {"dae_halfcheetah", "@0.05"},
                           {"gauss_halfcheetah", "@0.05"}})
