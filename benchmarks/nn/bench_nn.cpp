// Neural core benchmarks at the paper's shape (32 sub-trajectories x 64 steps, obs 40, act 6).
// Fast build: -DLANS_NATIVE=ON -DLANS_OPENMP=ON (see benchmarks/nn/README.md).
//
// Against the hardware: main first measures this CPU's fp32 FMA peak in this process
// (../peak_flops.hpp, 1 and 2 threads); every GFLOP/s counter has an of_peak beside it (the fraction of
// the peak for the benchmark's thread count), BM_sac_step gives each phase's FLOPs, GFLOP/s and fraction,
// BM_step_passes the production (replayed) step pass by pass (sac_passes.hpp), BM_gru_recurrence the
// serial part; tables after the run say where the time goes. Allocations of the acting step are counted
// by tests/support/allocation_counter.hpp (included first, before Eigen).
#include "../../tests/support/allocation_counter.hpp"  // first: before Eigen

#include <benchmark/benchmark.h>

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "../peak_flops.hpp"
#include "../ratio_main.hpp"
#include "sac_passes.hpp"
#include "sac_step_work.hpp"

namespace {

using namespace lans::nn;
constexpr Eigen::Index kObs = 40, kAct = 6, kB = 32, kL = 64, kN = kB * kL;

// n OpenMP threads for lans::nn::parallel_invoke; Eigen's own GEMM stays single-threaded, since its
// spin-waiting block synchronisation collapses when the other core is busy with another process.
void set_threads(int n) { lans::nn::use_network_level_threading(n); }

// of_peak: the benchmark's GFLOP/s (flops per iteration over the mean real time) over the peak for
// `threads` threads measured at start-up.
void fraction_of_peak(benchmark::State& st, double flops, double seconds, int threads) {
  const double pk = lans_bench::process_peak().for_threads(threads);
  if (pk > 0 && seconds > 0)
    st.counters["of_peak"] = flops / (seconds / static_cast<double>(st.iterations())) * 1e-9 / pk;
}

// The phases of BM_sac_step (sac_step_work.hpp) with their FLOPs by the reference's matched count, left
// for the table after the run.
struct sac_step_report {
  bool filled = false;
  double step_ms = 0;
  std::array<double, 6> ms{}, flops{};
};
std::array<sac_step_report, 3> step_reports;
constexpr std::array<const char*, 6> phase_names = {"actor forward",          "target critics",
                                                    "critic updates (+Adam)", "frozen critics dX",
                                                    "actor backward + Adam",  "temperature, Polyak"};

// The cache sizes Eigen read off this CPU, before main() pinned them (product_blocking.hpp).
std::array<std::ptrdiff_t, 3> detected_caches{};

// One recurrent SAC step per iteration on `threads` threads; the time of each phase in w.phase_s.
void time_sac_steps(benchmark::State& st, lans_bench::sac_step_work& w, int threads) {
  set_threads(threads);
  w.parallel = threads > 1;
  for (int i = 0; i < 2; ++i) w.step();
  w.phase_s = {};
  for (auto _ : st) {
    w.step();
    benchmark::ClobberMemory();
  }
}

void BM_sac_step(benchmark::State& st) {
  const int threads = static_cast<int>(st.range(0));
  lans_bench::sac_step_work w(kObs, kAct, kB, kL);
  time_sac_steps(st, w, threads);
  const double flops = lans_bench::step_flops(kObs, kAct, kN);
  const auto pf = lans_bench::phase_flops(kObs, kAct, kN);
  const char* names[] = {"ms_actor_fwd",  "ms_targets",   "ms_critic_upd",
                         "ms_frozen_bwd", "ms_actor_bwd", "ms_rest"};
  const double it = static_cast<double>(st.iterations()),
               pk = lans_bench::process_peak().for_threads(threads);
  sac_step_report& r = step_reports[static_cast<std::size_t>(std::min(threads, 2))];
  r = {};
  for (std::size_t k = 0; k < 6; ++k) {
    r.ms[k] = 1e3 * w.phase_s[k] / it;
    r.flops[k] = pf[k];
    r.step_ms += r.ms[k];
    st.counters[names[k]] = r.ms[k];
  }
  r.filled = true;
  st.counters["steps/s"] = benchmark::Counter(1, benchmark::Counter::kIsIterationInvariantRate);
  st.counters["GFLOP/s"] = benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  if (pk > 0) st.counters["of_peak"] = flops / (r.step_ms * 1e6) / pk;
}

void print_sac_step_table() {
  for (std::size_t t = 1; t < step_reports.size(); ++t) {
    const sac_step_report& r = step_reports[t];
    if (!r.filled) continue;
    const double pk = lans_bench::process_peak().for_threads(static_cast<int>(t));
    std::printf(
        "\nBM_sac_step/%zu (the reference's passes, matched FLOP count), fractions of the %.1f GFLOP/s "
        "peak measured above\n",
        t, pk);
    std::printf("  %-28s %8s %9s %9s %8s %8s\n", "phase", "GFLOP", "ms", "GFLOP/s", "of peak", "of step");
    double total = 0;
    for (std::size_t k = 0; k < 6; ++k) {
      total += r.flops[k];
      const double g = r.ms[k] > 0 ? r.flops[k] / (r.ms[k] * 1e6) : 0;
      std::printf("  %-28s %8.3f %9.2f %9.1f %7.1f%% %7.1f%%\n", phase_names[k], r.flops[k] * 1e-9, r.ms[k],
                  g, 100 * g / pk, 100 * r.ms[k] / r.step_ms);
    }
    const double g = total / (r.step_ms * 1e6);
    std::printf("  %-28s %8.3f %9.2f %9.1f %7.1f%% %7.1f%%\n", "whole step", total * 1e-9, r.step_ms, g,
                100 * g / pk, 100.0);
  }
}
BENCHMARK(BM_sac_step)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

// BM_sac_step/1 with the cache sizes this CPU reports in place of the pinned ones: what
// pin_product_blocking() costs or saves here (the ratio BM_sac_step/1 over this one).
void BM_sac_step_detected_caches(benchmark::State& st) {
  Eigen::setCpuCacheSizes(detected_caches[0], detected_caches[1], detected_caches[2]);
  lans_bench::sac_step_work w(kObs, kAct, kB, kL);
  time_sac_steps(st, w, 1);
  lans::nn::pin_product_blocking();
  st.counters["l1_KiB"] = static_cast<double>(detected_caches[0]) / 1024;
  st.counters["GFLOP/s"] = benchmark::Counter(lans_bench::step_flops(kObs, kAct, kN) * 1e-9,
                                              benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_sac_step_detected_caches)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

void BM_actor_fwd_bwd(benchmark::State& st) {
  set_threads(static_cast<int>(st.range(0)));
  actor<float> pi(kObs, kAct, 1);
  const matrix<float> obs = matrix<float>::Random(kObs, kN), da = matrix<float>::Random(kAct, kN);
  const row_vector<float> dl = row_vector<float>::Random(kN);
  lans::rng g(1);
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : st) {
    pi.forward(obs, kB, g);
    pi.zero_grad();
    pi.backward(da, dl, grad_mode::params);
    benchmark::ClobberMemory();
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double flops = 3 * 2 * lans_bench::net_macs(kObs, 2 * kAct) * kN;
  fraction_of_peak(st, flops, secs, static_cast<int>(st.range(0)));
  st.counters["GFLOP/s"] = benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_actor_fwd_bwd)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_critic_fwd_bwd(benchmark::State& st) {
  set_threads(static_cast<int>(st.range(0)));
  critic<float> q(kObs, kAct, 2);
  const matrix<float> obs = matrix<float>::Random(kObs, kN), act = matrix<float>::Random(kAct, kN);
  const row_vector<float> dq = row_vector<float>::Random(kN);
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : st) {
    q.forward(obs, act, kB);
    q.zero_grad();
    q.backward(dq, grad_mode::params);
    benchmark::ClobberMemory();
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double flops = 3 * 2 * lans_bench::net_macs(kObs + kAct, 1) * kN;
  fraction_of_peak(st, flops, secs, static_cast<int>(st.range(0)));
  st.counters["GFLOP/s"] = benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_critic_fwd_bwd)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// A frozen critic inside the actor loss: forward, then the action gradient only (no dW).
void BM_critic_fwd_input_grad(benchmark::State& st) {
  set_threads(static_cast<int>(st.range(0)));
  critic<float> q(kObs, kAct, 2);
  const matrix<float> obs = matrix<float>::Random(kObs, kN), act = matrix<float>::Random(kAct, kN);
  const row_vector<float> dq = row_vector<float>::Random(kN);
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : st) {
    q.forward(obs, act, kB);
    q.backward(dq, grad_mode::input);
    benchmark::DoNotOptimize(q.net().input_grad().data());
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double flops = 2 * 2 * lans_bench::net_macs(kObs + kAct, 1) * kN;
  fraction_of_peak(st, flops, secs, static_cast<int>(st.range(0)));
  st.counters["GFLOP/s"] = benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_critic_fwd_input_grad)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_critic_fwd(benchmark::State& st) {
  set_threads(static_cast<int>(st.range(0)));
  critic<float> q(kObs, kAct, 2);
  const matrix<float> obs = matrix<float>::Random(kObs, kN), act = matrix<float>::Random(kAct, kN);
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : st) {
    benchmark::DoNotOptimize(q.forward(obs, act, kB).data());
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double flops = 2 * lans_bench::net_macs(kObs + kAct, 1) * kN;
  fraction_of_peak(st, flops, secs, static_cast<int>(st.range(0)));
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
// Nanoseconds, the unit ratio_main's budgets and ratios assume.
BENCHMARK(BM_actor_inference)->UseRealTime();

// One deterministic acting step (GRU cell + MLP + tanh(mu)), single thread, with the
// heap allocations inside the loop counted (operator new and Eigen's malloc; the target is 0). At the
// paper's obs 40; benchmarks/deploy's deploy_act is the same step on HalfCheetah's encoded input
// behind the deploy controller.
void BM_actor_inference_deterministic(benchmark::State& st) {
  set_threads(1);
  actor<float> pi(kObs, kAct, 1);
  auto s = pi.make_step_state();
  const matrix<float> obs = matrix<float>::Random(kObs, 256);
  if (!lans_test::hooks_count()) {
    st.SkipWithError("the allocation hooks count nothing");
    return;
  }
  Eigen::Index i = 0;
  // Everything inside the timed loop, the benchmark library's bookkeeping included, is counted.
  const long n0 = lans_test::news.load(), e0 = lans_test::eigen_mallocs.load();
  Eigen::internal::set_is_malloc_allowed(false);
  for (auto _ : st) {
    benchmark::DoNotOptimize(pi.act_deterministic(obs.col(i++ & 255), s).data());
  }
  Eigen::internal::set_is_malloc_allowed(true);
  st.counters["allocs"] = static_cast<double>(lans_test::news.load() - n0);
  st.counters["eigen_allocs"] = static_cast<double>(lans_test::eigen_mallocs.load() - e0);
}
BENCHMARK(BM_actor_inference_deterministic)->UseRealTime();

// The floor under BM_actor_inference_deterministic: one step multiplies every weight once, so it cannot take
// less than reading the actor's parameters once (read_once: vector loads, 4 sums). Arg 1 reads all of them
// (683 KB at App. B sizes), Arg 2 the first half: when the whole set is larger than a core's L2, each
// acting step streams it from L3 again (the reads are cyclic, so a least-recently-used L2 keeps nothing
// of it), while the half stays in L2.
void BM_actor_weights_read(benchmark::State& st) {
  set_threads(1);
  const actor<float> pi(kObs, kAct, 1);
  const std::int64_t n = pi.param_count() / st.range(0);
  float sum = 0;
  for (auto _ : st) {
    sum += lans_bench::read_once(pi.params().data(), n);
    benchmark::DoNotOptimize(sum);
  }
  const double bytes = static_cast<double>(n) * sizeof(float);
  st.counters["KB"] = bytes / 1024;
  st.counters["L2_KB"] = static_cast<double>(lans_bench::l2_cache_bytes()) / 1024;
  st.counters["GB/s"] = benchmark::Counter(bytes * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_actor_weights_read)->Arg(1)->Arg(2)->UseRealTime();

// The replayed step pass by pass and the serial GRU recurrence (sac_passes.hpp).
[[maybe_unused]] const bool passes_registered =
    lans_bench::register_pass_benchmarks("BM_step_passes", "BM_gru_recurrence");

}  // namespace

// The malloc setting a training binary would use (see malloc_tuning.hpp); LANS_BENCH_DEFAULT_MALLOC=1 in
// the environment measures without it. The peak is measured first; the ratios (ratio_main.hpp, ns) set the
// deterministic acting step against its 5 us target, against the sampled step and against
// reading the actor's weights once, and the gradient step at the pinned blocking against the CPU's own.
int main(int argc, char** argv) {
  if (std::getenv("LANS_BENCH_DEFAULT_MALLOC") == nullptr) lans::nn::keep_freed_memory();
  detected_caches = {Eigen::l1CacheSize(), Eigen::l2CacheSize(), Eigen::l3CacheSize()};
  lans::nn::pin_product_blocking();  // the blocking lans-train trains with
  const bool timing = !lans_bench::times_nothing(argc, argv);
  if (timing) {
    lans_bench::process_peak() = lans_bench::measure_peak();
    lans_bench::print_peak(lans_bench::process_peak());
#ifdef LANS_GEMM_BF16
    std::printf("LANS_GEMM_BF16: float products with bf16 operands (nn/detail/gemm_bf16.hpp): %s\n",
                lans::nn::detail::bf16::available() ? "on, this CPU has AVX512_BF16"
                                                    : "off, this CPU has no AVX512_BF16 (fp32 products)");
#endif
  }
  const int rc = lans_bench::ratio_main(argc, argv,
                                        {{"BM_actor_inference_deterministic", "@5e-6"},
                                         {"BM_actor_inference_deterministic", "BM_actor_inference"},
                                         {"BM_actor_inference_deterministic", "BM_actor_weights_read/1"},
                                         {"BM_step_passes/2", "BM_sac_step/2"},
                                         {"BM_sac_step/1", "BM_sac_step_detected_caches"}});
  if (timing) {
    print_sac_step_table();
    lans_bench::print_pass_table(lans_bench::process_peak());
  }
  return rc;
}
