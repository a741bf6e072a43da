// Neural core benchmarks at the paper's shape (32 sub-trajectories x 64 steps, obs 40, act 6).
// Fast build: -DLANS_NATIVE=ON -DLANS_OPENMP=ON (see benchmarks/nn/README.md).
#include <benchmark/benchmark.h>

#include <cstdlib>

#include "sac_step_work.hpp"

namespace {

using namespace lans::nn;
constexpr Eigen::Index kObs = 40, kAct = 6, kB = 32, kL = 64, kN = kB * kL;

// n OpenMP threads for lans::nn::parallel_invoke; Eigen's own GEMM stays single-threaded, since its
// spin-waiting block synchronisation collapses when the other core is busy with another process.
void set_threads(int n) { lans::nn::use_network_level_threading(n); }

void BM_sac_step(benchmark::State& st) {
  set_threads(static_cast<int>(st.range(0)));
  lans_bench::sac_step_work w(kObs, kAct, kB, kL);
  w.parallel = st.range(0) > 1;
  for (int i = 0; i < 2; ++i) w.step();
  w.phase_s = {};
  for (auto _ : st) {
    w.step();
    benchmark::ClobberMemory();
  }
  const double flops = lans_bench::step_flops(kObs, kAct, kN);
  const char* names[] = {"ms_actor_fwd",  "ms_targets",   "ms_critic_upd",
                         "ms_frozen_bwd", "ms_actor_bwd", "ms_rest"};
  for (std::size_t k = 0; k < 6; ++k) {
    st.counters[names[k]] = 1e3 * w.phase_s[k] / static_cast<double>(st.iterations());
  }
  st.counters["steps/s"] = benchmark::Counter(1, benchmark::Counter::kIsIterationInvariantRate);
  st.counters["GFLOP/s"] = benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_sac_step)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

void BM_actor_fwd_bwd(benchmark::State& st) {
  set_threads(static_cast<int>(st.range(0)));
  actor<float> pi(kObs, kAct, 1);
  const matrix<float> obs = matrix<float>::Random(kObs, kN), da = matrix<float>::Random(kAct, kN);
  const row_vector<float> dl = row_vector<float>::Random(kN);
  lans::rng g(1);
  for (auto _ : st) {
    pi.forward(obs, kB, g);
    pi.zero_grad();
    pi.backward(da, dl, grad_mode::params);
    benchmark::ClobberMemory();
  }
  const double flops = 3 * 2 * lans_bench::net_macs(kObs, 2 * kAct) * kN;
  st.counters["GFLOP/s"] = benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_actor_fwd_bwd)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_critic_fwd_bwd(benchmark::State& st) {
  set_threads(static_cast<int>(st.range(0)));
  critic<float> q(kObs, kAct, 2);
  const matrix<float> obs = matrix<float>::Random(kObs, kN), act = matrix<float>::Random(kAct, kN);
  const row_vector<float> dq = row_vector<float>::Random(kN);
  for (auto _ : st) {
    q.forward(obs, act, kB);
    q.zero_grad();
    q.backward(dq, grad_mode::params);
    benchmark::ClobberMemory();
  }
  const double flops = 3 * 2 * lans_bench::net_macs(kObs + kAct, 1) * kN;
  st.counters["GFLOP/s"] = benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_critic_fwd_bwd)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// A frozen critic inside the actor loss: forward, then the action gradient only (no dW).
void BM_critic_fwd_input_grad(benchmark::State& st) {
  set_threads(static_cast<int>(st.range(0)));
  critic<float> q(kObs, kAct, 2);
  const matrix<float> obs = matrix<float>::Random(kObs, kN), act = matrix<float>::Random(kAct, kN);
  const row_vector<float> dq = row_vector<float>::Random(kN);
  for (auto _ : st) {
    q.forward(obs, act, kB);
    q.backward(dq, grad_mode::input);
    benchmark::DoNotOptimize(q.net().input_grad().data());
  }
  const double flops = 2 * 2 * lans_bench::net_macs(kObs + kAct, 1) * kN;
  st.counters["GFLOP/s"] = benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_critic_fwd_input_grad)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_critic_fwd(benchmark::State& st) {
  set_threads(static_cast<int>(st.range(0)));
  critic<float> q(kObs, kAct, 2);
  const matrix<float> obs = matrix<float>::Random(kObs, kN), act = matrix<float>::Random(kAct, kN);
  for (auto _ : st) {
    benchmark::DoNotOptimize(q.forward(obs, act, kB).data());
  }
  const double flops = 2 * lans_bench::net_macs(kObs + kAct, 1) * kN;
  st.counters["GFLOP/s"] = benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_critic_fwd)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_actor_inference(benchmark::State& st) {
  set_threads(1);
  actor<float> pi(kObs, kAct, 1);
  auto s = pi.make_step_state();
  const matrix<float> obs = matrix<float>::Random(kObs, 256);
  lans::rng g(3);
  Eigen::Index i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(pi.act(obs.col(i++ & 255), s, g).data());
  }
}
BENCHMARK(BM_actor_inference)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace

// BENCHMARK_MAIN with the malloc setting a training binary would use (see malloc_tuning.hpp);
// LANS_BENCH_DEFAULT_MALLOC=1 in the environment measures without it.
int main(int argc, char** argv) {
  if (std::getenv("LANS_BENCH_DEFAULT_MALLOC") == nullptr) lans::nn::keep_freed_memory();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
